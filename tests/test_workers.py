"""The figure worker pool (geldp.pipeline.workers): where a call runs, and what a dead worker
or a stop request does to the figure jobs waiting on it."""

import os
import signal
import threading
import time

import pytest

from geldp.engine import control
from geldp.pipeline import workers


def pid() -> int:
    return os.getpid()


def slow_pid(seconds: float) -> int:
    time.sleep(seconds)
    return os.getpid()


def die() -> None:
    os.kill(os.getpid(), signal.SIGKILL)


@pytest.fixture
def pool_of_two():
    workers.configure(2)
    yield
    pool = workers._STATE["pool"]
    workers.configure(0)
    if pool is not None:
        workers._discard(pool)
    control.clear_stop()


def in_worker() -> bool:
    return workers.in_worker()


def test_without_a_pool_the_call_runs_here():
    workers.configure(1)  # --cores 1, a cluster job, a dry run
    assert not workers.configured()
    assert workers.call(pid) == os.getpid()
    assert not workers.call(in_worker)


def test_with_a_pool_the_call_runs_in_a_worker_that_ignores_sigint(pool_of_two):
    assert workers.configured()
    child = workers.call(pid)
    assert child != os.getpid() and workers.call(in_worker)
    os.kill(child, signal.SIGINT)  # Ctrl-C reaches the whole process group
    assert workers.call(pid) == child  # the worker is still there, and is reused


def test_prestart_starts_the_pool_in_the_background(pool_of_two):
    t0 = time.monotonic()
    workers.prestart()
    assert time.monotonic() - t0 < 0.5  # the forkserver's imports do not hold up the caller
    assert workers._STATE["pool"] is not None
    assert workers.call(pid) != os.getpid()


def test_a_dead_worker_fails_its_job_with_the_reason_and_the_next_job_gets_a_new_pool(pool_of_two):
    with pytest.raises(RuntimeError, match="figure worker process died"):
        workers.call(die)
    assert workers.call(pid) != os.getpid()


def test_a_stop_request_drops_the_figures_not_yet_begun(pool_of_two):
    """Both workers drawing, four figures waiting: a stop request drops every waiting one,
    none is drawn. The one the pool's queue has already handed on (concurrent.futures queues
    one more call than it has workers) is dropped by the worker that takes it, once the
    figure being drawn is finished: the stop waits for that figure, as with threads."""
    workers.call(pid)  # the pool is up
    busy = [threading.Thread(target=workers.call, args=(slow_pid,), kwargs={"seconds": 3.0}) for _ in range(2)]
    for b in busy:
        b.start()
    time.sleep(0.5)  # both workers are drawing
    outcome = {}

    def wait(i):
        try:
            workers.call(pid)
            outcome[i] = ("ran", time.monotonic())
        except control.RunInterrupted:
            outcome[i] = ("dropped", time.monotonic())

    waiting = [threading.Thread(target=wait, args=(i,)) for i in range(4)]
    for w in waiting:
        w.start()
    time.sleep(0.3)
    t0 = time.monotonic()
    control.request_stop("test")
    for t in waiting + busy:
        t.join()
    dropped = [t - t0 for kind, t in outcome.values() if kind == "dropped"]
    assert len(dropped) == 4, outcome
    assert max(dropped) < 2.7, dropped  # the busy calls had 2.2 s left
