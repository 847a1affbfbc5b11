"""Readings side by side (config readings, reading_options; docs/readings.md): each reading's
results in its own folder, never written by another; the headline with a column group per
reading; one reading re-made alone; config/calibrated.yaml is what `snakemake calibrate` writes."""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path

import pytest
import wfutil
import yaml

from geldp.engine.io import attributes
from geldp.pipeline import render
from geldp.pipeline.readings import from_config

READINGS = ["physical", "calibrated"]
pytestmark = pytest.mark.xdist_group("readings")  # one worker makes the two-reading run


@pytest.fixture(scope="module")
def two_readings(tmp_path_factory):
    d = tmp_path_factory.mktemp("readings")
    cfg = wfutil.small_config()
    cfg["readings"] = list(READINGS)
    wfutil.copy_workflow(d, cfg)
    wfutil.smk(d, "all", "figures")  # `all` draws the default reading's figures, `figures` every reading's
    return d


def _files(d: Path, reading: str) -> dict[str, int]:
    root = d / "results" / "readings" / reading
    return {str(p.relative_to(root)): p.stat().st_mtime_ns for p in root.rglob("*") if p.is_file()}


def test_each_reading_has_its_own_results(two_readings):
    d = two_readings
    for reading in READINGS:
        sim = d / "results" / "readings" / reading / "sims" / "s1_1M.h5"
        params = attributes(sim)["params"]
        assert params["mixing_prefactor"] == (3998.63 if reading == "calibrated" else 0.0), reading
        assert (d / "results" / "readings" / reading / "figures" / "ch2_figure1.png").stat().st_size > 5000
        head = json.loads((d / "results" / "readings" / reading / "tables" / "headline.json").read_text())
        assert head["reading"] == reading and head["rows"]
    # the calibrated reading's own release threshold (its analysis), the physical one the config's
    metrics = {r: list(csv.DictReader(open(d / "results" / "readings" / r / "tables" / "metrics.csv"))) for r in READINGS}
    assert metrics["physical"][0].keys() == metrics["calibrated"][0].keys()


def test_the_headline_has_a_column_group_per_reading(two_readings):
    d = two_readings
    rows = list(csv.DictReader(open(d / "results" / "tables" / "headline.csv")))
    assert {"id", "quantity", "paper", "physical_ours", "physical_verdict", "calibrated_ours",
            "calibrated_verdict"} <= set(rows[0])
    for reading in READINGS:  # the side-by-side table is the readings' own headlines, cell for cell
        own = list(csv.DictReader(open(d / "results" / "readings" / reading / "tables" / "headline.csv")))
        assert [r["verdict"] for r in own] == [r[f"{reading}_verdict"] for r in rows]
        assert [r["ours"] for r in own] == [r[f"{reading}_ours"] for r in rows]
    claims = list(csv.DictReader(open(d / "results" / "tables" / "readings.csv")))
    assert [c["id"] for c in claims][:2] == ["P1", "P2"] and set(READINGS) <= set(claims[0])
    md = (d / "results" / "tables" / "readings.md").read_text()
    for reading in READINGS:
        assert f"* {reading} (" in md and "grid gel/supernatant cells" in md
    assert (d / "results" / "figures" / "dashboard.png").stat().st_size > 10000


def test_the_captions_show_the_verdicts_of_each_figures_reading(two_readings):
    from jinja2 import Environment

    text = (two_readings / "results" / "report" / "captions" / "ch2_figure1.rst").read_text()
    env = Environment(trim_blocks=True, lstrip_blocks=True)  # as Snakemake renders captions
    shown = {}
    for reading in READINGS:
        snakemake = type("S", (), {"wildcards": type("W", (), {"reading": reading})})
        shown[reading] = env.from_string(text).render(snakemake=snakemake)
        assert f"Reading **{reading}**" in shown[reading]
    assert shown["physical"] != shown["calibrated"]


