"""The pipeline's jobs, each a function of one :class:`~geldp.pipeline.job.Job`.

Every rule of ``workflow/rules/`` calls one of these (or of :mod:`geldp.pipeline.study_jobs`)
the same way, ``jobs.<name>(Job(input, output, params, wildcards, log, threads, config))``.
A job reads its inputs (result files through :func:`load_results`: verified, and the planned
ones), computes with the study library and writes with a renderer (:mod:`geldp.pipeline.render`).

* :func:`simulate`, :func:`check`: one case (or a family of cases) and its read-back check;
* :func:`estimates`, :func:`parameter_table`: P1-P3 and the paper's Table next to ours;
* :func:`tables`, :func:`headline`, :func:`provenance`, :func:`captions`: the tables;
* :func:`figure`: one figure of the paper (in a worker process where the run has them).
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from ..engine.io import load
from ..study import analysis as A
from ..study import headline as H
from . import pool
from . import provenance as P
from .job import Job, job_log

# verified results already read by this process: path -> (file identity, result). The jobs of
# one Snakemake run (figures, tables, headline, in this process) read the same files many
# times. A file re-made or altered gets a new inode, size, mtime or ctime, so it is read and
# verified again (and replaces the old entry: one per path).
_LOADED: dict[str, tuple[tuple, dict[str, Any]]] = {}


def _identity(path) -> tuple:
    """What changes when a file does: an edit in place changes its ctime, even where its
    modification time is set back."""
    st = os.stat(path)
    return (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns)


def _frozen(r: dict[str, Any]) -> dict[str, Any]:
    """The loaded dict with its arrays read-only (shared between the jobs that read it)."""
    for group in ("series", "profiles"):
        for arr in r.get(group, {}).values():
            arr.setflags(write=False)
    for key in ("t", "h"):
        if key in r:
            r[key].setflags(write=False)
    return r


def load_results(paths: Iterable, plan: Mapping[str, dict[str, Any]] | None = None) -> dict[str, dict[str, Any]]:
    """case -> verified result (or failure marker) for the given files, each file read and
    verified once per process (unless it changed since).

    ``plan``: case -> its planned identity (:func:`geldp.pipeline.integrity.planned_identity`;
    the file of case ``c`` is ``.../c.h5``). A file that is not its planned result raises
    :class:`~geldp.pipeline.integrity.PlanMismatch` (one line naming the differing keys): the job
    fails, and the next run's planning pass has the file re-made."""
    from .integrity import PlanMismatch, plan_mismatch

    out = {}
    for path in paths:
        real, ident = os.path.realpath(path), _identity(path)
        cached = _LOADED.get(real)
        if cached is None or cached[0] != ident:
            cached = _LOADED[real] = (ident, _frozen(load(path)))
        r = {k: (dict(v) if isinstance(v, dict) else v) for k, v in cached[1].items()}  # the job's own dicts
        if plan is not None:
            planned = plan.get(Path(path).stem)
            why = (f"{path}: no plan for this file" if planned is None
                   else plan_mismatch(r.get("case"), r.get("params"), planned, str(path)))
            if why:
                raise PlanMismatch(f"{why}; it is re-made on the next run")
        out[r["case"]] = r
    return out


# --------------------------------------------------------------------------- simulations
def simulate(job: Job) -> None:
    """The simulations of ``params.cases`` (one case, a family on a cluster, or a reading's
    counterfactual runs ``<case>@<name>``) into ``output``, each with its log
    (:func:`geldp.pipeline.runner.run_case`): a result, or a failure marker for a failed or
    ill-posed run; bad input or an interruption fails the job."""
    from . import runner
    from .integrity import made_record, planned_identity

    provenance = P.record(job.config)  # read here, not a param: a new commit re-runs nothing
    for run, out, log in zip(job.params.cases, job.output, job.log, strict=True):
        # in a worker process where the run has them (geldp.pipeline.pool): the integrators then
        # share no interpreter lock with each other or with Snakemake's scheduler
        pool.call(runner.run_case, case=run.split("@")[0], out=out, sets=list(job.params.sets[run]), log=log,
                  provenance=provenance, summary=False)
        # what this workflow made (an earlier configuration's result is re-made without alarm)
        made_record(job.params.records, run, planned_identity(run.split("@")[0], job.params.sets[run]))


def set_aside(job: Job) -> None:
    """A result or calibration part that cannot be used, found while the workflow was planned
    (:func:`geldp.pipeline.integrity.set_aside`): moved, or copied, to results/quarantine/; the
    record ``output`` is an input of the job that re-makes it."""
    from .integrity import set_aside as put_aside

    with job_log(job) as log:
        dest = put_aside(job.params.item, job.output[0])
        print(f"{job.params.item['why']}; " + (f"kept as {dest}" if dest else "nothing kept"), file=log)


