"""The SLURM run guard (geldp.pipeline.cluster) against a scripted cluster: the pre-flight
refuses every status query that would make the plugin lose its jobs, and the watchdog
stops a run that can no longer finish. No cluster needed (tests/test_slurm.py runs the
real one); the families of cases that cluster jobs simulate together."""

from __future__ import annotations

import subprocess

import pytest

from geldp.pipeline import cluster
from geldp.pipeline.runner import simulation_families, simulation_priorities

QUERIES = {"sacct": "sacct -X --name geldp-preflight", "squeue": "squeue --name geldp-preflight"}


def fake(answers):
    """A `run` that answers by the command's first word: (returncode, stdout, stderr)."""
    calls = []

    def run(command, timeout=30.0):
        args = command.split() if isinstance(command, str) else list(command)
        calls.append(args)
        code, out, err = answers.get(args[0], (0, "", ""))
        if callable(code):
            code, out, err = code(args)
        return subprocess.CompletedProcess(args, code, out, err)

    run.calls = calls
    return run


HEALTHY = {"scontrol": (0, "Slurmctld(primary) at vm is UP\n", ""), "sinfo": (0, "idle\n", ""),
           "squeue": (0, "", ""), "sacct": (1, "", "Slurm accounting storage is disabled\n")}


def test_preflight_accepts_squeue_with_long_min_job_age():
    line = cluster.preflight("squeue", 2, QUERIES, 3600, True, run=fake(HEALTHY))
    assert "status via squeue" in line


@pytest.mark.parametrize("requested, age, init, message", [
    ("sacct", 3600, 2, "status query 'sacct' fails here (Slurm accounting storage is disabled)"),
    # squeue asked for, but MinJobAge < 3 x init: the plugin switches to sacct by itself
    ("squeue", 3600, 2000, "asked for 'squeue', but MinJobAge=3600 s < 3 x"),
    ("squeue", None, 2, "status query 'sacct'"),  # slurmctld gives no MinJobAge: sacct again
    # squeue works, but a finished job leaves it before the plugin's next look (180 s)
    ("squeue", 100, 2, "MinJobAge=100 s: a finished job leaves squeue"),
])
def test_preflight_refuses_a_status_query_that_loses_jobs(requested, age, init, message):
    with pytest.raises(cluster.ClusterError, match=None) as err:
        cluster.preflight(requested, init, QUERIES, age, True, run=fake(HEALTHY))
    assert message in str(err.value) and "\n" not in str(err.value)


def test_preflight_names_a_dead_controller_and_no_usable_node():
    down = dict(HEALTHY, scontrol=(1, "", "slurm_load_ctl_conf error: Unable to contact slurm controller"))
    with pytest.raises(cluster.ClusterError, match="slurmctld does not answer"):
        cluster.preflight("squeue", 2, QUERIES, 3600, True, run=fake(down))
    drained = dict(HEALTHY, sinfo=(0, "drained\ndown*\n", ""))
    with pytest.raises(cluster.ClusterError, match="no SLURM node can run a job .*drained, down"):
        cluster.preflight("squeue", 2, QUERIES, 3600, True, run=fake(drained))


def test_min_job_age_units():
    for text, seconds in [("MinJobAge = 300 sec", 300), ("MinJobAge               = 3600", 3600),
                          ("MinJobAge = 5 min", 300)]:
        assert cluster.min_job_age(run=fake({"scontrol": (0, f"Foo = 1\n{text}\n", "")})) == seconds
    assert cluster.min_job_age(run=fake({"scontrol": (1, "", "down")})) is None


def _watch(squeue, waiting=1, **settings):
    stops = []
    dog = cluster.Watchdog("run-1", lambda: waiting, cluster.GuardSettings(poll_s=5, **settings),
                           run=fake({"squeue": squeue}), stop=stops.append, say=lambda msg: None)
    return dog, stops


def _polls(dog, n):
    clock = dog.__dict__.setdefault("test_clock", {"down": 0.0, "idle": 0.0})  # kept between calls
    for _ in range(n):
        reason = dog.check(clock)
        if reason:
            return reason
    return None


def test_watchdog_quiet_while_jobs_run():
    dog, _ = _watch((0, "17|RUNNING|None\n18|PENDING|Resources\n", ""))
    assert _polls(dog, 200) is None
    assert dog._run.calls[0][:3] == ["squeue", "-h", "--name"] and "run-1" in dog._run.calls[0]


def test_watchdog_stops_when_squeue_keeps_failing():
    dog, _ = _watch((1, "", "slurm_load_jobs error: Unable to contact slurm controller"), down_s=60)
    assert _polls(dog, 11) is None
    assert "squeue has failed for 60 s" in _polls(dog, 1)


def test_watchdog_stops_when_snakemake_waits_for_a_job_slurm_lost():
    dog, _ = _watch((0, "", ""), waiting=2, stall_s=300)
    assert _polls(dog, 59) is None
    assert "held no job of this run for 300 s while Snakemake still waits for 2" in _polls(dog, 1)
    idle, _ = _watch((0, "", ""), waiting=0, stall_s=300)  # nothing to wait for: no stall
    assert _polls(idle, 100) is None


def test_watchdog_stops_a_job_that_can_never_start():
    dog, _ = _watch((0, "21|PENDING|PartitionConfig\n", ""), pending_s=60)
    assert "job 21 has pended 60 s with Reason=PartitionConfig" in _polls(dog, 12)
    waiting, _ = _watch((0, "21|PENDING|Resources\n", ""), pending_s=60)  # clears by itself
    assert _polls(waiting, 100) is None


def test_watchdog_thread_stops_the_run_once():
    dog, stops = _watch((0, "", ""), waiting=1, stall_s=0.05)
    dog.settings = cluster.GuardSettings(poll_s=0.01, stall_s=0.05)
    dog.start()
    dog.join(5)
    assert not dog.is_alive() and len(stops) == 1 and "lost track of a job" in stops[0]


def test_families_are_the_cases_figures_show_together():
    figures = {"a": ["x_1", "x_2"], "b": ["x_2", "x_3"], "c": ["y_1"], "d": ["z_1", "z_2"]}
    families = simulation_families(figures, ["x_1", "x_2", "x_3", "y_1", "z_1", "z_2", "w_1"])
    assert families == {"x": ["x_1", "x_2", "x_3"], "y": ["y_1"], "z": ["z_1", "z_2"], "w": ["w_1"]}


def test_simulations_start_family_by_family_the_smallest_first():
    families = {"x": ["x_1", "x_2", "x_3"], "y": ["y_1"], "z": ["z_1", "z_2"]}
    priority = simulation_priorities(families)
    started = sorted(priority, key=priority.get, reverse=True)
    assert started == ["y_1", "z_1", "z_2", "x_1", "x_2", "x_3"]
    assert len(set(priority.values())) == len(priority)  # one order, no ties
