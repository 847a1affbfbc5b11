"""The pipeline's product jobs, each a function of the ``snakemake`` object.

``workflow/scripts/<name>.py`` is one line, ``jobs.<name>(snakemake)``; the logic lives
here, where it is imported and tested like any other code. Each job reads its inputs
through :func:`geldp.engine.io.load` (verified files only), computes with the study
library and writes with the one table writer (:mod:`geldp.pipeline.tables`).

* :func:`figure`: one figure of the paper (PNG and PDF, provenance in the metadata);
* :func:`tables`: tidy metrics, time series, profiles, and the solver timings apart;
* :func:`headline`: every claim of the registry, judged;
* :func:`parameter_table`: the paper's Table next to our values;
* :func:`provenance_table`: run status and provenance of every case;
* :func:`captions`: the report's figure captions, from the registry and the headline.
"""

from __future__ import annotations

import contextlib
import json
import os
import sys
import warnings
from collections.abc import Iterable, Mapping
from pathlib import Path
from types import SimpleNamespace
from typing import Any

from ..engine.io import load
from ..study import analysis as A
from ..study import headline as H
from . import provenance as P


@contextlib.contextmanager
def job_log(smk, c_level: bool = False):
    """The job's log file. A job in a process of its own (a script job, or a worker process:
    :func:`study_job`) also gets it as ``sys.stderr`` (and, with ``c_level``, as file
    descriptors 1 and 2: SUNDIALS writes its warnings from C), until the job ends; a job run
    in the Snakemake process (``smk.in_process``, see :func:`in_process`) leaves the
    process-wide streams alone, since other jobs run beside it in other threads."""
    with open(smk.log[0], "w") as log:
        if getattr(smk, "in_process", False):
            yield log
            return
        previous = sys.stderr
        sys.stderr = log
        saved = []
        if c_level:
            for stream in (log, sys.stdout, previous):
                stream.flush()
            saved = [os.dup(1), os.dup(2)]
            os.dup2(log.fileno(), 1)
            os.dup2(log.fileno(), 2)
        try:
            yield log
        finally:
            sys.stderr = previous
            if saved:  # a worker's next job writes where the worker did before
                sys.stdout.flush()
                for fd, saved_fd in zip((1, 2), saved, strict=True):
                    os.dup2(saved_fd, fd)
                    os.close(saved_fd)


class Named(list):
    """A picklable copy of one of Snakemake's named lists (``input``, ``params``, ...): its
    items, and its named items as attributes (what a study job reads of ``snakemake``)."""


def _plain(value):
    if isinstance(value, str):
        return str(value)  # Snakemake's file names are str subclasses that carry their rule
    if isinstance(value, list):
        named = Named(_plain(v) for v in value)
        for key, item in getattr(value, "items", lambda: [])():
            setattr(named, key, _plain(item))
        return named
    return value


def study_job(function: str, input, output, params, log, wildcards) -> None:
    """A study job (``run:``): ``geldp.pipeline.study_jobs.<function>(snakemake)`` in a worker
    process of the engine pool where this run has one (:mod:`geldp.pipeline.workers`), so its
    timings share no interpreter lock and it does not pay the engine's imports; else here."""
    from . import workers

    smk = SimpleNamespace(input=_plain(input), output=_plain(output), params=_plain(params), log=_plain(log),
                          wildcards=_plain(wildcards))
    where = workers.call("engine", _study_job, function=function, smk=smk)
    with open(smk.log[0], "a") as f:
        print(f"{function}: ran in {where}", file=f)


def _study_job(function: str, smk) -> str:
    from . import study_jobs, workers

    # in a worker the process is the job's own (its log may take over sys.stderr)
    smk.in_process = not workers.in_worker()
    with warnings.catch_warnings():  # a job's warning filters stay its own
        getattr(study_jobs, function)(smk)
    return workers.where(pid=True)


def in_process(input, output, params, log, wildcards, config):
    """What a script job receives as ``snakemake``, for a job run in the Snakemake process
    (a ``run:`` directive: ``jobs.figure(jobs.in_process(input, output, params, log,
    wildcards, config))``)."""
    return SimpleNamespace(input=input, output=output, params=params, log=log, wildcards=wildcards, config=config,
                           in_process=True)


# verified results already read by this process: path -> (file identity, result). The product
# jobs of one Snakemake run (figures, tables, headline, in this process) read the same files
# many times. A file re-made or altered gets a new inode, size or mtime, so it is read and
# verified again (and replaces the old entry: one per path).
_LOADED: dict[str, tuple[tuple, dict[str, Any]]] = {}


def _identity(path) -> tuple:
    st = os.stat(path)
    return (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns)


def _frozen(r: dict[str, Any]) -> dict[str, Any]:
    """The loaded dict with its arrays read-only (shared between the jobs that read it)."""
    for group in ("series", "profiles"):
        for arr in r.get(group, {}).values():
            arr.setflags(write=False)
    for key in ("t", "h"):
        if key in r:
            r[key].setflags(write=False)
    return r


