"""A run through the SLURM executor plugin that cannot hang (docs/cluster.md).

snakemake-executor-plugin-slurm (2.8) loses a job *silently* when its status query fails
(five failed attempts in one cycle and the job leaves its list; Snakemake then waits for
it forever), and it waits just as long for a job that pends with a reason that never
clears. Where that can be foreseen, :func:`preflight` turns it into one line before
anything is submitted; while the run goes on, :class:`Watchdog` (a thread of the main
Snakemake process) stops it with one line when it can no longer finish:

* the status query the plugin will use does not work here (``sacct`` without an accounting
  database; ``squeue`` with a ``MinJobAge`` below 3 x the init seconds, where the plugin
  switches to ``sacct`` by itself; ``squeue`` with a ``MinJobAge`` shorter than the plugin's
  longest status interval, where a finished job leaves ``squeue`` before it is seen);
* slurmctld does not answer, or no node can run a job (pre-flight);
* ``squeue`` fails for ``down_s`` seconds during the run (the plugin drops its jobs);
* Snakemake waits for cluster jobs of which SLURM holds none for ``stall_s`` seconds (it
  lost one); ``stall_s`` exceeds the plugin's longest status interval, 180 s;
* a job pends ``pending_s`` seconds with a reason that never clears by itself
  (``PartitionConfig``, ``ReqNodeNotAvail``, ...).

The watchdog stops the run as Ctrl-C does (SIGINT: Snakemake cancels its SLURM jobs,
``scancel``); if Snakemake has not exited ``grace_s`` seconds later it cancels the jobs by
name itself and exits with status 3.

This module runs commands (``scontrol``, ``squeue``, ``sinfo``) but does not import
Snakemake or the plugin: the workflow (``workflow/rules/cluster.smk``) passes the plugin's
own query commands and the scheduler's state in.
"""

from __future__ import annotations

import os
import re
import shlex
import signal
import subprocess
import sys
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass

# the plugin's status interval grows by 10 s per check up to this (2.8: __init__.py)
PLUGIN_MAX_STATUS_INTERVAL_S = 180
# pending reasons that never clear by themselves (squeue %r)
STUCK_REASONS = re.compile(
    r"^(PartitionConfig|BadConstraints|ReqNodeNotAvail.*|PartitionNodeLimit|PartitionTimeLimit|PartitionDown|"
    r"PartitionInactive|InvalidAccount|InvalidQOS|AccountNotAllowed|QOSNotAllowed|DependencyNeverSatisfied|"
    r"JobHeldAdmin|.*Max.*PerJob.*Limit.*)$"
)
ACTIVE_STATES = "PD,R,CG,CF,S,RQ,RS,RH,SE,SO,ST,RD"
UNUSABLE_NODE_STATES = ("down", "drain", "fail", "unknown", "not_responding", "future", "inval")


class ClusterError(RuntimeError):
    """A cluster run cannot work (or can no longer finish); the message is one line."""


@dataclass(frozen=True)
class GuardSettings:
    """The config's ``cluster_guard`` block (config/schema.yaml)."""

    poll_s: float = 5.0
    down_s: float = 60.0
    stall_s: float = 300.0
    pending_s: float = 60.0
    grace_s: float = 240.0

    @classmethod
    def from_config(cls, block: Mapping | None) -> GuardSettings:
        return cls(**{k: float(v) for k, v in (block or {}).items()})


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
              sacct_available: bool, run: Callable = _run) -> str:
    """Check, before anything is submitted, that the run can be tracked to its end.

    ``queries``: the plugin's exact status commands by name (``sacct``, ``squeue``) for a
    run id no job has. Returns a one-line summary; raises :class:`ClusterError`.
    """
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


def min_job_age(run: Callable = _run) -> int | None:
    """slurm.conf MinJobAge in seconds (``scontrol show config``), None when unknown."""
    out = run("scontrol show config")
    if out.returncode != 0:
        return None
    for line in out.stdout.splitlines():
        if line.strip().startswith("MinJobAge"):
            match = re.search(r"=\s*(\d+)\s*(sec|min|h)?", line)
            if match:
                return int(match.group(1)) * {"min": 60, "h": 3600}.get(match.group(2) or "", 1)
    return None


