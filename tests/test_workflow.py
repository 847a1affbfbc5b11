"""The Snakemake workflow itself: the shared small configuration's run from scratch
(tests/conftest.py's ``clean_run``, tests/wfutil.py: ``small_config``), one of whose cases is
made ill-posed on purpose (nu_dp_mode=constant at R_e = 3R: engine exit 3, kept as a marker),
then dry runs that check what would re-run. The tests change nothing in it that they do not
restore (their extra files go into their own folders).
"""

import csv
import json
import os
import shutil
import sys
from pathlib import Path

import pytest
import wfutil
import yaml
from wfutil import FAILING_CASE, dry_run_jobs, smk

ROOT = Path(__file__).resolve().parents[1]
SNAKEFILE = ROOT / "Snakefile"

pytestmark = pytest.mark.skipif(shutil.which("geldp") is None and not (Path(sys.executable).parent / "geldp").exists(),
                                reason="geldp CLI not installed")


@pytest.fixture
def workdir(clean_run):
    """The small configuration, run to completion (shared with the other tests of the clean run)."""
    return clean_run


def test_full_dry_run_default_config(tmp_path):
    wfutil.copy_workflow(tmp_path)
    out = smk(tmp_path, "-n").stdout
    stats = dry_run_jobs(out)
    # three readings side by side (config readings), each with its 21 cases and 8 figures
    assert stats["simulate"] == 3 * 21
    assert stats["headline"] == 3 and stats["parameters"] == 3
    # every reading's 8 figures (the reproduction document shows them side by side): the default
    # reading's as PNG and PDF, the others' as PNG
    assert sum(n for r, n in stats.items() if r.startswith("plot_") and not r.endswith("_png")) == 8
    assert sum(n for r, n in stats.items() if r.startswith("plot_") and r.endswith("_png")) == 2 * 8
    assert stats["readings_headline"] == 1 and stats["dashboard"] == 1 and stats["captions"] == 1
    assert stats["reproduction"] == 1 and stats["counterfactual"] > 0
    every = dry_run_jobs(smk(tmp_path, "-n", "figures").stdout)
    assert sum(n for r, n in every.items() if r.startswith("plot_")) == 3 * 8
    # one reading's set
    one = dry_run_jobs(smk(tmp_path, "-n", "figures_calibrated").stdout)
    assert one["simulate"] == 21 and sum(n for r, n in one.items() if r.startswith("plot_")) == 8
    # a single figure target lists only that figure's simulations
    fig = dry_run_jobs(smk(tmp_path, "-n", "fig_ch2_figure1").stdout)
    assert fig == {"simulate": 3, "plot_ch2_figure1": 1, "fig_ch2_figure1": 1}
    alias = dry_run_jobs(smk(tmp_path, "-n", "fig_scenario3").stdout)
    assert alias == {"simulate": 4, "plot_ch2_figure3": 1, "fig_scenario3": 1}


def test_outputs_exist_and_are_sane(workdir):
    res = workdir / "results/readings/physical"
    for name in ("model1", "ap_Phi_model1", "ch2_figure1", "app_figure2", "ch2_figure5", "ap_phi_varying_R",
                 "diffusive_force_vs_diffusiophoretic_force", "ch2_figure3"):
        for ext in ("png", "pdf"):
            p = res / "figures" / f"{name}.{ext}"
            assert p.exists() and p.stat().st_size > 5000, p
        # --cores 2 in the main process: drawn in the worker pool (geldp.pipeline.pool)
        assert "drawn in a worker process" in (res / "logs" / "figures" / f"{name}.log").read_text()
    est = json.loads((res / "parameters.json").read_text())
    assert est["gamma"] == pytest.approx(6.08, rel=2e-3)
    with open(res / "tables" / "metrics.csv") as f:
        metrics = {r["case"]: r for r in csv.DictReader(f)}
    ok = metrics["s1_1M"]
    assert ok["status"] == "ok"
    assert 0.9 < float(ok["h0"]) < float(ok["h_max"]) < 1.5
    assert 0 < float(ok["t_max"]) < 2 and float(ok["s"]) > 0
    assert 0 < float(ok["tau_total"]) < 2
    with open(res / "tables" / "headline.csv") as f:
        rows = list(csv.DictReader(f))
    ids = {r["id"] for r in rows}
    from geldp.study.claims import CLAIMS

    assert ids == set(CLAIMS)  # NOTES' P1 ... E1 and the claims of the Results with no NOTES row
    assert {"P1", "P2", "P3", "P4", "M1", "M2", "S1a", "S1b", "S1c", "S1d", "S2a", "S2b", "S2c",
            "S3a", "S3b", "S3c", "A1", "E1"} <= ids
    assert all(r["verdict"] for r in rows)
    assert (res / "tables" / "headline.md").read_text().startswith("# Headline")
    with open(res / "tables" / "timeseries.csv") as f:
        ts = list(csv.DictReader(f))
    assert {"case", "t", "h", "phi_b_total", "f_dp", "f_el"} <= set(ts[0])
    with open(res / "tables" / "profiles.csv") as f:
        prof = list(csv.DictReader(f))
    assert {float(r["t_requested"]) for r in prof} == {0.1, 0.15, 0.25}


