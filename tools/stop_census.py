"""Stops, looped under load: every signal x {Snakemake's process, its process group} x target,
at a random moment, while a CPU-bound process runs beside it.

    python tools/stop_census.py [--loops 20] [--targets all,calibrate,"cluster job"] [--no-load]

Each attempt is tests/wfutil.py's ``stop_once`` (the stop tests' own): the small configuration
with a simulation that never ends by itself, the target started in a process group of its own,
the signal sent once engine work is in flight plus a random 0-2 s (``--early``: at a random
moment 0-4 s after the start, the parse and the forkserver's start-up included, no work
needed), then the time until Snakemake's process has ended and until no process of its group is
left, and what it left behind (temporary files, existing outputs marked incomplete, a lock, a
result of the stopped run). Prints one line per attempt and a table of the worst times per
signal and target; exit status 1 if any attempt did not stop within the limit or left anything.
"""

from __future__ import annotations

import argparse
import random
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
import wfutil  # noqa: E402

LIMIT_S = 20.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--loops", type=int, default=20)
    ap.add_argument("--targets", default=",".join(wfutil.STOP_TARGETS))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--early", action="store_true", help="signal at a random moment of the start-up as well")
    ap.add_argument("--no-load", action="store_true", help="no CPU-bound process beside the runs")
    args = ap.parse_args(argv)
    targets = [t.strip() for t in args.targets.split(",") if t.strip()]
    unknown = [t for t in targets if t not in wfutil.STOP_TARGETS]
    if unknown:
        ap.error(f"unknown target(s) {unknown} (one of {', '.join(wfutil.STOP_TARGETS)})")
    rng = random.Random(args.seed)
    work = Path(tempfile.mkdtemp(prefix="geldp-stops-"))
    load = None if args.no_load else subprocess.Popen([sys.executable, "-c", "while True: pass"])
    rows, bad = [], []
    try:
        template = wfutil.stop_workflows(work, 1)[0]
        for loop in range(args.loops):
            for target in targets:
                for sig in wfutil.STOP_SIGNALS:
                    for group in (False, True):
                        d = work / "run"
                        shutil.rmtree(d, ignore_errors=True)
                        shutil.copytree(template, d, symlinks=True)
                        early = args.early and rng.random() < 0.5
                        delay = rng.uniform(0.0, 4.0) if early else rng.uniform(0.0, 2.0)
                        o = wfutil.stop_once(d, target, sig, group, after=delay, early=early, limit=60.0)
                        ok = o.rc not in (None, 0) and o.gone_s <= LIMIT_S and not o.leftovers
                        rows.append((target, o.signal, o.to, o.exit_s, o.gone_s, ok))
                        moment = f"{delay:.2f} s after the start" if early else f"work + {delay:.2f} s"
                        print(f"{loop + 1:3d} {target:12s} {o.signal:8s} to the {o.to:8s} at {moment:22s} rc {o.rc} "
                              f"exit {o.exit_s:5.2f} s, gone {o.gone_s:5.2f} s{'' if ok else '  DEFECT ' + str(o.leftovers)}",
                              flush=True)
                        if not ok:
                            bad.append((o, (d / "defect.log")))
                            kept = work / f"defect-{len(bad)}"
                            shutil.copytree(d, kept, symlinks=True, dirs_exist_ok=True)
    finally:
        if load is not None:
            load.kill()
    print(f"\n{len(rows)} stops ({args.loops} loops{'' if args.no_load else ', a CPU-bound process beside them'}); "
          f"worst seconds from the signal (Snakemake ended / no process of its group left):")
    print(f"{'target':12s} {'signal':8s} {'process':>15s} {'group':>15s}")
    for target in targets:
        for sig in wfutil.STOP_SIGNALS:
            cells = []
            for to in ("process", "group"):
                mine = [r for r in rows if r[0] == target and r[1] == sig.name and r[2] == to]
                cells.append(f"{max(r[3] for r in mine):5.2f} / {max(r[4] for r in mine):5.2f}" if mine else "-")
            print(f"{target:12s} {sig.name:8s} {cells[0]:>15s} {cells[1]:>15s}")
    print(f"defects: {len(bad)}" + (f" (runs kept under {work})" if bad else ""))
    if not bad:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if bad else 0


if __name__ == "__main__":
    t0 = time.time()
    code = main()
    print(f"({time.time() - t0:.0f} s)")
    sys.exit(code)
