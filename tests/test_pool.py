"""The worker pool of the figure and timed study jobs (geldp.pipeline.pool): work runs in another
process in the caller's working directory; a stop request drops the calls not yet begun and
stops a running engine run inside its time step; a worker that dies fails its call in one line
and the next call gets a new pool."""

import functools
import os
import threading
import time

import pytest
import wfutil

from geldp.engine import control
from geldp.pipeline import pool
from geldp.study.runs import run

# an engine run that would take hours (explicit steps of 1e-8), each of its steps short
LONG_RUN = functools.partial(run, "s1_1M", {"n_gel": 16, "solver": "explicit", "explicit_dt": 1e-8})


@pytest.fixture
def workers():
    if "forkserver" not in __import__("multiprocessing").get_all_start_methods():
        pytest.skip("no forkserver here")
    control.clear_stop()
    pool.configure(2)
    yield
    pool.configure(0)
    pool.shutdown()
    control.clear_stop()


def test_work_runs_in_a_worker_in_the_callers_directory(workers, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert pool.call(os.getpid) != os.getpid()
    assert pool.call(os.getcwd) == str(tmp_path)


def test_a_stop_drops_queued_calls_and_stops_running_runs(workers):
    # both workers up, with the engine imported and its kernels loaded
    warm = [threading.Thread(target=pool.call, args=(functools.partial(run, "s1_1M", {"n_gel": 16}),))
            for _ in range(2)]
    for t in warm:
        t.start()
    for t in warm:
        t.join(60)
    outcomes, threads = {}, []

    def one(i):
        t0 = time.perf_counter()
        try:
            pool.call(LONG_RUN)
            outcomes[i] = ("finished", time.perf_counter() - t0)
        except control.RunInterrupted:
            outcomes[i] = ("interrupted", time.perf_counter() - t0)

    for i in range(4):  # two run, two wait for a worker
        threads.append(threading.Thread(target=one, args=(i,)))
        threads[-1].start()
    time.sleep(1.0)
    t_stop = time.perf_counter()
    control.request_stop("test")
    for t in threads:
        t.join(60)
    after = time.perf_counter() - t_stop
    assert sorted(kind for kind, _ in outcomes.values()) == ["interrupted"] * 4, outcomes
    # the running runs stop at their next step once the worker's stop watcher gets the
    # interpreter lock: well under a second on a quiet machine, seconds under load
    assert after < 15.0, f"the calls took {after:.1f} s to stop: {outcomes}"
    # after the stop is cleared, the next call runs on a fresh pool
    control.clear_stop()
    assert pool.call(os.getpid) != os.getpid()


def test_a_worker_that_dies_fails_its_call_in_one_line(workers):
    with pytest.raises(RuntimeError) as err:
        pool.call(os.abort)
    assert "a worker process died" in str(err.value) and "\n" not in str(err.value)
    assert pool.call(os.getpid) != os.getpid()


def test_the_workers_ignore_signals_the_workflow_handles(workers):
    """A signal to the whole process group (``timeout``, a closed terminal) reaches the workers too:
    they ignore it, and the run stops through the pool's flag when the workflow asks."""
    import signal

    pids = {pool.call(os.getpid) for _ in range(4)}
    for pid in pids:
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            os.kill(pid, sig)
    time.sleep(0.3)
    assert pool.call(os.getpid) in pids  # every worker still there


def test_a_worker_killed_under_a_waiting_caller_never_leaves_it_waiting(workers):
    """The workers die (SIGKILL, as an out-of-memory kill) while calls wait on them and a stop is
    requested: every caller returns within seconds, interrupted (the stop flag never blocks)."""
    import signal

    outcomes, threads = {}, []

    def one(i):
        try:
            pool.call(LONG_RUN)
            outcomes[i] = "finished"
        except control.RunInterrupted:
            outcomes[i] = "interrupted"
        except RuntimeError as err:
            outcomes[i] = f"failed: {err}"

    pids = {pool.call(os.getpid) for _ in range(4)}
    for i in range(3):
        threads.append(threading.Thread(target=one, args=(i,)))
        threads[-1].start()
    time.sleep(1.0)
    for pid in pids:
        os.kill(pid, signal.SIGKILL)
    control.request_stop("test")
    t0 = time.perf_counter()
    for t in threads:
        t.join(30)
    assert not any(t.is_alive() for t in threads) and time.perf_counter() - t0 < 10, outcomes
    assert set(outcomes.values()) <= {"interrupted"}, outcomes
    with pytest.raises(control.RunInterrupted):  # after the stop nothing new starts
        pool.call(os.getpid)


def test_pending_timers_are_cancelled():
    fired = threading.Event()
    timer = threading.Timer(60.0, fired.set)
    timer.start()
    pool.cancel_pending_timers()
    timer.join(5.0)
    assert not timer.is_alive() and not fired.is_set()


def test_a_run_leaves_no_timer_for_the_process_to_wait_for(tmp_path):
    """The workflow's onsuccess cancels the re-evaluation timers Snakemake's job-rate limiter
    leaves behind (each would hold the process's exit for up to a second after the work). The
    target ends with a job shorter than a second (a read-back check after its simulation), so
    without the hook the timer of the round that started it is still waiting."""
    if not wfutil.HAVE_GELDP:
        pytest.skip("geldp CLI not installed")
    d = wfutil.copy_workflow(tmp_path / "wf", wfutil.small_config())
    wfutil.smk(d, "--cores", "1", f"{wfutil.RESULTS}/checks/s3_5M.json")
    waiting = [t for t in threading.enumerate() if isinstance(t, threading.Timer)]
    for t in waiting:
        t.join(0.5)  # a cancelled timer's thread ends at once
    assert not [t for t in waiting if t.is_alive()], waiting
