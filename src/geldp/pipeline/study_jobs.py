"""The pipeline's study jobs (fidelity, benchmark, stress), each a function of ``snakemake``.

* :func:`fidelity_reading`, :func:`fidelity_scan`, :func:`fidelity_table`: the fidelity
  study (``snakemake sensitivity``; docs/fidelity.md);
* :func:`benchmark_case`, :func:`benchmark_report`: the work-precision study and the grid
  convergence index (``snakemake benchmark``; docs/performance.md);
* :func:`stress_report`: the stability stress map's table and figure (``snakemake stress``);
* :func:`calibrate`: the joint calibration of the paper's unstated constants
  (``snakemake calibrate``; docs/calibration.md).

The computations live in :mod:`geldp.study`, the figures in :mod:`geldp.plotting`; these
functions only read the job's inputs, call them and write the outputs.
"""

from __future__ import annotations

import csv
import json
import os
import platform
import time
import warnings
from typing import TYPE_CHECKING

import numpy as np

from ..engine.cases import case_parameters
from ..study import benchmarking as B
from ..study import fidelity as F
from ..study import scans as S
from ..study.runs import estimates, run
from .jobs import job_log

if TYPE_CHECKING:
    import pandas as pd

# pandas and the table writer are imported by the functions that write tables: the
# simulation jobs (benchmark_case, fidelity_reading) start 0.4 s sooner without them


# ----------------------------------------------------------------------------- fidelity
def fidelity_reading(smk) -> None:
    """results/sensitivity/readings/{reading}.json: every headline case under one reading, in
    this process; a failed or ill-posed run is kept as a marker with the engine's class and message."""
    name = smk.wildcards.reading
    with job_log(smk, c_level=True) as log:
        start = time.perf_counter()
        reading = F.get_reading(name)
        results = F.run_reading(reading.overrides, smk.params.cases, dict(smk.params.limits))
        summary = F.reading_summary(name, results, estimates(reading.overrides), smk.params.figures,
                                    smk.params.headline, smk.params.analysis)
        summary["overrides"] = reading.overrides
        summary["process_wall_s"] = time.perf_counter() - start
        for case, f in summary["failures"].items():
            print(f"{name}: {case}: FAILED ({f['reason']})", file=log)
        print(f"{name}: {summary['n_reproduced']}/{summary['n_rows']} rows reproduced/passed; "
              f"{F.conservation_label(summary)}; {summary['process_wall_s']:.1f} s", file=log)
    with open(smk.output[0], "w") as f:
        json.dump(summary, f, indent=1, default=float)


def fidelity_scan(smk) -> None:
    """results/sensitivity/scans/{scan}.csv: a one-parameter scan of the registry numbers it
    targets (config sensitivity.scans.<scan>: option, values, targets, base reading)."""
    import pandas as pd

    spec = dict(smk.params.spec)
    with job_log(smk, c_level=True) as log:
        base = F.get_reading(spec.get("base", "default")).overrides
        rows = S.scan(spec["option"], list(spec["values"]), list(spec["targets"]), base, smk.params.analysis,
                      dict(smk.params.limits))
        for r in rows:
            print(f"{r['option']}={r['value']}: {r['target']} = {r['metric']:.4g} ({r['status']}) {r['reason']}", file=log)
    pd.DataFrame(rows).assign(scan=smk.wildcards.scan, base=spec.get("base", "default")).to_csv(smk.output[0], index=False)


