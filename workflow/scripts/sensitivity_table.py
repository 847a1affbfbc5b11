"""The fidelity study's outputs.

results/tables/sensitivity.{csv,md,html,json}: one row per reading (headline numbers
S1a-S3c, E1 with ok/x against the paper's tolerance, the qualitative checks, mass
conservation, failed runs); results/tables/scan_account.csv: per scanned number, the
parameter value that reproduces it or how close the scan gets; results/tables/
differences.{md,html}: "Where we differ from the paper" for the active configuration;
results/figures/sensitivity_scans.png.
"""

import json
import sys

import pandas as pd

from geldp import sensitivity as S

smk = snakemake  # noqa: F821
with open(smk.log[0], "w") as log:
    sys.stderr = log
    tol_cons = float(smk.params.conservation_tol)
    summaries = []
    for path in smk.input.readings:
        with open(path) as f:
            summaries.append(json.load(f))
    active = S.matching_reading(smk.params.overrides)
    best = S.recommend(summaries, tol_cons)
    rows = [S.paper_row()] + S.table_rows(summaries, active)
    df = pd.DataFrame(rows, columns=S.TABLE_COLUMNS)
    df.to_csv(smk.output.csv, index=False)

    scan_rows = []
    for path in smk.input.scans:
        scan_rows += pd.read_csv(path).to_dict("records")
    accounts = S.closest_account(scan_rows, float(smk.params.tolerance["relative"]))
    acc_df = pd.DataFrame(accounts)
    acc_df.to_csv(smk.output.account, index=False)
    S.plot_scans(scan_rows, smk.output.figure)

    headline = pd.read_csv(smk.input.headline, keep_default_na=False).to_dict("records")
    for r in headline:
        try:
            r["rel_diff"] = float(r["rel_diff"])
        except (TypeError, ValueError):
            r["rel_diff"] = float("nan")
    diff = S.differences(headline, summaries, accounts, tol_cons)

    failed = {s["reading"]: s["failures"] for s in summaries if s["failures"]}
    drift = {s["reading"]: S.conservation_label(s, tol_cons) for s in summaries}
    wall = {s["reading"]: s.get("process_wall_s") for s in summaries}
    legend = ("Cells: our value, then `ok` (within the headline tolerance) or `x`; `n/c` = not computed "
              "(a needed case failed or never swelled). Checks: pass / FAIL. `reproduced` counts every "
              "headline row (P1-E1) reproduced or passed. Conservation: max relative drift of "
              "series/copper_total and of series/acid_total - series/acid_net_inflow over the closed-system "
              f"cases (tolerance {tol_cons:g}).")
    head = (f"Active configuration (config `overrides` = {json.dumps(smk.params.overrides)}): reading "
            f"**{active or 'none of the registry'}**. Best supported reading (most rows reproduced among the "
            f"mass-conserving readings without failed runs): **{best}**.")
    with open(smk.output.md, "w") as f:
        f.write("# Sensitivity study: the headline numbers under each reading of the paper\n\n")
        f.write(head + "\n\n" + legend + "\n\n")
        f.write(S.to_markdown(rows, S.TABLE_COLUMNS))
        f.write("\n## Readings\n\n")
        for s in summaries:
            rd = S.READINGS.get(s["reading"])
            f.write(f"* `{s['reading']}` (NOTES {rd.notes if rd else '?'}): {rd.description if rd else ''}; "
                    f"overrides `{json.dumps(s.get('overrides', {}))}`\n")
        f.write("\n## Failed or ill-posed runs (engine failure class and message)\n\n")
        for name, fl in failed.items():
            for case, info in fl.items():
                f.write(f"* {name} / {case}: {info['reason']}\n")
        if not failed:
            f.write("none\n")
        f.write("\n## What it would take (one-parameter scans)\n\n")
        f.write(S.to_markdown(accounts, ["target", "option", "base", "paper", "at_default", "best_value",
                                         "best_metric", "best_rel_diff", "crossing", "account", "failed"]))
    html_table = df.to_html(index=False, na_rep="")
    with open(smk.output.html, "w") as f:
        f.write("<html><head><meta charset='utf-8'><title>Sensitivity study</title></head><body>\n")
        f.write(f"<p>{head.replace('**', '')}</p><p>{legend}</p>\n{html_table}\n")
        f.write("<h3>What it would take (one-parameter scans)</h3>\n")
        f.write(acc_df.to_html(index=False, na_rep="") + "\n")
        f.write("<h3>Failed or ill-posed runs</h3><ul>\n")
        for name, fl in failed.items():
            for case, info in fl.items():
                f.write(f"<li>{name} / {case}: {info['reason']}</li>\n")
        f.write("</ul></body></html>\n")
    with open(smk.output.json, "w") as f:
        json.dump({"active": active, "best": best, "conservation": drift, "process_wall_s": wall,
                   "reproduced": {s["reading"]: f"{s['n_reproduced']}/{s['n_rows']}" for s in summaries},
                   "accounts": accounts}, f, indent=1, default=str)

    dcols = S.DIFF_COLUMNS
    intro = (f"Every headline claim (P1-E1) that the active configuration (reading {active or 'custom'}) does "
             "not reproduce, with the paper's number and ours, the readings of the sensitivity study that do "
             "reproduce it, what a one-parameter scan says it would take, and the most likely cause.")
    with open(smk.output.diff_md, "w") as f:
        f.write("# Where we differ from the paper\n\n" + intro + "\n\n")
        f.write(S.to_markdown(diff, dcols))
    with open(smk.output.diff_html, "w") as f:
        f.write("<html><head><meta charset='utf-8'><title>Where we differ from the paper</title></head><body>\n")
        f.write(f"<h2>Where we differ from the paper</h2><p>{intro}</p>\n")
        f.write(pd.DataFrame(diff, columns=dcols).to_html(index=False, na_rep="",
                                                          float_format=lambda x: f"{x:+.3g}") + "\n</body></html>\n")
    print(f"active {active}, best {best}; {len(diff)} headline rows differ", file=log)
