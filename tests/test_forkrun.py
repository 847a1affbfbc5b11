"""The tests' forked runs (tests/forkrun.py) behave as ``python -m snakemake`` and
``python -m geldp.cli`` do: the same plan, the same exit status and message for a bad option, a timeout that
stops the run and everything it started, and the run's own environment; a run started and signalled
while it goes on behaves as a ``subprocess.Popen``."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import forkrun
import pytest
import wfutil

pytestmark = pytest.mark.skipif(not forkrun.ENABLED, reason="GELDP_TESTS_FORK=0")

# shell jobs: without this workflow's profile (force-use-threads), a run: job would be a
# fresh Snakemake process of its own (2 s here); onsuccess as the workflow's: without it,
# Snakemake's last scheduler timer holds the exit for 1 s (geldp.pipeline.shutdown)
SNAKEFILE = """
from geldp.pipeline.shutdown import release_scheduler_timers

rule all:
    input: "env.txt"

rule env:
    output: "env.txt"
    shell: "printf '%s\\\\n%s\\\\n' \\"${{PYTEST_CURRENT_TEST:-}}\\" \\"$(pwd)\\" > {output}"

onsuccess:
    release_scheduler_timers()

rule slow:
    output: "slow.txt"
    shell: "echo $$ > slow.pid; sleep 60; touch {output}"
"""


def _both(argv, **kw):
    plain = subprocess.run([*wfutil.SNAKEMAKE, *argv], capture_output=True, text=True, env=wfutil.env(), **kw)
    forked = forkrun.run("snakemake", argv, wfutil.env(), **kw)
    return plain, forked


def test_a_forked_dry_run_plans_what_the_command_line_plans(tmp_path):
    wfutil.copy_workflow(tmp_path, wfutil.small_config())
    argv = wfutil.smk_args(tmp_path, "-n")
    plain, forked = _both(argv)
    assert plain.returncode == forked.returncode == 0, forked.stderr
    assert wfutil.dry_run_jobs(forked.stdout) == wfutil.dry_run_jobs(plain.stdout) != {}
    plain, forked = _both([*argv, "--no-such-option"])
    assert plain.returncode == forked.returncode == 2
    assert plain.stderr.splitlines()[-1] == forked.stderr.splitlines()[-1]


def _running(pid: int) -> bool:
    """Whether ``pid`` runs: a zombie does not (once its parent is killed, this machine's
    init reaps it up to a second later)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:  # it ended just now, or there is no /proc (then signal 0 has said it exists)
        return not Path("/proc/self").exists()


def test_a_forked_run_has_its_environment_and_a_timeout_stops_all_of_it(tmp_path, monkeypatch):
    (tmp_path / "Snakefile").write_text(SNAKEFILE)
    monkeypatch.chdir(tmp_path)
    argv = ["--cores", "1", "-s", str(tmp_path / "Snakefile"), "--directory", str(tmp_path)]
    proc = forkrun.run("snakemake", argv, wfutil.env())
    assert proc.returncode == 0, proc.stderr
    test_name, cwd = (tmp_path / "env.txt").read_text().splitlines()
    assert test_name == os.environ["PYTEST_CURRENT_TEST"] and cwd == str(tmp_path)
    with pytest.raises(subprocess.TimeoutExpired):
        forkrun.run("snakemake", [*argv, "slow"], wfutil.env(), timeout=2.5)
    pid = int((tmp_path / "slow.pid").read_text())
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and _running(pid):
        time.sleep(0.1)
    if _running(pid):
        pytest.fail("the shell job of a run that timed out is still running")
    assert not (tmp_path / "slow.txt").exists()


def test_a_forked_geldp_command_exits_as_the_command_line_does(tmp_path):
    argv = ["simulate", "s1_1M", "--set", "n_gel=2", "--out", str(tmp_path / "x.h5")]
    plain = subprocess.run([sys.executable, "-m", "geldp.cli", *argv], capture_output=True, text=True,
                           env=wfutil.env())
    forked = forkrun.run("geldp.cli", argv, wfutil.env())
    assert plain.returncode == forked.returncode == 2
    assert plain.stderr == forked.stderr and "n_gel=2" in forked.stderr
    assert not list(tmp_path.iterdir())


SLEEPER = """
import os, sys, time
print("up", os.getppid(), flush=True)
print("to stderr", file=sys.stderr, flush=True)
time.sleep(0 if "quick" in sys.argv else 60)
"""


def test_a_started_run_is_signalled_as_a_popen_is_and_its_streams_go_to_files(tmp_path, monkeypatch):
    """forkrun.start: returns while the run goes on, the run leads a process group of its own
    (start_new_session=True), a signal ends it with Popen's return code (-N), stderr=None
    writes both streams into the one file; the runs of the resume and signal tests use it."""
    (tmp_path / "sleeper.py").write_text(SLEEPER)
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out.txt"
    proc = forkrun.start("sleeper", [], wfutil.env(), out)
    try:
        deadline = time.monotonic() + 30
        while "up" not in (out.read_text() if out.exists() else ""):
            assert proc.poll() is None and time.monotonic() < deadline
            time.sleep(0.05)
        assert proc.poll() is None and os.getpgid(proc.pid) == proc.pid
        with pytest.raises(subprocess.TimeoutExpired):
            proc.wait(timeout=0.2)
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=30) == -signal.SIGTERM == proc.returncode
    finally:
        proc.kill()
    up, err = out.read_text().splitlines()
    assert up.startswith("up ") and err == "to stderr"
    # the server is free again: the next run is forked from it (the same parent)
    quick = forkrun.start("sleeper", ["quick"], wfutil.env(), tmp_path / "o2.txt", tmp_path / "e2.txt")
    assert quick.wait(timeout=30) == 0
    assert (tmp_path / "o2.txt").read_text() == up + "\n" and (tmp_path / "e2.txt").read_text() == "to stderr\n"
