"""The performance goals (from-empty wall time, per-case overhead, solver ratios, scaling),
measured side by side (a benchmark, not a test).

    python benchmarks/goals.py [--runs 3] [--skip-pipeline] [--baseline REV] [--cold] [--out results/benchmark/goals.md]

1. From-empty ``snakemake --cores 2`` wall time (median of --runs, each in a fresh copy of
   the committed tree with an empty results/ and the warm numba cache, or with an empty one:
   --cold), with where it goes:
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


def _copy_tree(dest: Path, rev: str | None = None) -> None:
    """The working tree (tracked and untracked, not ignored files), or commit ``rev`` of it."""
    if rev is not None:
        archive = subprocess.run(["git", "archive", rev], cwd=ROOT, check=True, capture_output=True).stdout
        subprocess.run(["tar", "x", "-C", str(dest)], input=archive, check=True)
        return
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, check=True,
                           capture_output=True, text=True).stdout.split("\n")
    for rel in filter(None, files):
        src = ROOT / rel
        if src.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            (dest / rel).write_bytes(src.read_bytes())


def _env(tree: Path | None) -> dict:
    """The environment for a run of ``tree``'s code: its ``src`` first on the path (a baseline
    commit's package instead of the installed one)."""
    env = dict(os.environ)
    if tree is not None:
        env["PYTHONPATH"] = str(tree / "src") + os.pathsep + env.get("PYTHONPATH", "")
    return env


SPEED_PROBE = "s = 0\nfor i in range(10_000_000):\n    s += i\n"


def machine_speed(repeats: int = 3) -> float:
    """Seconds a fresh interpreter takes for a 10-million-step Python loop, best of ``repeats``:
    this machine's speed at the moment, which varies from hour to hour (0.86 s on the fastest
    hour seen, the morning of 2026-12-17; 3.2 s on 2026-12-16), so that goals timed on different
    hours can be compared."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", SPEED_PROBE], check=True)
        best = min(best, time.perf_counter() - t0)
    return best


def busy_cpu_seconds() -> float | None:
    """CPU time used on the whole machine so far (every process: /proc/stat, all but idle and
    I/O wait), or None where there is no /proc/stat."""
    try:
        ticks = [int(x) for x in Path("/proc/stat").read_text().splitlines()[0].split()[1:]]
    except (OSError, ValueError, IndexError):
        return None
    return (sum(ticks) - ticks[3] - ticks[4]) / os.sysconf("SC_CLK_TCK")


def _snakemake(cwd: Path, *args: str, env=None) -> tuple[float, float | None]:
    """(wall seconds, the machine's busy CPU-seconds meanwhile, or None) of one Snakemake run."""
    t0, b0 = time.perf_counter(), busy_cpu_seconds()
    subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", *args], cwd=cwd, check=True,
                   capture_output=True, text=True, env=env)
    wall, b1 = time.perf_counter() - t0, busy_cpu_seconds()
    return wall, (None if b0 is None or b1 is None else b1 - b0)


def _job_timing(results: Path) -> dict[str, float]:
    tot: dict[str, float] = {}
    for log in (results / "logs" / "simulate").glob("*.log"):
        for line in log.read_text().splitlines():
            if line.startswith("timing "):
                for k, v in json.loads(line[7:]).items():
                    tot[k] = tot.get(k, 0.0) + v
    return tot


def _pipeline_once(rev: str | None, code: Path | None, cold: bool = False) -> tuple[float, float, dict]:
    """One from-empty run in a fresh copy of the workflow (``rev``'s, or this tree's), with the
    package of ``code`` (a fixed copy of ``rev``, so its numba cache stays warm) or the installed one;
    ``cold``: with an empty numba cache (``NUMBA_CACHE_DIR``), as a new user's first run."""
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp) / "work"
        work.mkdir()
        _copy_tree(work, rev)
        env = _env(code)
        if cold:
            env["NUMBA_CACHE_DIR"] = str(Path(tmp) / "numba-cache")
        dry, _ = _snakemake(work, "-n", env=env)
        wall, busy = _snakemake(work, env=env)
        timing = _job_timing(work / "results")
        if busy is not None:
            timing["busy_cpu_s"] = busy
        return wall, dry, timing


