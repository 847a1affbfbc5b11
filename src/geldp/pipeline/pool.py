"""Worker processes for the jobs that hold the interpreter lock: simulations, figures, tables,
read-back checks and timed study runs.

The Snakemake process runs this workflow's jobs as threads (:mod:`geldp.pipeline.job`), and
threads share one interpreter lock: matplotlib holds it while it draws, the engine's
integrators while they call back into Python. Drawn in threads, the figures use one core of
two; timed in threads, a benchmark run is slowed by its neighbours. Such jobs hand their work
to :func:`call`, which runs it

* in one of ``n`` worker processes where :func:`configure` set ``n >= 2`` (the workflow's
  main process of a local run with ``--cores`` >= 2: workflow/rules/common.smk). The workers
  are forked from a forkserver that :func:`start` launches from the workflow's ``onstart``
  (the main thread). The forkserver and every worker ignore SIGINT, SIGTERM and SIGHUP
  (:mod:`geldp.pipeline.worker_env`, the forkserver's first import; the signals are blocked
  while it starts): a signal to the whole process group (``timeout``, a closed terminal, a
  batch system's stop) reaches the workflow's process, which stops the workers' work, and
  never kills a worker under a waiting job. The workers import the figures' modules once,
  in the forkserver, and run one thread in their linear-algebra libraries;
* in the calling thread everywhere else (a cluster job, ``--cores 1``, a test).

A stop request (:func:`geldp.engine.control.request_stop`: Ctrl-C, SIGTERM, SIGHUP) starts no
new call, drops the calls not yet begun and reaches a running one through the pool's stop flag
(a byte of shared memory: setting or reading it never blocks, whatever became of the workers):
a run stops inside its current time step, a figure is finished. A caller waits at most
:data:`STOP_GRACE_S` after the stop for its worker, and a worker that has not finished its work
by then, or whose workflow process is gone, exits. A worker that dies fails the jobs it had,
with one line, and the next call starts a new pool.
"""

from __future__ import annotations

import gc
import multiprocessing
import os
import signal
import threading
import time
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from ..engine import control

# the modules of the jobs the workers run (simulations, figures, tables), imported once in the
# forkserver (started in onstart, once the DAG is built): every worker is forked with them.
# A worker still runs the `snakemake` script as multiprocessing's __mp_main__ (its import of
# snakemake.cli, ~0.45 s of CPU): Python 3.11 ignores "__main__" in this list (CPython issue
# 126631, fixed in 3.13)
PRELOAD = ["geldp.pipeline.worker_env", "geldp.plotting.paper", "geldp.pipeline.jobs", "matplotlib.backends.backend_pdf",
           "geldp.pipeline.runner", "geldp.engine.simulation", "geldp.engine.io"]
_DROPPED = "geldp.pipeline.pool: dropped on a stop request"
# after a stop request: how long a caller waits for its worker, and a worker for its work, before
# the caller gives up (the job fails as interrupted) and the worker exits (a run stops within a
# time step, a figure is drawn in about a second, and seconds under heavy load)
STOP_GRACE_S = 5.0
_POLL_S = 0.05
# the signals the forkserver and the workers ignore (geldp.pipeline.worker_env)
SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
# a worker's young-generation collection threshold (Python's default: 700 allocations). Figures
# allocate and drop containers by the hundred thousand: with the default a worker spent ~0.8 s
# of a from-empty run in the cyclic collector, with this and the forkserver's modules frozen
# (gc.freeze) ~0.2 s
WORKER_GC_THRESHOLD = 10_000
_STATE: dict = {"workers": 0, "executor": None, "stop": None}
_LOCK = threading.Lock()
_IN_WORKER = {"stop": None}


def configure(workers: int) -> None:
    """Run :func:`call`'s work in ``workers`` processes (0 or 1: in the calling thread)."""
    _STATE["workers"] = max(0, int(workers))


def enabled() -> bool:
    return _STATE["workers"] >= 2 and "forkserver" in multiprocessing.get_all_start_methods()


def start() -> None:
    """Launch the forkserver now (the main thread only: the workflow's ``onstart``), with SIGINT,
    SIGTERM and SIGHUP blocked in this thread while it starts: the forkserver is born with them
    blocked and ignores them before it unblocks them (:mod:`geldp.pipeline.worker_env`), and a
    signal that arrives meanwhile waits for this process instead of being lost."""
    if not enabled() or threading.current_thread() is not threading.main_thread():
        return
    from multiprocessing import forkserver

    multiprocessing.get_context("forkserver").set_forkserver_preload(PRELOAD)
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, SIGNALS)
    try:
        forkserver.ensure_running()
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def freeze_workflow_heap() -> None:
    """In the workflow's process once the DAG is built (``onstart``): the objects that exist then
    (the parsed workflow, the DAG, the imported modules) live until the process exits. Frozen
    (:func:`gc.freeze`), the cyclic collector skips them in every later full collection and at
    the interpreter's exit, where walking them took ~0.7 s of one core after the last job
    (a from-empty run; ~0.2 s frozen). Frozen objects are still freed by their reference counts;
    only a cycle among them is never collected (the process keeps them to its exit anyway; a
    process that runs the workflow more than once unfreezes after each run: tests/wfutil.py)."""
    gc.freeze()


