"""Worker processes for the jobs that hold the interpreter lock: simulations, figures, tables
and timed study runs.

The Snakemake process runs this workflow's jobs as threads (:mod:`geldp.pipeline.job`), and
threads share one interpreter lock: matplotlib holds it while it draws, the engine's
integrators while they call back into Python. Drawn in threads, the figures use one core of
two; timed in threads, a benchmark run is slowed by its neighbours. Such jobs hand their work
to :func:`call`, which runs it

* in one of ``n`` worker processes where :func:`configure` set ``n >= 2`` (the workflow's
  main process of a local run with ``--cores`` >= 2: workflow/rules/common.smk). The workers
  are forked from a forkserver that :func:`start` launches from the workflow's ``onstart``
  (the main thread), with SIGINT ignored meanwhile: the forkserver and every worker ignore
  Ctrl-C, which Snakemake handles; they import the figures' modules once, in the forkserver,
  and run one thread in their linear-algebra libraries (:mod:`geldp.pipeline.worker_env`);
* in the calling thread everywhere else (a cluster job, ``--cores 1``, a test).

A stop request (:func:`geldp.engine.control.request_stop`: Ctrl-C, SIGTERM) drops the calls
not yet begun and reaches a running one through the pool's stop event: a study run stops
inside its current time step, a figure is finished. A worker that dies fails the jobs it had,
with one line, and the next call starts a new pool.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from ..engine import control

# the modules of the jobs the workers run (simulations, figures, tables), imported once in the
# forkserver while Snakemake plans the run: every worker is forked with them
PRELOAD = ["geldp.pipeline.worker_env", "geldp.plotting.paper", "geldp.pipeline.jobs", "matplotlib.backends.backend_pdf",
           "geldp.pipeline.runner", "geldp.engine.simulation", "geldp.engine.io"]
_DROPPED = "geldp.pipeline.pool: dropped on a stop request"
_STATE: dict = {"workers": 0, "executor": None, "stop": None}
_LOCK = threading.Lock()
_IN_WORKER = {"stop": None}


def configure(workers: int) -> None:
    """Run :func:`call`'s work in ``workers`` processes (0 or 1: in the calling thread)."""
    _STATE["workers"] = max(0, int(workers))


def enabled() -> bool:
    return _STATE["workers"] >= 2 and "forkserver" in multiprocessing.get_all_start_methods()


def start() -> None:
    """Launch the forkserver now, with SIGINT ignored while it starts (the main thread only:
    the workflow's ``onstart``), so that it and the workers forked from it never get Ctrl-C."""
    if not enabled() or threading.current_thread() is not threading.main_thread():
        return
    from multiprocessing import forkserver

    multiprocessing.get_context("forkserver").set_forkserver_preload(PRELOAD)
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        forkserver.ensure_running()
    finally:
        signal.signal(signal.SIGINT, previous)


def _watch(stop) -> None:
    stop.wait()
    control.request_stop("the workflow was interrupted")


def _init_worker(stop) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _IN_WORKER["stop"] = stop
    threading.Thread(target=_watch, args=(stop,), name="stop-watch", daemon=True).start()


def _run(func, cwd, kwargs):
    """In a worker: ``func(**kwargs)`` in the caller's working directory (relative paths are the
    job's), unless a stop was requested since the call was queued."""
    if _IN_WORKER["stop"] is not None and _IN_WORKER["stop"].is_set():
        return _DROPPED
    os.chdir(cwd)
    return func(**kwargs)


def _executor():
    with _LOCK:
        stale = _STATE["stop"] is not None and _STATE["stop"].is_set() and not control.stop_requested()
        if _STATE["executor"] is None or stale:
            if _STATE["executor"] is not None:
                _STATE["executor"].shutdown(wait=False, cancel_futures=True)
            ctx = multiprocessing.get_context("forkserver")
            ctx.set_forkserver_preload(PRELOAD)
            _STATE["stop"] = ctx.Event()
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
    executor, stop = _executor()
    future = executor.submit(_run, func, os.getcwd(), kwargs)
    try:
        while True:
            try:
                out = future.result(timeout=0.1)
                break
            except TimeoutError:
                if control.stop_requested():
                    stop.set()
                    if future.cancel():
                        out = _DROPPED
                        break
    except control.RunInterrupted:
        if control.stop_requested():  # stopped in the worker through the pool's event: say why
            raise control.RunInterrupted(control.stop_reason()) from None
        raise
    except BrokenProcessPool as err:
        with _LOCK:
            if _STATE["executor"] is executor:
                _STATE["executor"] = None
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
