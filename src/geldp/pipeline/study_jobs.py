"""The studies' jobs, each a function of one :class:`~geldp.pipeline.job.Job` (as every rule
calls them: ``study_jobs.<name>(Job(input, output, params, wildcards, log, threads, config))``).

Each is an adapter: it reads its inputs, calls the study's computation (:mod:`geldp.study`:
no file I/O there) and hands the result to its renderer (:mod:`geldp.pipeline.render`). The
jobs that run the engine and are timed, or run many cases, do their work in a worker process
where this run has them (:func:`geldp.pipeline.pool.call`): threads of the Snakemake process
share one interpreter lock.

* fidelity (``snakemake fidelity``; docs/fidelity.md): :func:`fidelity_reading`,
  :func:`fidelity_scan`, :func:`fidelity_table`;
* work-precision and GCI (``snakemake benchmark``): :func:`benchmark_case`, :func:`benchmark_report`;
* cost scaling (``snakemake scaling``): :func:`benchmark_scaling`;
* the stability stress map (``snakemake stress``): :func:`stress_run`, :func:`stress_report`;
* the joint calibration (``snakemake calibrate``; docs/calibration.md): :func:`calibration_part`,
  :func:`calibrate`;
* the cost of a study against its size and the local cores (``snakemake study_cost``): :func:`study_cost`.
"""

from __future__ import annotations

import json
import os
import sys
import time
from typing import Any

from . import pool
from .job import Job, job_log


def _in_worker(work, job: Job, **kwargs) -> Any:
    """``work(job, **kwargs)`` in a worker process where this run has them, else here."""
    return pool.call(_work, work=work, job=job, kwargs=kwargs)


def _work(work, job: Job, kwargs) -> Any:
    job.in_worker = pool.in_worker()
    return work(job, **kwargs)


def _quiet(func, **kwargs) -> tuple[Any, str]:
    """``func(**kwargs)`` and what the integrators printed meanwhile, kept out of the terminal in
    a worker process (:func:`geldp.pipeline.runner.integrator_messages`)."""
    from .runner import integrator_messages

    with integrator_messages() as printed:
        out = func(**kwargs)
    return out, "".join(printed)


def _read_json(path) -> Any:
    with open(path) as f:
        return json.load(f)


def _write_json(path, obj, **kw) -> None:
    with open(path, "w") as f:
        json.dump(obj, f, **kw)


# ----------------------------------------------------------------------------- fidelity
def fidelity_reading(job: Job) -> None:
    """results/sensitivity/readings/{reading}.json: every headline case under one reading; a
    failed or ill-posed run is kept as a marker with the engine's class and message."""
    _in_worker(_fidelity_reading, job)


def _fidelity_reading(job: Job) -> None:
    from ..study import fidelity as F
    from ..study.runs import estimates

    name = job.wildcards.fidelity_reading
    with job_log(job, c_level=True) as log:
        start = time.perf_counter()
        reading = F.get_choice(name)
        results = F.run_reading(reading.overrides, job.params.cases, dict(job.params.limits))
        summary = F.reading_summary(name, results, estimates(reading.overrides), job.params.figures,
                                    job.params.headline, job.params.analysis)
        summary["overrides"] = reading.overrides
        summary["process_wall_s"] = time.perf_counter() - start
        for case, f in summary["failures"].items():
            print(f"{name}: {case}: FAILED ({f['reason']})", file=log)
        print(f"{name}: {summary['n_reproduced']}/{summary['n_rows']} rows reproduced/passed; "
              f"{F.conservation_label(summary)}; {summary['process_wall_s']:.1f} s", file=log)
    _write_json(job.output[0], summary, indent=1, default=float)


def fidelity_scan(job: Job) -> None:
    """results/sensitivity/scans/{scan}.csv: a one-parameter scan of the registry numbers it
    targets (config sensitivity.scans.<scan>: option, values, targets, base reading)."""
    _in_worker(_fidelity_scan, job)