class Watchdog(threading.Thread):
    """Stops a cluster run that can no longer finish (module docstring).

    ``run_name``: the SLURM job name of this run's jobs (the plugin's run id);
    ``waiting``: how many cluster jobs Snakemake is waiting for now.
    """

    def __init__(self, run_name: str, waiting: Callable[[], int], settings: GuardSettings,
                 run: Callable = _run, stop: Callable[[str], None] | None = None, say=None):
        super().__init__(name="geldp-cluster-watchdog", daemon=True)
        self.run_name = run_name
        self.waiting = waiting
        self.settings = settings
        self._run = run
        self._stop_run = stop or self._interrupt
        self._say = say or (lambda msg: print(msg, file=sys.stderr, flush=True))
        self.finished = threading.Event()
        self.reason: str | None = None

    def check(self, clock: dict) -> str | None:
        """One poll; ``clock`` carries the running counters. Returns a reason to stop."""
        s = self.settings
        out = self._run(["squeue", "-h", "--name", self.run_name, "-t", ACTIVE_STATES, "-o", "%i|%T|%r"])
        if out.returncode != 0:
            clock["down"] += s.poll_s
            if clock["down"] >= s.down_s:
                return (f"squeue has failed for {clock['down']:.0f} s ({_first_line(out.stderr)}): the SLURM plugin "
                        "drops jobs whose status it cannot query and would wait for them forever")
            return None
        clock["down"] = 0.0
        jobs = [line.split("|", 2) for line in out.stdout.splitlines() if line.count("|") >= 2]
        if not jobs and self.waiting() > 0:
            clock["idle"] += s.poll_s
            if clock["idle"] >= s.stall_s:
                return (f"SLURM has held no job of this run for {clock['idle']:.0f} s while Snakemake still waits for "
                        f"{self.waiting()}: the plugin lost track of a job (a failed status query drops it silently)")
        else:
            clock["idle"] = 0.0
        pending = clock.setdefault("pending", {})
        seen = set()
        for job_id, state, reason in jobs:
            seen.add(job_id)
            if state == "PENDING" and STUCK_REASONS.match(reason.strip()):
                pending[job_id] = pending.get(job_id, 0.0) + s.poll_s
                if pending[job_id] >= s.pending_s:
                    return (f"SLURM job {job_id} has pended {pending[job_id]:.0f} s with Reason={reason.strip()}, "
                            "which never clears by itself (fix its resources: config `resources`)")
        for job_id in list(pending):
            if job_id not in seen:
                del pending[job_id]
        return None

    def run(self) -> None:
        clock = {"down": 0.0, "idle": 0.0}
        while not self.finished.wait(self.settings.poll_s):
            reason = self.check(clock)
            if reason:
                self.reason = reason
                self._say(f"geldp: ERROR: {reason}. Stopping the run (its SLURM jobs are cancelled); "
                          "run the same command again to resume")
                self._stop_run(reason)
                return

    def cancel_jobs(self) -> None:
        self._run(["scancel", "--name", self.run_name])

    def _interrupt(self, reason: str) -> None:
        """As Ctrl-C: Snakemake cancels its jobs and exits; after grace_s, do it here."""
        os.kill(os.getpid(), signal.SIGINT)
        if self.finished.wait(self.settings.grace_s):
            return
        self._say(f"geldp: Snakemake did not stop within {self.settings.grace_s:.0f} s: cancelling the run's "
                  f"SLURM jobs ({self.run_name}) and exiting with status 3")
        self.cancel_jobs()
        os._exit(3)


def interrupt_on_terminate() -> None:
    """SIGTERM and SIGHUP stop a cluster run as SIGINT does (its jobs are cancelled).

    Snakemake's own SIGTERM handler waits for the running jobs to finish, which on a
    cluster may be hours or, with a lost job, forever. Main thread only."""
    for name in ("SIGTERM", "SIGHUP"):
        sig = getattr(signal, name, None)
        if sig is not None:
            signal.signal(sig, signal.default_int_handler)