def check(job: Job) -> None:
    """The read-back checks of ``params.cases`` (:func:`geldp.pipeline.integrity.check_case`):
    verified, the planned result, and the failure policy ``params.policy`` applied; read in a
    worker process where this run has them (the Snakemake process schedules every job)."""
    from .integrity import check_case

    for case, path, out, log in zip(job.params.cases, job.input.sims, job.output, job.log, strict=True):
        pool.call(check_case, case=case, path=path, policy=job.params.policy, out=out, log=log, config=job.config,
                  planned=job.params.plan[case])


def estimates(job: Job) -> None:
    """results/readings/<reading>/parameters.json: gamma, chi, a, b, the mixing prefactor (P1-P3) under the
    configuration's overrides (the values ``geldp estimate --json`` prints)."""
    from ..engine.parameters import parse_assignments
    from ..study.runs import estimates as estimate

    with job_log(job) as log:
        values = estimate(parse_assignments(list(job.params.sets)))
        Path(job.output[0]).write_text(json.dumps(values, indent=2) + "\n")
        print(f"{len(values)} estimates", file=log)


def parameter_table(job: Job) -> None:
    """results/readings/<reading>/tables/parameters.{csv,md,html}: the paper's Table next to our values."""
    from ..engine.parameters import Parameters, parse_assignments
    from . import render

    with job_log(job) as log:
        values = Parameters(parse_assignments(list(job.params.sets))).as_dict()
        estimated = json.loads(Path(job.input.estimates).read_text())
        values.update({k: v for k, v in estimated.items() if k in values})  # the engine's estimates
        rows = H.parameter_rows(values)
        render.parameter_table(rows, job.output)
        print(f"{len(rows)} parameters", file=log)


# ------------------------------------------------------------------------------ tables
SERIES_COLUMNS = ["case", "t", "h", "phi_b_total", "f_dp", "f_el"]
PROFILE_COLUMNS = ["case", "t_requested", "t", "Z", "F_DP", "strain_rate", "elastic_force", "J", "Phi0", "Phi_b"]


def _plain_plan(plan):
    return None if plan is None else dict(plan)


def tables(job: Job) -> None:
    """Tidy tables of every simulated case (failed cases appear with their reason), and the
    solver timings (measurements of the machine) apart from them; written in a worker process
    where the run has them (:mod:`geldp.pipeline.pool`)."""
    summary = pool.call(write_tables, sims=list(job.input.sims), plan=_plain_plan(job.params.plan),
                        analysis=dict(job.params.analysis), out=dict(job.output.items()))
    with job_log(job) as log:
        print(summary, file=log)


def write_tables(sims, plan, analysis, out) -> str:
    import pandas as pd

    from . import tables as T

    results = load_results(sims, plan)
    metrics, series, profiles, timings, lines = [], [], [], [], []
    for case, r in results.items():
        metrics.append(A.case_metrics(r, analysis))
        timings.append(A.solver_timing(r))
        if A.is_ok(r):
            series += A.tidy_series(r)
            profiles += A.tidy_profiles(r, analysis["profile_times"])
        else:
            lines.append(f"{case}: failed: {r.get('reason')}")
    T.write(pd.DataFrame(metrics), csv=out["metrics"])
    T.write(pd.DataFrame(timings), csv=out["timings"])
    T.write(pd.DataFrame(series, columns=SERIES_COLUMNS), csv=out["timeseries"])
    T.write(pd.DataFrame(profiles, columns=PROFILE_COLUMNS), csv=out["profiles"])
    lines.append(f"{len(metrics)} cases, {len(series)} series rows, {len(profiles)} profile rows")
    return "\n".join(lines)


def headline(job: Job) -> None:
    """One reading's headline.{csv,md,html,json}: every claim, paper vs ours, verdict
    (in a worker process where the run has them)."""
    p = job.params
    summary = pool.call(write_headline, sims=list(job.input.sims), estimates=job.input.estimates, plan=_plain_plan(p.plan),
                        figures=dict(p.figures), headline_cfg=dict(p.headline), analysis=dict(p.analysis),
                        reading=p.reading, label=p.label, out=dict(job.output.items()),
                        counterfactuals=list(job.input.get("counterfactuals", [])),
                        counterfactual_plan=dict(p.get("counterfactual_plan") or {}), fitted=dict(p.get("fitted") or {}),
                        estimate_sets=list(p.get("estimate_sets") or []))
    with job_log(job) as log:
        print(summary, file=log)


def counterfactual_evidence(results, estimates, figures, headline_cfg, analysis, paths, plan):
    """name -> (label, evidence): the reading's results with the counterfactual runs of that
    name (``paths``: ``.../<case>@<name>.h5``, verified against ``plan``) in place of their cases
    (:func:`geldp.study.headline.counterfactual_evidence`)."""
    runs: dict[str, dict[str, Any]] = {}
    for path in paths:
        _case, name = Path(path).stem.split("@")
        runs.setdefault(name, {}).update(load_results([path], {Path(path).stem: plan[Path(path).stem]} if plan else None))
    return H.counterfactual_evidence(results, runs, estimates, figures, headline_cfg, analysis)


