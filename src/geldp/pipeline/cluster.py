"""Before a cluster run: can the SLURM executor plugin track every job to its end here?

    python -m geldp.pipeline.cluster [--status-command squeue] [--init-seconds 2]

snakemake-executor-plugin-slurm (2.8) loses a job *silently* when its status query fails
(five failed attempts in one cycle and the job leaves its list; Snakemake then waits for it
forever). This command turns what can be foreseen into one line before anything is submitted
(docs/cluster.md): it exits 0 with a one-line summary, or 2 with ``geldp: ERROR: ...`` when

* slurmctld does not answer, or no node can run a job;
* the status query the plugin will use does not work here (``sacct`` without an accounting
  database; ``squeue`` with a ``MinJobAge`` below 3 x the init seconds, where the plugin
  switches to ``sacct`` by itself);
* ``squeue`` with a ``MinJobAge`` shorter than the plugin's longest status interval, where a
  finished job leaves ``squeue`` before it is seen.

It runs SLURM's own commands (``scontrol``, ``sinfo``, ``squeue``, ``sacct``) and imports
neither Snakemake nor the plugin. ``profiles/slurm`` sets the plugin's options it checks.
"""

from __future__ import annotations

import argparse
import re
import shlex
import shutil
import subprocess
import sys
from collections.abc import Callable, Mapping

# the plugin's status interval grows by 10 s per check up to this (2.8: __init__.py)
PLUGIN_MAX_STATUS_INTERVAL_S = 180
UNUSABLE_NODE_STATES = ("down", "drain", "fail", "unknown", "not_responding", "future", "inval")
# the two status queries, for a job name no job has (the plugin queries by its run's name)
QUERIES = {"squeue": "squeue --noheader --name geldp-preflight",
           "sacct": "sacct --allocations --noheader --name geldp-preflight --starttime now-1days"}


class ClusterError(RuntimeError):
    """A cluster run cannot work; the message is one line."""


def _run(command: str | list[str], timeout: float = 30.0) -> subprocess.CompletedProcess:
    args = shlex.split(command) if isinstance(command, str) else command
    try:
        return subprocess.run(args, capture_output=True, text=True, timeout=timeout, check=False)
    except FileNotFoundError as err:
        return subprocess.CompletedProcess(args, 127, "", str(err))
    except subprocess.TimeoutExpired:
        return subprocess.CompletedProcess(args, 124, "", f"no answer within {timeout:g} s")


def _first_line(text: str) -> str:
    lines = [ln.strip() for ln in (text or "").splitlines() if ln.strip()]
    return lines[0] if lines else "no message"


def effective_status_command(requested: str, min_job_age: int | None, init_seconds: float,
                             sacct_available: bool) -> str:
    """The query the plugin will really make (its own fallback rules, 2.8)."""
    command = requested
    if command == "squeue" and (min_job_age is None or min_job_age < 3 * init_seconds) and sacct_available:
        command = "sacct"
    if command == "sacct" and not sacct_available:
        command = "squeue"
    return command


def preflight(requested: str, init_seconds: float, queries: Mapping[str, str], min_job_age: int | None,
              sacct_available: bool, run: Callable | None = None) -> str:
    """Check, before anything is submitted, that the run can be tracked to its end.

    ``queries``: the status commands by name (``sacct``, ``squeue``) for a job name no job has. Returns a one-line summary; raises :class:`ClusterError`.
    """
    run = run or _run
    ping = run("scontrol ping")
    if ping.returncode != 0 or "DOWN" in ping.stdout:
        raise ClusterError(f"slurmctld does not answer (scontrol ping: {_first_line(ping.stdout + ping.stderr)}); "
                           "start the cluster (tools/slurm-local/start here) and run again")
    nodes = run(["sinfo", "-h", "-o", "%T"])
    states = [s.strip().lower() for s in nodes.stdout.split()] if nodes.returncode == 0 else []
    if not any(not s.startswith(UNUSABLE_NODE_STATES) for s in states):
        raise ClusterError(f"no SLURM node can run a job (sinfo: {', '.join(states) or _first_line(nodes.stderr)})")
    command = effective_status_command(requested, min_job_age, init_seconds, sacct_available)
    fallback = (f" (asked for '{requested}', but MinJobAge={min_job_age} s < 3 x "
                f"--slurm-init-seconds-before-status-checks ({init_seconds:g} s), so the plugin switches to it)"
                if command != requested else "")
    answer = run(queries[command])
    if answer.returncode != 0:
        raise ClusterError(
            f"the SLURM plugin's status query '{command}'{fallback} fails here "
            f"({_first_line(answer.stderr or answer.stdout)}): it would lose every job and wait forever. "
            "Use --slurm-status-command squeue (profiles/slurm sets it) with a MinJobAge of at least "
            f"{PLUGIN_MAX_STATUS_INTERVAL_S + 60} s, or set up accounting for sacct"
        )
    if command == "squeue" and (min_job_age or 0) < PLUGIN_MAX_STATUS_INTERVAL_S + 60:
        raise ClusterError(
            f"MinJobAge={min_job_age} s: a finished job leaves squeue before the SLURM plugin's next status check "
            f"(up to {PLUGIN_MAX_STATUS_INTERVAL_S} s later) and Snakemake would wait for it forever; raise MinJobAge "
            f"to at least {PLUGIN_MAX_STATUS_INTERVAL_S + 60} s or use --slurm-status-command sacct with accounting"
        )
    return f"status via {command} (MinJobAge {min_job_age} s, init {init_seconds:g} s)"


def min_job_age(run: Callable | None = None) -> int | None:
    """slurm.conf MinJobAge in seconds (``scontrol show config``), None when unknown."""
    run = run or _run
    out = run("scontrol show config")
    if out.returncode != 0:
        return None
    for line in out.stdout.splitlines():
        if line.strip().startswith("MinJobAge"):
            match = re.search(r"=\s*(\d+)\s*(sec|min|h)?", line)
            if match:
                return int(match.group(1)) * {"min": 60, "h": 3600}.get(match.group(2) or "", 1)
    return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m geldp.pipeline.cluster", description=__doc__.split("\n\n")[0])
    ap.add_argument("--status-command", choices=sorted(QUERIES), default="squeue",
                    help="the plugin's --slurm-status-command (profiles/slurm: squeue)")
    ap.add_argument("--init-seconds", type=float, default=2.0,
                    help="the plugin's --slurm-init-seconds-before-status-checks (profiles/slurm: 2)")
    args = ap.parse_args(argv)
    try:
        summary = preflight(args.status_command, args.init_seconds, QUERIES, min_job_age(),
                            sacct_available=shutil.which("sacct") is not None)
    except ClusterError as err:
        print(f"geldp: ERROR: {err}", file=sys.stderr)
        return 2
    print(f"cluster pre-flight ok: {summary}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
