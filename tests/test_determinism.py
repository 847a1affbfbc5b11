"""Determinism: two runs of the workflow from scratch give byte-identical tables (the
solver's wall-clock times are measurements of the machine and live in their own table,
results/tables/timings.csv, which is the only one left out).

The two runs are the session's shared ones: the uninterrupted ``clean_run`` and
``resumed_run``, the same configuration from scratch in another folder, interrupted twice
(SIGINT, SIGKILL) and resumed in three Snakemake processes, so its simulations ran in another
order and in other processes (tests/wfutil.py)."""

import pytest
import wfutil

pytestmark = pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp CLI not installed")


def test_two_runs_from_scratch_identical_tables(clean_run, resumed_run):
    first, second = clean_run, resumed_run.dir
    compared = 0
    for name in wfutil.TABLES:
        a, b = first / wfutil.RESULTS / name, second / wfutil.RESULTS / name
        assert b.exists(), name
        assert wfutil.table_differences(a, b) == [], name
        assert a.read_bytes() == b.read_bytes(), f"{name} is not byte-identical"
        compared += len(wfutil.read_table(a))
    assert compared > 500  # rows compared (time series and profiles included)
    # no timing column is left in the results tables: they are in timings.csv
    header = (first / "results/readings/physical" / "tables" / "metrics.csv").read_text().splitlines()[0].split(",")
    assert not [c for c in header if wfutil.TIMING_COLUMNS.search(c)], header
    timing = (first / "results/readings/physical" / "tables" / "timings.csv").read_text().splitlines()[0].split(",")
    assert "integrator_wall_s" in timing