def test_ill_posed_case_is_a_visible_gap(workdir):
    res = workdir / "results/readings/physical"
    from geldp.engine.io import attributes

    a = attributes(res / "sims" / f"{FAILING_CASE}.h5")
    assert a["status"] == "failed"
    reason = a["reason"]
    assert "parabolicity" in reason or "ill-posed" in reason
    with open(res / "tables" / "metrics.csv") as f:
        metrics = {r["case"]: r for r in csv.DictReader(f)}
    assert metrics[FAILING_CASE]["status"] == "failed" and metrics[FAILING_CASE]["reason"] == reason
    log = (res / "logs" / "figures" / "ch2_figure5.log").read_text()
    assert FAILING_CASE in log
    with open(res / "tables" / "headline.csv") as f:
        s2a = [r for r in csv.DictReader(f) if r["id"] == "S2a" and "3R" in r["quantity"]]
    assert any(r["verdict"] == "not computed" for r in s2a)
    assert FAILING_CASE in (res / "tables" / "headline.md").read_text()


def test_second_run_does_nothing(workdir):
    out = smk(workdir, "-n").stdout
    assert "Nothing to be done" in out


def test_plotting_change_reruns_no_simulation(workdir):
    """Editing the plotting library re-runs figures, no simulation (nor table)."""
    for path in (workdir / "src" / "geldp" / "plotting" / "paper.py",):
        original, st = path.read_text(), path.stat()
        try:
            path.write_text(original + "\n# cosmetic edit\n")
            out = smk(workdir, "-n").stdout
        finally:
            path.write_text(original)
            os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))
        stats = dry_run_jobs(out)
        assert "simulate" not in stats and "tables" not in stats and "headline" not in stats, out
        assert sum(1 for r in stats if r.startswith("plot_")) == 8, out
    assert "Nothing to be done" in smk(workdir, "-n").stdout


def test_one_case_parameter_reruns_only_that_case(workdir, tmp_path):
    cfg = wfutil.small_config(s1_5M={"n_gel": 14})
    path = tmp_path / "changed.yaml"
    path.write_text(yaml.safe_dump(cfg))
    stats = dry_run_jobs(smk(workdir, "-n", "--configfile", str(path)).stdout)
    assert stats["simulate"] == 1
    assert "plot_model1" not in stats and "plot_ch2_figure3" not in stats
    assert stats["plot_ch2_figure1"] == 1 and stats["headline"] == 1


def test_bad_input_fails_the_rule(workdir, tmp_path):
    cfg = wfutil.small_config(s3_1M={"n_gel": 1})  # outside its range: engine exit 2
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(cfg))
    proc = smk(workdir, "results/readings/physical/sims/s3_1M.h5", "--configfile", str(path), check=False)
    assert proc.returncode != 0
    assert not (workdir / "results/readings/physical" / "sims" / "s3_1M.h5").exists()
    # caught by the config check before any job (docs/reliability.md), in one line
    assert "config case_overrides.s3_1M.n_gel: 1 is out of range" in proc.stderr


def test_lint_and_report(workdir, tmp_path):
    """--lint and --report, and a dry run, of a finished run: the report, and no file under
    results/ changed (content or time): planning writes nothing (docs/reliability.md)."""
    before = wfutil.tree_state(workdir / "results")
    lint = smk(workdir, "--lint", check=False)
    assert "Congratulations" in lint.stdout + lint.stderr, lint.stdout + lint.stderr
    smk(workdir, "--report", str(tmp_path / "report.html"))  # not into the shared run's results/
    html = (tmp_path / "report.html").read_text()
    assert "Verdict:" in html and "reproduced" in html
    assert "Nothing to be done" in smk(workdir, "-n").stdout
    assert wfutil.tree_state(workdir / "results") == before