def estimate_counterfactuals(results, estimates, figures, headline_cfg, analysis, sets):
    """name -> (label, evidence): the parameter estimates (P1-P3) under the reading's options
    (``sets``) with each estimate counterfactual's overrides, where they change an estimate."""
    from ..engine.parameters import parse_assignments
    from ..study.claims import COUNTERFACTUALS
    from ..study.runs import estimates as estimate

    out = {}
    base = parse_assignments(list(sets))
    for name, cf in COUNTERFACTUALS.items():
        if not cf.estimates or name not in headline_cfg.get("counterfactuals", COUNTERFACTUALS):
            continue
        changed = estimate({**base, **cf.overrides})
        if any(changed.get(k) != estimates.get(k) for k in changed):
            out[name] = (cf.label, H.evidence(results, changed, figures, headline_cfg, analysis))
    return out


def _matched(sets) -> dict[str, str]:
    """The rows the reading's choices (its estimation options ``sets``; none: every default) were
    picked to reproduce."""
    from ..engine.parameters import Parameters, parse_assignments
    from ..study.fidelity import matched_rows

    return matched_rows(Parameters(parse_assignments(list(sets))).as_dict(), Parameters().as_dict())


def write_headline(sims, estimates, plan, figures, headline_cfg, analysis, reading, label, out,
                   counterfactuals=(), counterfactual_plan=None, fitted=None, estimate_sets=()) -> str:
    """The reading's headline: every row judged (:func:`geldp.study.headline.judge`), with its
    marginal flags and, for each row it does not reproduce, the analysis choices and
    counterfactual runs tried."""
    from types import SimpleNamespace

    from . import render

    results = load_results(sims, plan)
    estimated = json.loads(Path(estimates).read_text())
    ev = H.evidence(results, estimated, figures, headline_cfg, analysis)
    variants = H.analysis_variants(results, estimated, figures, headline_cfg, analysis)
    cfs = counterfactual_evidence(results, estimated, figures, headline_cfg, analysis, counterfactuals,
                                  counterfactual_plan or {})
    cfs.update(estimate_counterfactuals(results, estimated, figures, headline_cfg, analysis, estimate_sets))
    fitted = fitted or {}
    rows = H.judge(ev, variants, cfs, fitted_numbers=bool(fitted.get("numbers")),
                   fitted_options=list(fitted.get("options") or ()), matched=_matched(estimate_sets))
    failed = {c: r.get("reason") for c, r in results.items() if not A.is_ok(r)}
    runs = {run: {"file": str(path), "options": counterfactual_plan[Path(path).stem]["params"]}
            for path in counterfactuals for run in [Path(path).stem]} if counterfactual_plan else {}
    return render.headline(rows, H.COLUMNS, H.verdict_summary(rows), failed, reading, label, SimpleNamespace(**out),
                           counterfactual_runs={run: info["file"] for run, info in runs.items()})


def _headlines(paths) -> dict[str, dict[str, Any]]:
    """reading -> its headline.json (results/readings/<reading>/tables/headline.json)."""
    out = {}
    for path in paths:
        data = json.loads(Path(path).read_text())
        out[data["reading"]] = data
    return out


def readings_headline(job: Job) -> None:
    """results/tables/headline.* and readings.*: every reading's headline side by side, and
    which claims each reading reproduces, with the grid each ran on."""
    from ..study import claims as C
    from ..study import fidelity as F
    from . import render

    with job_log(job) as log:
        heads = _headlines(job.input.headlines)
        rows = H.across_readings({r: heads[r]["rows"] for r in job.params.readings})
        lines = [H.reading_line(r, spec["label"], job.params.grids[r], rows[r]) for r, spec in job.params.readings.items()]
        choices = [row for r, spec in job.params.choices.items() for row in F.reading_choices(
            r, spec["resolved"], job.params.defaults, spec["base"], spec["own"], spec["fitted"], spec["description"])]
        render.readings_headline(H.side_by_side(rows), H.claims_by_reading(rows), lines, job.output,
                                 choices=choices, rows_by_reading=rows, paper=C.paper_consistency(),
                                 readings=dict(job.params.readings))
        print("\n".join(lines), file=log)


def reproduction(job: Job) -> None:
    """results/reproduction.html (:mod:`geldp.pipeline.document`), in a worker process where the
    run has them (it embeds every figure)."""
    from ..report import FIGURES

    figures = {r: {Path(p).stem: p for p in job.input.figures if f"/readings/{r}/" in p} for r in job.params.readings}
    with job_log(job) as log:
        summary = pool.call(_write_reproduction, out=job.output.html, headline=job.input.headline,
                            headlines=list(job.input.headlines), dashboard=job.input.dashboard, figures=figures,
                            titles={k: f.description for k, f in FIGURES.items()})
        print(summary, file=log)