def fidelity_table(smk) -> None:
    """The fidelity study's outputs: results/tables/sensitivity.{csv,md,html,json} (one row per
    reading), scan_account.csv (per scanned number, the value that reproduces it or how close a
    scan gets), differences.{md,html} ("Where we differ from the paper"), the scan figure."""
    import pandas as pd

    from .. import plotting
    from . import tables as T

    with job_log(smk) as log:
        tol_cons = float(smk.params.conservation_tol)
        summaries = [json.loads(open(path).read()) for path in smk.input.readings]
        active = F.matching_reading(smk.params.overrides)
        best = F.recommend(summaries, tol_cons)
        rows = [F.paper_row()] + F.table_rows(summaries, active)
        df = pd.DataFrame(rows, columns=F.table_columns())

        scan_rows = []
        for path in smk.input.scans:
            scan_rows += pd.read_csv(path).to_dict("records")
        accounts = S.closest_account(scan_rows, float(smk.params.tolerance["relative"]))
        acc_df = pd.DataFrame(accounts)
        T.write(acc_df, csv=smk.output.account)
        plotting.plot_scans(scan_rows, smk.output.figure)

        headline = pd.read_csv(smk.input.headline, keep_default_na=False).to_dict("records")
        for r in headline:
            try:
                r["rel_diff"] = float(r["rel_diff"])
            except (TypeError, ValueError):
                r["rel_diff"] = float("nan")
        diff = F.differences(headline, summaries, accounts, tol_cons)

        failed = {s["reading"]: s["failures"] for s in summaries if s["failures"]}
        drift = {s["reading"]: F.conservation_label(s, tol_cons) for s in summaries}
        wall = {s["reading"]: s.get("process_wall_s") for s in summaries}
        legend = ("Cells: our value, then `ok` (within the headline tolerance) or `x`; `n/c` = not computed "
                  "(a needed case failed or never swelled). Checks: pass / FAIL. `reproduced` counts every "
                  "headline row (P1-E1) reproduced or passed. Conservation: max relative drift of "
                  "series/copper_total and of series/acid_total - series/acid_net_inflow over the closed-system "
                  f"cases (tolerance {tol_cons:g}).")
        head = (f"Active configuration (config `overrides` = {json.dumps(smk.params.overrides)}): reading "
                f"**{active or 'none of the registry'}**. Best supported reading (most rows reproduced among the "
                f"mass-conserving readings without failed runs): **{best}**.")
        readings = "".join(
            f"* `{s['reading']}` (NOTES {F.READINGS[s['reading']].notes if s['reading'] in F.READINGS else '?'}): "
            f"{F.READINGS[s['reading']].description if s['reading'] in F.READINGS else ''}; "
            f"overrides `{json.dumps(s.get('overrides', {}))}`\n" for s in summaries)
        failures = [f"{name} / {case}: {info['reason']}" for name, fl in failed.items() for case, info in fl.items()]
        account_columns = ["target", "option", "base", "paper", "at_default", "best_value", "best_metric",
                           "best_rel_diff", "crossing", "account", "failed"]
        T.write(df, csv=smk.output.csv)
        with open(smk.output.md, "w") as f:
            f.write("# Sensitivity study: the headline numbers under each reading of the paper\n\n")
            f.write(head + "\n\n" + legend + "\n\n")
            f.write(T.markdown(rows, F.table_columns()))
            f.write("\n## Readings\n\n" + readings)
            f.write("\n## Failed or ill-posed runs (engine failure class and message)\n\n")
            f.write("".join(f"* {line}\n" for line in failures) or "none\n")
            f.write("\n## What it would take (one-parameter scans)\n\n")
            f.write(T.markdown(accounts, account_columns))
        with open(smk.output.html, "w") as f:
            f.write(T.html_page("Sensitivity study", [
                T.paragraph(head.replace("**", "")), T.paragraph(legend), T.html_table(df),
                T.heading("What it would take (one-parameter scans)", 3), T.html_table(acc_df),
                T.heading("Failed or ill-posed runs", 3), T.bullets(failures)]))
        with open(smk.output.json, "w") as f:
            json.dump({"active": active, "best": best, "conservation": drift, "process_wall_s": wall,
                       "reproduced": {s["reading"]: f"{s['n_reproduced']}/{s['n_rows']}" for s in summaries},
                       "accounts": accounts}, f, indent=1, default=str)

        intro = (f"Every headline claim (P1-E1) that the active configuration (reading {active or 'custom'}) does "
                 "not reproduce, with the paper's number and ours, the readings of the sensitivity study that do "
                 "reproduce it, what a one-parameter scan says it would take, and the most likely cause.")
        T.write(pd.DataFrame(diff, columns=F.DIFF_COLUMNS), md=smk.output.diff_md, md_rows=diff,
                md_columns=F.DIFF_COLUMNS, md_head="# Where we differ from the paper\n\n" + intro + "\n\n",
                html=smk.output.diff_html, title="Where we differ from the paper",
                html_head=[T.heading("Where we differ from the paper"), T.paragraph(intro)],
                float_format=lambda x: f"{x:+.3g}")
        print(f"active {active}, best {best}; {len(diff)} headline rows differ", file=log)


