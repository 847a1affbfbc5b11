"""The command line and the pipeline stop cleanly at odd moments: a signal while the engine is
still being imported, a stop request after the solve, closed or full standard streams, a name
too long for the file system, an unreadable configuration file, a results folder that cannot
be written. Each ends in one line and the documented exit status, never a traceback, and a
failed command leaves no file."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
import wfutil

from geldp import cli
from geldp.engine import control

GELDP = [sys.executable, "-m", "geldp"]  # the `geldp` command (geldp/__main__.py)
QUICK = ["--set", "t_end=0.2", "--set", "n_gel=16", "--set", "n_supernatant=32"]


def _lines(proc) -> list[str]:
    return [line for line in (proc.stdout + proc.stderr).splitlines() if line.strip()]


def _handles_sigterm(pid: int, timeout: float = 30.0) -> None:
    """Wait until process ``pid`` has a SIGTERM handler (geldp/__main__.py's first lines: before
    them the interpreter is still starting, ~25 ms quiet and far more on a loaded machine, and a
    signal takes its default action, which no program can turn into a line). Linux only."""
    status = f"/proc/{pid}/status"
    if not os.path.exists(status):
        return
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        with open(status) as f:
            caught = next((line.split()[1] for line in f if line.startswith("SigCgt:")), "0")
        if int(caught, 16) >> (signal.SIGTERM - 1) & 1:
            return
        time.sleep(0.002)
    raise AssertionError(f"process {pid} installed no SIGTERM handler in {timeout:g} s")


# 50 ms and 300 ms after geldp took the signals in hand: the engine is still being imported
@pytest.mark.parametrize("delay", [0.05, 0.3])
@pytest.mark.parametrize("sig,status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_while_the_engine_loads_is_one_line(tmp_path, delay, sig, status):
    out = tmp_path / "r.h5"
    proc = subprocess.Popen([*GELDP, "simulate", "s3_5M", "--out", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=wfutil.env())
    _handles_sigterm(proc.pid)
    time.sleep(delay)
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=60)
    lines = [x for x in (stdout + stderr).splitlines() if x.strip()]
    assert proc.returncode == status and len(lines) == 1 and "interrupted" in lines[0], (stdout, stderr)
    assert not out.exists() and not list(tmp_path.glob(".*.part"))


def test_a_signal_before_main_is_a_stop(tmp_path, capsys):
    out = tmp_path / "r.h5"
    assert cli.main(["simulate", "s1_1M", *QUICK, "--out", str(out)], received=[signal.SIGTERM]) == 143
    assert "interrupted (SIGTERM) before the run started; nothing written" in capsys.readouterr().err
    assert not out.exists()


def test_a_stop_request_after_the_solve_wins_over_the_write(tmp_path, monkeypatch, capsys):
    from geldp.engine import simulation

    solve = simulation.simulate

    def solve_then_sigterm(*args, **kwargs):
        result = solve(*args, **kwargs)
        control.request_stop("SIGTERM")  # as the handler does when SIGTERM arrives now
        return result

    monkeypatch.setattr(simulation, "simulate", solve_then_sigterm)
    out = tmp_path / "r.h5"
    assert cli.main(["simulate", "s1_1M", *QUICK, "--quiet", "--out", str(out)]) == 143
    assert "interrupted (SIGTERM)" in capsys.readouterr().err
    assert not out.exists() and not list(tmp_path.glob(".*.part"))


def _close(fd):
    return lambda: os.close(fd)


@pytest.mark.parametrize("how", ["stdout closed", "stderr closed", "stderr full"])
def test_closed_or_full_streams_never_fail_a_run(tmp_path, how):
    out = tmp_path / "r.h5"
    args = [sys.executable, "-m", "geldp.cli", "simulate", "s1_1M", *QUICK, "--out", str(out)]
    kw = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    if how.endswith("closed"):
        kw["preexec_fn"] = _close(1 if how.startswith("stdout") else 2)
        kw.pop("stdout" if how.startswith("stdout") else "stderr")
    else:
        kw["stdout" if how.startswith("stdout") else "stderr"] = open("/dev/full", "w")  # noqa: SIM115
    proc = subprocess.run(args, env=wfutil.env(), timeout=120, **kw)
    assert proc.returncode == 0, how
    assert out.exists()


def test_a_listing_that_cannot_be_written_says_so(capsys, monkeypatch):
    def full(*a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("builtins.print", full)
    assert cli.main(["options"]) == 4


def test_a_name_too_long_is_bad_input(tmp_path):
    out = tmp_path / ("a" * 300 + ".h5")
    proc = subprocess.run([sys.executable, "-m", "geldp.cli", "simulate", "s1_1M", "--out", str(out)],
                          capture_output=True, text=True, env=wfutil.env(), timeout=120)
    assert proc.returncode == 2 and len(_lines(proc)) == 1 and "geldp: error: --out" in proc.stderr, proc.stderr


def test_the_validation_command_on_a_missing_file():
    proc = subprocess.run([sys.executable, "-m", "geldp.pipeline.validation", "/nonexistent/config.yaml"],
                          capture_output=True, text=True, env=wfutil.env(), timeout=60)
    assert proc.returncode == 2 and _lines(proc) == [
        "config file /nonexistent/config.yaml: cannot be read (No such file or directory)"]


def test_a_results_folder_that_cannot_be_written_stops_before_any_job(tmp_path):
    d = wfutil.copy_workflow(tmp_path / "wf", wfutil.small_config())
    (d / "results").write_text("not a folder")  # as root, a read-only mode would not stop a write
    proc = wfutil.smk(d, check=False, process=True)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "Traceback" not in out, out
    assert "geldp: ERROR: results/ cannot be written" in out, out
