"""results/tables/headline.{csv,md,html,json}: every claim, paper vs ours, verdict."""

import json
import sys

import pandas as pd

from geldp import analysis as A
from geldp import report as R

smk = snakemake  # noqa: F821
with open(smk.log[0], "w") as log:
    sys.stderr = log
    results = A.load_results(smk.input.sims)
    metrics = {c: A.case_metrics(r, smk.params.analysis) for c, r in results.items()}
    with open(smk.input.estimates) as f:
        estimates = json.load(f)
    rows = R.evaluate_claims(results, metrics, estimates, smk.params.figures, smk.params.headline, smk.params.analysis)
    df = pd.DataFrame(rows, columns=R.COLUMNS)
    df.to_csv(smk.output.csv, index=False)
    counts = df["verdict"].value_counts().to_dict()
    summary = ", ".join(f"{v}: {n}" for v, n in counts.items())
    failed = {c: r.get("reason") for c, r in results.items() if not A.is_ok(r)}
    with open(smk.output.md, "w") as f:
        f.write("# Headline: the paper's claims against this reproduction\n\n")
        f.write(f"Rows: {len(df)} ({summary}).\n\n")
        if failed:
            f.write("Failed simulations: " + "; ".join(f"{c}: {why}" for c, why in failed.items()) + "\n\n")
        f.write(R.to_markdown(rows))
    html = df.to_html(index=False, na_rep="", float_format=lambda x: f"{x:+.3g}")
    with open(smk.output.html, "w") as f:
        f.write("<html><head><meta charset='utf-8'><title>Headline</title></head><body>\n")
        f.write(f"<p>Rows: {len(df)} ({summary}).</p>\n")
        if failed:
            f.write("<p>Failed simulations: " + "; ".join(f"{c}: {why}" for c, why in failed.items()) + "</p>\n")
        f.write(html + "\n</body></html>\n")
    with open(smk.output.json, "w") as f:
        json.dump({"by_claim": R.verdict_summary(rows), "counts": counts, "failed": failed}, f, indent=1)
    print(summary, file=log)
