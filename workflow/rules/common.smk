# Shared definitions: cases, figures, options, library inputs, paths. No rules here.
import os
import re
import shlex
from pathlib import Path

from geldp.engine.cases import CASES
from geldp.pipeline import integrity as _integrity
from geldp.pipeline import jobs as _jobs
from geldp.pipeline import provenance as _provenance
from geldp.pipeline import runner as _runner
from geldp.pipeline import shutdown as _shutdown
from geldp.pipeline import workers as _workers
from geldp.report import FIGURES

ROOT = Path(workflow.basedir)
# figures and study runs go to worker processes when this process runs several jobs at once
# (a local run's main process with --cores >= 2): matplotlib holds the interpreter lock that
# the in-process jobs share, and a benchmark's timings must not share it (geldp.pipeline.workers)
_LOCAL_CORES = (workflow.resource_settings.cores if workflow.is_main_process and workflow.local_exec else 0) or 0
_workers.configure(figures=min(_LOCAL_CORES, len(FIGURES)), engine=_LOCAL_CORES)
PKG = ROOT / "src" / "geldp"
ENV = "../../envs/geldp.yaml"
# what each kind of job asks a cluster for (config cluster.resources; docs/cluster.md)
RESOURCES = config["cluster"]["resources"]


def sources(*patterns):
    """Library files as inputs (local(): never looked up in remote storage)."""
    return [local(str(p)) for pattern in patterns for p in sorted(PKG.glob(pattern))]


# A change to the engine (src/geldp/engine/) re-runs the simulations; a change to the study
# or pipeline library re-runs only the jobs that read it (config track_engine_sources:
# false turns the first off, e.g. for tests while the engine is edited).
ENGINE_SOURCES = sources("engine/*.py") if config["track_engine_sources"] else []
LIB = {
    "figures": sources("plotting.py", "study/analysis.py", "pipeline/jobs.py"),
    "tables": sources("study/analysis.py", "pipeline/jobs.py", "pipeline/tables.py"),
    "headline": sources(
        "study/analysis.py", "study/claims.py", "study/headline.py", "pipeline/jobs.py", "pipeline/tables.py"
    ),
    "captions": sources("report.py", "study/claims.py", "pipeline/jobs.py"),
    "study": sources("study/*.py", "plotting.py", "pipeline/study_jobs.py", "pipeline/tables.py"),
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


def option_sets(case=None):
    """Sorted KEY=VALUE overrides for a case: global `overrides`, then `case_overrides`."""
    merged = dict(config["overrides"])
    if case is not None:
        merged.update(config["case_overrides"].get(case) or {})
    return [f"{k}={'true' if v is True else 'false' if v is False else v}" for k, v in sorted(merged.items())]


def sim(case):
    return f"results/sims/{case}.h5"


def sims_for(fig):
    return [sim(c) for c in figure_cases(fig)]


def figure_files(fig):
    return [f"results/figures/{fig}.png", f"results/figures/{fig}.pdf"]


ALL_FIGURES = [f for fig in FIGURES for f in figure_files(fig)]
# the simulations are targets too: a deleted or quarantined result is re-made (and then,
# by modification time, everything that reads it); Snakemake does not re-make a missing
# file that only intermediate jobs need while their outputs exist
ALL_SIMS = [sim(c) for c in ALL_CASES]


# the cases the figures show together; one job per case, or per family (cluster runs:
# config cluster.simulation_jobs, docs/cluster.md)
_FAMILIES = _runner.simulation_families({fig: figure_cases(fig) for fig in FIGURES}, ALL_CASES)
FAMILIES = _FAMILIES if config["cluster"]["simulation_jobs"] == "family" else {}
# the simulations start family by family, the smallest first: a family's figures are drawn
# while the next one's simulations run (geldp.pipeline.runner.simulation_priorities)
SIMULATION_PRIORITY = _runner.simulation_priorities(_FAMILIES)


def simulation_log(case):
    return f"results/logs/simulate/{case}.log"


# what each simulation stores and how long it runs: the config's `consumers` table
CONSUMER_NEEDS = _runner.consumer_needs(config, {fig: figure_cases(fig) for fig in FIGURES}, ALL_CASES)


def simulation_options(case):
    return _runner.simulation_sets(case, CONSUMER_NEEDS, option_sets(case))


# what the result of each case must be: its case name and every resolved option. Every reader
# (check, tables, figures, headline, provenance) compares a file with it (docs/reliability.md)
PLAN = {case: _integrity.planned_identity(case, simulation_options(case)) for case in ALL_CASES}


def plan_for(cases):
    return {case: PLAN[case] for case in cases}


def plan_stamp(case):
    """The plan stamp of a case (geldp.pipeline.integrity.plan_stamp; written by the start-up pass)."""
    return f"results/plans/{case}.{_integrity.identity_hash(PLAN[case])}.json"


def run_simulations(cases, output, sets, log):
    # provenance (config hash, code version) is read here, not a param: no re-run when it changes
    provenance = _provenance.record(config)
    for case, out, case_log in zip(cases, output, log):
        # a cluster job is a process of its own: its runs stop when SLURM ends the job
        _runner.run_case(
            case, out, list(sets[case]), case_log, provenance=provenance, own_process=not workflow.is_main_process
        )


def check_simulations(cases, inputs, policy, output, log, plan):
    for case, path, out, case_log in zip(cases, inputs, output, log):
        _integrity.check_case(case, path, policy, out, case_log, config, plan[case])
