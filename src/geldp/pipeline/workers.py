"""Worker processes for the jobs that hold the interpreter lock: the figures.

Snakemake runs this workflow's ``run:`` jobs as threads of its own process (the default
profile's ``force-use-threads``), so the engine and the result files are loaded once. Threads
share one interpreter lock, and matplotlib holds it for the whole drawing: with the figures
drawn in threads, a run used one core of two, and the figures were most of its CPU time
(docs/performance.md). A figure job therefore hands its drawing to a small pool of processes:

* started from a *forkserver* that has imported matplotlib and geldp's plotting once
  (:data:`PRELOAD`), so a worker costs a fork, not an interpreter start and its imports
  (about 2 s here); a worker draws many figures;
* used only where Snakemake runs several jobs at once in this process (:func:`configure`,
  from ``workflow/rules/common.smk``: the main process of a local run with ``--cores`` >= 2).
  A cluster job, a dry run or ``--cores 1`` draws in the job's own thread, as before;
* a worker ignores SIGINT: Ctrl-C reaches the whole process group, and Snakemake, which
  receives it too, stops: a figure being drawn is finished (as in a thread), the figures
  not yet begun are dropped (:func:`geldp.engine.control.stop_requested`). Any other death
  of a worker (SIGKILL, out of memory) fails the figure jobs it had, with the reason, and
  the next figure job starts a new pool.

The drawing is the same function in either place (:func:`geldp.pipeline.jobs.draw_figure`).
"""

from __future__ import annotations

import multiprocessing
import signal
import threading
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from ..engine import control

PRELOAD = ["geldp.pipeline.jobs", "geldp.plotting", "matplotlib.backends.backend_agg", "matplotlib.backends.backend_pdf"]

_STATE: dict = {"workers": 0, "pool": None, "stop": None}
_LOCK = threading.Lock()
_DROPPED = "geldp.pipeline.workers: dropped on a stop request"
_WORKER_STOP = None  # in a worker: the pool's stop event


def configure(workers: int) -> None:
    """Draw figures in ``workers`` processes (0 or 1: in the job's own thread)."""
    with _LOCK:
        _STATE["workers"] = max(0, int(workers))


def configured() -> bool:
    """Whether figure jobs go to worker processes."""
    return _STATE["workers"] >= 2 and "forkserver" in multiprocessing.get_all_start_methods()


def in_worker() -> bool:
    """Whether this process is one of the pool's workers."""
    return _WORKER_STOP is not None


def _start_worker(stop) -> None:
    global _WORKER_STOP
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _WORKER_STOP = stop


def _run(func, kwargs):
    """In a worker: ``func(**kwargs)``, unless a stop was requested since the call was queued."""
    if _WORKER_STOP is not None and _WORKER_STOP.is_set():
        return _DROPPED
    return func(**kwargs)


def _pool():
    """(pool, its stop event), or None where figures are drawn in the job's thread."""
    with _LOCK:
        if not configured():
            return None
        stale = _STATE["stop"] is not None and _STATE["stop"].is_set() and not control.stop_requested()
        if _STATE["pool"] is None or stale:  # stale: a stop request since cleared (a new run in this process)
            if _STATE["pool"] is not None:
                _STATE["pool"].shutdown(wait=False, cancel_futures=True)
            ctx = multiprocessing.get_context("forkserver")
            ctx.set_forkserver_preload(PRELOAD)
            _STATE["stop"] = ctx.Event()
            _STATE["pool"] = ProcessPoolExecutor(_STATE["workers"], mp_context=ctx, initializer=_start_worker,
                                                 initargs=(_STATE["stop"],))
        return _STATE["pool"], _STATE["stop"]


def _discard(pool: ProcessPoolExecutor) -> None:
    with _LOCK:
        if _STATE["pool"] is pool:
            _STATE["pool"] = _STATE["stop"] = None
    pool.shutdown(wait=False, cancel_futures=True)


def _nothing() -> None:
    return None


def prestart() -> None:
    """Start the pool now, in the background: its forkserver's imports (about 1.4 s here)
    then overlap the simulations instead of delaying the first figure (the Snakefile's
    onstart, when the run has figure jobs)."""
    got = _pool()
    if got is not None:
        threading.Thread(target=got[0].submit, args=(_nothing,), name="figure-pool-start", daemon=True).start()


def call(func, /, **kwargs):
    """``func(**kwargs)`` in a worker process when a pool is configured, else here.

    A stop request (Ctrl-C, SIGTERM: the workflow's onstart handler) drops the calls not yet
    begun, in this process and in the workers' queue (:class:`RunInterrupted`); a call
    being drawn is finished, as a thread's would be."""
    got = _pool()
    if got is None:
        return func(**kwargs)
    pool, stop = got
    future = pool.submit(_run, func, kwargs)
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
    except BrokenProcessPool as err:
        _discard(pool)
        raise RuntimeError(f"the figure worker process died ({err}); run the workflow again to re-make this figure") from None
    if isinstance(out, str) and out == _DROPPED:
        raise control.RunInterrupted(control.stop_reason())
    return out