def _fresh(r: dict[str, Any]) -> dict[str, Any]:
    """A job's own copy of the dicts around the (read-only) arrays."""
    return {k: (dict(v) if isinstance(v, dict) else v) for k, v in r.items()}


def load_results(paths: Iterable, plan: Mapping[str, dict[str, Any]] | None = None) -> dict[str, dict[str, Any]]:
    """case -> verified result (or failure marker) for the given files, each file read and
    verified once per process (unless it changed since).

    ``plan``: case -> its planned identity (:func:`geldp.pipeline.integrity.planned_identity`;
    the file of case ``c`` is ``.../c.h5``). A file that is not its planned result raises
    :class:`~geldp.pipeline.integrity.PlanMismatch` (one line naming the differing keys): the job
    fails, and the next run's start-up pass has the file re-made."""
    from .integrity import PlanMismatch, plan_mismatch

    out = {}
    for path in paths:
        real, ident = os.path.realpath(path), _identity(path)
        cached = _LOADED.get(real)
        if cached is None or cached[0] != ident:
            cached = _LOADED[real] = (ident, _frozen(load(path)))
        r = _fresh(cached[1])
        planned = (plan or {}).get(Path(path).stem)
        if plan is not None:
            why = (f"{path}: no plan for this file" if planned is None
                   else plan_mismatch(r.get("case"), r.get("params"), planned, str(path)))
            if why:
                raise PlanMismatch(f"{why}; it is re-made on the next run")
        out[r["case"]] = r
    return out


# ----------------------------------------------------------------------------- figures
def run_label(smk) -> str:
    """The config's ``run_label`` (e.g. config/calibrated.yaml: fitted to the paper's numbers)."""
    params = getattr(smk, "params", None)
    label = getattr(params, "run_label", None) if params is not None else None
    if label is None:
        label = (getattr(smk, "config", None) or {}).get("run_label", "")
    return str(label or "")


def figure(smk) -> None:
    """Draw one figure of the paper from the simulation files (PNG and PDF); in a worker
    process where this run has them (:mod:`geldp.pipeline.workers`)."""
    from . import workers

    with job_log(smk) as log:
        name = smk.params.figure
        summary = workers.call(
            "figures", draw_figure, name=name, sims=[str(p) for p in smk.input.sims], spec=dict(smk.params.spec),
            analysis=dict(smk.params.analysis), dpi=smk.params.dpi, png=str(smk.output.png), pdf=str(smk.output.pdf),
            # provenance (code version, config hash, package versions) in the PNG/PDF metadata
            png_meta=P.figure_metadata(smk.config, "png", figure=name),
            pdf_meta=P.figure_metadata(smk.config, "pdf", figure=name), label=run_label(smk),
            plan=dict(smk.params.plan))
        print(summary, file=log)


def draw_figure(name, sims, spec, analysis, dpi, png, pdf, png_meta, pdf_meta, label="", plan=None) -> str:
    """Figure ``name`` from the result files ``sims``, written to ``png`` and ``pdf``; returns
    the job's log line."""
    from .. import plotting
    from . import workers

    results = load_results(sims, plan)
    with plotting.LOCK:  # matplotlib's mathtext parser is not thread-safe
        fig = plotting.make_figure(name, results, spec, analysis, dpi=dpi)
        if label:  # a run that is not the physical reading says so on every figure
            fig.text(0.995, 0.995, label, ha="right", va="top", fontsize=7, color="darkred", parse_math=False)
        fig.savefig(png, dpi=dpi, metadata=png_meta)
        fig.savefig(pdf, metadata=pdf_meta)
    failed = [c for c, r in results.items() if not A.is_ok(r)]
    return f"{name}: {len(results)} cases, failed: {failed or 'none'}; drawn in {workers.where()}"


# ------------------------------------------------------------------------------ tables
SERIES_COLUMNS = ["case", "t", "h", "phi_b_total", "f_dp", "f_el"]
PROFILE_COLUMNS = ["case", "t_requested", "t", "Z", "F_DP", "strain_rate", "elastic_force", "J", "Phi0", "Phi_b"]


def tables(smk) -> None:
    """Tidy tables of every simulated case (failed cases appear with their reason), and the
    solver timings (measurements of the machine) apart from them."""
    import pandas as pd

    from . import tables as T

    cfg = smk.params.analysis
    with job_log(smk) as log:
        results = load_results(smk.input.sims, smk.params.plan)
        metrics, series, profiles, timings = [], [], [], []
        for case, r in results.items():
            metrics.append(A.case_metrics(r, cfg))
            timings.append(A.solver_timing(r))
            if A.is_ok(r):
                series += A.tidy_series(r)
                profiles += A.tidy_profiles(r, cfg["profile_times"])
            else:
                print(f"{case}: failed: {r.get('reason')}", file=log)
        T.write(pd.DataFrame(metrics), csv=smk.output.metrics)
        T.write(pd.DataFrame(timings), csv=smk.output.timings)
        T.write(pd.DataFrame(series, columns=SERIES_COLUMNS), csv=smk.output.timeseries)
        T.write(pd.DataFrame(profiles, columns=PROFILE_COLUMNS), csv=smk.output.profiles)
        print(f"{len(metrics)} cases, {len(series)} series rows, {len(profiles)} profile rows", file=log)


