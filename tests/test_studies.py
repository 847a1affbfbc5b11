"""The study targets end to end on a small configuration: each one's jobs run, compute, render
its tables and draw its plot (a plot or a table writer that cannot run fails here)."""

import csv

import pytest
import wfutil

pytestmark = pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp is not installed")

OUTPUTS = {
    "stress": ["stress/stress_map.csv", "stress/stress_map.html", "stress/stress_map.png"],
    "benchmark": ["benchmark/summary.md", "benchmark/summary.csv", "benchmark/gci.csv",
                  "benchmark/work_precision.png"],
    "scaling": ["benchmark/scaling/summary.md", "benchmark/scaling/summary.csv", "benchmark/scaling/scaling.png"],
    "fidelity": ["tables/sensitivity.md", "tables/sensitivity.csv", "tables/scan_account.csv",
                 "tables/differences.md"],
}


# the study jobs that compute (their input: the study library, not the plotting code)
RUNS = {"fidelity_reading", "fidelity_scan", "benchmark_reference", "benchmark_sweep", "benchmark_explicit",
        "benchmark_gci", "stress_run"}


def _edited(d, rel):
    """Edit ``d/rel`` (a comment appended: Snakemake compares a small input's checksum, not
    only its time), newer than every output."""
    import os
    import time

    path = d / rel
    path.write_text(path.read_text() + "\n# an edit\n")
    os.utime(path, (time.time() + 5, time.time() + 5))


def test_every_study_target_runs_and_writes_its_results(tmp_path):
    d = wfutil.copy_workflow(tmp_path / "w", wfutil.small_study_config())
    wfutil.smk(d, *OUTPUTS, timeout=600)
    # docs/pipeline.md, "Which edits re-run what": a plotting edit re-runs the studies' reports, never their runs
    _edited(d, "src/geldp/plotting/common.py")
    planned = wfutil.dry_run_jobs(wfutil.smk(d, "-n", *OUTPUTS).stdout)
    assert planned and not RUNS & set(planned), planned
    assert {"fidelity_table", "benchmark_report", "stress_report"} <= set(planned), planned
    for target, files in OUTPUTS.items():
        for name in files:
            path = d / "results" / name
            assert path.exists() and path.stat().st_size > 100, (target, name)
    stress = list(csv.DictReader((d / "results" / "stress" / "stress_map.csv").open()))
    assert [(r["id"], r["class"]) for r in stress] == [("s1__n_gel=16", "ok"), ("s1__n_gel=20", "ok")]
    png = (d / "results" / "stress" / "stress_map.png").read_bytes()
    assert png.startswith(b"\x89PNG")
    # the grid convergence index of three grids: the scheme's second order, in the asymptotic range
    gci = list(csv.DictReader((d / "results" / "benchmark" / "gci.csv").open()))
    assert {r["quantity"] for r in gci} == {"h_max", "t_max", "s"}
    for r in gci:
        assert 1.5 < float(r["order"]) < 2.5, r
        assert abs(float(r["asymptotic_ratio"]) - 1) < 0.01, r
