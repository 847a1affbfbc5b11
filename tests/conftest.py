"""The pipeline runs several test modules share, and how the suite runs in parallel.

`python -m pytest` runs with pytest-xdist (pyproject.toml: ``-n auto --dist loadgroup``):
one worker process per usable core (at most MAX_WORKERS). A shared run is made once per worker, in place, and some
tests modify it in place and restore it (a copy elsewhere would change the absolute paths
of its library inputs and re-run everything). So every test that uses a shared run goes
to the same worker (its xdist group): the run is made once, and no test reads it while
another one modifies it. ``SHARED_RUNS`` is the one list of them; a new shared run
fixture only needs an entry here.
"""

from __future__ import annotations

import gc
import os
from pathlib import Path

import pytest
import wfutil

MAX_WORKERS = 4  # three big groups and many small tests: more workers add memory, not speed

# fixture -> the group of every test that uses it (directly or through another fixture)
SHARED_RUNS = {
    "clean_run": "clean-run",        # the small configuration from scratch (wfutil.clean_run)
    "resumed_run": "resumed-run",    # the same, interrupted twice and resumed (wfutil.resumed_run)
    "faults_run": "faults-run",      # four injected faults, then the report (wfutil.faults_run)
    "slurm_cluster": "clean-run",    # tests/test_slurm.py: one local cluster, compared with the clean run
}


@pytest.fixture(scope="session")
def clean_run(tmp_path_factory):
    return wfutil.clean_run(tmp_path_factory)


@pytest.fixture(scope="session")
def resumed_run(tmp_path_factory):
    """wfutil.Resumed: what the interrupted and resumed run did."""
    return wfutil.resumed_run(tmp_path_factory)


@pytest.fixture(scope="session")
def faults_run(tmp_path_factory):
    """(dir, the run's CompletedProcess)."""
    return wfutil.faults_run(tmp_path_factory)


def pytest_configure(config):
    """A test process holds Snakemake, the engine and matplotlib, and every full collection of
    Python's cyclic collector walks them: its young objects are collected every 10 000
    allocations instead of 700 (as in the pool's workers: geldp.pipeline.pool.WORKER_GC_THRESHOLD),
    so full collections are rare (collector time per xdist worker over the suite 4.3 -> 1.2 s)."""
    from geldp.pipeline.pool import WORKER_GC_THRESHOLD

    gc.set_threshold(WORKER_GC_THRESHOLD, *gc.get_threshold()[1:])


def usable_cores(cgroup: Path = Path("/sys/fs/cgroup")) -> int:
    """The cores this process may run on: its CPU affinity, lowered by a cgroup CPU quota
    (containers often see every core of the host but may use only a few)."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    try:  # cgroup v2: "quota period", quota "max" when there is none
        quota, period = (cgroup / "cpu.max").read_text().split()
    except (OSError, ValueError):
        try:  # cgroup v1: quota -1 when there is none
            quota = (cgroup / "cpu" / "cpu.cfs_quota_us").read_text().strip()
            period = (cgroup / "cpu" / "cpu.cfs_period_us").read_text().strip()
        except OSError:
            return cores
    if quota.lstrip("-").isdigit() and int(quota) > 0 and period.isdigit() and int(period) > 0:
        cores = min(cores, max(1, int(quota) // int(period)))
    return cores


def pytest_xdist_auto_num_workers(config):
    """``-n auto``: one worker per usable core, at most MAX_WORKERS
    (PYTEST_XDIST_AUTO_NUM_WORKERS still decides when set)."""
    env = os.environ.get("PYTEST_XDIST_AUTO_NUM_WORKERS")
    if env:
        return int(env)
    return min(MAX_WORKERS, usable_cores())


def shared_run_groups(items) -> dict[str, str]:
    """Each shared run's xdist group: the runs one test uses together share one group (and so
    one worker), and so do the runs linked through such tests (a test that uses clean_run and
    resumed_run puts every test of either on one worker: each run is made once)."""
    parent = {group: group for group in SHARED_RUNS.values()}

    def root(group):
        while parent[group] != group:
            group = parent[group]
        return group

    for item in items:
        used = sorted({root(SHARED_RUNS[name]) for name in item.fixturenames if name in SHARED_RUNS})
        for other in used[1:]:
            parent[other] = used[0]
    members: dict[str, list[str]] = {}
    for group in parent:
        members.setdefault(root(group), []).append(group)
    return {group: "+".join(sorted(members[root(group)])) for group in parent}


def pytest_collection_modifyitems(config, items):
    groups = shared_run_groups(items)
    for item in items:
        used = {groups[SHARED_RUNS[name]] for name in item.fixturenames if name in SHARED_RUNS}
        if used:
            (group,) = used
            item.add_marker(pytest.mark.xdist_group(group))
