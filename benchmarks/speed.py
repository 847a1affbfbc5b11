"""Speed of the engine (a benchmark, not a test).

1. every paper case at the default grid/tolerances: solver wall time (py-pde
   Controller, trackers and all) -- target <= 0.5 s each;
2. a fresh process (`geldp simulate s1_1M`), imports and JIT included -- target
   <= 3 s with warm caches;
3. one case (default s1_1M) with each integrator side by side: CVODE (ours),
   scipy BDF with our banded sparsity, plain scipy BDF (dense finite-difference
   Jacobian), and py-pde's explicit Euler (run on a short window at its stable
   time step and extrapolated to the full run; accuracy vs the reference given).

    python benchmarks/speed.py [--out results/benchmarks/speed.csv]
"""

from __future__ import annotations

import argparse
import csv
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from geldp.engine.cases import CASES, case_parameters
from geldp.engine.simulation import simulate
from geldp.engine.solver import SimulationError


def timed(params):
    t0 = time.perf_counter()
    r = simulate(params)
    return r, time.perf_counter() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default="results/benchmarks/speed.csv")
    ap.add_argument("--case", default="s1_1M")
    ap.add_argument("--explicit-window", type=float, default=2e-3)
    args = ap.parse_args(argv)
    rows = []
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, python {platform.python_version()}")

    print("\n1. every paper case (best of 3 runs, seconds)")
    worst = 0.0
    for name, case in CASES.items():
        if case.group != "paper":
            continue
        try:
            walls = [timed(case_parameters(name))[1] for _ in range(3)]
        except SimulationError as e:
            print(f"  {name:16s} FAILED {e}")
            continue
        worst = max(worst, min(walls))
        rows.append({"benchmark": "case", "name": name, "wall_s": min(walls)})
        print(f"  {name:16s} {min(walls):.3f}")
    print(f"  worst case: {worst:.3f} s (target <= 0.5 s)")

    print("\n2. fresh process, `geldp simulate s1_1M` (3 runs after one warm-up)")
    with tempfile.TemporaryDirectory() as tmp:
        cmd = ["geldp", "simulate", "s1_1M", "--quiet", "--no-progress", "--out", os.path.join(tmp, "a.h5")]
        subprocess.run(cmd, check=True)
        walls = []
        for _ in range(3):
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True)
            walls.append(time.perf_counter() - t0)
    print(f"  {', '.join(f'{w:.2f}' for w in walls)} s (target <= 3 s)")
    rows.append({"benchmark": "fresh_process", "name": "s1_1M", "wall_s": min(walls)})

    print(f"\n3. integrators on {args.case}")
    params = case_parameters(args.case)
    ref, _ = timed(params.replace(n_gel=params.n_gel * 4, n_supernatant=params.n_supernatant * 4,
                                  supernatant_first_cell=params.supernatant_first_cell / 4,
                                  rtol=params.rtol / 100, atol=params.atol / 100))
    for solver in ("cvode", "scipy_bdf", "scipy_bdf_dense"):
        r, wall = timed(params.replace(solver=solver))
        err = float(np.max(np.abs(r.h - ref.h)))
        s = r.stats
        print(f"  {solver:16s} wall {wall:7.3f} s  steps {s['steps']:6d}  rhs {s['rhs_evaluations']:7d}  "
              f"jac {s['jacobian_evaluations']:4d}  max|h-h_ref| {err:.2e}")
        rows.append({"benchmark": "integrator", "name": solver, "wall_s": wall, "steps": s["steps"],
                     "rhs_evaluations": s["rhs_evaluations"], "max_abs_error_h": err})
    # explicit Euler: find the largest stable step on a short window, extrapolate
    window = args.explicit_window
    dt = 1e-6
    while dt > 1e-10:
        try:
            p = params.replace(solver="explicit", explicit_dt=dt, t_end=window, n_output=3, output_spacing="linear")
            r, wall = timed(p)
            short_ref = simulate(params.replace(t_end=window, n_output=3, output_spacing="linear"))
            if np.max(np.abs(r.h - short_ref.h)) < 1e-4:
                break
        except (SimulationError, FloatingPointError, RuntimeError, ValueError):
            pass
        dt /= 2
    steps = window / dt
    full = wall * params.t_end / window
    print(f"  {'explicit (py-pde)':16s} stable dt {dt:.2e}: {steps:.0f} steps took {wall:.2f} s on t <= {window:g}; "
          f"extrapolated to t_end = {params.t_end:g}: {full:.0f} s ({params.t_end / dt:.2e} steps)")
    rows.append({"benchmark": "integrator", "name": "explicit_extrapolated", "wall_s": full,
                 "steps": int(params.t_end / dt)})

    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    keys = ["benchmark", "name", "wall_s", "steps", "rhs_evaluations", "max_abs_error_h"]
    with open(args.out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for row in rows:
            w.writerow({k: row.get(k, "") for k in keys})
    print(f"\n-> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