def headline(smk) -> None:
    """results/tables/headline.{csv,md,html,json}: every claim, paper vs ours, verdict."""
    import pandas as pd

    from . import tables as T

    with job_log(smk) as log:
        results = load_results(smk.input.sims, smk.params.plan)
        estimates = json.loads(Path(smk.input.estimates).read_text())
        ev = H.evidence(results, estimates, smk.params.figures, smk.params.headline, smk.params.analysis)
        rows = H.evaluate(ev)
        df = pd.DataFrame(rows, columns=H.COLUMNS)
        counts = df["verdict"].value_counts().to_dict()
        summary = ", ".join(f"{v}: {n}" for v, n in counts.items())
        failed = {c: r.get("reason") for c, r in results.items() if not A.is_ok(r)}
        failed_line = ("Failed simulations: " + "; ".join(f"{c}: {why}" for c, why in failed.items())) if failed else ""
        label = run_label(smk)
        md_label = f"**Run: {label}**\n\n" if label else ""
        md_head = (f"# Headline: the paper's claims against this reproduction{f' ({label})' if label else ''}\n\n"
                   f"{md_label}Rows: {len(df)} ({summary}).\n\n" + (failed_line + "\n\n" if failed else ""))
        html_head = (([T.paragraph(f"Run: {label}", bold=True)] if label else []) + [T.paragraph(f"Rows: {len(df)} ({summary}).")]
                     + ([T.paragraph(failed_line)] if failed else []))
        T.write(df, csv=smk.output.csv, md=smk.output.md, md_rows=rows, md_columns=H.COLUMNS, md_head=md_head,
                html=smk.output.html, title="Headline" + (f" ({label})" if label else ""), html_head=html_head,
                float_format=lambda x: f"{x:+.3g}")
        with open(smk.output.json, "w") as f:
            json.dump({"by_claim": H.verdict_summary(rows), "counts": counts, "failed": failed, "run_label": label},
                      f, indent=1)
        print(summary, file=log)


def estimates(smk) -> None:
    """results/parameters.json: gamma, chi, a, b, the mixing prefactor (P1-P3) under the
    configuration's overrides (the values ``geldp estimate --json`` prints)."""
    from ..engine.parameters import parse_assignments
    from ..study.runs import estimates as estimate

    values = estimate(parse_assignments(list(smk.params.sets)))
    Path(smk.output[0]).write_text(json.dumps(values, indent=2) + "\n")


def parameter_table(smk) -> None:
    """results/tables/parameters.{csv,md,html}: the paper's Table next to our values."""
    import pandas as pd

    from ..engine.parameters import Parameters, parse_assignments
    from . import tables as T

    with job_log(smk) as log:
        values = Parameters(parse_assignments(list(smk.params.sets))).as_dict()
        estimates = json.loads(Path(smk.input.estimates).read_text())
        values.update({k: v for k, v in estimates.items() if k in values})  # the engine's estimates
        rows = H.parameter_rows(values)
        T.write(pd.DataFrame(rows), csv=smk.output.csv, md=smk.output.md, md_rows=rows,
                md_columns=["symbol", "meaning", "paper", "ours", "rel_diff", "option", "note"],
                html=smk.output.html, float_format=lambda x: f"{x:.4g}")
        print(f"{len(rows)} parameters", file=log)


def provenance_table(smk) -> None:
    """Provenance table of the report: one row per simulated case (status, and for results the
    code and py-pde versions that made them, the options hash, the config hash they were made
    under), headed by this workflow's code version, config hash and package versions."""
    import pandas as pd

    from . import tables as T

    with job_log(smk) as log:
        rec = P.record(smk.config)
        load_results(smk.input.sims, smk.params.plan)  # each file verified and the planned one
        rows = []
        for path in smk.input.sims:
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
        table = pd.DataFrame(rows)
        head = [("workflow code version", rec["code_version"]), ("config hash", rec["config_hash"])]
        head += [(f"package {k}", v) for k, v in rec["packages"].items()]
        summary = pd.DataFrame(head, columns=["", "value"])
        n_bad = int((table["status"] != "ok").sum()) if len(table) else 0
        T.write(table, csv=smk.output.csv)
        Path(smk.output.html).write_text(T.html_page("Provenance", [
            T.heading("Provenance and run status", 1, anchor="provenance"),
            T.paragraph(f"{len(table) - n_bad} of {len(table)} cases computed; {n_bad} not computed.", anchor="run-status"),
            T.html_table(summary, table_id="provenance-summary", border=1),
            T.html_table(table, table_id="provenance-cases", border=1)]))
        print(f"{len(table)} cases, {n_bad} not computed", file=log)


def captions(smk) -> None:
    """The report's figure captions (RST): each figure's description from the figure registry,
    the claims it shows from the claims registry, their verdicts from headline.json."""
    from .. import report

    verdicts = json.loads(Path(smk.input.headline).read_text())["by_claim"]
    for path in smk.output:
        label = Path(path).stem
        Path(path).write_text(report.caption(label, verdicts))
