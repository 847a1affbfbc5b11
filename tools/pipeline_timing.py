"""Where a pipeline run's time goes: the per-job `timing` lines of the simulate logs.

    python tools/pipeline_timing.py [results/readings/physical/logs/simulate] [--wall SECONDS]

Sums, over the simulate jobs, the engine import (paid once per Snakemake process when the
jobs run in-process), the integrator (result.stats wall_time_s), the py-pde Controller
around it (controller_wall_time_s), the rest of simulate() (diagnostics, derived series),
writing and the read-back check. --wall: the run's elapsed time, to print the remainder
(Snakemake start-up, scheduling and the other jobs).
"""

import argparse
import glob
import json
import os


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("logs", nargs="?", default="results/readings/physical/logs/simulate")
    ap.add_argument("--wall", type=float, default=None)
    args = ap.parse_args(argv)
    tot, n = {}, 0
    for path in sorted(glob.glob(os.path.join(args.logs, "*.log"))):
        for line in open(path):
            if line.startswith("timing "):
                n += 1
                for k, v in json.loads(line[7:]).items():
                    tot[k] = tot.get(k, 0.0) + v
    if not n:
        print("no timing lines found")
        return 1
    rest = tot.get("run_s", 0) - tot.get("controller_s", 0)
    print(f"{n} simulate jobs (sums over jobs, seconds):")
    print(f"  engine import      {tot.get('import_s', 0):7.2f}  (once per process)")
    print(f"  integrator         {tot.get('integrator_s', 0):7.2f}  (result.stats wall_time_s)")
    print(f"  controller         {tot.get('controller_s', 0):7.2f}  (py-pde Controller incl. integrator, trackers)")
    print(f"  rest of simulate() {rest:7.2f}  (diagnostics and derived series per stored state)")
    print(f"  write + verify     {tot.get('write_s', 0) + tot.get('verify_s', 0):7.2f}")
    print(f"  total              {tot.get('total_s', 0):7.2f}")
    if args.wall:
        print(f"run wall time {args.wall:.2f} s; simulate jobs (summed) {tot.get('total_s', 0):.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
