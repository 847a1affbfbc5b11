# Shared definitions: cases, figures, options, library inputs, paths, the plan; no rules here.
import os
import re
import sys as _sys
from pathlib import Path

from geldp.engine import control as _control
from geldp.engine.cases import CASES
from geldp.pipeline import integrity as _integrity
from geldp.pipeline import jobs, pool as _pool, readings as _readings, runner as _runner, study_jobs
from geldp.pipeline.job import Job
from geldp.report import FIGURES
from geldp.study.claims import COUNTERFACTUALS

ROOT = Path(workflow.basedir)
PKG = ROOT / "src" / "geldp"
ENV = "../../envs/geldp.yaml"
# what each kind of job asks a cluster for (config cluster.resources; docs/cluster.md)
RESOURCES = config["cluster"]["resources"]
# the simulation, figure and study jobs' worker processes: in the main process of a local run with
# --cores >= 2 (geldp.pipeline.pool); a cluster job runs in a process of its own, and its
# runs stop on SIGINT, SIGTERM or SIGHUP and when the job's parent process is gone
_pool.configure(workflow.cores if workflow.is_main_process else 0)
if not workflow.is_main_process:
    _runner.watch_job_process()
else:
    # until onstart takes them over (Snakemake holds its lock from before the DAG is built): a
    # signal requests the stop instead of killing the process and leaving the lock behind
    _control.install_signal_handlers(chain=True)
# While the pool runs, a job takes no core of Snakemake's (threads 0): the pool's workers bound
# the CPU work, and Snakemake hands a job over as soon as it is ready. A job held back for a core
# would cost the scheduler a round a second (its job-rate limiter re-runs the selection while
# any job waits).
THREADS = 0 if _pool.enabled() else 1


def sources(*patterns):
    """Library files as inputs (local(): never looked up in remote storage)."""
    return [local(str(p)) for pattern in patterns for p in sorted(PKG.glob(pattern))]


# A change to the engine (src/geldp/engine/) re-runs the simulations; a change to the study,
# plotting or pipeline library re-runs only the jobs that read it (config track_engine_sources:
# false turns the first off, e.g. for tests while the engine is edited).
ENGINE_SOURCES = sources("engine/*.py") if config["track_engine_sources"] else []
LIB = {
    "figures": sources("plotting/*.py", "study/analysis.py", "pipeline/jobs.py"),
    "tables": sources("study/analysis.py", "pipeline/jobs.py", "pipeline/tables.py", "pipeline/render.py"),
    "headline": sources(
        "study/analysis.py",
        "study/claims.py",
        "study/headline.py",
        "pipeline/jobs.py",
        "pipeline/tables.py",
        "pipeline/render.py",
    ),
    "captions": sources("report.py", "study/claims.py", "pipeline/jobs.py"),
    # a study's runs (calibration parts, fidelity readings and scans, accuracy cases) read the
    # study library; its reports (tables and plots) the plotting and rendering code too
    "study_runs": sources("study/*.py", "study/calibration/*.py", "pipeline/study_jobs.py"),
    "study_reports": sources(
        "study/*.py",
        "study/calibration/*.py",
        "plotting/*.py",
        "pipeline/study_jobs.py",
        "pipeline/tables.py",
        "pipeline/render.py",
    ),
}


def figure_cases(fig):
    """The cases a figure shows (config figures.<fig>.cases, then its profile_case)."""
    spec = config["figures"][fig]
    cases = list(spec["cases"])
    if spec.get("profile_case") and spec["profile_case"] not in cases:
        cases.append(spec["profile_case"])
    return cases


# every case a figure shows, in the engine's order
ALL_CASES = [c for c in CASES if any(c in figure_cases(f) for f in FIGURES)]


# the readings run side by side (config readings, reading_options; geldp.pipeline.readings):
# each one's results under results/readings/<name>/; the first is the default reading
READINGS = _readings.from_config(config)
DEFAULT_READING = next(iter(READINGS))
READING_DIR = "results/readings/{reading}"


