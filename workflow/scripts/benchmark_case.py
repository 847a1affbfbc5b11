"""One job of the work-precision study, for one case (workflow/rules/benchmark.smk).

mode = reference: the converged reference (finest grid, tightest tolerances) -> JSON
       sweep:     every solver x grid x tolerance, side by side in this process, interleaved
                  (solvers alternate for each setting), best of `repeats` for short runs;
                  error = max_t |h - h_ref| -> CSV
       explicit:  py-pde's explicit Euler: the largest stable step on a short window
                  (halving from dt_start until h agrees with CVODE on that window), its wall
                  time extrapolated to the case's window (labelled as such) -> JSON
       gci:       the GCI grids at tight tolerances (the finest is the reference) -> JSON
Runs are separate processes (script:), so timings do not share an interpreter lock.
"""

import csv
import json
import platform
import sys
import time
import warnings

import numpy as np

from geldp import benchmarking as B
from geldp.cases import case_parameters
from geldp.simulation import simulate
from geldp.solver import SimulationError

smk = snakemake  # noqa: F821
cfg = dict(smk.params.cfg)
case = smk.wildcards.bcase
mode = smk.params.mode
warnings.simplefilter("ignore")  # scipy's finite-difference Jacobian warns on trial states
QUIET = {"profiles": "none", "store_trajectory": False}


def options(n_gel, rtol, **extra):
    o = {**B.grid_options(n_gel), **B.tolerance_options(rtol, cfg["atol_ratio"]), **QUIET,
         "max_wall_time": cfg["max_wall_time"]}
    o.update(extra)
    return o


def timed(opts):
    """(result or None, summary dict) of one run."""
    t0 = time.perf_counter()
    try:
        r = simulate(case_parameters(case, opts))
    except SimulationError as err:
        return None, {"status": err.category, "reason": str(err).splitlines()[0], "total_s": time.perf_counter() - t0}
    s = r.stats
    return r, {"status": "ok", "total_s": time.perf_counter() - t0, "integrator_s": s["wall_time_s"],
               "controller_s": s["controller_wall_time_s"], "steps": s["steps"], "rhs": s["rhs_evaluations"],
               "jac": s["jacobian_evaluations"]}


def machine():
    import os

    return {"machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                       f"python {platform.python_version()}", "date": time.strftime("%Y-%m-%d %H:%M %Z")}


with open(smk.log[0], "w") as log:
    sys.stderr = log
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
            r, summary = timed(options(n, rtol, max_wall_time=10 * cfg["max_wall_time"]))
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
        for n in cfg["n_gel"]:
            for rtol in cfg["rtol"]:
                for solver in cfg["solvers"]:
                    if solver == "scipy_bdf_dense" and n > cfg["dense_max_n_gel"]:
                        continue
                    best = None
                    for _ in range(int(cfg["repeats"])):
                        r, summary = timed(options(n, rtol, solver=solver))
                        if r is not None:
                            summary["error"] = B.max_error(r.t, r.h, ref["t"], ref["h"])
                        if best is None or (summary["status"] == "ok" and summary["total_s"] < best["total_s"]):
                            best = summary
                        if summary["status"] != "ok" or summary["total_s"] > 2.0:
                            break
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
        base = {**QUIET, "t_end": window, "n_output": 3, "output_spacing": "linear"}
        short_ref = simulate(case_parameters(case, base))
        dt, found = float(e["dt_start"]), None
        attempts = []
        while dt >= float(e["dt_min"]):
            t0 = time.perf_counter()
            try:
                r = simulate(case_parameters(case, {**base, "solver": "explicit", "explicit_dt": dt}))
                wall = time.perf_counter() - t0
                err = float(np.max(np.abs(r.h - short_ref.h)))
            except (SimulationError, FloatingPointError, RuntimeError, ValueError) as exc:
                wall, err = time.perf_counter() - t0, float("nan")
                print(f"dt {dt:.3g}: {type(exc).__name__}: {exc}", file=log)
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