def test_deleting_one_readings_results_remakes_only_that_reading(two_readings):
    """The plan once one reading's folder is gone (moved aside for the dry run, then back): every
    file of that reading made again, by its own jobs and the side-by-side ones, none of the
    other reading's (what each job writes: test_each_reading_has_its_own_results)."""
    import re

    d = two_readings  # (in place: a copy elsewhere has other absolute library inputs)
    folder = d / "results" / "readings" / "calibrated"
    before = _files(d, "calibrated")
    aside = d / "calibrated-aside"
    folder.rename(aside)
    try:
        proc = wfutil.smk(d, "-n", "all", "figures")
        out = proc.stdout + proc.stderr
    finally:
        aside.rename(folder)
    files = {f.strip() for line in out.splitlines() if line.strip().startswith(("output:", "log:"))
             for f in line.strip().split(":", 1)[1].split(",")}
    jobs = re.findall(r"^\s*(?:local)?rule (\w+):", out, re.M)
    assert not [f for f in files if f.startswith("results/readings/physical/")], files
    remade = {f.removeprefix("results/readings/calibrated/") for f in files}
    # every file back (the simulations' records of what they made are written beside their results)
    assert {f for f in before if not f.startswith("plans/")} <= remade, sorted(set(before) - remade)
    assert jobs.count("simulate") == len(wfutil.SMALL_CASES)
    assert "reading=physical" not in out


def test_one_readings_figures_target(two_readings):
    planned = wfutil.dry_run_jobs(wfutil.smk(two_readings, "-n", "-F", "figures_calibrated").stdout)
    assert planned["simulate"] == len(wfutil.SMALL_CASES)
    assert sum(n for r, n in planned.items() if r.startswith("plot_")) == 8


def test_a_reading_runs_on_top_of_the_registry_and_the_user_overrides():
    cfg = wfutil.base_config()
    cfg["overrides"] = {"solver": "scipy_bdf"}
    cal = from_config(cfg)["calibrated"]
    opts = cal.options("s2_R3.00", cfg)
    assert opts["scale_copper_diffusivity"] is True and opts["scaled_copper_diffusivities"] == "gel"  # base
    assert opts["nu_dp"] == 3434.95 and opts["n_gel"] == 128  # its constants and its grid
    assert opts["solver"] == "scipy_bdf"  # the user's overrides apply to every reading
    assert cal.analysis_config(cfg)["release_threshold"] == 0.0614193
    assert from_config(cfg)["physical"].options("s2_R3.00", {"overrides": {}}) == {}


# --- config/calibrated.yaml is what `snakemake calibrate` writes --------------------------
def _fitted(reading_yaml: dict) -> dict:
    spec = dict(reading_yaml["reading_options"]["calibrated"])
    return {k: spec[k] for k in ("label", "base", "overrides", "analysis", "fitted")}


def test_the_calibration_writes_a_reading():
    """The writer's output is a reading of the pipeline: label, base, constants (6 digits)."""
    text = render.calibrated_reading("scale_copper_gel", {"mixing_prefactor": 3999.990123, "perm_b": 203106000.4,
                                                          "nu_dp": 3427.8712, "max_volume_change": 1000.0}, 0.06142249)
    fitted = _fitted(yaml.safe_load(text))
    assert fitted["base"] == "scale_copper_gel" and fitted["overrides"]["nu_dp"] == 3427.87
    assert fitted["analysis"] == {"release_threshold": 0.0614225}
    assert fitted["overrides"]["perm_b"] == 2.03106e8


@pytest.mark.skipif(not os.environ.get("GELDP_CALIBRATED_READING"),
                    reason="set GELDP_CALIBRATED_READING to the calibrated_reading.yaml of a `snakemake calibrate` "
                           "run (CI does)")
def test_config_calibrated_yaml_is_what_calibrate_writes():
    written = yaml.safe_load(Path(os.environ["GELDP_CALIBRATED_READING"]).read_text())
    shipped = yaml.safe_load((wfutil.ROOT / "config" / "calibrated.yaml").read_text())
    assert _fitted(shipped) == _fitted(written)
