"""The end of a workflow run: what kept the Snakemake process alive after its last job.

Measured on a from-empty ``snakemake --cores 2`` (docs/performance.md, "2026-12-17, late
night"): the process exited 2.2-2.4 s after its last job had finished, out of 12-16 s.

* 1.0 s of it: Snakemake's job scheduler starts a :class:`threading.Timer` after every round
  of job selection (its rate limiter, ``--max-jobs-per-timespan``, at least 1 s: the
  option's syntax takes whole seconds). The last one is an ordinary (non-daemon) thread, so
  the interpreter waits for it before it exits. Once the scheduler has returned, which is
  when ``onsuccess`` and ``onerror`` run, nothing is left for it to wake:
  :func:`release_scheduler_timers` cancels those timers, and only those (a timer is
  recognised by the function it would call).
* The rest, 0.6-1.0 s: the interpreter's own teardown (its last garbage collections over a
  heap that holds Snakemake, the engine, pandas and matplotlib). Freezing the heap at exit
  (:func:`gc.freeze`) skips most of it, but was not kept: a file that was opened at module
  level and never closed then loses what it had buffered (tried: it came out empty; without
  the freeze it is flushed), and a reproduction must not trade a result for 0.8 s.

No Snakemake import: the Snakefile calls :func:`release_scheduler_timers` from ``onsuccess``
and ``onerror``.
"""

from __future__ import annotations

import threading

# the function Snakemake's scheduler hands to its re-evaluation timers
# (snakemake.scheduling.job_scheduler.JobScheduler._schedule_reevalutation, spelled as there)
_SCHEDULER_TIMER = "_schedule_reevalutation"


def release_scheduler_timers() -> int:
    """Cancel the job scheduler's pending re-evaluation timers; returns how many.

    Call only after the scheduler has returned (``onsuccess``/``onerror``): while it runs,
    the timers are how it learns that its rate limit allows more jobs."""
    cancelled = 0
    for thread in threading.enumerate():
        function = getattr(thread, "function", None)
        if isinstance(thread, threading.Timer) and _SCHEDULER_TIMER in getattr(function, "__qualname__", ""):
            thread.cancel()
            cancelled += 1
    return cancelled