def cancel_pending_timers() -> None:
    """At the end of a run (``onsuccess``, ``onerror``): cancel the :class:`threading.Timer`
    threads still waiting. Snakemake's job-rate limiter starts one per scheduling round (a
    re-evaluation one second later); they are not daemon threads, so the interpreter waited up
    to a second for the last ones before the process could exit, after the work was done."""
    for thread in threading.enumerate():
        if isinstance(thread, threading.Timer):
            thread.cancel()


def _watch(stop) -> None:
    """In a worker: request the stop once the pool's flag is set or the workflow's process is
    gone; exit once the work has had :data:`STOP_GRACE_S` to stop."""
    parent = multiprocessing.parent_process()
    while not stop.value:
        if parent is not None and not parent.is_alive():
            control.request_stop("the workflow's process is gone")
            break
        time.sleep(_POLL_S)
    else:
        control.request_stop("the workflow was interrupted")
    time.sleep(STOP_GRACE_S)
    os._exit(1)


def _init_worker(stop) -> None:
    # what the forkserver imported (numba, scipy, matplotlib, pandas) lives as long as the worker:
    # frozen, the cyclic collector no longer walks it at every full collection
    gc.freeze()
    gc.set_threshold(WORKER_GC_THRESHOLD, *gc.get_threshold()[1:])
    _IN_WORKER["stop"] = stop
    threading.Thread(target=_watch, args=(stop,), name="stop-watch", daemon=True).start()


def _run(func, cwd, kwargs):
    """In a worker: ``func(**kwargs)`` in the caller's working directory (relative paths are the
    job's), unless a stop was requested since the call was queued."""
    if _IN_WORKER["stop"] is not None and _IN_WORKER["stop"].value:
        return _DROPPED
    os.chdir(cwd)
    return func(**kwargs)


def _executor():
    with _LOCK:
        stale = _STATE["stop"] is not None and _STATE["stop"].value and not control.stop_requested()
        if _STATE["executor"] is None or stale:
            if _STATE["executor"] is not None:
                _STATE["executor"].shutdown(wait=False, cancel_futures=True)
            ctx = multiprocessing.get_context("forkserver")
            ctx.set_forkserver_preload(PRELOAD)
            _STATE["stop"] = ctx.Value("b", 0, lock=False)  # never blocks (a lock could die with a worker)
            _STATE["executor"] = ProcessPoolExecutor(_STATE["workers"], mp_context=ctx, initializer=_init_worker,
                                                     initargs=(_STATE["stop"],))
        return _STATE["executor"], _STATE["stop"]


def in_worker() -> bool:
    """Whether this process is one of the pool's workers."""
    return _IN_WORKER["stop"] is not None


def call(func, /, **kwargs):
    """``func(**kwargs)`` in a worker process where the pool is enabled, else here."""
    if not enabled() or in_worker():
        return func(**kwargs)
    control.raise_if_stopped()  # after a stop request nothing new starts
    executor, stop = _executor()
    given_up = None  # when the caller stops waiting for a worker that does not stop
    try:
        future = executor.submit(_run, func, os.getcwd(), kwargs)
        while True:
            try:
                out = future.result(timeout=_POLL_S)
                break
            except TimeoutError:
                if not control.stop_requested():
                    continue
                stop.value = 1
                if future.cancel():
                    out = _DROPPED
                    break
                given_up = given_up or time.monotonic() + STOP_GRACE_S + 1.0
                if time.monotonic() > given_up:
                    raise control.RunInterrupted(f"{control.stop_reason()}; the worker did not stop in "
                                                 f"{STOP_GRACE_S + 1.0:g} s") from None
    except control.RunInterrupted:
        if control.stop_requested():  # stopped in the worker through the pool's flag: say why
            raise control.RunInterrupted(control.stop_reason()) from None
        raise
    except BrokenProcessPool as err:
        with _LOCK:
            if _STATE["executor"] is executor:
                _STATE["executor"] = None
        if control.stop_requested():  # a worker that ended after the stop (its grace was up)
            raise control.RunInterrupted(control.stop_reason()) from None
        raise RuntimeError(f"a worker process died ({err}); run the workflow again to re-make this job's "
                           "outputs") from None
    if isinstance(out, str) and out == _DROPPED:
        raise control.RunInterrupted(control.stop_reason())
    return out


def shutdown() -> None:
    """Stop the workers (tests)."""
    with _LOCK:
        executor, _STATE["executor"] = _STATE["executor"], None
    if executor is not None:
        executor.shutdown(wait=True, cancel_futures=True)
