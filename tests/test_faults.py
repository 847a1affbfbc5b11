"""Solver faults inside the pipeline (failed_runs: fail, --keep-going).

Four faults, one per failure class: an ill-posed model (loss of parabolicity), a
grid-scale runaway with the parabolicity check off, a wall-clock budget used up and a
step budget used up. Each fails its case's check_simulation job with a message naming
the case, the time and the cause; no partial result is left; every other job finishes;
the tables, headline and report mark the case and the claims that need it as not computed.
"""

import csv
import json
import re

import h5py
import pytest
import wfutil

from geldp.pipeline.integrity import CorruptResultError, check_case, classify

pytestmark = pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp CLI not installed")


def test_each_fault_fails_its_job_naming_case_time_cause(faults_run):
    d, proc = faults_run
    assert proc.returncode != 0
    text = proc.stdout + proc.stderr
    for case, (_opts, cause) in wfutil.FAULTS.items():
        lines = [ln for ln in text.splitlines() if f"check_simulation {case}: simulation failed" in ln]
        assert lines, f"no failure message for {case}:\n{text[-3000:]}"
        assert re.search(r"at t = [0-9.e+-]+", lines[0]) and cause in lines[0], lines[0]
        assert not (d / "results/readings/physical" / "checks" / f"{case}.json").exists()
    assert "check_simulation" in re.findall(r"Error in rule (\w+)", text)
    assert len(re.findall(r"Error in rule check_simulation", text)) == len(wfutil.FAULTS)


def test_no_partial_result_left(faults_run):
    d, _ = faults_run
    sims = d / "results/readings/physical" / "sims"
    assert not list(sims.glob(".*part")) and not list(sims.glob("*.tmp"))
    for case in wfutil.FAULTS:
        assert classify(sims / f"{case}.h5") == "marker"  # a marker, never a result
        with h5py.File(sims / f"{case}.h5") as f:
            assert "t" not in f and "h" not in f
    for case in set(wfutil.SMALL_CASES) - set(wfutil.FAULTS):
        assert classify(sims / f"{case}.h5") == "result"


def test_rest_of_pipeline_finished_and_marks_not_computed(faults_run):
    d, _ = faults_run
    res = d / "results/readings/physical"
    for fig in wfutil.SMALL_FIGURES:
        for ext in ("png", "pdf"):
            assert (res / "figures" / f"{fig}.{ext}").stat().st_size > 5000
    with open(res / "tables" / "metrics.csv") as f:
        metrics = {r["case"]: r for r in csv.DictReader(f)}
    with open(res / "tables" / "provenance.csv") as f:
        prov = {r["case"]: r for r in csv.DictReader(f)}
    for case in wfutil.FAULTS:
        assert metrics[case]["status"] == "failed" and metrics[case]["reason"]
        assert prov[case]["status"] == "not computed" and prov[case]["reason"]
    with open(res / "tables" / "headline.csv") as f:
        rows = list(csv.DictReader(f))
    nc = [r for r in rows if r["verdict"] == "not computed"]
    # claims that need a failed case: Scenario 1 at 1 M, Scenario 2 at 3R, Scenario 3 at 5 M
    assert any("1M" in r["quantity"] or "1 M" in r["quantity"] for r in nc), nc
    assert any("5 M" in r["quantity"] or "5M" in r["quantity"] for r in nc), nc
    assert any(r["verdict"] not in ("not computed", "") for r in rows)
    html = (d / "results" / "report.html").read_text()
    assert len(html) > 10000
    checks = [json.loads(p.read_text()) for p in (res / "checks").glob("*.json")]
    assert {c["case"] for c in checks} == set(wfutil.FAULTS_CASES) - set(wfutil.FAULTS)


def test_rerun_re_simulates_nothing_and_fails_the_same(faults_run, tmp_path):
    d, _ = faults_run
    stats = wfutil.dry_run_jobs(wfutil.smk(d, "-n").stdout)
    assert stats == {"check_simulation": 4, "all": 1}, stats
    # the marker policy accepts the recorded failures: the (cheap) checks re-run, no simulation
    stats = wfutil.dry_run_jobs(wfutil.smk(d, "-n", "--config", "failed_runs=marker").stdout)
    assert stats == {"check_simulation": len(wfutil.FAULTS_CASES), "all": 1}, stats


def test_check_case_policies(faults_run, tmp_path):
    d, _ = faults_run
    marker = d / "results/readings/physical" / "sims" / "s2_R3.00.h5"
    rec = check_case("s2_R3.00", marker, "marker", tmp_path / "c.json", tmp_path / "c.log")
    assert rec["status"] == "not computed" and "parabolicity" in rec["reason"]
    with pytest.raises(RuntimeError, match=r"s2_R3.00: simulation failed .*at t = "):
        check_case("s2_R3.00", marker, "fail", tmp_path / "d.json", tmp_path / "d.log")
    assert not (tmp_path / "d.json").exists()
    bad = tmp_path / "bad.h5"
    data = (d / "results/readings/physical" / "sims" / "s1_5M.h5").read_bytes()
    bad.write_bytes(data[: len(data) // 2])
    with pytest.raises(CorruptResultError):
        check_case("s1_5M", bad, "marker", tmp_path / "e.json", tmp_path / "e.log")
