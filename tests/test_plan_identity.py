"""A result is used only if it is the planned one: the case and every resolved option stored
in a file are compared with the configuration's plan by the planning pass and by every reader
(check job, tables, figures, headline, provenance); a file of another case or of other options
is re-made (a copy quarantined when no plan of this workflow made it), with one line naming the
differing keys (docs/reliability.md).

A finished run with planted files (another case, made by hand): tests/test_integrity.py."""

from __future__ import annotations

import csv
import shutil

import pytest
import wfutil
import yaml

from geldp.engine.io import attributes
from geldp.pipeline import integrity, jobs

TARGETS = ("results/readings/physical/tables/headline.csv", "results/readings/physical/tables/metrics.csv", "results/readings/physical/tables/provenance.csv")


def _metrics(d) -> dict[str, dict]:
    with open(d / "results/readings/physical" / "tables" / "metrics.csv", newline="") as f:
        return {row["case"]: row for row in csv.DictReader(f)}


def _headline(d, claim: str, number: str) -> str:
    with open(d / "results/readings/physical" / "tables" / "headline.csv", newline="") as f:
        return next(r["ours"] for r in csv.DictReader(f) if r["id"] == claim and number in r["quantity"])


def _rerun(d, *args) -> str:
    proc = wfutil.smk(d, *args)
    return proc.stdout + proc.stderr


def test_results_of_another_configuration_are_remade(clean_run, tmp_path):
    """A copy of the run (modification times kept), another tolerance for one case: that case is
    re-made, with Snakemake's records of the last run for explicit table targets (the results
    are not targets), and without them (.snakemake/ deleted) for a rule target (docs/reliability.md:
    Snakemake does not re-make a missing intermediate file for an up-to-date file target)."""
    d = tmp_path / "copy"
    shutil.copytree(clean_run, d, symlinks=True)
    cfg = wfutil.small_config()
    cfg["case_overrides"]["s1_1M"] = {"rtol": 1.0e-6}
    other = d / "other.yaml"
    other.write_text(yaml.safe_dump(cfg))
    runs = 1 + len(list((d / "results/readings/physical" / "sims").glob("s1_1M@*.h5")))
    # without .snakemake/, the default target: the case and its counterfactual runs are planned
    bare = tmp_path / "bare"
    shutil.copytree(d, bare, symlinks=True, ignore=shutil.ignore_patterns(".snakemake"))
    planned = wfutil.dry_run_jobs(wfutil.smk(bare, "-n", "--configfile", str(bare / "other.yaml")).stdout)
    assert planned.get("set_aside") == runs and planned.get("simulate") == 1, planned
    assert planned.get("counterfactual", 0) == runs - 1, planned
    out = _rerun(d, *TARGETS, "--configfile", str(other))
    assert "Nothing to be done" not in out, out
    assert "rtol = 1e-05 (planned 1e-06)" in out, out
    # an earlier plan of this workflow made it (a configuration change): one line, no alarm
    assert [x for x in out.splitlines() if x.startswith("plan: ")] == [
        x for x in out.splitlines() if "rtol = 1e-05 (planned 1e-06)" in x], out
    # the case, and its counterfactual runs (the same case with one choice changed, for the headline)
    assert [x for x in out.splitlines() if x.startswith("plan: ")][0].startswith(f"plan: {runs} result(s)")
    assert not [x for x in out.splitlines() if x.startswith("integrity:")], out
    assert attributes(d / "results/readings/physical" / "sims" / "s1_1M.h5")["params"]["rtol"] == 1e-6
    assert attributes(d / "results/readings/physical" / "sims" / "s1_5M.h5")["params"]["rtol"] == 1e-5  # the others are kept
    assert [r["case"] for r in csv.DictReader(open(d / "results/readings/physical" / "tables" / "provenance.csv"))] == \
        [r["case"] for r in csv.DictReader(open(clean_run / "results/readings/physical" / "tables" / "provenance.csv"))]
    assert "Nothing to be done" in wfutil.smk(d, *TARGETS, "--configfile", str(other), "-n").stdout


def test_changing_only_the_label_redraws_the_figures(clean_run):
    planned = wfutil.dry_run_jobs(wfutil.smk(clean_run, "-n", "--config",
                                             'reading_options={"physical": {"label": "a new label"}}').stdout)
    assert sum(n for rule, n in planned.items() if rule.startswith("plot_")) == 8, planned
    assert not any(rule.startswith(("simulate", "check")) for rule in planned), planned


def test_readers_refuse_a_file_swapped_after_the_start(tmp_path, clean_run):
    src = clean_run / "results/readings/physical" / "sims"
    sims = tmp_path / "results/readings/physical" / "sims"
    sims.mkdir(parents=True)
    shutil.copy(src / "s1_5M.h5", sims / "s1_1M.h5")
    plan = {"s1_1M": {"case": "s1_1M", "params": attributes(src / "s1_1M.h5")["params"]}}
    with pytest.raises(integrity.PlanMismatch, match="holds case 's1_5M', planned 's1_1M'"):
        jobs.load_results([sims / "s1_1M.h5"], plan)
    with pytest.raises(integrity.PlanMismatch):
        integrity.check_case("s1_1M", sims / "s1_1M.h5", "marker", tmp_path / "c.json", tmp_path / "c.log",
                             planned=plan["s1_1M"])
    assert not (tmp_path / "c.json").exists()

