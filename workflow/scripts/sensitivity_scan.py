"""results/sensitivity/scans/{scan}.csv: a one-parameter scan of the headline numbers.

spec (config sensitivity.scans.<scan>): option (an engine option, or analysis.<key> for
a post-processing definition such as analysis.release_threshold), values, targets (keys
of geldp.sensitivity.SCAN_METRICS), base (the reading the scan starts from).
"""

import os
import sys

import pandas as pd

from geldp import sensitivity as S

smk = snakemake  # noqa: F821
spec = dict(smk.params.spec)
with open(smk.log[0], "w") as log:
    sys.stderr = log
    log.flush()
    os.dup2(log.fileno(), 1)  # CVODE writes its warnings from C, past sys.stderr
    os.dup2(log.fileno(), 2)
    base = S.get_reading(spec.get("base", "default")).overrides
    rows = S.scan(spec["option"], list(spec["values"]), list(spec["targets"]), base, smk.params.analysis,
                  dict(smk.params.limits))
    for r in rows:
        print(f"{r['option']}={r['value']}: {r['target']} = {r['metric']:.4g} ({r['status']}) {r['reason']}", file=log)
pd.DataFrame(rows).assign(scan=smk.wildcards.scan, base=spec.get("base", "default")).to_csv(smk.output[0], index=False)
