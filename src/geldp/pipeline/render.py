"""The renderers: each writes one result (a table of the pipeline, or a study's result object
from :mod:`geldp.study`) as its CSV, Markdown, HTML and figure files, with the one table
writer (:mod:`geldp.pipeline.tables`: pandas, one escaping HTML template). Nothing here
computes a number: the prose around the tables says what the result object holds.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from . import tables as T


def _g(digits: int):
    return lambda x: f"{x:.{digits}g}"


# ------------------------------------------------------------------------------ pipeline
def _json_safe(value: Any) -> Any:
    """NaN and infinities as null (strict JSON)."""
    import math

    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Mapping):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def headline(rows: Sequence[Mapping[str, Any]], columns: Sequence[str], by_claim: Mapping[str, str],
             failed: Mapping[str, str], reading: str, label: str, out,
             counterfactual_runs: Mapping[str, str] | None = None) -> str:
    """One reading's results/readings/<reading>/tables/headline.{csv,md,html,json}; returns the
    summary line (verdict: count)."""
    import pandas as pd

    df = pd.DataFrame(list(rows), columns=list(columns))
    counts = df["verdict"].value_counts().to_dict()
    summary = ", ".join(f"{v}: {n}" for v, n in counts.items())
    failed_line = ("Failed simulations: " + "; ".join(f"{c}: {why}" for c, why in failed.items())) if failed else ""
    md_head = (f"# Headline: the paper's claims against this reproduction, reading {T.md_text(reading)}\n\n"
               f"**Reading {T.md_text(reading)}: {T.md_text(label)}**\n\nRows: {len(df)} ({T.md_text(summary)}).\n\n"
               + (T.md_text(failed_line) + "\n\n" if failed else ""))
    html_head = ([T.paragraph(f"Reading {reading}: {label}", bold=True), T.paragraph(f"Rows: {len(df)} ({summary}).")]
                 + ([T.paragraph(failed_line)] if failed else []))
    T.write(df, csv=out.csv, md=out.md, md_rows=list(rows), md_columns=list(columns), md_head=md_head,
            html=out.html, title=f"Headline, reading {reading}", html_head=html_head,
            float_format=lambda x: f"{x:+.3g}")
    with open(out.json, "w") as f:
        json.dump(_json_safe({"reading": reading, "label": label, "by_claim": dict(by_claim), "counts": counts,
                              "failed": dict(failed), "rows": [dict(r) for r in rows],
                              "counterfactual_runs": dict(counterfactual_runs or {})}), f, indent=1)
    return summary


def readings_headline(table, claims, summaries, out, choices=(), rows_by_reading=None, paper=(), readings=None) -> None:
    """results/tables/headline.* (a column group per reading, the paper's value once),
    results/tables/readings.* (which claims each reading reproduces) and
    results/tables/choices.* (each reading's choice at every open point); ``table``,
    ``claims``: frames with two-level columns (group, column); ``summaries``: one line per
    reading; ``rows_by_reading``, ``paper`` (the paper's own inconsistencies): kept in
    headline.json for the reproduction document."""
    import pandas as pd

    from ..study.fidelity import OPEN_POINTS  # noqa: F401  (the choices' columns follow its fields)

    if getattr(out, "choices_csv", None):
        frame = pd.DataFrame(list(choices), columns=["reading", "notes", "open point", "the paper", "choice", "why",
                                                     "picked to match"])
        T.write(frame, csv=out.choices_csv, md=out.choices_md, md_head="# Each reading's choice at the paper's open points\n\n",
                html=out.choices_html, title="Each reading's choices",
                html_head=[T.heading("Each reading's choice at the paper's open points"),
                           T.paragraph("NOTES 1-10 of the paper's notes, the release time and the engine's cap on J: "
                                       "the paper's words, each reading's values, why, and the published result a "
                                       "choice was picked to match.")])
    flat = table.copy()
    flat.columns = [b if not a else f"{a}_{b}" for a, b in table.columns]
    flat.to_csv(out.csv, index=False)
    claims_flat = claims.copy()
    claims_flat.columns = [b if not a else a for a, b in claims.columns]
    claims_flat.to_csv(out.claims_csv, index=False)
    lines = "".join(f"* {T.md_text(line)}\n" for line in summaries)
    Path(out.md).write_text("# Headline: the paper's claims under each reading\n\n" + lines + "\n"
                            + T.markdown(flat, list(flat.columns)))
    Path(out.claims_md).write_text("# Which claims each reading reproduces\n\n" + lines + "\n"
                                   + T.markdown(claims_flat, list(claims_flat.columns)))
    blocks = [T.bullets(summaries)]
    Path(out.html).write_text(T.html_page("Headline: every reading", [
        T.heading("The paper's claims under each reading"), *blocks,
        T.html_table(table, float_format=lambda x: f"{x:+.3g}", table_id="headline-readings", border=1)]))
    Path(out.claims_html).write_text(T.html_page("Which claims each reading reproduces", [
        T.heading("Which claims each reading reproduces"), *blocks,
        T.html_table(claims, table_id="readings-claims", border=1)]))
    with open(out.json, "w") as f:
        json.dump(_json_safe({"summaries": list(summaries), "table": flat.to_dict("records"),
                              "readings": dict(readings or {}), "rows": dict(rows_by_reading or {}),
                              "choices": list(choices), "paper_consistency": list(paper)}), f, indent=1)


def parameter_table(rows: Sequence[Mapping[str, Any]], out) -> None:
    """results/readings/<reading>/tables/parameters.{csv,md,html}: the paper's Table next to our values."""
    import pandas as pd

    T.write(pd.DataFrame(list(rows)), csv=out.csv, md=out.md, md_rows=list(rows),
            md_columns=["symbol", "meaning", "paper", "ours", "rel_diff", "option", "note"],
            html=out.html, float_format=lambda x: f"{x:.4g}")


def provenance(rows: Sequence[Mapping[str, Any]], head: Sequence[tuple[str, str]], out) -> int:
    """results/readings/<reading>/tables/provenance.{csv,html}; returns the number of cases not computed."""
    import pandas as pd

    table = pd.DataFrame(list(rows))
    summary = pd.DataFrame(list(head), columns=["", "value"])
    n_bad = int((table["status"] != "ok").sum()) if len(table) else 0
    T.write(table, csv=out.csv)
    Path(out.html).write_text(T.html_page("Provenance", [
        T.heading("Provenance and run status", 1, anchor="provenance"),
        T.paragraph(f"{len(table) - n_bad} of {len(table)} cases computed; {n_bad} not computed.", anchor="run-status"),
        T.html_table(summary, table_id="provenance-summary", border=1),
        T.html_table(table, table_id="provenance-cases", border=1)]))
    return n_bad


def accuracy(rows, worst, cfg: Mapping[str, Any], out) -> None:
    """results/tables/accuracy.{csv,md,html} (:mod:`geldp.study.accuracy`)."""
    import pandas as pd

    from ..study.accuracy import COLUMNS

    frame = pd.DataFrame(list(rows), columns=COLUMNS)
    best = pd.DataFrame(list(worst))
    head = (f"Every case of every reading on its own grid against a grid {cfg['factor']}x finer at the same tolerances: "
            f"max_t |h - h_ref| / max_t h_ref; target <= {cfg['max_relative_error']:g}.")
    frame.to_csv(out.csv, index=False)
    Path(out.md).write_text("# Accuracy of each reading's grid\n\n" + head + "\n\n" + T.markdown(best, list(best.columns))
                            + "\n" + T.markdown(frame, COLUMNS))
    Path(out.html).write_text(T.html_page("Accuracy of each reading's grid", [
        T.heading("Accuracy of each reading's grid"), T.paragraph(head),
        T.html_table(best, float_format=_g(3), table_id="accuracy-worst", border=1),
        T.html_table(frame, float_format=_g(3), table_id="accuracy-cases", border=1)]))


# ------------------------------------------------------------------------------ fidelity
def fidelity(study, columns: Sequence[str], out) -> None:
    """The fidelity study (:class:`geldp.study.fidelity.FidelityStudy`): sensitivity.{csv,md,html,json},
    scan_account.csv, differences.{md,html} and the scan figure."""
    import pandas as pd

    from ..plotting import studies as plots
    from ..study.fidelity import ACCOUNT_COLUMNS, DIFF_COLUMNS

    df = pd.DataFrame(study.rows, columns=list(columns))
    acc_df = pd.DataFrame(study.accounts)
    T.write(acc_df, csv=out.account)
    plots.plot_scans(study.scan_rows, out.figure)
    T.write(df, csv=out.csv)
    with open(out.md, "w") as f:
        f.write("# Sensitivity study: the headline numbers under each reading of the paper\n\n")
        f.write(study.head + "\n\n" + study.legend + "\n\n")
        f.write(T.markdown(study.rows, list(columns)))
        f.write("\n## Readings\n\n" + "".join(f"* {T.md_text(line)}\n" for line in study.readings))
        f.write("\n## Failed or ill-posed runs (engine failure class and message)\n\n")
        f.write("".join(f"* {T.md_text(line)}\n" for line in study.failures) or "none\n")
        f.write("\n## What it would take (one-parameter scans)\n\n")
        f.write(T.markdown(study.accounts, ACCOUNT_COLUMNS))
    Path(out.html).write_text(T.html_page("Sensitivity study", [
        T.paragraph(study.head.replace("**", "")), T.paragraph(study.legend), T.html_table(df),
        T.heading("What it would take (one-parameter scans)", 3), T.html_table(acc_df),
        T.heading("Failed or ill-posed runs", 3), T.bullets(study.failures)]))
    with open(out.json, "w") as f:
        json.dump(study.summary, f, indent=1, default=str)
    T.write(pd.DataFrame(study.differences, columns=DIFF_COLUMNS), md=out.diff_md, md_rows=study.differences,
            md_columns=DIFF_COLUMNS, md_head="# Where we differ from the paper\n\n" + study.intro + "\n\n",
            html=out.diff_html, title="Where we differ from the paper",
            html_head=[T.heading("Where we differ from the paper"), T.paragraph(study.intro)],
            float_format=lambda x: f"{x:+.3g}")


# ----------------------------------------------------------------------------- benchmark
def work_precision(wp, cfg: Mapping[str, Any], explicit: Mapping[str, Any], out) -> None:
    """The work-precision study and the GCI (:class:`geldp.study.workprecision.WorkPrecision`)."""
    from ..plotting import studies as plots

    wp.rows.to_csv(out.rows, index=False)
    wp.same_grid.to_csv(out.same_grid, index=False)
    wp.summary.to_csv(out.summary, index=False)
    cols = wp.summary_columns
    head = (f"Fastest run of each solver with max_t |h - h_ref| <= {wp.target_error:g} (integrator = result.stats "
            f"wall_time_s; total = the whole simulate() call). Explicit Euler: a short window at its largest stable "
            f"step, extrapolated (labelled). Machine: {wp.when}.")
    with open(out.summary_md, "w") as f:
        f.write("# Work-precision summary\n\n" + head + "\n\n")
        f.write(T.markdown(wp.summary[cols], cols))
        f.write("\n## Grid by grid (same equations and grid)\n\n")
        f.write(T.markdown(wp.same_grid, list(wp.same_grid.columns)))
    Path(out.summary_html).write_text(T.html_page("Work-precision summary", [
        T.paragraph(head), T.html_table(wp.summary[cols], _g(3)),
        T.heading("Grid by grid (same equations and grid)", 3), T.html_table(wp.same_grid, _g(3))]))
    wp.gci.to_csv(out.gci, index=False)
    ghead = ("Roache grid convergence index (safety factor 1.25), three grids refined by 2 at rtol "
             f"{wp.gci_rtol:g}; gci_fine is the relative error band of the finest value; asymptotic_ratio ~ 1 "
             "in the asymptotic range. Model I has no interior maximum: t_rise (90 % of the rise) and s_rise replace "
             f"t_max and s. Output times are the engine's (t_max refined by a parabola). Machine: {wp.when}.")
    Path(out.gci_html).write_text(T.html_page("Grid convergence index", [T.paragraph(ghead), T.html_table(wp.gci, _g(4))]))
    plots.plot_work_precision(wp.rows, dict(explicit), cfg, wp.when, out.png)


def stress(df, counts: Mapping[str, int], head: str, when: str, cfg: Mapping[str, Any], out) -> None:
    """The stability stress map: one row per run (CSV, HTML) and a map per block (PNG)."""
    from ..plotting import studies as plots
    from ..study.stress import COLUMNS

    T.write(df, csv=out.csv)
    T.write(df[COLUMNS], html=out.html, title="Stress map", html_head=[T.paragraph(head)], float_format=_g(3))
    plots.plot_stress_map(df, cfg, counts, when, out.png)


def scaling(frame, summary, cfg: Mapping[str, Any], when: str, out) -> None:
    """How the cost grows: the rows (CSV), the summary with its slopes (CSV, Markdown, HTML), the figure."""
    from ..plotting import studies as plots

    frame.to_csv(out.rows, index=False)
    T.write(summary, csv=out.summary, md=out.summary_md, html=out.summary_html)
    plots.plot_scaling(frame, cfg, when, out.png)


# --------------------------------------------------------------------------- calibration
CALIBRATION_TABLES = (("readings", "readings_rows", "Calibration: chi² per discrete reading"),
                      ("constants", "constants_rows", "Calibration: fitted constants (best reading)"),
                      ("residuals", "residual_rows", "Calibration: every published number at the best fit"),
                      ("heldout", "heldout_rows", "Calibration: held out (fit on Scenario 1 only)"),
                      ("loo", "loo_rows", "Calibration: leave one out"),
                      ("timing", "timing_rows", "Calibration: forward runs and wall time"))


def _md_to_html(text: str):
    """One of the verdict's Markdown paragraphs (bold, code) as an HTML paragraph, the text escaped."""
    import html
    import re

    from markupsafe import Markup

    text = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", html.escape(text, quote=False))
    return Markup("<p>" + re.sub(r"`(.+?)`", r"<code>\1</code>", text) + "</p>")


def calibration(res: Mapping[str, Any], overrides: Mapping[str, Any], threshold: float, out) -> None:
    """The joint calibration (:func:`geldp.study.calibration.study.study`): calibration.{json,md},
    the report's tables (CSV, HTML), the verdict (Markdown, RST, HTML), the profile figure and
    the overrides of the best fit (config/calibrated.yaml's content)."""
    import pandas as pd

    from ..plotting import studies as plots
    from ..study.calibration import report as CR
    from ..study.calibration import verdict as CV
    from ..study.calibration.targets import VARIABLES

    with open(out.json, "w") as f:
        json.dump(res, f, indent=1, default=float)
    with open(out.md, "w") as f:
        f.write(CR.markdown(res))
    load = res["load_average"]
    head = (f"Fitted to the paper's numbers (claims registry, fit=True). Best reading: {res['best_reading']}. "
            f"{res['forward_runs']} forward runs, {res['timing']['total']['wall_s']:.0f} s wall "
            f"(load average {load['start'][0]:.2f} at the start, {load['end'][0]:.2f} at the end).")
    for key, rows_of, title in CALIBRATION_TABLES:
        T.write(pd.DataFrame(getattr(CR, rows_of)(res)), csv=out[f"{key}_csv"], html=out[key], title=title,
                html_head=[T.heading(title), T.paragraph(head)], float_format=_g(4))
    text = CV.verdict(res) + "\n\n" + CV.identifiability(res)
    with open(out.verdict_md, "w") as f:
        f.write("# Calibration: verdict\n\n" + text + "\n")
    with open(out.verdict_rst, "w") as f:
        f.write(text.replace("`", "``").replace("|", "\\|") + "\n")  # RST: |x| is a substitution
    Path(out.verdict).write_text(T.html_page("Calibration: verdict", [
        T.heading("Calibration: verdict"), T.paragraph(head), *[_md_to_html(p) for p in text.split("\n\n")]]))
    best = res["fits"][res["best_reading"]][0]["values"]
    bounds = {v.name: (v.lo, v.hi) for v in VARIABLES}
    plots.plot_calibration_profiles(res["profiles"], bounds, best, f"Profiles of the cost, reading "
                                    f"{res['best_reading']} (fitted to the paper's numbers)", out.profiles)
    Path(out.reading).write_text(calibrated_reading(res["best_reading"], overrides, threshold))


def six_digits(x: float) -> float:
    """``x`` rounded to 6 significant digits (the calibrated reading's constants: far inside
    their uncertainty, results/calibration/constants.csv)."""
    return float(f"{float(x):.6g}")


def calibrated_reading(best_reading: str, overrides: Mapping[str, Any], threshold: float) -> str:
    """The calibrated reading as config/calibrated.yaml holds it (its grids apart): label, the
    best discrete reading as ``base``, the fitted constants (6 digits) and release threshold."""
    import yaml

    reading = {"label": "fitted to the paper's numbers", "base": best_reading,
               "overrides": {k: (six_digits(v) if isinstance(v, float) else v) for k, v in overrides.items()},
               "analysis": {"release_threshold": six_digits(threshold)},
               # what was fitted: the registry's fit=True numbers, and these constants
               "fitted": {"numbers": True, "options": [*(k for k in overrides if k != "max_volume_change"),
                                                       "release_threshold"]}}
    return (f"# best fit of `snakemake calibrate` (reading {best_reading}): fitted to the paper's numbers;\n"
            "# config/calibrated.yaml holds it, with the grids the reading needs (tests/test_readings.py)\n"
            + yaml.safe_dump({"reading_options": {"calibrated": reading}}, sort_keys=False))
