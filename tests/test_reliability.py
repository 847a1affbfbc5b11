"""Reliability defects found by trying bad input and faults as a new user would (issue 9).

Each test reproduces one defect and fails on the code that had it:

* the HDF5 lock race (a process forked while a result is open inherits its lock);
* runs that could not be stopped (a step that never ends; the explicit solver);
* a silently altered result trusted downstream;
* garbage written with exit status 0; a full disk crashing HDF5;
* tracebacks instead of one line for bad input; late or missing checks of the output path;
* signals leaving temporary files or being reported as solver failures;
* an integer option silently truncated; a deleted result never re-made.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
import wfutil

from geldp.engine import io as gio
from geldp.engine.cases import case_parameters
from geldp.engine.control import RunInterrupted, clear_stop, request_stop
from geldp.engine.simulation import simulate
from geldp.engine.solver import SimulationError

SMALL = {"n_gel": 12, "n_supernatant": 24, "n_output": 21, "store_trajectory": False}


def run_cli(*args, timeout=60):
    return wfutil.geldp(*args, timeout=timeout)


def one_line(stderr: str) -> str:
    lines = [ln for ln in stderr.strip().splitlines() if "[WARNING]" not in ln and ln.strip()]
    assert len(lines) == 1, stderr
    return lines[0]


def nothing_in(folder: Path) -> bool:
    return not any(folder.iterdir()) if folder.exists() else True


# ------------------------------------------------------------------- 5. the HDF5 lock race
def _child_inheriting_descriptors():
    """A child process started while files are open; it keeps the inheritable descriptors
    (HDF5 opens its files without O_CLOEXEC) until it exits: the race window of Snakemake's
    own subprocesses (shell jobs, git, the ILP solver), made deterministic."""
    return subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"], close_fds=False)


def test_lock_mechanism_reproduced_with_h5py_path_writes(tmp_path):
    """The mechanism behind the flaky first run: write with h5py on a path, a process is
    forked meanwhile, close, reopen for the read-back -> 'unable to lock file' (errno 11)."""
    path = tmp_path / "legacy.h5"
    f = h5py.File(path, "w")  # flock(LOCK_EX) on a descriptor a child can inherit
    f["t"] = np.arange(3.0)
    child = _child_inheriting_descriptors()
    try:
        f.close()
        with pytest.raises(OSError, match="lock"):
            h5py.File(path, "r")  # the verify step of the old writer
    finally:
        child.kill()
        child.wait()


def test_save_result_safe_while_children_inherit_descriptors(tmp_path, monkeypatch):
    """The writer builds the file in memory and writes it with one ordinary write: a child
    forked while a result is being built, written or verified holds no HDF5 lock, and the
    result reads back at once (with and without HDF5 locking)."""
    params = case_parameters("s1_1M", {**SMALL, "t_end": 0.1})
    result = simulate(params)
    children = []
    real_write_result, real_fsync = gio.write_result, os.fsync

    def write_result_forking(f, *a, **k):
        written = real_write_result(f, *a, **k)
        children.append(_child_inheriting_descriptors())  # while the HDF5 file is open (in memory)
        return written

    def fsync_forking(fd):
        children.append(_child_inheriting_descriptors())  # while the temporary file is open
        real_fsync(fd)

    monkeypatch.setattr(gio, "write_result", write_result_forking)
    monkeypatch.setattr(gio.os, "fsync", fsync_forking)
    try:
        for k in range(3):
            path = tmp_path / f"r{k}.h5"
            gio.save_result(path, result, "s1_1M")
            assert gio.kind(path) == "result"
            with h5py.File(path, "r") as f:  # even a reader that takes HDF5's lock
                assert f["h"].shape == result.h.shape
        assert len(children) == 6 and all(c.poll() is None for c in children)  # all still alive
    finally:
        for c in children:
            c.kill()
            c.wait()
    assert not list(tmp_path.glob(".*part"))


def test_runner_under_concurrent_subprocesses(tmp_path):
    """The pipeline's in-process runner writes and reads back results while another thread
    starts processes in a tight loop (as Snakemake's scheduler and shell jobs do)."""
    from geldp.pipeline import runner as sim
    stop = threading.Event()

    def spawner():
        while not stop.is_set():
            subprocess.run(["true"], close_fds=False)

    threads = [threading.Thread(target=spawner, daemon=True) for _ in range(2)]
    for t in threads:
        t.start()
    try:
        sets = [f"{k}={v}" for k, v in {**SMALL, "t_end": 0.05}.items()]
        for k in range(12):
            out = tmp_path / f"s{k}.h5"
            summary = sim.run_case("s1_1M", str(out), sets, str(tmp_path / f"s{k}.log"))
            assert summary["status"] == "ok" and gio.kind(out) == "result"
    finally:
        stop.set()
        for t in threads:
            t.join()


# ---------------------------------------------------------------- 1. runs that never stop
@pytest.mark.parametrize("solver", ["cvode", "scipy_bdf"])
def test_budget_enforced_inside_a_step_that_never_ends(tmp_path, solver):
    """pressure_drop=1e300: the integrator's step size is 0 and one step never returns; the
    wall-clock budget is checked in every right-hand-side call, so the run still stops."""
    out = tmp_path / "x.h5"
    start = time.perf_counter()
    res = run_cli("simulate", "s3_5M", "--set", "pressure_drop=1e300", "--set", "max_wall_time=1",
                  "--set", f"solver={solver}", "--set", "store_trajectory=false", "--out", str(out), timeout=60)
    assert res.returncode == 3, res.stderr
    assert time.perf_counter() - start < 30
    assert "wall-clock budget" in one_line(res.stderr) or "failed" in res.stderr
    assert nothing_in(tmp_path)


def test_explicit_solver_has_budget_and_monitor(tmp_path):
    params = case_parameters("s1_1M", {**SMALL, "solver": "explicit", "explicit_dt": 1e-8, "max_wall_time": 0.5})
    start = time.perf_counter()
    with pytest.raises(SimulationError, match="wall-clock budget") as err:
        simulate(params)
    assert err.value.category == "out of time" and time.perf_counter() - start < 10
    # 3. an unstable explicit step gives NaN: the monitor stops it (was: h = NaN written, exit 0)
    out = tmp_path / "x.h5"
    res = run_cli("simulate", "s1_1M", "--set", "solver=explicit", "--set", "explicit_dt=1e-3", "--set", "t_end=0.05",
                  "--set", "n_output=11", "--set", "output_spacing=linear", "--out", str(out))
    assert res.returncode == 3 and "non-finite" in one_line(res.stderr)
    assert nothing_in(tmp_path)


def test_stop_request_interrupts_a_running_simulation():
    params = case_parameters("s1_1M", {**SMALL, "solver": "explicit", "explicit_dt": 1e-8})
    timer = threading.Timer(0.5, request_stop, args=("SIGTERM",))
    timer.start()
    try:
        start = time.perf_counter()
        with pytest.raises(RunInterrupted, match="SIGTERM"):
            simulate(params)
        assert time.perf_counter() - start < 5
    finally:
        timer.cancel()
        clear_stop()


def handlers_installed(proc, timeout=60.0) -> None:
    """Wait until ``proc`` catches SIGTERM and SIGHUP: the command line has installed its
    handlers (SIGINT's is Python's own from the start). A fixed wait was too short on a
    loaded machine, where the signal came during the imports (exit -15). Without /proc,
    3 s."""
    status = Path(f"/proc/{proc.pid}/status")
    if not status.exists():
        time.sleep(3.0)
        return
    wanted = (1 << (signal.SIGTERM - 1)) | (1 << (signal.SIGHUP - 1))
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        assert proc.poll() is None, "the command ended before it could be signalled"
        caught = next(int(ln.split()[1], 16) for ln in status.read_text().splitlines() if ln.startswith("SigCgt:"))
        if caught & wanted == wanted:
            return
        time.sleep(0.05)
    raise AssertionError(f"the command did not install its signal handlers within {timeout} s")


# SIGTERM: tests/test_cli_stops.py (while the engine loads)
@pytest.mark.parametrize("sig,status", [(signal.SIGINT, 130), (signal.SIGHUP, 129)])
def test_cli_signal_leaves_nothing_and_says_interrupted(tmp_path, sig, status):
    """12. SIGINT/SIGTERM/SIGHUP stop the run inside its step: exit 128 + N, one line
    'interrupted', no output and no temporary file (was: .part files; Ctrl-C reported as
    'step-size collapse' with exit 3)."""
    out, streams = tmp_path / "out" / "x.h5", tmp_path / "streams"
    streams.mkdir()
    cmd = [sys.executable, "-m", "geldp", "simulate", "s1_1M", "--set", "solver=explicit", "--set", "explicit_dt=1e-8",
           "--out", str(out)]
    with open(streams / "stdout", "w") as o, open(streams / "stderr", "w") as e:
        proc = subprocess.Popen(cmd, stdout=o, stderr=e, env=wfutil.env())
    try:
        handlers_installed(proc)
        time.sleep(0.5)  # stepping, where the machine is not loaded
        assert proc.poll() is None
        proc.send_signal(sig)
        proc.wait(timeout=20)
    finally:  # a failed test leaves no endless run behind
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    err = (streams / "stderr").read_text()
    assert proc.returncode == status, err
    line = one_line(err)
    assert "interrupted" in line and "nothing written" in line and "step-size" not in line
    assert nothing_in(out.parent)


# ------------------------------------------------------------- 2. altered results, 4. disk
def test_altered_result_is_not_trusted(tmp_path):
    path = tmp_path / "r.h5"
    gio.save_result(path, simulate(case_parameters("s1_1M", {**SMALL, "t_end": 0.1})), "s1_1M")
    assert gio.kind(path) == "result"
    with h5py.File(path, "a") as f:  # a finite, plausible, wrong value
        f["h"][3] = 0.95
    with pytest.raises(gio.CorruptResultError, match="digest"):
        gio.verify_result(path)
    with pytest.raises(gio.CorruptResultError):
        gio.load(path)


def test_a_result_stored_otherwise_than_given_is_not_written(tmp_path, monkeypatch):
    """The write's read-back (of the built file's bytes) compares what HDF5 stored with the
    arrays the digest was made from: a stored value that differs fails it, and nothing is
    written."""
    write_result = gio.write_result

    def altered(f, *args, **kwargs):
        datasets = write_result(f, *args, **kwargs)
        f["h"][3] = 0.95  # stored, but not the array the digest is made from
        return datasets

    monkeypatch.setattr(gio, "write_result", altered)
    path = tmp_path / "r.h5"
    with pytest.raises(gio.CorruptResultError, match="result of s1_1M: content does not match its digest"):
        gio.save_result(path, simulate(case_parameters("s1_1M", {**SMALL, "t_end": 0.1})), "s1_1M")
    assert list(tmp_path.iterdir()) == []


def mounted_tmpfs(mnt: Path, options: str):
    """Mount a tmpfs at ``mnt`` (a full or read-only disk); skip where mounting is not allowed."""
    mnt.mkdir()
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(mnt)], capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({proc.stderr.strip() or proc.returncode})")
    return mnt


