"""Determinism: two runs of the workflow from scratch give the same numbers in every table
(to 1e-12; the solver's wall-clock time is a measurement and is left out)."""

import pytest
import wfutil

pytestmark = pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp CLI not installed")


def test_two_runs_from_scratch_identical_tables(tmp_path_factory, tmp_path):
    first = wfutil.clean_run(tmp_path_factory)
    second = wfutil.copy_workflow(tmp_path / "second", wfutil.small_config())
    # the second run makes only the tables (its simulations from scratch, no figures)
    wfutil.smk(second, "tables", "headline", "parameter_table", "provenance")
    compared = 0
    for name in wfutil.TABLES:
        a, b = first / "results" / name, second / "results" / name
        assert b.exists(), name
        assert wfutil.table_differences(a, b) == [], name
        compared += len(wfutil.read_table(a))
    assert compared > 500  # rows compared (time series and profiles included)
    # and the only columns left out are timings
    header = (first / "results" / "tables" / "metrics.csv").read_text().splitlines()[0].split(",")
    assert [c for c in header if wfutil.TIMING_COLUMNS.search(c)] == ["solver_wall_s"]