# ---------------------------------------------------------------------------- benchmark


def _machine():
    return {"machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                       f"python {platform.python_version()}", "date": time.strftime("%Y-%m-%d %H:%M %Z")}


def _best_of(once, repeats, long_s: float) -> dict:
    """The fastest successful summary of up to ``repeats`` calls of ``once()``; a failed run or
    one longer than ``long_s`` seconds is not repeated."""
    best = None
    for _ in range(int(repeats)):
        summary = once()
        if best is None or (summary["status"] == "ok" and summary["total_s"] < best["total_s"]):
            best = summary
        if summary["status"] != "ok" or summary["total_s"] > long_s:
            break
    return best


def benchmark_case(smk) -> None:
    """One job of the work-precision study, for one case.

    mode = reference: the converged reference (finest grid, tightest tolerances) -> JSON
           sweep:     every solver x grid x tolerance, side by side in this process, interleaved
                      (solvers alternate for each setting), best of `repeats` for short runs;
                      error = max_t |h - h_ref| -> CSV
           explicit:  py-pde's explicit Euler: the largest stable step on a short window
                      (halving from dt_start until h agrees with CVODE on that window), its wall
                      time extrapolated to the case's window (labelled as such) -> JSON
           gci:       the GCI grids at tight tolerances (the finest is the reference) -> JSON
    The job runs in a worker process of the engine pool (``geldp.pipeline.jobs.study_job``), so
    timings do not share an interpreter lock with other jobs.
    """
    cfg = dict(smk.params.cfg)
    case = smk.wildcards.bcase
    mode = smk.params.mode
    warnings.simplefilter("ignore")  # scipy's finite-difference Jacobian warns on trial states

    def timed(opts):
        """(result or None, summary dict) of one run."""
        outcome = run(case, opts)
        return outcome.result, outcome.summary()

    machine = _machine
    with job_log(smk) as log:
        if mode in ("reference", "gci"):
            ref_cfg = cfg["reference"]
            grids = [ref_cfg["n_gel"]] if mode == "reference" else list(cfg["gci"]["n_gel"])
            out = {"case": case, **machine(), "runs": []}
            for n in grids:
                if mode == "gci" and n == ref_cfg["n_gel"] and cfg["gci"]["rtol"] == ref_cfg["rtol"]:
                    with open(smk.input.reference) as f:
                        ref = json.load(f)
                    out["runs"].append({"n_gel": n, "t": ref["runs"][0]["t"], "h": ref["runs"][0]["h"],
                                        "summary": ref["runs"][0]["summary"], "reused_reference": True})
                    continue
                rtol = ref_cfg["rtol"] if mode == "reference" else cfg["gci"]["rtol"]
                r, summary = timed(B.reference_options(cfg, n, rtol))
                if r is None:
                    raise RuntimeError(f"{case}: {mode} run n_gel={n} failed: {summary['reason']}")
                out["runs"].append({"n_gel": n, "rtol": rtol, "t": r.t.tolist(), "h": r.h.tolist(), "summary": summary,
                                    "model": r.params.model})
                print(f"{mode} n_gel={n}: {summary}", file=log)
            with open(smk.output[0], "w") as f:
                json.dump(out, f)
        elif mode == "sweep":
            with open(smk.input.reference) as f:
                ref = json.load(f)["runs"][0]
            rows = []
            out_of_time: dict[str, list[tuple[int, float]]] = {s: [] for s in cfg["solvers"]}
            for n, rtol in B.sweep_settings(cfg["n_gel"], cfg["rtol"]):
                for solver in cfg["solvers"]:
                    if solver == "scipy_bdf_dense" and n > cfg["dense_max_n_gel"]:
                        continue
                    dominating = B.dominating_failure(n, rtol, out_of_time[solver]) if cfg["skip_dominated"] else None
                    if dominating:  # it would run out of time too: recorded, not run
                        best = {"status": "not run",
                                "reason": f"n_gel={dominating[0]}, rtol={dominating[1]:g} (no more demanding) "
                                          f"ran out of its {cfg['max_wall_time']:g} s"}
                    else:
                        opts = B.run_options(cfg, n, rtol, solver=solver)

                        def once(opts=opts):
                            r, summary = timed(opts)
                            if r is not None:
                                summary["error"] = B.max_error(r.t, r.h, ref["t"], ref["h"])
                            return summary

                        best = _best_of(once, cfg["repeats"], long_s=2.0)
                        if best["status"] == "out of time":
                            out_of_time[solver].append((n, rtol))
                    row = {"case": case, "solver": solver, "n_gel": n, "rtol": rtol, **best}
                    rows.append(row)
                    print(json.dumps(row), file=log, flush=True)
            keys = ["case", "solver", "n_gel", "rtol", "status", "error", "integrator_s", "controller_s", "total_s",
                    "steps", "rhs", "jac", "reason"]
            with open(smk.output[0], "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=keys)
                w.writeheader()
                for row in rows:
                    w.writerow({k: row.get(k, "") for k in keys})
        elif mode == "explicit":
            e = cfg["explicit"]
            window = float(e["window"])
            params = case_parameters(case)
            base = B.explicit_base(cfg)
            short_ref = run(case, base).result
            dt, found = float(e["dt_start"]), None
            attempts = []
            while dt >= float(e["dt_min"]):
                outcome = run(case, B.explicit_options(cfg, dt))
                wall = outcome.timing["total_s"]
                if outcome.ok:
                    err = float(np.max(np.abs(outcome.result.h - short_ref.h)))
                else:
                    err = float("nan")
                    print(f"dt {dt:.3g}: {outcome.error.category}: {outcome.error}", file=log)
                attempts.append({"dt": dt, "wall_s": wall, "error_vs_cvode": err})
                print(f"dt {dt:.3g}: wall {wall:.2f} s, max|h - h_cvode| on t <= {window:g}: {err:.3g}", file=log, flush=True)
                if np.isfinite(err) and err < float(e["accept"]):
                    found = attempts[-1]
                    break
                dt /= 2
            out = {"case": case, **machine(), "window": window, "t_end": params.t_end, "attempts": attempts}
            if found:
                out.update(stable_dt=found["dt"], window_wall_s=found["wall_s"], window_error=found["error_vs_cvode"],
                           steps_full=params.t_end / found["dt"],
                           extrapolated_wall_s=B.extrapolate(found["wall_s"], window, params.t_end))
            with open(smk.output[0], "w") as f:
                json.dump(out, f, indent=1)
        else:
            raise ValueError(f"unknown mode {mode!r}")


def benchmark_report(smk) -> None:
    """Aggregate the work-precision study: rows CSV, summary at equal error, GCI table, plot."""
    import pandas as pd

    from .. import plotting
    from . import tables as T

    cfg = dict(smk.params.cfg)
    tol = float(cfg["target_error"])
    with job_log(smk) as log:
        rows = pd.concat([pd.read_csv(p) for p in smk.input.sweeps], ignore_index=True)
        rows.to_csv(smk.output.rows, index=False)
        explicit = {}
        for p in smk.input.explicit:
            with open(p) as f:
                e = json.load(f)
            explicit[e["case"]] = e
        gcis = []
        for p in smk.input.gci:
            with open(p) as f:
                gcis.append(json.load(f))
        stamp = next(iter(explicit.values()))
        when = f"{stamp['machine']}; {stamp['date']}"

        # --- summary at equal error -------------------------------------------------------------
        summary = []
        for case, grp in rows.groupby("case", sort=False):
            recs = grp.to_dict("records")
            best = {key: B.fastest_within(recs, tol, time_key=key) for key in ("integrator_s", "total_s")}
            row = {"case": case, "target_error": tol}
            for solver in cfg["solvers"]:
                b = best["integrator_s"].get(solver)
                row[f"{solver}_integrator_s"] = b["integrator_s"] if b else np.nan
                row[f"{solver}_setting"] = f"n_gel={b['n_gel']}, rtol={b['rtol']:g}, err={b['error']:.2e}" if b else "never <= target"
                bt = best["total_s"].get(solver)
                row[f"{solver}_total_s"] = bt["total_s"] if bt else np.nan
            for solver in cfg["solvers"][1:]:
                row[f"speedup_vs_{solver}_integrator"] = row[f"{solver}_integrator_s"] / row["cvode_integrator_s"]
                row[f"speedup_vs_{solver}_total"] = row[f"{solver}_total_s"] / row["cvode_total_s"]
            e = explicit.get(case, {})
            row["explicit_stable_dt"] = e.get("stable_dt", np.nan)
            row["explicit_extrapolated_s"] = e.get("extrapolated_wall_s", np.nan)
            row["speedup_vs_explicit_integrator"] = row["explicit_extrapolated_s"] / row["cvode_integrator_s"]
            row["speedup_vs_explicit_total"] = row["explicit_extrapolated_s"] / row["cvode_total_s"]
            summary.append(row)
        # the same comparison grid by grid ("same equations and grid")
        same = []
        for (case, n), grp in rows.groupby(["case", "n_gel"], sort=False):
            recs = grp.to_dict("records")
            row = {"case": case, "n_gel": n}
            for key in ("integrator_s", "total_s"):
                b = B.fastest_within(recs, tol, time_key=key)
                for solver in cfg["solvers"]:
                    row[f"{solver}_{key}"] = b[solver][key] if solver in b else np.nan
                    if key == "integrator_s":
                        row[f"{solver}_rtol"] = b[solver]["rtol"] if solver in b else np.nan
                for solver in cfg["solvers"][1:]:
                    row[f"ratio_{solver}_{key}"] = row[f"{solver}_{key}"] / row[f"cvode_{key}"]
            same.append(row)
        same_df = pd.DataFrame(same)
        same_df.to_csv(smk.output.same_grid, index=False)
        summ = pd.DataFrame(summary)
        summ.to_csv(smk.output.summary, index=False)
        cols = ["case", "cvode_integrator_s", "cvode_total_s", "cvode_setting", "scipy_bdf_integrator_s", "scipy_bdf_total_s",
                "scipy_bdf_setting", "speedup_vs_scipy_bdf_integrator", "speedup_vs_scipy_bdf_total",
                "scipy_bdf_dense_integrator_s", "speedup_vs_scipy_bdf_dense_integrator", "explicit_stable_dt",
                "explicit_extrapolated_s", "speedup_vs_explicit_integrator", "speedup_vs_explicit_total"]
        cols = [c for c in cols if c in summ]
        head = (f"Fastest run of each solver with max_t |h - h_ref| <= {tol:g} (integrator = result.stats wall_time_s; "
                f"total = the whole simulate() call). Explicit Euler: a short window at its largest stable step, "
                f"extrapolated (labelled). Machine: {when}.")
        with open(smk.output.summary_md, "w") as f:
            f.write("# Work-precision summary\n\n" + head + "\n\n")
            f.write(T.markdown(summ[cols], cols))
            f.write("\n## Grid by grid (same equations and grid)\n\n")
            f.write(T.markdown(same_df, list(same_df.columns)))
        g3 = lambda x: f"{x:.3g}"  # noqa: E731
        with open(smk.output.summary_html, "w") as f:
            f.write(T.html_page("Work-precision summary", [
                T.paragraph(head), T.html_table(summ[cols], g3),
                T.heading("Grid by grid (same equations and grid)", 3), T.html_table(same_df, g3)]))

        # --- GCI ----------------------------------------------------------------------------------
        grows = []
        for g in gcis:
            runs = sorted(g["runs"], key=lambda r: -r["n_gel"])  # finest first
            if len(runs) < 3:
                continue
            ratio = runs[0]["n_gel"] / runs[1]["n_gel"]
            model = runs[-1].get("model") or runs[0].get("model") or ("I" if g["case"].startswith("model1") else "II")
            q = [B.case_quantities(r["t"], r["h"], model) for r in runs[:3]]
            for key in ("h_max", "t_max", "s"):
                res = B.gci(q[0][key], q[1][key], q[2][key], ratio)
                grows.append({"case": g["case"], "quantity": key if model != "I" or key == "h_max" else {"t_max": "t_rise", "s": "s_rise"}[key],
                              "n_fine": runs[0]["n_gel"], "n_medium": runs[1]["n_gel"], "n_coarse": runs[2]["n_gel"],
                              "f_fine": q[0][key], "f_medium": q[1][key], "f_coarse": q[2][key], **res})
        gdf = pd.DataFrame(grows)
        gdf.to_csv(smk.output.gci, index=False)
        ghead = ("Roache grid convergence index (safety factor 1.25), three grids refined by 2 at rtol "
                 f"{cfg['gci']['rtol']:g}; gci_fine is the relative error band of the finest value; asymptotic_ratio ~ 1 "
                 "in the asymptotic range. Model I has no interior maximum: t_rise (90 % of the rise) and s_rise replace "
                 f"t_max and s. Output times are the engine's (t_max refined by a parabola). Machine: {when}.")
        with open(smk.output.gci_html, "w") as f:
            f.write(T.html_page("Grid convergence index", [T.paragraph(ghead), T.html_table(gdf, lambda x: f"{x:.4g}")]))
        print(gdf.to_string(), file=log)
        plotting.plot_work_precision(rows, explicit, cfg, when, smk.output.png)
        print(summ.to_string(), file=log)


def stress_report(smk) -> None:
    """The stability stress map: one row per run (CSV, HTML) and a map per block (PNG)."""
    import pandas as pd

    from .. import plotting
    from . import tables as T

    with job_log(smk) as log:
        rows = []
        for p in smk.input.runs:
            with open(p) as f:
                r = json.load(f)
            flat = {"id": r["id"], "block": r["block"], "case": r["case"], "class": r["class"], "cause": r["cause"],
                    "t_fail": r["t_fail"], "wall_s": r["wall_s"], "integrator_s": r["integrator_s"], "steps": r["steps"],
                    "h_max": r["h_max"], "evidence": r["evidence"], "options": " ".join(r["sets"])}
            for k, v in r["axes"].items():
                flat[k] = v
            rows.append(flat)
        df = pd.DataFrame(rows)
        T.write(df, csv=smk.output.csv)
        when = (f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
                f"{time.strftime('%Y-%m-%d %H:%M %Z')}")
        counts = df["class"].value_counts().to_dict()
        head = (f"{len(df)} runs, wall-clock budget {smk.params.cfg['max_wall_time']:g} s each; "
                + ", ".join(f"{k}: {v}" for k, v in counts.items()) + f". Machine: {when}.")
        cols = ["block", "case", "class", "cause", "t_fail", "evidence", "wall_s", "steps", "h_max", "options"]
        T.write(df[cols], html=smk.output.html, title="Stress map", html_head=[T.paragraph(head)],
                float_format=lambda x: f"{x:.3g}")
        print(head, file=log)
        plotting.plot_stress_map(df, smk.params.cfg, counts, when, smk.output.png)


# ----------------------------------------------------------------------------- cost scaling
def benchmark_scaling(smk) -> None:
    """How the cost grows (docs/performance.md): one case, every solver, against the grid N
    (gel and supernatant refined together) and against the time window; best of `repeats`.
    Writes the rows (CSV), a summary with log-log slopes (CSV, Markdown, HTML) and the figure."""
    import pandas as pd

    from .. import plotting
    from . import tables as T

    cfg = dict(smk.params.cfg)
    case = cfg["case"]
    warnings.simplefilter("ignore")
    t_end = case_parameters(case).t_end
    settings = B.scaling_settings(cfg, smk.params.atol_ratio, t_end)
    rows = []
    with job_log(smk) as log:
        for i, (axis, value, opts) in enumerate(settings, 1):
            for solver in cfg["solvers"]:
                options = B.scaling_options(cfg, opts, solver)
                best = _best_of(lambda o=options: run(case, o).summary(), cfg["repeats"], long_s=5.0)
                row = {"case": case, "axis": axis, "value": value, "solver": solver, **best}
                rows.append(row)
                msg = (f"[{i}/{len(settings)}] {axis}={value:g} {solver}: {best['status']}, integrator "
                       f"{best.get('integrator_s', float('nan')):.3g} s, total {best['total_s']:.3g} s, "
                       f"{best.get('steps', '')} steps")
                print(msg, file=log, flush=True)
                print("scaling " + msg, flush=True)
        keys = ["case", "axis", "value", "solver", "status", "integrator_s", "total_s", "steps", "rhs", "jac", "reason"]
        frame = pd.DataFrame([{k: r.get(k, "") for k in keys} for r in rows])
        frame.to_csv(smk.output.rows, index=False)
        summary = scaling_summary(frame)
        T.write(summary, csv=smk.output.summary, md=smk.output.summary_md, html=smk.output.summary_html)
        plotting.plot_scaling(frame, cfg, f"{_machine()['machine']}; {_machine()['date']}", smk.output.png)


def scaling_summary(frame: pd.DataFrame) -> pd.DataFrame:
    """Per axis and solver: the log-log slope of the integrator time over the whole range and
    over its upper and lower halves, the time per step at the ends, and the first point where
    the local slope exceeds 1.5 (where the growth stops being close to linear)."""
    import pandas as pd

    out = []
    for (axis, solver), grp in frame.groupby(["axis", "solver"], sort=False):
        ok = grp[grp["status"] == "ok"].sort_values("value")
        x, y = ok["value"].to_numpy(float), ok["integrator_s"].to_numpy(float)
        half = len(x) // 2
        local = B.local_slopes(x, y)
        steep = [f"{x[i]:g} -> {x[i + 1]:g} (slope {s:.2f})" for i, s in enumerate(local) if s > 1.5]
        per_step = (ok["integrator_s"] / ok["steps"].astype(float)).to_numpy(float)
        out.append({"axis": axis, "solver": solver, "points ok": f"{len(ok)}/{len(grp)}",
                    "range": f"{x.min():g} ... {x.max():g}" if len(x) else "",
                    "slope (all)": B.loglog_slope(x, y), "slope (lower half)": B.loglog_slope(x[:half + 1], y[:half + 1]),
                    "slope (upper half)": B.loglog_slope(x[half:], y[half:]),
                    "integrator s at ends": f"{y[0]:.3g} / {y[-1]:.3g}" if len(y) else "",
                    "ms per step at ends": f"{1e3 * per_step[0]:.3g} / {1e3 * per_step[-1]:.3g}" if len(y) else "",
                    "steps at ends": f"{int(ok['steps'].iloc[0])} / {int(ok['steps'].iloc[-1])}" if len(y) else "",
                    "first steeper than 1.5": steep[0] if steep else "none"})
    return pd.DataFrame(out)


# -------------------------------------------------------------------------- calibration
def calibrate(smk) -> None:
    """results/calibration/*: the joint calibration (geldp.study.calibration.study) and its
    tables (geldp.study.calibration_report), the profile figure, the verdict, the overrides
    of the best fit. Progress lines go to the log and to the terminal."""
    import pandas as pd
    import yaml

    from .. import plotting
    from ..study import calibration as CAL
    from ..study import calibration_report as CR
    from . import tables as T

    cfg = dict(smk.params.cfg)
    out = smk.output
    term = os.fdopen(os.dup(2), "w")  # the terminal, before job_log points fd 2 at the log
    with job_log(smk, c_level=True) as log:
        t0 = time.perf_counter()
        c0 = time.process_time()
        load0 = os.getloadavg()

        def say(*parts):
            line = f"calibrate [{time.perf_counter() - t0:6.1f} s] " + " ".join(str(p) for p in parts)
            for stream in (log, term):
                print(line, file=stream, flush=True)

        say(f"start: readings {', '.join(cfg['readings'])}; {int(smk.threads)} workers; load {load0[0]:.2f}")
        res = CAL.study(workers=int(smk.threads), grid=cfg["grid"], n_profile=int(cfg["n_profile"]),
                        readings=list(cfg["readings"]), m_max_relaxed=float(cfg["m_max_relaxed"]), progress=say,
                        tolerance=smk.params.tolerance, checks=smk.params.checks)
        res["timing"]["job"] = {"wall_s": round(time.perf_counter() - t0, 2),
                                "parent_cpu_s": round(time.process_time() - c0, 2)}
        res["load_average"] = {"start": list(load0), "end": list(os.getloadavg())}
        res["forward_runs"] = CR.forward_runs(res)
        with open(out.json, "w") as f:
            json.dump(res, f, indent=1, default=float)
        with open(out.md, "w") as f:
            f.write(CR.markdown(res))
        head = (f"Fitted to the paper's numbers (claims registry, fit=True). Best reading: {res['best_reading']}. "
                f"{res['forward_runs']} forward runs, {res['timing']['total']['wall_s']:.0f} s wall "
                f"(load average {load0[0]:.2f} at the start, {res['load_average']['end'][0]:.2f} at the end).")
        g = lambda x: f"{x:.4g}"  # noqa: E731
        for key, rows, title in (("readings", CR.readings_rows(res), "Calibration: chi² per discrete reading"),
                                 ("constants", CR.constants_rows(res), "Calibration: fitted constants (best reading)"),
                                 ("residuals", CR.residual_rows(res), "Calibration: every published number at the best fit"),
                                 ("heldout", CR.heldout_rows(res), "Calibration: held out (fit on Scenario 1 only)"),
                                 ("loo", CR.loo_rows(res), "Calibration: leave one out"),
                                 ("timing", CR.timing_rows(res), "Calibration: forward runs and wall time")):
            T.write(pd.DataFrame(rows), csv=out[f"{key}_csv"], html=out[key], title=title,
                    html_head=[T.heading(title), T.paragraph(head)], float_format=g)
        text = CR.verdict(res) + "\n\n" + CR.identifiability(res)
        with open(out.verdict_md, "w") as f:
            f.write("# Calibration: verdict\n\n" + text + "\n")
        with open(out.verdict_rst, "w") as f:
            f.write(text.replace("`", "``").replace("|", "\\|") + "\n")  # RST: |x| is a substitution
        with open(out.verdict, "w") as f:
            f.write(T.html_page("Calibration: verdict", [T.heading("Calibration: verdict"), T.paragraph(head),
                                                         *[_md_to_html(p) for p in text.split("\n\n")]]))
        best = res["fits"][res["best_reading"]][0]["values"]
        bounds = {v.name: (v.lo, v.hi) for v in CAL.VARIABLES}
        with plotting.LOCK:
            plotting.plot_calibration_profiles(res["profiles"], bounds, best,
                                               f"Profiles of the cost, reading {res['best_reading']} "
                                               "(fitted to the paper's numbers)", out.profiles)
        # the fit ran with the J cap raised (CAL.MAX_VOLUME_CHANGE): Scenario 2 at 3R passes J = 10 there
        overrides = {**CAL.reading_options(res["best_reading"]),
                     **CAL.engine_overrides({k: best[k] for k in CAL.SIM_VARS}),
                     "max_volume_change": CAL.MAX_VOLUME_CHANGE}
        with open(out.overrides, "w") as f:
            f.write(f"# best fit of `snakemake calibrate` (reading {res['best_reading']}): fitted to the paper's numbers\n")
            yaml.safe_dump({"run_label": "calibrated: fitted to the paper's numbers",
                            "overrides": {k: (float(v) if isinstance(v, float) else v) for k, v in overrides.items()},
                            "analysis": {"release_threshold": float(best[CAL.THR])}}, f, sort_keys=False)
        say(f"done: best reading {res['best_reading']}, chi2 {2 * res['fits'][res['best_reading']][0]['cost']:.3f}; "
            f"{res['forward_runs']} forward runs; {time.perf_counter() - t0:.1f} s")
    term.close()


def _md_to_html(text: str):
    """One of the verdict's Markdown paragraphs (bold, code) as an HTML paragraph, the text escaped."""
    import html
    import re

    from markupsafe import Markup

    text = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", html.escape(text, quote=False))
    return Markup("<p>" + re.sub(r"`(.+?)`", r"<code>\1</code>", text) + "</p>")

