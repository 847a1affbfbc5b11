"""The work-precision study and the grid convergence index (``snakemake benchmark``): the runs
of one case (reference, sweep, explicit Euler, GCI grids) and the study's tables, computed
here without file I/O; :mod:`geldp.pipeline.render` writes them.

* :func:`reference`: the converged reference (finest grid, tightest tolerances), or the GCI's
  three grids refined by 2 (the finest is the reference, reused);
* :func:`sweep`: every solver x grid x tolerance, side by side in this process and interleaved
  (solvers alternate for each setting), best of ``repeats`` for short runs, the error
  max_t |h - h_ref|; a setting is not run when a less demanding one of the same solver ran out
  of its wall-clock budget (``skip_dominated``);
* :func:`explicit`: py-pde's explicit Euler, the largest stable step on a short window (halving
  from dt_start until h agrees with CVODE there), its wall time extrapolated to the case's window;
* :func:`report`: the summary at equal error (the fastest run of each solver meeting the target
  error), the same comparison grid by grid, and the GCI table.

The options of every run come from :func:`geldp.study.benchmarking.planned_runs`'s helpers,
which the configuration check resolves before any job.
"""

from __future__ import annotations

import os
import platform
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import benchmarking as B
from .runs import run

SWEEP_COLUMNS = ["case", "solver", "n_gel", "rtol", "status", "error", "integrator_s", "controller_s", "total_s",
                 "steps", "rhs", "jac", "reason"]
SUMMARY_COLUMNS = ["case", "cvode_integrator_s", "cvode_total_s", "cvode_setting", "scipy_bdf_integrator_s",
                   "scipy_bdf_total_s", "scipy_bdf_setting", "speedup_vs_scipy_bdf_integrator",
                   "speedup_vs_scipy_bdf_total", "scipy_bdf_dense_integrator_s", "speedup_vs_scipy_bdf_dense_integrator",
                   "explicit_stable_dt", "explicit_extrapolated_s", "speedup_vs_explicit_integrator",
                   "speedup_vs_explicit_total"]