@pytest.fixture
def tiny_fs(tmp_path):
    """A 150 KiB tmpfs: a full disk within a few writes."""
    yield mounted_tmpfs(tmp_path / "full", "size=150k")
    subprocess.run(["umount", "-l", str(tmp_path / "full")], check=False)


def test_full_disk_one_line_exit_4_nothing_left(tiny_fs):
    out = tiny_fs / "x.h5"
    res = run_cli("simulate", "s1_1M", "--set", "t_end=0.5", "--out", str(out))
    assert res.returncode == 4, res.stderr  # was: segmentation fault (139), 55 lines
    assert "No space left on device" in one_line(res.stderr)
    assert nothing_in(tiny_fs)


def test_full_disk_in_the_pipeline_fails_cleanly(tiny_fs, tmp_path):
    d = wfutil.copy_workflow(tmp_path / "wf", wfutil.small_config())
    (d / "results/readings/physical").mkdir(parents=True)
    (d / "results/readings/physical" / "sims").symlink_to(tiny_fs, target_is_directory=True)
    # the simulations as targets: the disk is theirs (what fits would go on to the figures,
    # which are written elsewhere and draw nothing this test looks at)
    sims = [f"results/readings/physical/sims/{case}.h5" for case in wfutil.SMALL_CASES]
    proc = wfutil.smk(d, "--keep-going", *sims, check=False, timeout=300)
    assert proc.returncode == 1, proc.stderr[-2000:]  # a failed workflow, not a crashed Snakemake
    assert "No space left on device" in proc.stderr + proc.stdout
    assert not list(tiny_fs.glob(".*part"))
    for p in tiny_fs.glob("*.h5"):  # what did fit is complete and verified
        assert gio.kind(p) in ("result", "marker")
    assert len(wfutil.finished_jobs(proc.stderr + proc.stdout)) < len(sims)  # not all fitted
    locks = d / ".snakemake" / "locks"
    assert not (locks.is_dir() and any(locks.iterdir()))  # Snakemake released its lock


