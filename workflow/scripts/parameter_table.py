"""results/tables/parameters.{csv,md,html}: the paper's Table next to our values."""

import json
import sys

import pandas as pd

from geldp.parameters import Parameters, parse_assignments
from geldp.report import parameter_rows, to_markdown

smk = snakemake  # noqa: F821
with open(smk.log[0], "w") as log:
    sys.stderr = log
    values = Parameters(parse_assignments(list(smk.params.sets))).as_dict()
    with open(smk.input.estimates) as f:
        estimates = json.load(f)
    values.update({k: v for k, v in estimates.items() if k in values})  # the engine's estimates
    rows = parameter_rows(values)
    df = pd.DataFrame(rows)
    df.to_csv(smk.output.csv, index=False)
    with open(smk.output.md, "w") as f:
        f.write(to_markdown(rows, ["symbol", "meaning", "paper", "ours", "rel_diff", "option", "note"]))
    df.to_html(smk.output.html, index=False, na_rep="", float_format=lambda x: f"{x:.4g}")
    print(f"{len(rows)} parameters", file=log)
