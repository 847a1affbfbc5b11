"""The garbage collector over a workflow run, and the end of the run: what kept the Snakemake
process alive after its last job.

At the start (``onstart``, :func:`freeze_planned_heap`): the heap of the parsed workflow and
its DAG (about 120 000 objects, alive until the process ends) is frozen, so the full
collections during the run skip it. There were 3 in a from-empty run, 0.43 s of the main
process, which runs the simulations and the scheduler; frozen, 0.10 s.

Measured on a from-empty ``snakemake --cores 2`` (docs/performance.md, "2026-12-17, late
night"): the process exited 2.2-2.4 s after its last job had finished, out of 12-16 s; with
both changes below, 0.4-0.6 s.

* 1.0 s of it: Snakemake's job scheduler starts a :class:`threading.Timer` after every round
  of job selection (its rate limiter, ``--max-jobs-per-timespan``, at least 1 s: the
  option's syntax takes whole seconds). The last one is an ordinary (non-daemon) thread, so
  the interpreter waits for it before it exits. Once the scheduler has returned, which is
  when ``onsuccess`` and ``onerror`` run, nothing is left for it to wake:
  :func:`release_scheduler_timers` cancels those timers, and only those (a timer is
  recognised by the function it would call).
* 0.6-0.8 s more: the interpreter's own teardown, mostly its last garbage collections over
  a heap that holds Snakemake, the engine, pandas and matplotlib, only to free memory the
  operating system frees anyway. :func:`skip_final_collection` freezes the heap
  (:func:`gc.freeze`) in an exit hook, so they skip it. A frozen module is not torn down,
  so what its objects would do when destroyed is not done: above all, a file opened at
  module level and never closed would lose what it had buffered (tried: with the freeze
  alone it came out empty). So the hook first flushes every buffered file still open
  (about 0.17 s: one pass over the heap). Python does not promise to run the destructors
  of objects alive at exit (the ``__del__`` documentation), and nothing here relies on one:
  results are written and closed explicitly (:func:`geldp.engine.io.write_bytes_atomic`),
  and Snakemake's log handlers are flushed and closed by ``logging``'s own exit hook, which
  still runs after this one.

No Snakemake import: the Snakefile calls :func:`freeze_planned_heap` from ``onstart`` and
:func:`at_workflow_end` from ``onsuccess`` and ``onerror``.
"""

from __future__ import annotations

import atexit
import gc
import io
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


# buffered files: what a destructor would flush (io.FileIO and sockets buffer nothing)
_BUFFERED = (io.TextIOWrapper, io.BufferedWriter, io.BufferedRandom, io.BufferedRWPair)


def flush_open_files() -> int:
    """Flush every buffered file still open for writing; returns how many. A file that
    cannot be flushed (a closed pipe, a full disk) is left as the interpreter would leave it."""
    flushed = 0
    for obj in gc.get_objects():
        if isinstance(obj, _BUFFERED):  # concrete classes: no ABC checks on odd objects
            try:
                if not obj.closed and obj.writable():
                    obj.flush()
                    flushed += 1
            except (OSError, ValueError):
                pass
    return flushed


def freeze_planned_heap() -> int:
    """Move every object alive now out of the garbage collector's generations
    (:func:`gc.freeze`), so that later collections do not traverse it; returns how many. For
    objects that live as long as the process: those of the parsed workflow and its DAG
    (``onstart``). A reference cycle among them is never collected, which at this point
    only keeps memory that the process's end frees anyway."""
    gc.freeze()
    return gc.get_freeze_count()


def _flush_and_freeze() -> None:
    gc.unfreeze()  # what an earlier freeze_planned_heap() moved is seen by the flush too
    flush_open_files()
    gc.freeze()


def skip_final_collection() -> None:
    """At interpreter exit: flush the open files, then freeze the heap, so the final garbage
    collections skip it (registered once per process, however often this is called)."""
    atexit.unregister(_flush_and_freeze)
    atexit.register(_flush_and_freeze)


def at_workflow_end() -> int:
    """What ``onsuccess`` and ``onerror`` do: cancel the scheduler's timers and freeze the heap
    at exit; returns the number of timers cancelled."""
    skip_final_collection()
    return release_scheduler_timers()
