"""The performance goals of issue 12, measured side by side (a benchmark, not a test).

    python benchmarks/goals.py [--runs 3] [--skip-pipeline] [--out results/benchmark/goals.md]

1. From-empty ``snakemake --cores 2`` wall time (median of --runs, each in a fresh copy of
   the committed tree with an empty results/ and the warm numba cache), with where it goes:
   ``snakemake -n`` (Python start, Snakemake import, parsing, DAG), the simulate jobs'
   integrator and everything else they do (from their timing log lines), and the rest
   (figures, tables, scheduling).
2. Per paper case, in this process (no other job competing for the interpreter): the
   integrator time and everything ``simulate()`` and the result write do around it, median
   of 3; the goal is overhead <= 50 % of the integrator.
3. At equal error (max|h - h_ref| <= 1e-3), the integrator and end-to-end ratios scipy BDF
   (banded) / CVODE per headline case: read from ``results/benchmark/summary.csv``
   (``snakemake --cores 2 benchmark``; not re-run here).
6. How the cost grows with N and the window: read from
   ``results/benchmark/scaling/summary.csv`` (``snakemake --cores 2 scaling``).

Prints Markdown; --out also writes it to a file.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _copy_tree(dest: Path) -> None:
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, check=True,
                           capture_output=True, text=True).stdout.split("\n")
    for rel in filter(None, files):
        src = ROOT / rel
        if src.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            (dest / rel).write_bytes(src.read_bytes())


def _snakemake(cwd: Path, *args: str) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", *args], cwd=cwd, check=True,
                   capture_output=True, text=True)
    return time.perf_counter() - t0


def _job_timing(results: Path) -> dict[str, float]:
    tot: dict[str, float] = {}
    for log in (results / "logs" / "simulate").glob("*.log"):
        for line in log.read_text().splitlines():
            if line.startswith("timing "):
                for k, v in json.loads(line[7:]).items():
                    tot[k] = tot.get(k, 0.0) + v
    return tot


def goal1(runs: int) -> list[str]:
    walls, dry, parts = [], [], []
    for _ in range(runs):
        with tempfile.TemporaryDirectory() as tmp:
            work = Path(tmp)
            _copy_tree(work)
            dry.append(_snakemake(work, "-n"))
            walls.append(_snakemake(work))
            parts.append(_job_timing(work / "results"))
    med = statistics.median(walls)
    i = walls.index(sorted(walls)[len(walls) // 2])
    p = parts[i]
    sims = p.get("total_s", 0.0)
    integ = p.get("integrator_s", 0.0)
    out = ["## Goal 1: from-empty `snakemake --cores 2` (goal <= 6 s)", "",
           f"wall: median **{med:.1f} s** of {runs} ({', '.join(f'{w:.1f}' for w in walls)} s)", "",
           "| part | seconds |", "|---|---|",
           f"| `snakemake -n` (start, import, parse, DAG) | {statistics.median(dry):.2f} |",
           f"| simulate jobs, integrator (sum over 21 cases) | {integ:.2f} |",
           f"| simulate jobs, everything else (sum: controller, diagnostics, write) | {sims - integ:.2f} |",
           f"| the rest: figures, tables, checks, scheduling (wall - dry run - simulate sum) | "
           f"{med - statistics.median(dry) - sims:.2f} |", ""]
    return out


def goal2(repeats: int = 3) -> list[str]:
    from geldp.engine.cases import CASES
    from geldp.engine.io import save_result
    from geldp.study.runs import run

    rows = ["## Goal 2: per case, everything around the integrator (goal <= 50 % of it)", "",
            "| case | integrator [ms] | simulate() rest [ms] | write [ms] | overhead / integrator |",
            "|---|---|---|---|---|"]
    worst = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for case in CASES:
            run(case, {})  # warm: compiled kernels loaded, caches filled
            samples = []
            for _ in range(repeats):
                o = run(case, {})
                t0 = time.perf_counter()
                save_result(os.path.join(tmp, f"{case}.h5"), o.result, case)
                write = time.perf_counter() - t0
                samples.append((o.timing["integrator_s"], o.timing["total_s"] - o.timing["integrator_s"], write))
            integ, rest, write = (statistics.median(s[k] for s in samples) for k in range(3))
            ratio = (rest + write) / integ
            worst = max(worst, ratio)
            rows.append(f"| {case} | {1e3 * integ:.1f} | {1e3 * rest:.1f} | {1e3 * write:.1f} | {100 * ratio:.0f} % |")
    rows += ["", f"worst case: {100 * worst:.0f} % ({'met' if worst <= 0.5 else 'NOT met'})", ""]
    return rows


def _table(path: Path, columns: list[str]) -> list[str]:
    import pandas as pd

    if not path.exists():
        return [f"({path.relative_to(ROOT)} missing: run the target first)", ""]
    frame = pd.read_csv(path)
    cols = [c for c in columns if c in frame.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, r in frame.iterrows():
        lines.append("| " + " | ".join(f"{r[c]:.3g}" if isinstance(r[c], float) else str(r[c]) for c in cols) + " |")
    return [*lines, ""]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--skip-pipeline", action="store_true", help="goal 1 off (it runs the pipeline --runs times)")
    ap.add_argument("--out", type=Path)
    args = ap.parse_args(argv)
    load = os.getloadavg()[0]
    lines = [f"# Performance goals ({time.strftime('%Y-%m-%d %H:%M %Z')}, {os.cpu_count()} cores, "
             f"load average {load:.2f} at the start)", ""]
    if not args.skip_pipeline:
        lines += goal1(args.runs)
    lines += goal2()
    lines += ["## Goal 3: at equal error, scipy BDF banded / CVODE (goal >= 3x)", "",
              *_table(ROOT / "results/benchmark/summary.csv",
                      ["case", "speedup_vs_scipy_bdf_integrator", "speedup_vs_scipy_bdf_total",
                       "cvode_setting", "scipy_bdf_setting"])]
    lines += ["## Goal 6: cost against grid N and time window", "",
              *_table(ROOT / "results/benchmark/scaling/summary.csv",
                      ["axis", "solver", "points ok", "slope (all)", "slope (upper half)", "ms per step at ends",
                       "steps at ends", "first steeper than 1.5"])]
    text = "\n".join(lines)
    print(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