# ------------------------------------------------------------------- 6, 10, 11, 13. input
BAD_CLI = [
    (["--set", "n_gel=inf"], "n_gel"),
    (["--set", "n_gel=1e400"], "n_gel"),
    (["--set", "max_steps=inf"], "max_steps"),
    (["--set", "n_gel=32.9"], "n_gel"),  # was: silently run with 32
    (["--set", "initial_bound_copper=0"], "initial_bound_copper"),
    (["--set", "gel_height_m=1e300"], "gel_height_m"),
    (["--set", "supernatant_first_cell=1e-300"], "supernatant_first_cell"),
    (["--set", "t_end=1e-300"], "t_end"),
    (["--set", "solver=explicit", "--set", "explicit_dt=1e300"], "explicit_dt"),
    (["--set", "solver=explicit", "--set", "explicit_dt=0.5"], "explicit_dt"),
    (["--set", "n_gel=4096", "--set", "n_supernatant=8192"], "GiB"),  # was: a 10 GiB array, MemoryError
    (["--set", "rtol=nan"], "rtol"),
    (["--set", "alpha=-inf"], "alpha"),
    (["--set", "gel_height_m=1e-10"], "b = H^2/k_f0"),
]


@pytest.mark.parametrize("extra,key", BAD_CLI, ids=[" ".join(b[0]) for b in BAD_CLI])
def test_bad_input_one_line_exit_2(tmp_path, capsys, extra, key):
    from geldp.cli import main

    out = tmp_path / "o" / "x.h5"
    assert main(["simulate", "s1_1M", *extra, "--out", str(out)]) == 2
    line = one_line(capsys.readouterr().err)
    assert key in line and "allowed" in line, line
    assert nothing_in(tmp_path)


