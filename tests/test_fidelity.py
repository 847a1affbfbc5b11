"""The fidelity study (geldp.study.fidelity, geldp.study.scans) and its pipeline targets (fast: coarse grids)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import wfutil
import yaml

from geldp.engine.parameters import Parameters
from geldp.study import analysis as A
from geldp.study import claims as C
from geldp.study import fidelity as F
from geldp.study import headline as R
from geldp.study import scans as Sc
from geldp.study.runs import estimates, run

ROOT = Path(__file__).resolve().parents[1]
COARSE = {"n_gel": 12, "n_supernatant": 24, "n_output": 81}
ANALYSIS = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())["analysis"]


def test_every_reading_is_valid_engine_input():
    for reading in F.CHOICES.values():
        resolved = Parameters(dict(reading.overrides)).as_dict()  # raises on an unknown key or a value out of range
        for key, value in reading.overrides.items():  # each override is what the engine then runs with
            assert resolved[key] == value, (reading.name, key, resolved[key], value)


def test_config_readings_and_scans_exist():
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())["sensitivity"]
    for name in cfg["readings"]:
        assert name in F.CHOICES
    from geldp.engine.cases import CASES

    assert set(cfg["cases"]) <= set(CASES)
    for spec in cfg["scans"].values():
        assert spec.get("base", "default") in F.CHOICES
        for target in spec["targets"]:
            assert target in C.scan_targets()


def test_the_pipeline_as_printed_reading_is_the_registry_one():
    from wfutil import base_config

    from geldp.pipeline.readings import from_config

    reading = from_config(base_config())["as_printed"]
    assert reading.options("s1_1M", {"overrides": {}}) == F.AS_PRINTED
    assert F.matching_reading(reading.options(None, {"overrides": {}})) == "as_printed"
    assert F.matching_reading({}) == "default"
    assert F.matching_reading({"mixing_prefactor": "auto"}) == "mixing_table_units"


def _series_result(copper, acid=None, inflow=None, **params):
    s = {"copper_total": np.asarray(copper, float)}
    if acid is not None:
        s["acid_total"] = np.asarray(acid, float)
        s["acid_net_inflow"] = np.asarray(inflow if inflow is not None else np.zeros(len(acid)), float)
    return {"status": "ok", "series": s, "params": {"model": "II", "scenario": 1, **params}}


def test_mass_drift_definitions():
    d = A.mass_drift(_series_result([1.0, 1.0, 1.1], acid=[2.0, 3.0, 4.0], inflow=[0.0, 1.0, 2.0]))
    assert d["copper"] == pytest.approx(0.1)
    assert d["acid"] == pytest.approx(0.0)
    d = A.mass_drift(_series_result([1.0, 1.0], acid=[0.0, 0.0]))  # 0 M: nothing to conserve
    assert math.isnan(d["acid"])
    # open systems: Model I, Scenario 3 with outflow at the top
    assert math.isnan(A.mass_drift({**_series_result([1.0, 2.0]), "params": {"model": "I"}})["copper"])
    assert math.isnan(A.mass_drift(_series_result([1.0, 0.5], scenario=3, outlet_condition="outflow"))["copper"])


def test_crossing_and_account():
    assert Sc.crossing([0, 1, 2], [0.0, 1.0, 2.0], 1.5) == pytest.approx(1.5)
    assert Sc.crossing([0, 1, 2], [0.0, 1.0, 2.0], 5.0) is None
    rows = [{"option": "x", "value": v, "base_value": 1.0, "target": "S1c 1M", "paper": 0.44,
             "metric": m, "status": "ok", "reason": "", "base": "default"}
            for v, m in ((0.0, 0.2), (1.0, 0.3), (2.0, 0.6))]
    (acc,) = Sc.closest_account(rows, 0.1)
    assert acc["crossing"] == pytest.approx(1.0 + 0.14 / 0.3)
    assert acc["at_default"] == pytest.approx(0.3)
    assert "reproduces" in acc["account"]
    rows[2]["metric"] = 0.4
    (acc,) = Sc.closest_account(rows, 0.1)
    assert acc["crossing"] is None and acc["best_value"] == 2.0 and "no scanned" in acc["account"]


def test_failed_run_is_a_marker_with_the_engine_class():
    r = run("s2_R3.00", {**COARSE, "nu_dp_mode": "constant"}).as_dict()
    assert r["status"] == "failed"
    assert r["category"] == "ill-posed"
    assert r["reason"].startswith("ill-posed: ")


def test_literal_interface_does_not_conserve_copper():
    ok = run("s1_1M", {**COARSE, "t_end": 0.3}).as_dict()
    bad = run("s1_1M", {**COARSE, "t_end": 0.3, "interface_flux_scaling": "literal"}).as_dict()
    assert A.mass_drift(ok)["copper"] < 1e-8
    assert A.mass_drift(bad)["copper"] > 1e-3


def test_reading_summary_uses_the_headline_logic():
    cfg = wfutil.base_config()
    cases = ["s1_1M", "s1_5M"]
    results = {c: run(c, {**COARSE, "mixing_prefactor": 0.0}).as_dict() for c in cases}
    summ = F.reading_summary("mixing_table_units", results, estimates({}), cfg["figures"], cfg["headline"], cfg["analysis"])
    ids = {r["id"] for r in summ["rows"]}
    assert {"P1", "S1a", "S1c", "S3a"} <= ids
    assert summ["numbers"]["S1c 1M"]["verdict"] in (R.REPRODUCED, R.DIFFERS)
    assert summ["numbers"]["S2a 3R"]["verdict"] == R.NOT_COMPUTED  # not simulated here
    assert summ["max_copper_drift"] < 1e-6
    (row,) = F.table_rows([summ], active="mixing_table_units")
    assert row["reading"] == "mixing_table_units (active config)"
    assert row["conservation"].startswith("conserved")
    diff = F.differences(summ["rows"], [summ], [], 1e-6)
    assert all(d["verdict"] != R.REPRODUCED for d in diff)
    assert any(d["id"] == "S2a" for d in diff)


def test_analysis_scan_reuses_one_run():
    rows = Sc.scan("analysis.release_threshold", [0.01, 0.1], ["S1a 1M"], {**COARSE, "t_end": 1.0}, ANALYSIS)
    assert [r["value"] for r in rows] == [0.01, 0.1]
    assert rows[0]["metric"] > rows[1]["metric"] > 0  # a lower threshold is reached later


def test_recommend_skips_non_conserving_and_failing():
    base = {"failures": {}, "max_copper_drift": 0.0, "max_acid_drift": 0.0}
    a = {**base, "reading": "default", "n_reproduced": 10}
    b = {**base, "reading": "mixing_table_units", "n_reproduced": 12}
    c = {**base, "reading": "interface_literal", "n_reproduced": 20, "max_copper_drift": 1.0}
    d = {**base, "reading": "nu_dp_constant", "n_reproduced": 30, "failures": {"x": {}}}
    assert F.recommend([a, b, c, d]) == "mixing_table_units"


def test_sensitivity_target_dry_run(tmp_path):
    from wfutil import copy_workflow, dry_run_jobs, smk

    copy_workflow(tmp_path)
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())["sensitivity"]
    stats = dry_run_jobs(smk(tmp_path, "-n", "sensitivity").stdout)
    assert stats["fidelity_reading"] == len(cfg["readings"])
    assert stats["fidelity_scan"] == len(cfg["scans"])
    assert stats["fidelity_table"] == 1 and stats["headline"] == 1
    # the as-printed reading is one of the pipeline's: the whole pipeline under it alone
    stats = dry_run_jobs(smk(tmp_path, "-n", "--config", "readings=[as_printed]").stdout)
    assert stats["simulate"] == 21 and stats["headline"] == 1