def goal1(runs: int, baseline: str | None = None, base_code: Path | None = None, cold: bool = False) -> list[str]:
    """From-empty runs of this tree (and of ``baseline``), alternating, so both see the same machine;
    ``cold``: every run with an empty numba cache."""
    sides = {"this tree": (None, None)} | ({f"baseline {baseline}": (baseline, base_code)} if baseline else {})
    if baseline and not cold:
        _pipeline_once(baseline, base_code)  # not counted: fills the baseline package's numba cache
    got: dict[str, list] = {k: [] for k in sides}
    for _ in range(runs):
        for label, (rev, code) in sides.items():
            got[label].append(_pipeline_once(rev, code, cold))
    cache = "an empty numba cache in every run (a first run)" if cold else "a warm numba cache"
    out = ["## Goal 1: from-empty `snakemake --cores 2` (goal <= 6 s)", "", f"With {cache}.", ""]
    if cold:
        out += ["numba compilation counts as the integrator's time where the engine compiles inside the "
                "stepper's clock (before 641127f), and as 'everything else' where it compiles first.", ""]
    meds: dict[str, float] = {}
    for label, samples in got.items():
        walls = [s[0] for s in samples]
        med = meds[label] = statistics.median(walls)
        wall, dry, p = sorted(samples, key=lambda s: s[0])[len(samples) // 2]
        sims, integ = p.get("total_s", 0.0), p.get("integrator_s", 0.0)
        busy = [s[2]["busy_cpu_s"] for s in samples if "busy_cpu_s" in s[2]]
        cpu = f"; the machine's busy CPU time {', '.join(f'{b:.1f}' for b in busy)} s" if busy else ""
        out += [f"### {label}", "", f"wall: median **{med:.1f} s** of {runs} ({', '.join(f'{w:.1f}' for w in walls)} s){cpu}",
                "", "| part | seconds |", "|---|---|",
                f"| `snakemake -n` (start, import, parse, DAG) | {dry:.2f} |",
                f"| simulate jobs, integrator (sum over 21 cases) | {integ:.2f} |",
                f"| simulate jobs, everything else (sum: controller, diagnostics, write) | {sims - integ:.2f} |",
                f"| the rest: figures, tables, checks, scheduling (wall - dry run - simulate sum) | {wall - dry - sims:.2f} |", "",
                "The simulate sums are job time, and the jobs run beside each other and beside the figures, "
                "so the rest can come out negative.", ""]
    if baseline:
        ratio = meds[f"baseline {baseline}"] / meds["this tree"]
        out += [f"ratio baseline / this tree: **{ratio:.2f}x**", ""]
    return out


# goal 2 is measured in a child process, so a baseline commit's package can be imported
_GOAL2_CHILD = """
import json, os, statistics, sys, tempfile, time
from geldp.engine.cases import CASES
from geldp.engine.io import save_result
from geldp.study.runs import run
opts, repeats = json.loads(sys.argv[1]), int(sys.argv[2])
rows = {}
with tempfile.TemporaryDirectory() as tmp:
    for case in CASES:
        run(case, opts)  # warm: compiled kernels loaded, caches filled
        samples = []
        for _ in range(repeats):
            o = run(case, opts)
            t0 = time.perf_counter()
            save_result(os.path.join(tmp, case + ".h5"), o.result, case)
            write = time.perf_counter() - t0
            samples.append((o.timing["integrator_s"], o.timing["total_s"] - o.timing["integrator_s"], write))
        rows[case] = [statistics.median(s[k] for s in samples) for k in range(3)]
print(json.dumps(rows))
"""


def _pipeline_options() -> dict:
    """The options a pipeline simulation gets from the tables, which read every case
    (geldp.pipeline.runner.CONSUMERS: its profiles, no trajectory)."""
    from geldp.pipeline.runner import CONSUMERS

    return {"profiles": ",".join(CONSUMERS["tables"].profiles), "store_trajectory": False}


def _goal2_rows(opts: dict, tree: Path | None, repeats: int) -> dict:
    proc = subprocess.run([sys.executable, "-c", _GOAL2_CHILD, json.dumps(opts), str(repeats)], check=True,
                          capture_output=True, text=True, env=_env(tree), cwd=tree or ROOT)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def goal2(repeats: int = 3, baseline: str | None = None, base_code: Path | None = None) -> list[str]:
    configs = {"as the pipeline runs it (its consumers' profiles, no trajectory)": _pipeline_options(),
               "`geldp simulate` defaults (every profile and the raw trajectory)": {}}
    out = ["## Goal 2: per case, everything around the integrator (goal <= 50 % of it)", "",
           "integrator: CVODE's steps, the output interpolation and the per-output well-posedness checks "
           "(the stepper's own clock); rest: everything else `simulate()` does (model set-up, py-pde's "
           "Controller, post-processing); write: `save_result` (build in memory, digest, read-back "
           "verification, one write, fsync, rename). Median of 3 runs per case, in one process.", ""]
    base_tree = base_code if baseline else None
    for title, opts in configs.items():
        rows = _goal2_rows(opts, None, repeats)
        base = _goal2_rows(opts, base_tree, repeats) if base_tree else {}
        head = "| case | integrator [ms] | simulate() rest [ms] | write [ms] | overhead / integrator |"
        line = "|---|---|---|---|---|"
        if base:
            head += f" baseline {baseline}: overhead / integrator |"
            line += "---|"
        out += [f"### {title}", "", head, line]
        worst = worst_base = 0.0
        for case, (integ, rest, write) in rows.items():
            ratio = (rest + write) / integ
            worst = max(worst, ratio)
            cell = f"| {case} | {1e3 * integ:.1f} | {1e3 * rest:.1f} | {1e3 * write:.1f} | {100 * ratio:.0f} % |"
            if base:
                bi, br, bw = base[case]
                worst_base = max(worst_base, (br + bw) / bi)
                cell += f" {100 * (br + bw) / bi:.0f} % |"
            out.append(cell)
        met = sum((r[1] + r[2]) / r[0] <= 0.5 for r in rows.values())
        out += ["", f"worst case: {100 * worst:.0f} %; goal met for {met} of {len(rows)} cases"
                + (f" (baseline worst: {100 * worst_base:.0f} %)" if base else ""), ""]
    return out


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
    ap.add_argument("--baseline", metavar="REV", help="also measure goals 1 and 2 for this commit, side by side")
    ap.add_argument("--cold", action="store_true",
                    help="goal 1 with an empty numba cache in every run (NUMBA_CACHE_DIR), as a new user's first run")
    args = ap.parse_args(argv)
    load = os.getloadavg()[0]
    speed = machine_speed()
    lines = [f"# Performance goals ({time.strftime('%Y-%m-%d %H:%M %Z')}, {os.cpu_count()} cores, "
             f"load average {load:.2f} at the start)", "",
             f"Machine speed: a 10-million-step Python loop took {speed:.2f} s at the start (best of 3; "
             "0.86 s on the fastest hour seen). Times measured on different hours compare only with it.", ""]
    with tempfile.TemporaryDirectory() as tmp:
        base_code = None
        if args.baseline:  # the baseline's package, one fixed copy for every run
            base_code = Path(tmp)
            _copy_tree(base_code, args.baseline)
        if not args.skip_pipeline:
            lines += goal1(args.runs, args.baseline, base_code, cold=args.cold)
        lines += goal2(baseline=args.baseline, base_code=base_code)
    lines += ["## Goal 3: at equal error, scipy BDF banded / CVODE (goal >= 3x)", "",
              *_table(ROOT / "results/benchmark/summary.csv",
                      ["case", "speedup_vs_scipy_bdf_integrator", "speedup_vs_scipy_bdf_total",
                       "cvode_setting", "scipy_bdf_setting"])]
    lines += ["## Goal 6: cost against grid N and time window", "",
              *_table(ROOT / "results/benchmark/scaling/summary.csv",
                      ["axis", "solver", "points ok", "slope (all)", "slope (upper half)", "ms per step at ends",
                       "steps at ends", "first steeper than 1.5"])]
    lines += [f"Machine speed at the end: {machine_speed():.2f} s for the same loop.", ""]
    text = "\n".join(lines)
    print(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