def test_out_problems_found_before_the_run(tmp_path, capsys, monkeypatch):
    from geldp import cli

    def no_run(*a, **k):
        raise AssertionError("the run started before --out was checked")

    monkeypatch.setattr("geldp.engine.simulation.simulate", no_run)  # was: IsADirectoryError after the whole run
    (tmp_path / "dir.h5").mkdir()
    assert cli.main(["simulate", "s1_1M", "--out", str(tmp_path / "dir.h5")]) == 2
    assert "is a directory" in one_line(capsys.readouterr().err)
    assert cli.main(["simulate", "s1_1M", "--out", "/proc/geldp-test/x.h5"]) == 2
    assert "cannot write" in one_line(capsys.readouterr().err)


def test_read_only_target_found_before_the_run(tmp_path):
    mnt = mounted_tmpfs(tmp_path / "ro", "ro,size=64k")
    try:
        res = run_cli("simulate", "s1_1M", "--out", str(mnt / "x.h5"))
        assert res.returncode == 2, res.stderr  # was: an OSError traceback after the run
        assert "cannot write" in one_line(res.stderr) and "Read-only" in res.stderr
    finally:
        subprocess.run(["umount", "-l", str(mnt)], check=False)


def test_validation_cli_on_a_yaml_list(tmp_path):
    path = tmp_path / "list.yaml"
    path.write_text("- a\n- b\n")
    res = subprocess.run([sys.executable, "-m", "geldp.pipeline.validation", str(path)], capture_output=True, text=True,
                         cwd=wfutil.ROOT)
    assert res.returncode == 2 and "not a mapping" in one_line(res.stderr)


# fuzz: every option with extreme values must give a parameter set or one ParameterError
EXTREMES = [float("nan"), float("inf"), -float("inf"), "1e400", 1e300, -1e300, 1e-300, 0, -1, 2**70, "abc", "", 3.5]


def test_every_option_with_extreme_values_is_refused_or_usable():
    from geldp.engine.model import GelDiffusiophoresisPDE
    from geldp.engine.parameters import OPTIONS, ParameterError

    refused = usable = 0
    for key in OPTIONS:
        for value in EXTREMES:
            try:
                params = case_parameters("s1_1M", {key: value})
            except ParameterError as err:
                text = str(err)
                assert "\n" not in text and key in text, (key, value, text)
                refused += 1
                continue
            model = GelDiffusiophoresisPDE(params)  # the discretisation can be built
            dy = model.rhs(0.0, model.initial_vector())
            assert dy.shape == (model.size,)
            usable += 1
    assert refused > 400 and usable > 50, (refused, usable)


# ------------------------------------------------------------------------ the pipeline
@pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp CLI not installed")
def test_deleted_result_is_remade_with_its_figures(clean_run):
    """9. `rm results/sims/X.h5` then `snakemake` re-makes X and everything that shows it
    (was: 'Nothing to be done', for the default target and for a figure target)."""
    d = clean_run
    sim = d / "results/readings/physical" / "sims" / "s1_5M.h5"
    backup = sim.read_bytes()
    stamp = sim.stat().st_mtime_ns
    sim.unlink()
    try:
        fig = wfutil.dry_run_jobs(wfutil.smk(d, "-n", "fig_ch2_figure1").stdout)
        assert fig.get("simulate") == 1 and fig.get("plot_ch2_figure1") == 1, fig
        plan = wfutil.dry_run_jobs(wfutil.smk(d, "-n").stdout)
        assert plan.get("simulate") == 1 and plan.get("plot_ch2_figure1") == 1 and plan.get("headline") == 1, plan
    finally:
        sim.write_bytes(backup)
        os.utime(sim, ns=(stamp, stamp))
    assert "Nothing to be done" in wfutil.smk(d, "-n").stdout