def _fidelity_scan(job: Job) -> None:
    import pandas as pd

    from ..study import fidelity as F
    from ..study import scans as S

    spec = dict(job.params.spec)
    with job_log(job, c_level=True) as log:
        base = F.get_choice(spec.get("base", "default")).overrides
        rows = S.scan(spec["option"], list(spec["values"]), list(spec["targets"]), base, job.params.analysis,
                      dict(job.params.limits))
        for r in rows:
            print(f"{r['option']}={r['value']}: {r['target']} = {r['metric']:.4g} ({r['status']}) {r['reason']}", file=log)
    frame = pd.DataFrame(rows).assign(scan=job.wildcards.scan, base=spec.get("base", "default"))
    frame.to_csv(job.output[0], index=False)


def fidelity_table(job: Job) -> None:
    """The fidelity study's tables, scan accounts, 'Where we differ from the paper' and figure."""
    import pandas as pd

    from ..study import fidelity as F
    from . import render

    with job_log(job) as log:
        summaries = [_read_json(path) for path in job.input.readings]
        scan_rows = [r for path in job.input.scans for r in pd.read_csv(path).to_dict("records")]
        headline = pd.read_csv(job.input.headline, keep_default_na=False).to_dict("records")
        for r in headline:
            try:
                r["rel_diff"] = float(r["rel_diff"])
            except (TypeError, ValueError):
                r["rel_diff"] = float("nan")
        study = F.study(summaries, scan_rows, headline, job.params.overrides,
                        float(job.params.tolerance["relative"]), float(job.params.conservation_tol))
        render.fidelity(study, F.table_columns(), job.output)
        print(f"active {study.summary['active']}, best {study.summary['best']}; "
              f"{len(study.differences)} headline rows differ", file=log)


# ---------------------------------------------------------------------------- benchmark
def benchmark_case(job: Job) -> None:
    """One job of the work-precision study for one case (``params.mode``): the reference, the
    sweep, the explicit-Euler probe or the GCI grids (:mod:`geldp.study.workprecision`), timed
    in a worker process where this run has them (its timings share no interpreter lock)."""
    _in_worker(_benchmark_case, job)


def _benchmark_case(job: Job) -> None:
    import pandas as pd

    from ..study import workprecision as W

    cfg, case, mode = dict(job.params.cfg), job.wildcards.bcase, job.params.mode
    with job_log(job) as log:
        def say(line):
            print(line, file=log, flush=True)

        if mode == "sweep":
            rows = W.sweep(case, cfg, _read_json(job.input.reference), say, solvers=[job.wildcards.bsolver])
            pd.DataFrame(rows, columns=W.SWEEP_COLUMNS).to_csv(job.output[0], index=False)
            return
        if mode == "explicit":
            out = W.explicit(case, cfg, say)
        else:
            reuse = _read_json(job.input.reference) if mode == "gci" else None
            out = W.reference(case, cfg, mode, reuse, say)
        _write_json(job.output[0], out, indent=1 if mode == "explicit" else None)


def benchmark_report(job: Job) -> None:
    """The work-precision study's tables and figure, and the GCI table."""
    import pandas as pd

    from ..study import workprecision as W
    from . import render

    with job_log(job) as log:
        cfg = dict(job.params.cfg)
        explicit = [_read_json(p) for p in job.input.explicit]
        wp = W.report([pd.read_csv(p) for p in job.input.sweeps], explicit, [_read_json(p) for p in job.input.gci], cfg)
        render.work_precision(wp, cfg, {e["case"]: e for e in explicit}, job.output)
        print(wp.gci.to_string(), file=log)
        print(wp.summary.to_string(), file=log)


def benchmark_scaling(job: Job) -> None:
    """How the cost grows with the grid and the window (:mod:`geldp.study.scaling`)."""
    _in_worker(_benchmark_scaling, job)


def _benchmark_scaling(job: Job) -> None:
    from ..study import scaling as SC
    from ..study.workprecision import machine
    from . import render

    cfg = dict(job.params.cfg)
    with job_log(job) as log:
        def say(line):
            print(line, file=log, flush=True)

        frame = SC.runs(cfg, job.params.atol_ratio, say)
        stamp = machine()
        render.scaling(frame, SC.summary(frame), cfg, f"{stamp['machine']}; {stamp['date']}", job.output)