def test_a_dry_run_of_a_fresh_copy_leaves_no_results(tmp_path):
    d = wfutil.copy_workflow(tmp_path / "wf", wfutil.small_config())
    planned = dry_run_jobs(smk(d, "-n").stdout)
    assert planned.get("simulate") == len(wfutil.SMALL_CASES), planned
    assert not (d / "results").exists()


def test_the_report_refuses_outputs_that_are_not_current(workdir, tmp_path):
    """`snakemake --report` (as a command: it checks its own command line) under a configuration
    whose headline is not the one on disk refuses in one line and writes no report; with
    --report-after-run it would re-make them first."""
    report = tmp_path / "report.html"
    proc = smk(workdir, "--report", str(report), "--config", "analysis={release_threshold: 0.02}", check=False,
               process=True)
    lines = [x for x in (proc.stdout + proc.stderr).splitlines() if x.startswith("geldp:")]
    assert proc.returncode != 0 and not report.exists(), proc.stdout + proc.stderr
    assert len(lines) == 1 and "not current" in lines[0] and "headline" in lines[0], lines


def test_a_figure_drawn_in_a_worker_is_the_one_drawn_in_a_thread(workdir, tmp_path):
    """A worker process (forked from the pool's forkserver, geldp.pipeline.pool) draws the pixels
    a job's thread draws: the same settings, fonts and code in either place."""
    import numpy as np
    from PIL import Image

    from geldp.pipeline import jobs, pool

    cfg = yaml.safe_load((workdir / "config" / "config.yaml").read_text())
    name = "ch2_figure3"  # log axes, legends, mathtext in labels, ticks and legend entries
    spec = cfg["figures"][name]
    cases = list(dict.fromkeys([*spec["cases"], *([spec["profile_case"]] if spec.get("profile_case") else [])]))
    kwargs = dict(name=name, sims=[str(workdir / "results/readings/physical" / "sims" / f"{c}.h5") for c in cases], spec=spec,
                  analysis=cfg["analysis"], dpi=cfg["plot"]["dpi"], png_meta={}, pdf_meta={})
    pixels = {}
    for where, n in (("thread", 0), ("worker", 2)):
        pool.configure(n)
        try:
            png = tmp_path / f"{where}.png"
            log = pool.call(jobs.draw_figure, png=str(png), pdf=str(tmp_path / f"{where}.pdf"), **kwargs)
            assert ("drawn in a worker process" if where == "worker" else "drawn in the job's thread") in log
            pixels[where] = np.asarray(Image.open(png).convert("RGB"))
        finally:
            pool.configure(0)
            pool.shutdown()
    assert pixels["thread"].shape == pixels["worker"].shape
    assert (pixels["thread"] == pixels["worker"]).all()


def test_every_cause_is_what_its_counterfactual_gives(workdir):
    """Each cause the headline reports from a counterfactual run is re-run here from scratch (the
    engine, with the options the run's file records) and judged by the same criterion: the
    outcome is the one the cause states."""
    import json

    from geldp.engine.io import attributes, load
    from geldp.study import claims as C
    from geldp.study import headline as H
    from geldp.study.runs import run

    res = workdir / "results/readings/physical"
    head = json.loads((res / "tables" / "headline.json").read_text())
    cfg = yaml.safe_load((workdir / "config" / "config.yaml").read_text())
    results = {p.stem: load(p) for p in (res / "sims").glob("*.h5") if "@" not in p.stem}
    estimates = json.loads((res / "parameters.json").read_text())
    tried = [(row, t) for row in head["rows"] for t in row.get("causes") or () if t.get("kind") == "counterfactual"]
    assert tried, "no cause of the small configuration came from a counterfactual run"
    rerun: dict[str, dict] = {}
    for run_name in head["counterfactual_runs"]:
        case, name = run_name.split("@")
        params = attributes(res / "sims" / f"{run_name}.h5")["params"]
        rerun.setdefault(name, {})[case] = run(case, params).as_dict()
    evs = H.counterfactual_evidence(results, rerun, estimates, cfg["figures"], cfg["headline"], cfg["analysis"])
    for row, t in tried:
        again = H.row_of(C.entry(row["key"]), evs[t["counterfactual"]][1])
        assert (again["verdict"], again["ours"]) == (t["verdict"], t["ours"]), (row["key"], t, again["verdict"])