def option_sets(reading, case=None):
    """Sorted KEY=VALUE options of a case (None: the parameter estimation) under a reading."""
    return _readings.assignments(READINGS[reading].options(case, config))


def reading_analysis(reading):
    """config analysis with the reading's own keys (the calibrated release threshold)."""
    return READINGS[reading].analysis_config(config)


def in_reading(path, reading="{reading}"):
    """``path`` (relative to a reading's folder) of one reading, or with its wildcard."""
    return f"{READING_DIR.format(reading=reading)}/{path}"


def sim(case, reading="{reading}"):
    return in_reading(f"sims/{case}.h5", reading)


def sims_for(fig, reading="{reading}"):
    return [sim(c, reading) for c in figure_cases(fig)]


def figure_files(fig, reading):
    """A figure's files under one reading: PNG, and for the default reading PDF too."""
    pdf = [in_reading(f"figures/{fig}.pdf", reading)] if reading == DEFAULT_READING else []
    return [in_reading(f"figures/{fig}.png", reading), *pdf]


def simulation_log(case, reading="{reading}"):
    return in_reading(f"logs/simulate/{case}.log", reading)


def check_file(case, reading="{reading}"):
    return in_reading(f"checks/{case}.json", reading)


def every_reading(templates):
    """``templates`` (plain paths with the {reading} wildcard; not a rule's outputs, which carry
    storage flags on a cluster and which expand() refuses) for every reading."""
    return expand(list(templates), reading=list(READINGS))


# each reading's tables (their rules' outputs; `all` asks for every reading's)
ESTIMATES = in_reading("parameters.json")
PARAMETER_TABLE = {ext: in_reading(f"tables/parameters.{ext}") for ext in ("csv", "md", "html")}
TIDY_TABLES = {name: in_reading(f"tables/{name}.csv") for name in ("metrics", "timeseries", "profiles", "timings")}
HEADLINE = {ext: in_reading(f"tables/headline.{ext}") for ext in ("csv", "md", "json", "html")}
PROVENANCE = {ext: in_reading(f"tables/provenance.{ext}") for ext in ("csv", "html")}


def reading_sims(reading):
    return [sim(c, reading) for c in ALL_CASES]


# the simulations are targets too: a deleted result is re-made (and then, by modification
# time, everything that reads it); Snakemake does not re-make a missing file that only
# intermediate jobs need while their outputs exist
ALL_SIMS = [sim(c, r) for r in READINGS for c in ALL_CASES]
ALL_CHECKS = [check_file(c, r) for r in READINGS for c in ALL_CASES]
# the paper's figures: the default reading's (in `all`), every reading's (target `figures`)
ALL_FIGURES = [f for fig in FIGURES for f in figure_files(fig, DEFAULT_READING)]
EVERY_READINGS_FIGURES = [f for r in READINGS for fig in FIGURES for f in figure_files(fig, r)]

# the cases the figures show together; one job per case, or per family (cluster runs:
# config cluster.simulation_jobs, docs/cluster.md)
_FAMILIES = _runner.simulation_families({fig: figure_cases(fig) for fig in FIGURES}, ALL_CASES)
FAMILIES = _FAMILIES if config["cluster"]["simulation_jobs"] == "family" else {}
# the simulations start family by family, the smallest first: a family's figures are drawn
# while the next one's simulations run (geldp.pipeline.runner.simulation_priorities)
SIMULATION_PRIORITY = _runner.simulation_priorities(_FAMILIES)
# what each simulation stores and how long it runs: what its figures and tables read
CONSUMER_NEEDS = _runner.consumer_needs(config["figures"], {fig: figure_cases(fig) for fig in FIGURES}, ALL_CASES)


def simulation_options(reading, case):
    return _runner.simulation_sets(case, CONSUMER_NEEDS, option_sets(reading, case))


