"""The pipeline on a real SLURM cluster (profiles/slurm, snakemake-executor-plugin-slurm):
the same tables as a local run, jobs seen by squeue, a cancelled job and a job past its
time limit reported as failed and re-made cleanly by the next invocation, and the pre-flight
command refusing a status query that cannot work, in one line. docs/cluster.md.

Opt-in (GELDP_SLURM_TESTS=1; .ci/run sets it): it needs root, installs Debian's slurm-wlm
and munge with apt-get when they are missing (~10 s) and starts a one-node cluster on this
machine with tools/slurm-local/start (~4 s; ~1 s when it is already up). About 14 minutes
in all: every member of a SLURM group job is its own srun + Snakemake process. Skipped,
with the reason, where SLURM cannot be installed or started; a cluster that was already
up is left up. Never run two sessions of these tests at once on one machine.
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import wfutil
import yaml

TOOLS = wfutil.ROOT / "tools" / "slurm-local"
pytestmark = [
    pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp CLI not installed"),
    pytest.mark.skipif(os.environ.get("GELDP_SLURM_TESTS") != "1",
                       reason="real-SLURM tests are opt-in: GELDP_SLURM_TESTS=1 (root, apt-get, ~14 min)"),
    pytest.mark.skipif(importlib.util.find_spec("snakemake_executor_plugin_slurm") is None,
                       reason="snakemake-executor-plugin-slurm not installed (pip install -r envs/requirements-slurm.txt)"),
]
# what differs between two runs by design: solver timings (measurements of the machine)
NOT_COMPARED = {"timings.csv"}


def _cluster_up() -> bool:
    return bool(shutil.which("scontrol")) and subprocess.run(
        ["scontrol", "ping"], capture_output=True, timeout=30).returncode == 0


@pytest.fixture(scope="module")
def slurm_cluster():
    if os.geteuid() != 0:
        pytest.skip("a local SLURM cluster needs root (apt-get, munged, slurmctld, slurmd)")
    if not shutil.which("sbatch") and not shutil.which("apt-get"):
        pytest.skip("SLURM is not installed and there is no apt-get to install it")
    was_up = _cluster_up()
    try:
        proc = subprocess.run([str(TOOLS / "start")], capture_output=True, text=True, timeout=600)
    except subprocess.TimeoutExpired:
        pytest.skip("tools/slurm-local/start did not finish in 600 s")
    if proc.returncode in (2, 3):  # not root / packages missing and not installable
        pytest.skip("no local SLURM: " + (proc.stderr.strip().splitlines() or ["?"])[-1])
    assert proc.returncode == 0, f"tools/slurm-local/start failed:\n{proc.stdout}\n{proc.stderr}"
    yield
    if not was_up:
        subprocess.run([str(TOOLS / "stop")], capture_output=True, text=True, timeout=120)


def _slurm_cmd(workdir: Path, *args) -> list[str]:
    return [sys.executable, "-m", "snakemake", "--profile", str(workdir / "profiles" / "slurm"), *args]


def _slurm(workdir: Path, *args, timeout=900) -> subprocess.CompletedProcess:
    return subprocess.run(_slurm_cmd(workdir, *args), cwd=workdir, env=wfutil.env(), capture_output=True,
                          text=True, timeout=timeout)


def _submitted(out: str) -> list[str]:
    return re.findall(r"has been submitted with SLURM jobid (\d+)", out)


def _run_id(out: str) -> str:
    return re.search(r"SLURM run ID: (\S+)", out).group(1)


def _squeue(name: str) -> dict[str, str]:
    """SLURM job id -> state of the jobs called ``name`` (finished ones too: MinJobAge)."""
    out = subprocess.run(["squeue", "-h", "--states=all", "--name", name, "-o", "%i|%T"], capture_output=True,
                         text=True, timeout=30, check=True).stdout
    return dict(line.split("|", 1) for line in out.split())


def _products(results: Path) -> dict[str, bytes]:
    """Every table and the parameters, as bytes; each case's check status (a result file's
    own bytes hold its solver timings, so its digest differs from run to run)."""
    import json

    files = [*(results / "tables").iterdir(), results / "parameters.json"]
    out = {str(p.relative_to(results)): p.read_bytes() for p in files if p.name not in NOT_COMPARED}
    for p in (results / "checks").glob("*.json"):
        record = json.loads(p.read_text())
        out[str(p.relative_to(results))] = f"{record['status']} {record['reason']}".encode()
    return out


def _no_partial_results(results: Path) -> None:
    from geldp.pipeline import integrity

    sims = results / "sims"
    assert not list(sims.glob(".*.part")), "temporary files left behind"
    for path in sims.glob("*.h5"):  # a result or a failure marker (the ill-posed case), each verified
        assert integrity.classify(path) == ("marker" if path.stem == wfutil.FAILING_CASE else "result"), path


def test_slurm_run_matches_local_run(tmp_path, clean_run, slurm_cluster):
    remote = wfutil.copy_workflow(tmp_path / "slurm", wfutil.small_config())
    # the pre-flight a user runs first (docs/cluster.md): the profile's status query works here
    check = subprocess.run([sys.executable, "-m", "geldp.pipeline.cluster"], capture_output=True, text=True,
                           env=wfutil.env(), cwd=remote)
    assert check.returncode == 0 and check.stdout.startswith("cluster pre-flight ok: status via squeue"), check
    t0 = time.perf_counter()
    proc = _slurm(remote, "all")
    wall = time.perf_counter() - t0
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-6000:]
    # a handful of SLURM jobs, all seen by squeue as completed: the sims, figures and tables groups
    # packed into a few jobs each (a reading's counterfactual runs one member of sims), the
    # side-by-side headline, the captions and the reproduction document one job each
    jobs = _submitted(out)
    assert 3 <= len(jobs) <= 8, jobs
    assert _squeue(_run_id(out)) == {j: "COMPLETED" for j in jobs}
    ran = wfutil.finished_jobs(out)
    assert {"simulate_s1", "check_s1", "parameters", "headline", "plot_ch2_figure1"} <= set(ran), ran
    assert "simulate" not in ran  # one job per family of cases, not per case
    assert "counterfactual" not in ran and f"counterfactuals_{wfutil.READING}" in ran
    local, slurm = _products(clean_run / wfutil.RESULTS), _products(remote / wfutil.RESULTS)
    assert sorted(local) == sorted(slurm)
    assert [name for name in local if local[name] != slurm[name]] == []
    _no_partial_results(remote / wfutil.RESULTS)
    print(f"SLURM run of the small configuration: {wall:.0f} s, {len(jobs)} SLURM jobs")


# a calibration small enough for a one-node cluster: one reading, one start, 16 cells, 2-point profiles
SMALL_CALIBRATION = {"readings": ["default"], "grid": "all16", "starts": 1, "n_profile": 2}


def _calibration_tables(results: Path) -> dict[str, bytes]:
    """The calibration's tables, verdict and reading, as bytes (timing.csv: measurements)."""
    files = [*results.glob("calibration/*.csv"), results / "calibration" / "verdict.md",
             results / "calibration" / "calibrated_reading.yaml"]
    return {p.name: p.read_bytes() for p in files if p.name != "timing.csv"}


