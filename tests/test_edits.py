"""docs/pipeline.md's "Which edits re-run what", row by row: in the finished small run (in
place: a copy elsewhere has other absolute library inputs and re-runs everything), each kind
of edit is made, the dry run's jobs are compared with what the row says, and the edit is
undone (content and time). A row of the table that no check here covers fails the first
test; a job the row does not name fails its row."""

from __future__ import annotations

import json
import os
import re
import time

import pytest
import wfutil

pytestmark = pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp CLI not installed")

# the kinds of job of the small configuration's default target
SIMS = {"simulate", "counterfactual"}
CHECKS = {"check_simulation"}
ESTIMATES = {"parameters", "parameter_table"}
TABLES = {"tables", "provenance"}
HEADLINE = {"headline", "readings_headline"}
DOCUMENT = {"captions", "reproduction", "dashboard"}
TARGETS = {"all"}


def _figures(planned):
    return {r for r in planned if r.startswith("plot_")}


def _planned(d, *args) -> dict[str, int]:
    return wfutil.dry_run_jobs(wfutil.smk(d, "-n", *args).stdout)


def _cfg(**top) -> list[str]:
    """--config arguments (Snakemake merges a nested value into the configuration)."""
    return ["--config", *(f"{k}={json.dumps(v)}" for k, v in top.items())]


class _Edit:
    """A comment appended to a library file (Snakemake compares a small input's checksum, not
    only its time) and newer than every output, undone on exit."""

    def __init__(self, d, rel):
        self.path = d / rel

    def __enter__(self):
        self.data, self.stat = self.path.read_bytes(), self.path.stat()
        self.path.write_bytes(self.data + b"\n# an edit\n")
        os.utime(self.path, (time.time() + 5, time.time() + 5))

    def __exit__(self, *exc):
        self.path.write_bytes(self.data)
        os.utime(self.path, ns=(self.stat.st_atime_ns, self.stat.st_mtime_ns))


def _engine(d):
    planned_before = _planned(d, "--rerun-triggers", "mtime", *_cfg(track_engine_sources=True))
    assert not SIMS & set(planned_before), planned_before  # the edit, not the key, re-runs them
    with _Edit(d, "src/geldp/engine/model.py"):
        planned = _planned(d, "--rerun-triggers", "mtime", *_cfg(track_engine_sources=True))
    assert planned["simulate"] == len(wfutil.SMALL_CASES) and planned["counterfactual"] >= 1, planned
    assert {*CHECKS, *TABLES, *HEADLINE, *DOCUMENT} <= set(planned) and len(_figures(planned)) == 8, planned


def _overrides(d):
    cfg = wfutil.small_config()
    planned = _planned(d, *_cfg(overrides={**cfg["overrides"], "rtol": 1.0e-6}))
    assert planned["simulate"] == len(wfutil.SMALL_CASES) and len(_figures(planned)) == 8, planned
    assert {*CHECKS, *TABLES, *HEADLINE} <= set(planned), planned
    one = _planned(d, *_cfg(case_overrides={**cfg["case_overrides"], "s1_5M": {"rtol": 1.0e-6}}))
    assert one["simulate"] == 1 and {*CHECKS, *TABLES, *HEADLINE} <= set(one), one
    shows = {f"plot_{f}" for f, cases in wfutil.SMALL_FIGURES.items() if "s1_5M" in cases}
    assert _figures(one) == shows, one


def _reading_options(d):
    planned = _planned(d, *_cfg(reading_options={wfutil.READING: {"overrides": {"rtol": 1.0e-6}}}))
    assert planned["simulate"] == len(wfutil.SMALL_CASES), planned
    assert {*CHECKS, *TABLES, *HEADLINE} <= set(planned), planned


def _plot_and_label(d):
    for args, extra in ((_cfg(plot={"dpi": 120}), set()),
                        (_cfg(reading_options={wfutil.READING: {"label": "a new label"}}), HEADLINE)):
        planned = _planned(d, *args)
        assert len(_figures(planned)) == 8, (args, planned)
        assert set(planned) - _figures(planned) <= DOCUMENT | TARGETS | extra, (args, planned)


