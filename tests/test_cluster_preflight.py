"""The cluster pre-flight (geldp.pipeline.cluster) against a scripted cluster: it refuses every
status query that would make the SLURM plugin lose its jobs, in one line. No cluster needed
(tests/test_slurm.py runs the real one)."""

from __future__ import annotations

import subprocess

import pytest

from geldp.pipeline import cluster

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


def test_the_command_is_one_line_and_an_exit_status(monkeypatch, capsys):
    monkeypatch.setattr(cluster, "_run", fake(HEALTHY))
    monkeypatch.setattr(cluster, "min_job_age", lambda: 3600)
    assert cluster.main(["--status-command", "squeue"]) == 0
    assert capsys.readouterr().out.startswith("cluster pre-flight ok: status via squeue")
    monkeypatch.setattr(cluster, "min_job_age", lambda: 100)
    assert cluster.main([]) == 2
    err = capsys.readouterr().err
    assert err.startswith("geldp: ERROR: MinJobAge=100 s") and err.count("\n") == 1