def test_slurm_calibrate_matches_local_calibrate(tmp_path, slurm_cluster):
    """`calibrate` on the small calibration: its parts packed into a few SLURM jobs (a group
    per stage), every table the same as a local run's."""
    cfg = {**wfutil.small_config(), "calibration": dict(SMALL_CALIBRATION)}
    local = wfutil.copy_workflow(tmp_path / "local", cfg)
    t0 = time.perf_counter()
    wfutil.smk(local, "calibrate", timeout=900)
    local_wall = time.perf_counter() - t0
    remote = wfutil.copy_workflow(tmp_path / "slurm", cfg)
    t0 = time.perf_counter()
    proc = _slurm(remote, "calibrate", timeout=1800)
    wall = time.perf_counter() - t0
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-6000:]
    jobs = _submitted(out)
    ran = wfutil.finished_jobs(out)
    assert ran.count("calibration_part") >= 20 and "calibrate" in ran, ran
    assert 4 <= len(jobs) <= 12, jobs  # the parts of a stage share a SLURM job (group-components)
    assert _squeue(_run_id(out)) == {j: "COMPLETED" for j in jobs}
    a, b = _calibration_tables(local / "results"), _calibration_tables(remote / "results")
    assert sorted(a) == sorted(b) and len(a) >= 7
    assert [name for name in a if a[name] != b[name]] == []
    print(f"calibrate, small calibration: local {local_wall:.0f} s; SLURM {wall:.0f} s, {len(jobs)} SLURM jobs, "
          f"{ran.count('calibration_part')} parts")


