"""Accuracy of the default discretisation for every paper case.

h_ref is the same case on a 4x finer grid (gel and supernatant cells x4, first
supernatant cell / 4) with 100x tighter tolerances.  Prints a table and writes
CSV:  python benchmarks/accuracy.py [--out results/benchmarks/accuracy.csv] [CASE ...]
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

from geldp.engine.cases import CASES, case_parameters
from geldp.engine.simulation import simulate
from geldp.engine.solver import SimulationError
from geldp.study.accuracy import refined


def refine(params, factor=4, tol_factor=100.0):
    """The grid ``factor`` times finer (geldp.study.accuracy.refined) at ``tol_factor`` tighter tolerances."""
    return {**refined(params, factor), "rtol": params.rtol / tol_factor, "atol": params.atol / tol_factor}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("cases", nargs="*")
    ap.add_argument("--out", default="results/benchmarks/accuracy.csv")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = ap.parse_args(argv)
    overrides = dict(s.split("=", 1) for s in args.set)
    names = args.cases or [n for n, c in CASES.items() if c.group == "paper"]
    rows = []
    print(f"{'case':16s} {'max|h-h_ref|':>12s} {'wall_s':>7s} {'steps':>6s} {'ref_wall_s':>10s}")
    for name in names:
        params = case_parameters(name, overrides)
        try:
            t0 = time.perf_counter()
            r = simulate(params)
            wall = time.perf_counter() - t0
            ref = simulate(params.replace(**refine(params)))
            ref_wall = time.perf_counter() - t0 - wall
            err = float(np.max(np.abs(r.h - ref.h)))
            rows.append({"case": name, "max_abs_error_h": err, "wall_s": wall, "steps": r.stats["steps"],
                         "ref_wall_s": ref_wall, "status": "ok"})
            print(f"{name:16s} {err:12.3e} {wall:7.3f} {r.stats['steps']:6d} {ref_wall:10.2f}", flush=True)
        except SimulationError as e:
            rows.append({"case": name, "max_abs_error_h": np.nan, "wall_s": np.nan, "steps": 0,
                         "ref_wall_s": np.nan, "status": f"failed: {e}"})
            print(f"{name:16s} FAILED {e}", flush=True)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    with open(args.out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    worst = max((r["max_abs_error_h"] for r in rows if r["status"] == "ok"), default=np.nan)
    print(f"worst max|h - h_ref| = {worst:.3e} (target <= 1e-3) -> {args.out}")
    return 0 if worst <= 1e-3 and all(r["status"] == "ok" for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
