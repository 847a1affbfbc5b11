"""Worker processes for the jobs that hold the interpreter lock: figures and study runs.

Snakemake runs this workflow's ``run:`` jobs as threads of its own process (the default
profile's ``force-use-threads``), so the engine and the result files are loaded once. Threads
share one interpreter lock, and matplotlib holds it for the whole drawing: with the figures
drawn in threads, a run used one core of two, and the figures were most of its CPU time
(docs/performance.md). The study jobs (the work-precision benchmark) time the engine, so they
must not share the lock either; as Snakemake ``script:`` jobs, each was a fresh interpreter
that spent about 2 s importing the engine before its first run. Such jobs hand their work to
a small pool of processes (one pool per kind of work, :data:`POOLS`):

* the workers are forked from a *forkserver*, which imports the first pool's modules once
  (a worker of another pool imports its own when it starts), so a worker costs a fork, not an
  interpreter start and its imports; a worker serves many jobs, one at a time;
* used only where Snakemake runs several jobs at once in this process (:func:`configure`,
  from ``workflow/rules/common.smk``: the main process of a local run with ``--cores`` >= 2).
  A cluster job, a dry run or ``--cores 1`` runs the work in the job's own thread, as before;
* a worker ignores SIGINT: Ctrl-C reaches the whole process group, and Snakemake, which
  receives it too, stops (:func:`geldp.engine.control.stop_requested`). The calls not yet
  begun are dropped; a figure being drawn is finished (as in a thread); a study run stops
  inside its current time step, as the engine does on a stop request in this process
  (:class:`~geldp.engine.control.RunInterrupted`). Any other death of a worker (SIGKILL, out
  of memory) fails the jobs it had, with the reason, and the next job starts a new pool.

The work is the same function in either place (e.g. :func:`geldp.pipeline.jobs.draw_figure`).
"""

from __future__ import annotations

import importlib
import multiprocessing
import os
import signal
import threading
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field

from ..engine import control
from . import _forkserver_main


@dataclass
class Pool:
    """One kind of work: what it is called in messages, the modules its workers import."""

    what: str
    preload: list[str]
    workers: int = 0
    executor: ProcessPoolExecutor | None = field(default=None, repr=False)
    stop: object = field(default=None, repr=False)  # the pool's multiprocessing Event


POOLS = {
    "figures": Pool("figure", ["geldp.pipeline.jobs", "geldp.plotting", "matplotlib.backends.backend_agg",
                               "matplotlib.backends.backend_pdf"]),
    "engine": Pool("study", ["geldp.pipeline.study_jobs", "geldp.engine.simulation", "geldp.engine.solver", "pde",
                             "sksundae", "scipy.integrate"]),
}

_LOCK = threading.Lock()
_DROPPED = "geldp.pipeline.workers: dropped on a stop request"
_WORKER_STOP = None  # in a worker: its pool's stop event


def configure(**workers: int) -> None:
    """How many worker processes each pool gets (``figures=2, engine=2``; 0 or 1: the work
    runs in the job's own thread)."""
    with _LOCK:
        for name, n in workers.items():
            POOLS[name].workers = max(0, int(n))


def configured(name: str = "figures") -> bool:
    """Whether the jobs of pool ``name`` go to worker processes."""
    return POOLS[name].workers >= 2 and "forkserver" in multiprocessing.get_all_start_methods()


def in_worker() -> bool:
    """Whether this process is a pool's worker."""
    return _WORKER_STOP is not None


def where(pid: bool = False) -> str:
    """Where this code runs, for a job's log: "a worker process" (with its pid) or "the job's thread"."""
    if not in_worker():
        return "the job's thread"
    return f"a worker process (pid {os.getpid()})" if pid else "a worker process"


def _watch(stop) -> None:
    stop.wait()
    control.request_stop("the workflow was interrupted")


def _start_worker(stop, preload) -> None:
    global _WORKER_STOP
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _WORKER_STOP = stop
    for module in preload:  # already there where the forkserver imported them
        importlib.import_module(module)
    # a stop request reaches a run in progress here as it would in the Snakemake process
    threading.Thread(target=_watch, args=(stop,), name="stop-watch", daemon=True).start()


def _run(func, kwargs):
    """In a worker: ``func(**kwargs)``, unless a stop was requested since the call was queued."""
    if _WORKER_STOP is not None and _WORKER_STOP.is_set():
        return _DROPPED
    return func(**kwargs)


def _pool(name: str):
    """Pool ``name`` with its executor started, or None where its work runs in the job's thread."""
    with _LOCK:
        if not configured(name):
            return None
        pool = POOLS[name]
        stale = pool.stop is not None and pool.stop.is_set() and not control.stop_requested()
        if pool.executor is None or stale:  # stale: a stop request since cleared (a new run in this process)
            if pool.executor is not None:
                pool.executor.shutdown(wait=False, cancel_futures=True)
            ctx = multiprocessing.get_context("forkserver")
            ctx.set_forkserver_preload([_forkserver_main.__name__, *pool.preload])  # the first pool's, once
            _start_forkserver()
            pool.stop = ctx.Event()
            pool.executor = ProcessPoolExecutor(pool.workers, mp_context=ctx, initializer=_start_worker,
                                                initargs=(pool.stop, pool.preload))
        return pool


def _start_forkserver() -> None:
    """Start the forkserver (if it is not running), with the path of this process's main
    script for it to run once (:mod:`geldp.pipeline._forkserver_main`)."""
    from multiprocessing import forkserver, spawn

    main_path = spawn.get_preparation_data("geldp-workers").get("init_main_from_path")
    os.environ[_forkserver_main.ENV] = main_path or ""  # also tells the module it is in the forkserver
    try:
        forkserver.ensure_running()
    finally:
        os.environ.pop(_forkserver_main.ENV, None)


def _discard(pool: Pool, executor: ProcessPoolExecutor | None = None) -> None:
    """Stop ``pool``'s executor (``executor``: only if it is still that one)."""
    with _LOCK:
        executor = executor or pool.executor
        if pool.executor is executor:
            pool.executor = pool.stop = None
    if executor is not None:
        executor.shutdown(wait=False, cancel_futures=True)


def discard_all() -> None:
    """Stop every pool's workers (tests)."""
    for pool in POOLS.values():
        _discard(pool)


def _nothing() -> None:
    return None


def prestart(name: str = "figures") -> None:
    """Start pool ``name`` now, in the background: its imports (about 1.4 s here for the
    figures) then overlap the simulations instead of delaying the first job (the
    Snakefile's onstart, when the run has such jobs)."""
    pool = _pool(name)
    if pool is not None:
        threading.Thread(target=pool.executor.submit, args=(_nothing,), name=f"{name}-pool-start", daemon=True).start()


def call(name: str, func, /, **kwargs):
    """``func(**kwargs)`` in a worker process of pool ``name`` where it is configured, else here.

    A stop request (Ctrl-C, SIGTERM: the workflow's onstart handler) drops the calls not yet
    begun, in this process and in the workers' queue (:class:`RunInterrupted`); a call in
    progress sees the request too (a study run stops, a figure is finished)."""
    pool = _pool(name)
    if pool is None:
        return func(**kwargs)
    executor, stop = pool.executor, pool.stop
    future = executor.submit(_run, func, kwargs)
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
        _discard(pool, executor)
        raise RuntimeError(f"the {pool.what} worker process died ({err}); run the workflow again to re-make "
                           "this job's outputs") from None
    if isinstance(out, str) and out == _DROPPED:
        raise control.RunInterrupted(control.stop_reason())
    return out
