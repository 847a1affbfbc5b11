"""A result is used only if it is the planned one: the case and every resolved option stored
in a file are compared with the configuration's plan by the start-up pass and by every reader
(check job, tables, figures, headline, provenance); a file of another case or of other options
is quarantined and re-made, with one line naming the differing keys (docs/reliability.md)."""

from __future__ import annotations

import csv
import shutil
import subprocess
import sys

import pytest
import wfutil
import yaml

from geldp.engine.io import attributes, load
from geldp.pipeline import integrity, jobs

TARGETS = ("results/tables/headline.csv", "results/tables/metrics.csv", "results/tables/provenance.csv")


def _metrics(d) -> dict[str, dict]:
    with open(d / "results" / "tables" / "metrics.csv", newline="") as f:
        return {row["case"]: row for row in csv.DictReader(f)}


def _headline(d, claim: str, number: str) -> str:
    with open(d / "results" / "tables" / "headline.csv", newline="") as f:
        return next(r["ours"] for r in csv.DictReader(f) if r["id"] == claim and number in r["quantity"])


@pytest.fixture(scope="module")
def plan_run(tmp_path_factory):
    """The small configuration, every target, from scratch (its own copy: the tests here plant files)."""
    d = tmp_path_factory.mktemp("plan")
    wfutil.copy_workflow(d, wfutil.small_config())
    wfutil.smk(d)
    return d


def _rerun(d, *args) -> str:
    proc = wfutil.smk(d, *args)
    return proc.stdout + proc.stderr


def test_a_result_of_another_case_is_remade(plan_run):
    d = plan_run
    sims = d / "results" / "sims"
    before = _headline(d, "S1a", "1 M")
    shutil.copy(sims / "s1_5M.h5", sims / "s1_1M.h5")  # a valid file, of the wrong case
    out = _rerun(d)
    line = next(x for x in out.splitlines() if x.startswith("integrity: results/sims/s1_1M.h5"))
    assert "holds case 's1_5M', planned 's1_1M'" in line and "it will be re-made" in line, out
    assert load(sims / "s1_1M.h5")["case"] == "s1_1M"
    assert {"s1_1M", "s1_5M"} <= set(_metrics(d)) and _headline(d, "S1a", "1 M") == before
    # the file was made by this workflow (under the plan of s1_5M): re-made, no copy kept
    assert "a copy is kept" not in line


def test_a_result_made_by_hand_with_other_options_is_quarantined_and_remade(plan_run, tmp_path):
    d = plan_run
    sims = d / "results" / "sims"
    before = _headline(d, "S1a", "1 M")
    planned = attributes(sims / "s1_1M.h5")["params"]
    other = tmp_path / "other.h5"
    sets = [f"{k}={planned[k]}" for k in ("n_gel", "n_supernatant", "n_output")] + ["acid_fraction=0.03"]
    args = ["simulate", "s1_1M", *[a for s in sets for a in ("--set", s)], "--out", str(other), "--quiet"]
    subprocess.run([sys.executable, "-m", "geldp", *args], check=True, capture_output=True)
    shutil.copy(other, sims / "s1_1M.h5")
    out = _rerun(d)
    line = next(x for x in out.splitlines() if x.startswith("integrity: results/sims/s1_1M.h5"))
    assert "other options than planned: acid_fraction = 0.03 (planned 0.006)" in line, line
    assert "no plan of this workflow made it: a copy is kept as results/quarantine/s1_1M.h5." in line, line
    assert _headline(d, "S1a", "1 M") == before and attributes(sims / "s1_1M.h5")["params"] == planned
    assert len(list((d / "results" / "quarantine").glob("s1_1M.h5.*"))) == 1


def test_results_of_another_configuration_are_remade_without_snakemake_metadata(plan_run):
    d = plan_run
    shutil.rmtree(d / ".snakemake")
    other = d / "other.yaml"  # the small configuration with another tolerance
    other.write_text(yaml.safe_dump({**wfutil.small_config(), "overrides": {**wfutil.small_config()["overrides"],
                                                                         "rtol": 1.0e-6}}))
    out = _rerun(d, *TARGETS, "--configfile", str(other))  # explicit targets: the results are not targets
    assert "Nothing to be done" not in out
    for path in (d / "results" / "sims").glob("*.h5"):
        assert attributes(path)["params"]["rtol"] == 1e-6, path
    with open(d / "results" / "tables" / "provenance.csv", newline="") as f:
        assert len(list(csv.DictReader(f))) == len(wfutil.SMALL_CASES)
    shutil.rmtree(d / ".snakemake")  # back to the small configuration: every result is re-made
    out = _rerun(d)
    assert sum("rtol = 1e-06 (planned 1e-05)" in x for x in out.splitlines()) == len(wfutil.SMALL_CASES), out
    assert not list((d / "results" / "quarantine").glob("s3_5M.h5.*"))  # results of a known plan: no copies


def test_changing_only_the_label_redraws_the_figures(plan_run):
    planned = wfutil.dry_run_jobs(wfutil.smk(plan_run, "-n", "--config", "run_label=a new label").stdout)
    assert sum(n for rule, n in planned.items() if rule.startswith("plot_")) == 8, planned
    assert not any(rule.startswith(("simulate", "check")) for rule in planned), planned


def test_readers_refuse_a_file_swapped_after_the_start(tmp_path, plan_run):
    src = plan_run / "results" / "sims"
    sims = tmp_path / "results" / "sims"
    sims.mkdir(parents=True)
    shutil.copy(src / "s1_5M.h5", sims / "s1_1M.h5")
    plan = {"s1_1M": {"case": "s1_1M", "params": attributes(src / "s1_1M.h5")["params"]}}
    with pytest.raises(integrity.PlanMismatch, match="holds case 's1_5M', planned 's1_1M'"):
        jobs.load_results([sims / "s1_1M.h5"], plan)
    with pytest.raises(integrity.PlanMismatch):
        integrity.check_case("s1_1M", sims / "s1_1M.h5", "marker", tmp_path / "c.json", tmp_path / "c.log",
                             planned=plan["s1_1M"])
    assert not (tmp_path / "c.json").exists()
