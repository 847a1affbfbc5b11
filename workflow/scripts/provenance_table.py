"""Provenance table of the report: one row per simulated case (status, and for results the
code and py-pde versions that made them, the options hash, the config hash they were made
under), headed by this workflow's code version, config hash and package versions."""

import html
import sys

import pandas as pd

from geldp import provenance as P

smk = snakemake  # noqa: F821
with open(smk.log[0], "w") as log:
    sys.stderr = log
    rec = P.record(smk.config)
    rows = []
    for path in smk.input.sims:
        a = P.read_hdf5_provenance(path)
        stamped = a.get("provenance") if isinstance(a.get("provenance"), dict) else {}
        status = str(a.get("status", "ok"))
        rows.append({
            "case": a.get("case", ""),
            "status": "ok" if status == "ok" else "not computed",
            "reason": "" if status == "ok" else str(a.get("reason", "")),
            "code_version": stamped.get("code_version", a.get("code_version", "")),
            "py_pde_version": a.get("py_pde_version", ""),
            "config_hash": stamped.get("config_hash", "not stamped"),
            "options_hash": P.options_hash(a.get("params", a.get("overrides", {}))),
        })
    table = pd.DataFrame(rows)
    table.to_csv(smk.output.csv, index=False)
    head = [("workflow code version", rec["code_version"]), ("config hash", rec["config_hash"])]
    head += [(f"package {k}", v) for k, v in rec["packages"].items()]
    n_bad = int((table["status"] != "ok").sum()) if len(table) else 0
    parts = ["<html><head><meta charset='utf-8'><title>Provenance</title></head><body>",
             "<h1 id='provenance'>Provenance and run status</h1>",
             f"<p id='run-status'>{len(table) - n_bad} of {len(table)} cases computed; "
             f"{n_bad} not computed.</p>",
             "<table id='provenance-summary' border='1'>"]
    parts += [f"<tr><th>{html.escape(k)}</th><td>{html.escape(str(v))}</td></tr>" for k, v in head]
    parts += ["</table>", table.to_html(index=False, table_id="provenance-cases", border=1), "</body></html>"]
    with open(smk.output.html, "w") as f:
        f.write("\n".join(parts))
    print(f"{len(table)} cases, {n_bad} not computed", file=log)
