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
    workers.configure(figures=2, engine=2)
    yield
    workers.configure(figures=0, engine=0)
    workers.discard_all()
    control.clear_stop()


def in_worker() -> bool:
    return workers.in_worker()


def blas_threads() -> dict[str, int]:
    """Thread count of every linear-algebra and OpenMP library this process has loaded (numpy's and scipy's)."""
    import scipy.linalg  # noqa: F401  (scipy's own OpenBLAS)
    from threadpoolctl import threadpool_info

    return {f"{i['internal_api']} {i['filepath']}": i["num_threads"] for i in threadpool_info()}


def test_a_worker_has_one_thread_in_its_linear_algebra(pool_of_two):
    """A worker runs one job at a time, one worker per core: its BLAS libraries get one thread, as
    Snakemake gives a job of ``threads: 1`` (without it, OpenBLAS's second thread in each worker
    competed with the other worker for the cores). This process keeps its own settings."""
    from conftest import usable_cores

    from geldp.pipeline._forkserver_main import THREAD_VARIABLES

    before = {k: os.environ.get(k) for k in THREAD_VARIABLES}
    here = blas_threads()
    if not here:
        pytest.skip("threadpoolctl finds no BLAS or OpenMP library here (a platform it does not know)")
    there = workers.call("engine", blas_threads)
    assert workers.call("engine", in_worker)
    assert there and set(there.values()) == {1}, there
    assert {k: os.environ.get(k) for k in THREAD_VARIABLES} == before
    if usable_cores() > 1 and not any(before.values()):
        assert max(here.values()) > 1, here  # the libraries would use more than one thread otherwise


def test_without_a_pool_the_call_runs_here():
    workers.configure(figures=1)  # --cores 1, a cluster job, a dry run
    assert not workers.configured()
    assert workers.call("figures", pid) == os.getpid()
    assert not workers.call("figures", in_worker)


def test_with_a_pool_the_call_runs_in_a_worker_that_ignores_sigint(pool_of_two):
    assert workers.configured()
    child = workers.call("figures", pid)
    assert child != os.getpid() and workers.call("figures", in_worker)
    os.kill(child, signal.SIGINT)  # Ctrl-C reaches the whole process group
    assert workers.call("figures", pid) == child  # the worker is still there, and is reused


def test_prestart_starts_the_pool_in_the_background(pool_of_two):
    t0 = time.monotonic()
    workers.prestart()
    assert time.monotonic() - t0 < 0.5  # the forkserver's imports do not hold up the caller
    assert workers.POOLS["figures"].executor is not None
    assert workers.call("figures", pid) != os.getpid()


def test_a_dead_worker_fails_its_job_with_the_reason_and_the_next_job_gets_a_new_pool(pool_of_two):
    with pytest.raises(RuntimeError, match="figure worker process died"):
        workers.call("figures", die)
    assert workers.call("figures", pid) != os.getpid()


def test_a_stop_request_drops_the_figures_not_yet_begun(pool_of_two):
    """Both workers drawing, four figures waiting: a stop request drops every waiting one,
    none is drawn. The one the pool's queue has already handed on (concurrent.futures queues
    one more call than it has workers) is dropped by the worker that takes it, once the
    figure being drawn is finished: the stop waits for that figure, as with threads."""
    workers.call("figures", pid)  # the pool is up
    finished = []

    def draw():  # a call that was drawing when the stop came is finished, then reports the stop
        try:
            workers.call("figures", slow_pid, seconds=3.0)
        except control.RunInterrupted:
            pass
        finished.append(time.monotonic())

    busy = [threading.Thread(target=draw) for _ in range(2)]
    for b in busy:
        b.start()
    time.sleep(0.5)  # both workers are drawing
    outcome = {}

    def wait(i):
        try:
            workers.call("figures", pid)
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
    assert len(finished) == 2