def machine() -> dict[str, str]:
    """The machine and the time of a measurement (every timing table says it)."""
    return {"machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                       f"python {platform.python_version()}", "date": time.strftime("%Y-%m-%d %H:%M %Z")}


def best_of(once: Callable[[], dict], repeats: int, long_s: float) -> dict:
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


def _timed(case, opts):
    outcome = run(case, opts)
    return outcome.result, outcome.summary()


def reference(case: str, cfg: Mapping[str, Any], mode: str = "reference", reuse: Mapping[str, Any] | None = None,
              say=print) -> dict[str, Any]:
    """The reference run (``mode`` "reference") or the GCI grids ("gci"; the finest is ``reuse``,
    the reference's result, when it has the same grid and tolerance)."""
    warnings.simplefilter("ignore")  # scipy's finite-difference Jacobian warns on trial states
    ref_cfg = cfg["reference"]
    grids = [ref_cfg["n_gel"]] if mode == "reference" else list(cfg["gci"]["n_gel"])
    out = {"case": case, **machine(), "runs": []}
    for n in grids:
        if mode == "gci" and reuse is not None and n == ref_cfg["n_gel"] and cfg["gci"]["rtol"] == ref_cfg["rtol"]:
            r0 = reuse["runs"][0]
            out["runs"].append({"n_gel": n, "t": r0["t"], "h": r0["h"], "summary": r0["summary"], "reused_reference": True})
            continue
        rtol = ref_cfg["rtol"] if mode == "reference" else cfg["gci"]["rtol"]
        r, summary = _timed(case, B.reference_options(cfg, n, rtol))
        if r is None:
            raise RuntimeError(f"{case}: {mode} run n_gel={n} failed: {summary['reason']}")
        out["runs"].append({"n_gel": n, "rtol": rtol, "t": r.t.tolist(), "h": r.h.tolist(), "summary": summary,
                            "model": r.params.model})
        say(f"{mode} n_gel={n}: {summary}")
    return out


def sweep(case: str, cfg: Mapping[str, Any], ref: Mapping[str, Any], say=print,
          solvers: Sequence[str] | None = None) -> list[dict[str, Any]]:
    """Every solver (or those of ``solvers``) x grid x tolerance of config ``benchmark``: one
    row each (``SWEEP_COLUMNS``)."""
    import json

    warnings.simplefilter("ignore")
    ref_run = ref["runs"][0]
    rows = []
    solvers = list(solvers or cfg["solvers"])
    out_of_time: dict[str, list[tuple[int, float]]] = {s: [] for s in solvers}
    for n, rtol in B.sweep_settings(cfg["n_gel"], cfg["rtol"]):
        for solver in solvers:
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
                    r, summary = _timed(case, opts)
                    if r is not None:
                        summary["error"] = B.max_error(r.t, r.h, ref_run["t"], ref_run["h"])
                    return summary

                best = best_of(once, cfg["repeats"], long_s=2.0)
                if best["status"] == "out of time":
                    out_of_time[solver].append((n, rtol))
            row = {"case": case, "solver": solver, "n_gel": n, "rtol": rtol, **best}
            rows.append(row)
            say(json.dumps(row))
    return [{k: row.get(k, "") for k in SWEEP_COLUMNS} for row in rows]


def explicit(case: str, cfg: Mapping[str, Any], say=print) -> dict[str, Any]:
    """py-pde's explicit Euler: the largest stable step on config ``benchmark.explicit``'s window."""
    from ..engine.cases import case_parameters

    warnings.simplefilter("ignore")
    e = cfg["explicit"]
    window = float(e["window"])
    params = case_parameters(case)
    short_ref = run(case, B.explicit_base(cfg)).result
    dt, found = float(e["dt_start"]), None
    attempts = []
    while dt >= float(e["dt_min"]):
        outcome = run(case, B.explicit_options(cfg, dt))
        wall = outcome.timing["total_s"]
        if outcome.ok:
            err = float(np.max(np.abs(outcome.result.h - short_ref.h)))
        else:
            err = float("nan")
            say(f"dt {dt:.3g}: {outcome.error.category}: {outcome.error}")
        attempts.append({"dt": dt, "wall_s": wall, "error_vs_cvode": err})
        say(f"dt {dt:.3g}: wall {wall:.2f} s, max|h - h_cvode| on t <= {window:g}: {err:.3g}")
        if np.isfinite(err) and err < float(e["accept"]):
            found = attempts[-1]
            break
        dt /= 2
    out = {"case": case, **machine(), "window": window, "t_end": params.t_end, "attempts": attempts}
    if found:
        out.update(stable_dt=found["dt"], window_wall_s=found["wall_s"], window_error=found["error_vs_cvode"],
                   steps_full=params.t_end / found["dt"],
                   extrapolated_wall_s=B.extrapolate(found["wall_s"], window, params.t_end))
    return out


@dataclass
class WorkPrecision:
    """The study's tables (pandas frames) and the machine and time the runs were timed on."""

    rows: Any            # every sweep run
    summary: Any         # per case: the fastest run of each solver at the target error, the ratios
    same_grid: Any       # the same, grid by grid
    gci: Any             # per case and quantity: the grid convergence index
    when: str
    target_error: float
    gci_rtol: float
    reference: dict      # the reference's n_gel and rtol

    @property
    def summary_columns(self) -> list[str]:
        return [c for c in SUMMARY_COLUMNS if c in self.summary]


def report(sweeps: Sequence[Any], explicit_runs: Sequence[Mapping[str, Any]], gcis: Sequence[Mapping[str, Any]],
           cfg: Mapping[str, Any]) -> WorkPrecision:
    """The study's tables from the per-case (or per case and solver) results (``sweeps``: frames
    of :func:`sweep`'s rows), in the order of one sweep over every solver: case, grid, tolerance
    (loose first), solver."""
    import pandas as pd

    tol = float(cfg["target_error"])
    rows = pd.concat(list(sweeps), ignore_index=True)
    rank = {"case": {c: i for i, c in enumerate(cfg.get("cases") or rows["case"].unique())},
            "solver": {s: i for i, s in enumerate(cfg["solvers"])}}
    rows = (rows.assign(_case=rows["case"].map(rank["case"]), _solver=rows["solver"].map(rank["solver"]))
            .sort_values(["_case", "n_gel", "rtol", "_solver"], ascending=[True, True, False, True], kind="stable")
            .drop(columns=["_case", "_solver"]).reset_index(drop=True))
    explicit = {e["case"]: e for e in explicit_runs}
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
    grows = []
    # --- GCI ----------------------------------------------------------------------------------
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
    return WorkPrecision(rows=rows, summary=pd.DataFrame(summary), same_grid=pd.DataFrame(same), gci=pd.DataFrame(grows),
                         when=when, target_error=tol, gci_rtol=float(cfg["gci"]["rtol"]), reference=dict(cfg["reference"]))