def _write_reproduction(out, headline, headlines, dashboard, figures, titles) -> str:
    from . import document

    return document.write(out, headline, headlines, dashboard, figures, titles)


def dashboard(job: Job) -> None:
    """results/figures/dashboard.png: every claim under every reading at a glance (a report
    figure: PNG only, unlike the paper's figures)."""
    with job_log(job) as log:
        summary = pool.call(draw_dashboard, headlines=list(job.input.headlines), png=job.output.png,
                            dpi=job.params.dpi, png_meta=P.figure_metadata(job.config, "png", figure="dashboard"))
        print(summary, file=log)


def draw_dashboard(headlines, png, dpi, png_meta) -> str:
    from ..plotting import dashboard as D

    heads = _headlines(headlines)
    D.draw(heads, png, dpi, png_meta)
    return f"dashboard: {len(heads)} readings"


def provenance(job: Job) -> None:
    """Provenance table of the report: one row per simulated case (status, and for results the
    code and py-pde versions that made them, the options hash, the config hash they were made
    under), headed by this workflow's code version, config hash and package versions; the files
    read in a worker process where this run has them."""
    with job_log(job) as log:
        summary = pool.call(write_provenance, sims=list(job.input.sims), plan=_plain_plan(job.params.plan),
                            config=job.config, output=job.output)
        print(summary, file=log)


def write_provenance(sims, plan, config, output) -> str:
    """The provenance table of the result files ``sims`` written to ``output``; returns the job's log line."""
    from . import render

    rec = P.record(config)
    load_results(sims, plan)  # each file verified and the planned one
    rows = []
    for path in sims:
        a = P.read_hdf5_provenance(path)
        stamped = a.get("provenance") if isinstance(a.get("provenance"), dict) else {}
        status = str(a.get("status", "ok"))
        rows.append({
            "case": a.get("case", ""),
            "status": "ok" if status == "ok" else "not computed",
            "reason": "" if status == "ok" else str(a.get("reason", "")),
            "code_version": stamped.get("code_version", a.get("code_version", "")),
            "py_pde_version": a.get("py_pde_version", ""),
            "config_hash": stamped.get("config_hash", "not stamped"),
            "options_hash": P.options_hash(a.get("params", a.get("overrides", {}))),
        })
    head = [("workflow code version", rec["code_version"]), ("config hash", rec["config_hash"])]
    head += [(f"package {k}", v) for k, v in rec["packages"].items()]
    n_bad = render.provenance(rows, head, output)
    return f"{len(rows)} cases, {n_bad} not computed"


def captions(job: Job) -> None:
    """The report's figure captions (RST): each figure's description from the figure registry,
    the claims it shows from the claims registry, their verdicts under each reading from its
    headline.json (the report shows the section of the figure's own reading)."""
    from .. import report

    heads = _headlines(job.input.headlines)
    verdicts = {r: heads[r]["by_claim"] for r in job.params.readings}
    for path in job.output:
        Path(path).write_text(report.caption(Path(path).stem, verdicts))


# ----------------------------------------------------------------------------- figures
def figure(job: Job) -> None:
    """One figure of the paper from the simulation files (PNG, and PDF where the rule has one;
    provenance in the metadata), drawn in a worker process where this run has them
    (:mod:`geldp.pipeline.pool`)."""
    name = job.params.figure
    summary = pool.call(draw_figure, name=name, sims=list(job.input.sims), spec=dict(job.params.spec),
                        analysis=dict(job.params.analysis), dpi=job.params.dpi, png=job.output.png,
                        pdf=job.output.get("pdf"), png_meta=P.figure_metadata(job.config, "png", figure=name),
                        pdf_meta=P.figure_metadata(job.config, "pdf", figure=name), label=job.params.label,
                        plan=dict(job.params.plan))
    with job_log(job) as log:
        print(summary, file=log)


def draw_figure(name, sims, spec, analysis, dpi, png, pdf, png_meta, pdf_meta, label="", plan=None) -> str:
    """Figure ``name`` from the result files ``sims``, written to ``png`` and ``pdf`` (None: no
    PDF); returns the job's log line."""
    from ..plotting import paper

    results = load_results(sims, plan)
    paper.draw(name, results, spec, analysis, dpi, png, pdf, png_meta, pdf_meta, label=label)
    failed = [c for c, r in results.items() if not A.is_ok(r)]
    where = f"a worker process (pid {os.getpid()})" if pool.in_worker() else "the job's thread"
    return f"{name}: {len(results)} cases, failed: {failed or 'none'}; drawn in {where}"