def until_stopped(limit: float) -> None:
    """A study run's view of a stop request: the engine checks it at every right-hand side."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit:
        if control.stop_requested():
            raise control.RunInterrupted(control.stop_reason())
        time.sleep(0.02)
    raise AssertionError("no stop request reached the worker")


def test_a_stop_request_reaches_a_study_run_in_progress(pool_of_two):
    """A benchmark job can run for many seconds: on Ctrl-C it stops inside its current run
    (RunInterrupted, so Snakemake removes its outputs), it is not waited for."""
    workers.call("engine", pid)  # the pool is up
    outcome = {}

    def job():
        t0 = time.monotonic()
        try:
            workers.call("engine", until_stopped, limit=20.0)
            outcome["job"] = "finished"
        except control.RunInterrupted as err:
            outcome["job"] = time.monotonic() - t0
            outcome["message"] = str(err)

    thread = threading.Thread(target=job)
    thread.start()
    time.sleep(0.5)
    control.request_stop("test")
    thread.join(10)
    assert isinstance(outcome.get("job"), float) and outcome["job"] < 3.0, outcome
    assert outcome["message"] == "interrupted (the workflow was interrupted)"  # as raised in the worker


@pytest.mark.parametrize("where", ["worker", "thread"])
def test_a_benchmark_job_runs_in_an_engine_worker(pool_of_two, tmp_path, where):
    """The job gets what a script job would have read of ``snakemake`` (Snakemake's own named
    lists, made picklable), runs in a worker of the engine pool and writes its output; without
    the pool (a cluster job, --cores 1) the same in the job's thread."""
    if where == "thread":
        workers.configure(engine=0)
    import json

    from snakemake.iocontainers import InputFiles, Log, OutputFiles, Params, Wildcards

    from geldp.pipeline import jobs

    def named(cls, items, **names):
        nl = cls(list(items) + list(names.values()))
        for i, name in enumerate(names, start=len(items)):
            nl._set_name(name, i)
        return nl

    out, log = tmp_path / "reference.json", tmp_path / "reference.log"
    cfg = {"reference": {"n_gel": 16, "rtol": 1e-6}, "atol_ratio": 1e-4, "max_wall_time": 30}
    jobs.study_job("benchmark_case", named(InputFiles, ["engine.py"]), named(OutputFiles, [str(out)]),
                   named(Params, [], cfg=cfg, mode="reference"), named(Log, [str(log)]),
                   named(Wildcards, [], bcase="model1_alpha20"))
    ref = json.loads(out.read_text())
    assert ref["case"] == "model1_alpha20" and ref["runs"][0]["n_gel"] == 16 and len(ref["runs"][0]["h"]) > 2
    text = log.read_text()
    assert "reference n_gel=16" in text
    last = text.strip().splitlines()[-1]
    if where == "thread":
        assert last == "benchmark_case: ran in the job's thread", last
        return
    assert last.startswith("benchmark_case: ran in a worker process (pid "), last
    assert f"(pid {os.getpid()})" not in last


MAIN_SCRIPT = '''
import os, sys, threading, time
print("main script ran:", os.getpid(), __name__, flush=True)


def slow_pid():
    time.sleep(1.0)
    return os.getpid()


if __name__ == "__main__":
    from geldp.pipeline import workers

    workers.configure(figures=2)
    pids = []
    calls = [threading.Thread(target=lambda: pids.append(workers.call("figures", slow_pid))) for _ in range(2)]
    for c in calls:
        c.start()
    for c in calls:
        c.join()
    print("workers:", sorted(set(pids)), flush=True)
'''


def test_the_main_script_runs_once_for_all_workers(tmp_path):
    """multiprocessing re-runs the parent's main script in each worker (the ``snakemake``
    console script: 0.7 s of imports each); the forkserver runs it once, and the workers
    forked from it skip it."""
    import subprocess
    import sys

    script = tmp_path / "main_script.py"
    script.write_text(MAIN_SCRIPT)
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120, check=True).stdout
    ran = [line.split()[3:] for line in out.splitlines() if line.startswith("main script ran:")]
    pids = out.split("workers:")[1].strip()
    assert len(eval(pids)) == 2, out  # two workers drew at once
    assert [name for _, name in ran] == ["__main__", "__mp_main__"], out  # here, and once in the forkserver
    assert all(pid not in pids for pid, _ in ran[1:]), out


def c_level_job(log_path: str, text: str) -> int:
    """A job that logs from C (file descriptors 1 and 2, as SUNDIALS does), then writes on."""
    from types import SimpleNamespace

    from geldp.pipeline.jobs import job_log

    with job_log(SimpleNamespace(log=[log_path]), c_level=True):
        os.write(1, text.encode())
        os.write(2, text.encode())
    os.write(1, b"after the job\n")  # where the worker wrote before the job
    return os.getpid()


def test_a_worker_gives_back_its_streams_after_each_job(pool_of_two, tmp_path):
    """A worker serves many jobs: a job's log takes over its file descriptors 1 and 2 only
    until the job ends, so nothing of the next job, or after it, lands in that log."""
    logs = [tmp_path / f"job{i}.log" for i in range(3)]
    pids = [workers.call("engine", c_level_job, log_path=str(log), text=f"job {i}\n") for i, log in enumerate(logs)]
    assert all(p != os.getpid() for p in pids)
    for i, log in enumerate(logs):
        assert log.read_text() == f"job {i}\n" * 2, log.read_text()