def test_cancelled_job_fails_the_run_and_is_remade(tmp_path, clean_run, slurm_cluster):
    """scancel of a running simulation job: reported as failed, nothing partial, re-made."""
    work = wfutil.copy_workflow(tmp_path / "w", wfutil.small_config())
    proc = subprocess.Popen(_slurm_cmd(work, "all", "--retries", "0"), cwd=work, env=wfutil.env(),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    cancelled = None
    deadline = time.time() + 300
    while cancelled is None and time.time() < deadline and proc.poll() is None:
        if list((work / "results/readings/physical" / "sims").glob("*.h5")):  # a group has finished a member
            running = subprocess.run(["squeue", "-h", "-t", "RUNNING", "-o", "%i|%k"], capture_output=True,
                                     text=True).stdout.split()
            sims = [line.split("|")[0] for line in running if "sims" in line]
            if sims:
                cancelled = sims[0]
                subprocess.run(["scancel", cancelled], check=True)
        time.sleep(0.2)
    out, _ = proc.communicate(timeout=600)
    assert cancelled is not None, "no running simulation job to cancel:\n" + out[-4000:]
    assert proc.returncode != 0, out[-4000:]
    assert "Error in group sims" in out and "CANCELLED" in out, out[-4000:]
    _no_partial_results(work / wfutil.RESULTS)
    again = _slurm(work, "all")
    assert again.returncode == 0, (again.stdout + again.stderr)[-6000:]
    _no_partial_results(work / wfutil.RESULTS)
    local, slurm = _products(clean_run / wfutil.RESULTS), _products(work / wfutil.RESULTS)
    assert [name for name in local if local.get(name) != slurm.get(name)] == []


def test_job_past_its_time_limit_fails_and_is_remade(tmp_path, slurm_cluster):
    """A simulation job that outlives its SLURM time limit (1 minute) is reported as
    failed (TIMEOUT); the next invocation, without the slow option, re-makes it."""
    cfg = wfutil.small_config(s1_1M={"solver": "explicit", "explicit_dt": 1e-7, "max_wall_time": 600})
    for fig in ("ch2_figure1", "app_figure2"):
        cfg["figures"][fig]["cases"] = ["s1_1M"]  # the s1 family: this one case
    work = wfutil.copy_workflow(tmp_path / "w", cfg)
    target = "results/readings/physical/sims/s1_1M.h5"
    limit = ["--retries", "0", "--config", "cluster={simulation_jobs: family, resources: {simulate: "
             "{runtime: 1, mem_mb: 1000}}}"]
    t0 = time.perf_counter()
    proc = _slurm(work, target, *limit, timeout=600)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0, out[-4000:]
    assert "TIME LIMIT" in out or "TIMEOUT" in out, out[-4000:]
    failed_after = time.perf_counter() - t0
    assert failed_after < 300
    assert not (work / target).exists()
    _no_partial_results(work / wfutil.RESULTS)
    del cfg["case_overrides"]["s1_1M"]
    (work / "config" / "config.yaml").write_text(yaml.safe_dump(cfg))
    again = _slurm(work, target)
    assert again.returncode == 0, (again.stdout + again.stderr)[-6000:]
    _no_partial_results(work / wfutil.RESULTS)
    assert (work / target).exists()
    print(f"time-limit fault: reported after {failed_after:.0f} s; re-made in {time.perf_counter() - t0 - failed_after:.0f} s")


def test_status_query_that_cannot_work_is_one_line(slurm_cluster):
    """sacct without an accounting database: the plugin would lose every job and wait forever;
    the pre-flight command (docs/cluster.md) says so in one line before anything is submitted,
    and passes the profile's squeue."""
    if subprocess.run(["sacct", "-X", "-n"], capture_output=True).returncode == 0:
        pytest.skip("this cluster has accounting: sacct works")
    check = [sys.executable, "-m", "geldp.pipeline.cluster"]
    bad = subprocess.run([*check, "--status-command", "sacct"], capture_output=True, text=True, env=wfutil.env())
    lines = (bad.stdout + bad.stderr).strip().splitlines()
    assert bad.returncode == 2 and len(lines) == 1 and "status query 'sacct' fails here" in lines[0], lines
    good = subprocess.run(check, capture_output=True, text=True, env=wfutil.env())
    assert good.returncode == 0 and good.stdout.startswith("cluster pre-flight ok: status via squeue"), good.stderr
