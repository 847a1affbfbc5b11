"""Grid convergence of h(t): observed order for one case (default s1_1M).

Refines gel and supernatant together (N gel cells, 2N supernatant cells, first supernatant
cell 4/N) at tight tolerances; errors are max_t |h_N - h_finest|.

    python benchmarks/convergence.py [CASE] [--out results/benchmarks/convergence.csv]
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from geldp.engine.cases import case_parameters
from geldp.engine.simulation import simulate


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("case", nargs="?", default="s1_1M")
    ap.add_argument("--out", default="results/benchmarks/convergence.csv")
    args = ap.parse_args(argv)
    sizes = [8, 16, 32, 64, 128, 256]
    runs = {}
    for n in sizes:
        p = case_parameters(args.case, {"n_gel": n, "n_supernatant": 2 * n,
                                        "supernatant_first_cell": 4.0 / n, "rtol": 1e-9, "atol": 1e-13})
        runs[n] = simulate(p).h
    finest = runs[sizes[-1]]
    rows, prev = [], None
    print(f"{args.case}: max_t |h_N - h_{sizes[-1]}|")
    for n in sizes[:-1]:
        err = float(np.max(np.abs(runs[n] - finest)))
        order = np.log2(prev / err) if prev else float("nan")
        rows.append({"n_gel": n, "max_abs_error_h": err, "observed_order": order})
        print(f"  N = {n:4d}  error {err:.3e}  order {order:.2f}")
        prev = err
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    with open(args.out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