# ----------------------------------------------------------------------------- accuracy
def accuracy_case(job: Job) -> None:
    """One case of one reading against the grid ``params.factor`` times finer (JSON), in a
    worker process where this run has them."""
    from ..engine.io import write_bytes_atomic
    from ..engine.parameters import parse_assignments
    from ..study import accuracy as AC

    p = job.params
    row, printed = pool.call(_quiet, func=AC.case_error, reading=job.wildcards.reading, case=job.wildcards.case,
                             options=parse_assignments(list(p.sets)), factor=int(p.cfg["factor"]),
                             max_relative_error=float(p.cfg["max_relative_error"]))
    with job_log(job) as log:
        print(f"{row['reading']} {row['case']}: grid {row['grid']} against {row['ref_grid']}: "
              f"{row.get('rel_error', 'nan')} ({row['status']})", file=log)
        if printed.strip():
            print("integrator messages:\n" + printed.strip(), file=log)
    write_bytes_atomic(job.output[0], json.dumps(row, indent=1, default=str).encode())


def accuracy_table(job: Job) -> None:
    """results/tables/accuracy.{csv,md,html}: every reading's cases against the finer grid, and
    the worst relative error per reading."""
    from ..study import accuracy as AC
    from . import render

    rows = [_read_json(p) for p in job.input.rows]
    worst = AC.worst_by_reading(rows)
    render.accuracy(rows, worst, dict(job.params.cfg), job.output)
    with job_log(job) as log:
        for w in worst:
            print(w, file=log)


# ------------------------------------------------------------------------------- stress
def stress_run(job: Job) -> None:
    """One run of the stress map -> its class and evidence (JSON) (a run is bounded by its
    wall-clock budget, and classified, not timed)."""
    from ..engine.io import write_bytes_atomic
    from ..study import stress as ST

    # in a worker process where the run has them (geldp.pipeline.pool), as the other runs, its
    # integrators' messages kept for the log
    row, printed = pool.call(_quiet, func=ST.run_one, run_id=job.wildcards.srun, spec=job.params.spec,
                             max_wall_time=job.params.max_wall_time)
    with job_log(job) as log:
        print(f"{row['id']}: {row['class']} {row['evidence']}".rstrip(), file=log)
        if printed.strip():
            print("integrator messages:\n" + printed.strip(), file=log)
    write_bytes_atomic(job.output[0], json.dumps(row, indent=1, default=str).encode())


def stress_report(job: Job) -> None:
    """The stability stress map: table (CSV, HTML) and figure."""
    from ..study import stress as ST
    from . import render

    cfg = dict(job.params.cfg)
    with job_log(job) as log:
        df, counts, head, when = ST.table([_read_json(p) for p in job.input.runs], cfg["max_wall_time"])
        render.stress(df, counts, head, when, cfg, job.output)
        print(head, file=log)


# -------------------------------------------------------------------------- calibration
def _calibration_cfg(job: Job) -> dict[str, Any]:
    return {**dict(job.params.cfg), "tolerance": dict(job.params.tolerance), "checks": dict(job.params.checks)}


def _json_default(value: Any) -> Any:
    import numpy as np

    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON-able: {type(value).__name__}")


def calibration_part(job: Job) -> None:
    """results/calibration/parts/<part>.json: one part of the joint calibration
    (:func:`geldp.study.calibration.study.run`) from the parts it needs, in a worker process
    where this run has them; its fits run one after the other."""
    _in_worker(_calibration_part, job)


def _calibration_part(job: Job) -> None:
    from ..engine.io import write_bytes_atomic
    from ..study.calibration import study as CS
    from .integrity import read_part

    name = job.wildcards.calibration_part
    with job_log(job, c_level=True) as log:
        inputs = {n: read_part(p, n) for n, p in zip(job.params.needs, job.input.parts, strict=True)}
        out = CS.run(name, inputs, _calibration_cfg(job))
        runs = sum(c["runs"] for c in out["counters"].values())
        print(f"calibrate {name}: {out['line']}; {runs} runs, {out['wall_s']:.1f} s", file=log)
    write_bytes_atomic(job.output[0], json.dumps(out, default=_json_default).encode())