# what the result of each case under each reading must be: its case name and every resolved
# option. Every reader (check, tables, figures, headline, provenance) compares a file with it
# (docs/reliability.md)
PLAN = {
    r: {case: _integrity.planned_identity(case, simulation_options(r, case)) for case in ALL_CASES} for r in READINGS
}


def plan_for(reading, cases):
    return {case: PLAN[reading][case] for case in cases}


# the counterfactual runs of each reading (geldp.study.claims.COUNTERFACTUALS): "<case>@<name>" ->
# its options and planned identity; the headline judges the rows a reading misses under them
COUNTERFACTUAL_SETS = {
    r: _runner.counterfactual_sets(
        {c: simulation_options(r, c) for c in ALL_CASES}, PLAN[r], config["headline"]["counterfactuals"]
    )
    for r in READINGS
}
COUNTERFACTUAL_PLAN = {
    r: {run: _integrity.planned_identity(run.split("@")[0], sets) for run, sets in COUNTERFACTUAL_SETS[r].items()}
    for r in READINGS
}


# While the workflow plans (main process only; cluster jobs re-parse this file), read only:
# a corrupt result, or one that is not its plan's (another case, other options), gets a
# set_aside job (moved, or a copy kept, in results/quarantine/<reading>/) whose record is an
# input of its simulation, so it is re-made with all that reads it; never plotted. A plan
# writes nothing (docs/reliability.md).
SET_ASIDE = {}  # token -> what its set_aside job does (geldp.pipeline.integrity.set_aside)
SET_ASIDE_ROOT = "results/set_aside"
SET_ASIDE_RECORD = "results/set_aside/{file}.{token}.json"  # _integrity.set_aside_record
# the records of files set aside earlier (read only, in every process)
SET_ASIDE_RECORDS = _integrity.set_aside_records(SET_ASIDE_ROOT)
# the folders written with write_bytes_atomic: results and markers, check records, made records
STALE_PART_FOLDERS = [in_reading(f, r) for r in READINGS for f in ("sims", "checks", "plans")]


def set_aside_input(path):
    """The records of ``path``'s set_aside jobs, earlier ones and the one planned now when the
    file cannot be used: inputs of the job that re-makes it (local(): never looked up in remote
    storage)."""
    new = [_integrity.set_aside_record(SET_ASIDE_ROOT, path, t) for t, i in SET_ASIDE.items() if i["path"] == str(path)]
    return [local(r) for r in sorted({*SET_ASIDE_RECORDS.get(str(path), []), *new})]


def set_aside_of(results):
    """The set_aside records of ``results``, as inputs of the target rules all, fig_<label> and
    figures: Snakemake makes a target rule's missing input even where no metadata of the last run
    is left in .snakemake/ (a record that is only an input of a simulation whose result exists is
    then not made: Snakemake does not re-make a missing intermediate file for an up-to-date target)."""
    return [r for path in results for r in set_aside_input(path)]


def with_set_aside(results):
    return [*results, *set_aside_of(results)]


if workflow.is_main_process:
    try:
        _integrity.check_writable("results")  # one line now, not a job's traceback later
        for _reading in READINGS:
            for _item in _integrity.planning_pass(
                in_reading("sims", _reading),
                f"results/quarantine/{_reading}",
                records=in_reading("plans", _reading),
                plan={**PLAN[_reading], **COUNTERFACTUAL_PLAN[_reading]},
            ):
                SET_ASIDE[_item["token"]] = _item
    except _integrity.NotWritable as _err:
        _sys.exit(f"geldp: ERROR: {_err}")
    # `snakemake --report` embeds what exists: only when every output it embeds is current
    # (Snakemake's own dry run of the same command has nothing to do; docs/reliability.md)
    if _integrity.report_requested(_sys.argv):
        _stale = _integrity.report_pending(_sys.argv)
        if _stale:
            _sys.exit(
                f"geldp: ERROR: the report would embed outputs that are not current: {_stale}; run the "
                "same targets first (snakemake --cores 2 TARGETS), or add --report-after-run"
            )