def _plotting_code(d):
    with _Edit(d, "src/geldp/plotting/common.py"):
        planned = _planned(d)
    assert len(_figures(planned)) == 8 and set(planned) - _figures(planned) <= DOCUMENT | TARGETS, planned


def _rendering_code(d):
    for rel in ("src/geldp/pipeline/render.py", "src/geldp/pipeline/tables.py"):
        with _Edit(d, rel):
            planned = _planned(d)
        assert {"tables", "headline", "parameter_table"} <= set(planned), (rel, planned)
        assert set(planned) <= TABLES | HEADLINE | ESTIMATES | DOCUMENT | TARGETS, (rel, planned)


def _figure_entry(d):
    cfg = wfutil.small_config()
    spec = dict(cfg["figures"]["ch2_figure1"])
    planned = _planned(d, *_cfg(figures={"ch2_figure1": {**spec, "cases": ["s1_1M"]}}))
    assert _figures(planned) == {"plot_ch2_figure1"} and not SIMS & set(planned), planned
    added = _planned(d, *_cfg(figures={"ch2_figure1": {**spec, "cases": [*spec["cases"], "s1_2M"]}}))
    assert added["simulate"] == 1 and "plot_ch2_figure1" in added, added


def _headline(d):
    cfg = wfutil.small_config()
    tol = {**cfg["headline"]["tolerance"], "approximate": 0.31}
    planned = _planned(d, *_cfg(headline={**cfg["headline"], "tolerance": tol}))
    assert "headline" in planned and set(planned) <= HEADLINE | DOCUMENT | TARGETS, planned
    more = _planned(d, *_cfg(headline={**cfg["headline"], "counterfactuals": ["inlet_flux", "mixing_stress"]}))
    assert more.get("counterfactual", 0) >= 1 and not {"simulate"} & set(more), more
    assert set(more) <= HEADLINE | DOCUMENT | TARGETS | {"counterfactual"}, more


def _claims_code(d):
    for rel in ("src/geldp/study/claims.py", "src/geldp/study/headline.py"):
        with _Edit(d, rel):
            planned = _planned(d)
        assert "headline" in planned and set(planned) <= HEADLINE | ESTIMATES | DOCUMENT | TARGETS, (rel, planned)


def _study_section(d):
    for key in ("sensitivity", "benchmark", "stress", "calibration"):
        cfg = wfutil.small_study_config()[key] if key != "calibration" else wfutil.small_config()["calibration"]
        changed = {**cfg, "max_wall_time": 7.0} if key == "stress" else cfg
        assert "Nothing to be done" in wfutil.smk(d, "-n", *_cfg(**{key: changed})).stdout, key


# the table's first column -> its check
ROWS = {
    "`src/geldp/engine/` (config `track_engine_sources: true`)": _engine,
    "`overrides`, or a case's `case_overrides`": _overrides,
    "a reading's `reading_options` entry": _reading_options,
    "`plot.dpi`, `plot.dpi_other_readings`, a reading's `label`": _plot_and_label,
    "`src/geldp/plotting/`": _plotting_code,
    "`src/geldp/pipeline/{render,tables}.py`": _rendering_code,
    "a figure's `figures.<label>` entry": _figure_entry,
    "`headline:`": _headline,
    "`src/geldp/study/claims.py`, `headline.py`": _claims_code,
    "a study's section (`sensitivity`, `benchmark`, `stress`, `calibration`)": _study_section,
}


def _table_rows() -> list[str]:
    text = (wfutil.ROOT / "docs" / "pipeline.md").read_text()
    table = text.split("## Which edits re-run what", 1)[1].split("\n## ", 1)[0]
    return [m.group(1).strip() for m in re.finditer(r"^\| (.+?) \| .+ \|$", table, re.M)
            if m.group(1).strip() not in ("edit", "---")]


def test_every_row_of_the_table_has_a_check():
    assert _table_rows() == list(ROWS)


@pytest.mark.parametrize("row", list(ROWS))
def test_an_edit_re_runs_what_its_row_says(clean_run, row):
    ROWS[row](clean_run)
    assert "Nothing to be done" in wfutil.smk(clean_run, "-n").stdout  # the edit undone