def calibrate(job: Job) -> None:
    """results/calibration/*: the joint calibration assembled from its parts
    (:func:`geldp.study.calibration.study.assemble`) and its report."""
    from ..study.calibration import report as CR
    from ..study.calibration import study as CS
    from ..study.calibration.forward import MAX_VOLUME_CHANGE
    from ..study.calibration.targets import SIM_VARS, THR, engine_overrides
    from . import render
    from .integrity import read_part

    with job_log(job) as log:
        outputs = {n: read_part(p, n) for n, p in zip(job.params.parts, job.input.parts, strict=True)}
        res = CS.assemble(outputs, _calibration_cfg(job))
        res["forward_runs"] = CR.forward_runs(res)
        best = res["fits"][res["best_reading"]][0]["values"]
        # the fit ran with the J cap raised (MAX_VOLUME_CHANGE): Scenario 2 at 3R passes J = 10 there
        overrides = {**engine_overrides({k: best[k] for k in SIM_VARS}), "max_volume_change": MAX_VOLUME_CHANGE}
        render.calibration(res, overrides, best[THR], job.output)
        cost = res["cost"]
        print(f"best reading {res['best_reading']}, chi2 {2 * res['fits'][res['best_reading']][0]['cost']:.3f}; "
              f"{res['forward_runs']} forward runs in {len(outputs)} parts, {res['timing']['total']['wall_s']:.1f} s "
              f"from the first part's start; per run, the rest is {cost['median_rest_over_integrator']:.2f} of the "
              f"integrator (median)", file=log)


# -------------------------------------------------------------------------- study cost
def study_cost(job: Job) -> None:
    """results/benchmark/studies/cost.{csv,png}: a study target (config benchmark.studies.target)
    from empty, in a fresh copy of this workflow, at each size (config overrides) and number of
    local cores: Snakemake's wall time and the study's forward runs (a benchmark: it times
    separate Snakemake runs, one after the other, with this job holding every core)."""
    import shutil
    import subprocess
    import tempfile
    from pathlib import Path

    import pandas as pd
    import yaml

    from .. import __file__ as package_file
    from ..plotting import studies as plots
    from ..study.workprecision import machine

    cfg = dict(job.params.cfg)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(Path(package_file).parents[1]),
                                                         os.environ.get("PYTHONPATH", "")])}
    rows = []
    with job_log(job) as log, tempfile.TemporaryDirectory(prefix="geldp-study-cost-") as tmp:
        for size, overrides in cfg["sizes"].items():
            for cores in cfg["cores"]:
                work = Path(tmp) / f"{size}-{cores}"
                work.mkdir()
                for item in ("Snakefile", "workflow", "config", "profiles"):
                    src = Path(item)
                    (shutil.copytree if src.is_dir() else shutil.copy2)(src, work / item)
                # plain dicts and lists (the job's params hold list subclasses, which YAML refuses)
                (work / "size.yaml").write_text(yaml.safe_dump(json.loads(json.dumps(overrides or {}))))
                cmd = [sys.executable, "-m", "snakemake", "--cores", str(cores), cfg["target"], "--configfile",
                       "size.yaml"]
                t0 = time.perf_counter()
                proc = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True)
                wall = time.perf_counter() - t0
                if proc.returncode != 0:
                    raise RuntimeError(f"study cost: {' '.join(cmd)} (size {size}) failed:\n{proc.stderr[-3000:]}")
                res = _read_json(work / "results" / "calibration" / "calibration.json")
                row = {"target": cfg["target"], "size": size, "cores": cores, "wall_s": round(wall, 2),
                       "study_wall_s": res["timing"]["total"]["wall_s"], "forward_runs": res["forward_runs"],
                       "jobs": res["timing"]["total"]["jobs"]}
                rows.append(row)
                print(json.dumps(row), file=log, flush=True)
    frame = pd.DataFrame(rows)
    frame.to_csv(job.output.csv, index=False)
    stamp = machine()
    plots.plot_study_cost(frame, f"{stamp['machine']}; {stamp['date']}", job.output.png)
