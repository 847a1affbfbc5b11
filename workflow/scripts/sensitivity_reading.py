"""results/sensitivity/readings/{reading}.json: every headline case under one reading.

All cases run in this one process through the engine's API (geldp.sensitivity.run_case);
a failed or ill-posed run is kept as a marker with the engine's failure class and message.
"""

import json
import os
import sys
import time

from geldp import sensitivity as S

smk = snakemake  # noqa: F821
name = smk.wildcards.reading
with open(smk.log[0], "w") as log:
    sys.stderr = log
    log.flush()
    os.dup2(log.fileno(), 1)  # CVODE writes its warnings from C, past sys.stderr
    os.dup2(log.fileno(), 2)
    start = time.perf_counter()
    reading = S.get_reading(name)
    results = S.run_reading(reading.overrides, smk.params.cases, dict(smk.params.limits))
    summary = S.reading_summary(name, results, S.estimates(reading.overrides), smk.params.figures,
                                smk.params.headline, smk.params.analysis)
    summary["overrides"] = reading.overrides
    summary["process_wall_s"] = time.perf_counter() - start
    for case, f in summary["failures"].items():
        print(f"{name}: {case}: FAILED ({f['reason']})", file=log)
    print(f"{name}: {summary['n_reproduced']}/{summary['n_rows']} rows reproduced/passed; "
          f"{S.conservation_label(summary)}; {summary['process_wall_s']:.1f} s", file=log)
with open(smk.output[0], "w") as f:
    json.dump(summary, f, indent=1, default=float)
