"""The pipeline's simulation jobs: run one case in the calling process and record its outcome.

Used by the ``simulate`` job (:func:`geldp.pipeline.jobs.simulate`): in a worker process of
:mod:`geldp.pipeline.pool` where the run has them (their forkserver has imported py-pde, numba
and scipy once, ~0.9 s against ~0.1 s of solving), else in the job's thread; on a cluster
each job (or group) is a process of its own.

Outcomes, as with ``geldp simulate``:

* success: the result is built in memory, verified from those bytes and written with one
  atomic rename (:func:`geldp.engine.io.save_result`);
* the run failed or the model is ill-posed there (the CLI's exit status 3): a *failure
  marker* is written instead (:func:`geldp.engine.io.save_marker`: ``status="failed"``,
  ``category``, ``cause``, ``t_fail``, ``reason``; no datasets), so tables and figures
  show the gap and its reason;
* bad input (the CLI's exit status 2) raises, failing the job; so does an interruption
  (:class:`geldp.engine.control.RunInterrupted`, raised inside the run's current step
  when Snakemake receives SIGINT, SIGTERM or SIGHUP).

What each simulation stores and how long it runs comes from what its consumers read
(:data:`CONSUMERS`, :func:`consumer_needs`, :func:`simulation_sets`). Every job's log ends with one
line ``timing {json}``: import, set-up, integrator, controller and write seconds
(``tools/pipeline_timing.py`` sums them over a run).
"""

from __future__ import annotations

import contextlib
import json
import os
import shlex
import signal
import sys
import tempfile
import threading
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..engine import control
from ..engine.cases import CASES
from ..engine.parameters import OPTIONS, PROFILE_NAMES
from ..report import FIGURES

_IMPORT = {"done": False}
_IMPORT_LOCK = threading.Lock()


def _import_engine() -> float:
    """Import the engine's heavy modules once per process; return the seconds it took."""
    with _IMPORT_LOCK:
        if _IMPORT["done"]:
            return 0.0
        t0 = time.perf_counter()
        from ..engine import io, simulation  # noqa: F401  (py-pde, numba, scipy, h5py)

        _IMPORT["done"] = True
        return time.perf_counter() - t0


# --- what each simulation stores and how long it runs ---------------------------------------
def case_window(case: str) -> float:
    """The case's own window t_end (the case registry, else the engine default)."""
    return float(CASES[case].overrides.get("t_end", OPTIONS["t_end"].default))


@dataclass(frozen=True)
class Consumer:
    """What one figure or table reads from the simulations: the cases (``"all"``, its own
    figure's, or ``figures.<fig>.<key>`` of the configuration), the profiles, the window
    (``None``: each case's own) and whether it needs the raw py-pde trajectory."""

    cases: str | None = None
    profiles: tuple[str, ...] = ()
    t_end: float | None = None
    trajectory: bool = False


# The one declaration of what every consumer reads (a simulation stores the union of the
# profiles its consumers read, and no raw trajectory unless one asks): the tables and the
# headline here, next to the code that reads them (geldp.study.analysis, geldp.study.claims);
# each figure's from its declaration (geldp.report.FIGURES: ``reads`` for its cases,
# ``profile_reads`` for its profile case)
CONSUMERS: dict[str, Consumer] = {
    # tidy_series (f_DP, f_el) and tidy_profiles of every case
    "tables": Consumer("all", ("J", "free_copper", "bound_copper", "strain_rate", "diffusiophoretic_force",
                               "elastic_force")),
    "headline": Consumer("all", ("strain_rate", "diffusiophoretic_force", "elastic_force")),  # A1, S2c
    "headline_m2": Consumer("figures.model1.profile_case", FIGURES["model1"].profile_reads),  # M2: phi0 in gel and supernatant
}
for _figure in FIGURES.values():
    CONSUMERS[_figure.label] = Consumer(profiles=_figure.reads)
    if _figure.profile_reads:
        CONSUMERS[f"{_figure.label}_profile"] = Consumer(f"figures.{_figure.label}.profile_case", _figure.profile_reads)


def consumer_cases(figures: Mapping[str, Any], name: str, consumer: Consumer, figure_cases: Mapping[str, list],
                   all_cases: Sequence[str]) -> list[str]:
    """Cases a consumer reads: its own figure's, every case, or a key of config ``figures``."""
    sel = consumer.cases
    if sel is None:
        return list(figure_cases[name])
    if sel == "all":
        return list(all_cases)
    _, fig, key = sel.split(".")
    value = figures[fig][key]
    return [value] if isinstance(value, str) else list(value)


def consumer_needs(figures: Mapping[str, Any], figure_cases: Mapping[str, list], all_cases: Sequence[str]) -> dict:
    """case -> {'profiles': set, 't_end': float, 'trajectory': bool, 'consumers': [names]}: the
    union over the :data:`CONSUMERS` that read the case; the window is the longest they need."""
    needs: dict = {}
    for name, consumer in CONSUMERS.items():
        for case in consumer_cases(figures, name, consumer, figure_cases, all_cases):
            n = needs.setdefault(case, {"profiles": set(), "t_end": 0.0, "trajectory": False, "consumers": []})
            n["profiles"].update(consumer.profiles)
            window = consumer.t_end
            n["t_end"] = max(n["t_end"], case_window(case) if window is None else float(window))
            n["trajectory"] = n["trajectory"] or consumer.trajectory
            n["consumers"].append(name)
    return needs


def simulation_sets(case: str, needs: Mapping[str, dict], user_sets: Sequence[str]) -> list[str]:
    """KEY=VALUE options of one pipeline simulation: what its consumers need (profiles,
    trajectory, window), then the user's ``overrides``/``case_overrides`` on top."""
    merged: dict = {}
    need = needs.get(case)
    if need is not None:
        names = [p for p in PROFILE_NAMES if p in need["profiles"]]
        merged["profiles"] = ",".join(names) if names else "none"
        merged["store_trajectory"] = "true" if need["trajectory"] else "false"
        if need["t_end"] != case_window(case):
            merged["t_end"] = repr(need["t_end"])
    merged.update(s.split("=", 1) for s in user_sets)
    return [f"{k}={v}" for k, v in sorted(merged.items())]


def simulation_families(figure_cases: Mapping[str, Sequence[str]], all_cases: Sequence[str]) -> dict[str, list[str]]:
    """The simulated cases in families: cases that figures show together (the connected
    components of the figure <-> case graph), in the engine's order.

    One cluster job per family (config ``cluster.simulation_jobs: family``) imports the
    engine once for all its cases. Named by the part of the first case's name before
    ``_`` (``model1``, ``s1``, ``s2``, ``s3`` for the paper's figures), else numbered.
    """
    parent = {c: c for c in all_cases}

    def root(c):
        while parent[c] != c:
            parent[c] = parent[parent[c]]
            c = parent[c]
        return c

    for cases in figure_cases.values():
        members = [c for c in cases if c in parent]
        for other in members[1:]:
            parent[root(other)] = root(members[0])
    families: dict[str, list[str]] = {}
    for case in all_cases:
        families.setdefault(root(case), []).append(case)
    named: dict[str, list[str]] = {}
    for k, cases in enumerate(families.values()):
        name = cases[0].split("_", 1)[0]
        if not name.isidentifier() or name in named:
            name = f"family{k + 1}"
        named[name] = cases
    return named


def simulation_priorities(families: Mapping[str, Sequence[str]]) -> dict[str, int]:
    """The order the simulate jobs start in, as Snakemake priorities (higher first): family by
    family (:func:`simulation_families`), the smallest first, in the engine's order within one.

    The figures are drawn in worker processes beside the simulations. Started in this order, a
    family's figures are drawn while the next family's simulations run, and the last family's
    figures are the run's tail; started in the DAG's order, the figures waited for nearly all
    the simulations.
    """
    order = [c for cases in sorted(families.values(), key=len) for c in cases]
    return {case: len(order) - k for k, case in enumerate(order)}


# --- the counterfactual runs ------------------------------------------------------------------
def counterfactual_sets(base_sets: Mapping[str, Sequence[str]], planned: Mapping[str, Any],
                        names: Sequence[str] | None = None) -> dict[str, list[str]]:
    """The counterfactual runs of one reading (:data:`geldp.study.claims.COUNTERFACTUALS`):
    ``"<case>@<name>"`` -> its ``KEY=VALUE`` options, the reading's simulation options of the
    case (``base_sets``: case -> options) with the counterfactual's overrides on top. A
    counterfactual whose overrides the case's resolved options already have (within 1e-3;
    ``planned``: case -> its planned identity) does not run for it: the reading made that
    choice already. ``names``: the counterfactuals to run (config ``headline.counterfactuals``;
    None: all)."""
    from ..study.claims import COUNTERFACTUALS
    from .integrity import planned_identity

    def same(a, b) -> bool:
        if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
            return abs(float(a) - float(b)) <= 1e-3 * max(abs(float(a)), abs(float(b)), 1e-300)
        return a == b

    out = {}
    for name, cf in COUNTERFACTUALS.items():
        if names is not None and name not in names:
            continue
        for case in () if cf.estimates else cf.cases:
            if case not in base_sets:
                continue
            if all(same(planned[case]["params"].get(k), v) for k, v in cf.overrides.items()):
                continue  # the reading has made this choice already
            merged = dict(s.split("=", 1) for s in base_sets[case])
            merged.update({k: ("true" if v is True else "false" if v is False else repr(v) if isinstance(v, float) else str(v))
                           for k, v in cf.overrides.items()})
            sets = [f"{k}={v}" for k, v in sorted(merged.items())]
            if planned_identity(case, sets) != planned[case]:  # an override that resolves to the same run
                out[f"{case}@{name}"] = sets
    return out


# --- running --------------------------------------------------------------------------------
def run_case(case: str, out: str, sets: list[str], log: str | None = None, *, write: bool = True,
             provenance: dict | None = None, summary: bool = True) -> dict | None:
    """Simulate ``case`` with ``KEY=VALUE`` overrides ``sets`` into ``out``.

    Returns a summary dict: ``status`` (``ok`` or ``failed``), ``category``, ``cause``,
    ``t_fail``, ``reason``, ``stats`` (the engine's solver statistics), ``h`` and ``t``
    (successful runs), ``timing``. ``write=False`` writes nothing (the stress map keeps
    only the summary). ``provenance`` (code version, config hash, package versions of the
    workflow run) is stored as the result's attribute; ``summary=False`` returns None instead
    (a worker process: nothing to send back). ``own_process``: this is a job process
    of its own (a cluster job), whose runs stop on a signal or when its parent process is gone
    (:func:`watch_job_process`). An exception (bad input, an
    interruption, a full disk) is logged, then re-raised: the job fails and nothing is
    left under ``out``.
    """
    try:
        result = _run_case(case, out, sets, log, write=write, provenance=provenance)
        return result if summary else None
    except BaseException as err:
        if log:
            Path(log).parent.mkdir(parents=True, exist_ok=True)
            with open(log, "a") as f:
                f.write(f"geldp simulate {case}: error: {type(err).__name__}: {err}\n")
        raise


_JOB_WATCH = {"started": False}
_JOB_SIGNALS = {2: "SIGINT (Ctrl-C)", 15: "SIGTERM", 1: "SIGHUP"}


def _descendants(pid: int) -> list[int]:
    """The processes under ``pid`` (Linux's /proc; none where it cannot be read)."""
    children: dict[int, list[int]] = {}
    for entry in os.listdir("/proc") if os.path.isdir("/proc") else []:
        fields = control.process_stat(int(entry)) if entry.isdigit() else None
        if fields is not None:
            children.setdefault(int(fields[1]), []).append(int(entry))
    out, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            out.append(child)
            todo.append(child)
    return out


JOB_PARENT_ENV = "GELDP_JOB_PARENT"


def watch_job_process(poll_s: float = 0.5) -> None:
    """In a job process of its own (a cluster job's Snakemake processes: the workflow calls this
    while the Snakefile is parsed, in the main thread, when it is not the main process), stop
    the process's runs inside their current step on SIGINT, SIGTERM or SIGHUP, and once the
    process that started it is gone.

    Snakemake runs a job's ``run:`` code in a thread of a ``--mode subprocess`` process that
    the cluster job's own Snakemake process starts (through ``sh -c``), and its SIGTERM handler
    waits for the job to finish: a signal to the job's process alone, or to all of them
    (``scancel``, a time limit), would let the simulation run on to its own wall-clock budget.
    So, with Python's documented interfaces only:

    * SIGINT and SIGHUP: the handlers installed here request the stop and send SIGTERM to the
      processes under this one (the job's ``--mode subprocess`` process, which does the same),
      and to those it starts later, then call the engine's handlers (:func:`geldp.engine.control.install_signal_handlers`);
    * SIGTERM, on which Snakemake's scheduler later puts its own handler: every signal that
      reaches a Python handler is also written to a wake-up pipe (:func:`signal.set_wakeup_fd`),
      whatever handler is installed, and a daemon thread that reads it does the same;
    * a daemon thread requests the stop once the job process that started this one is gone
      (its pid passed down in ``GELDP_JOB_PARENT``, or the parent: killed, or stopped before the
      shell between them started this process)."""
    if _JOB_WATCH["started"]:
        return
    control.install_signal_handlers(chain=True)
    forwarding = threading.Event()

    told: set[int] = set()

    def tell() -> None:
        for pid in set(_descendants(os.getpid())) - told:
            told.add(pid)
            try:
                os.kill(pid, signal.SIGTERM)
            except OSError:
                pass

    def forward():
        """SIGTERM to the processes started after the signal too (the job's process may not
        exist yet when it comes), until this process ends."""
        while True:
            time.sleep(0.1)
            tell()

    def stop(signum):
        control.request_stop(_JOB_SIGNALS[signum])
        if not forwarding.is_set():
            forwarding.set()
            tell()  # at once: after a SIGINT this process may end before a thread runs
            threading.Thread(target=forward, name="geldp-job-forward", daemon=True).start()

    # SIGINT and SIGHUP: here, before the handler installed above (Snakemake's KeyboardInterrupt
    # path ends this process at once, before a thread could pass the stop on)
    def passing_on(inner):
        def handler(sig, frame):
            stop(sig)
            inner(sig, frame)

        return handler

    for signum in (signal.SIGINT, signal.SIGHUP):
        signal.signal(signum, passing_on(signal.getsignal(signum)))
    # SIGTERM: through the wake-up pipe (Snakemake's scheduler replaces this handler)
    read_end, write_end = os.pipe()
    os.set_blocking(write_end, False)
    signal.set_wakeup_fd(write_end, warn_on_full_buffer=False)
    # the process to outlive none of: the job process that started this one (its pid passed down
    # in the environment: a --mode subprocess process's own parent is a shell, and when the job
    # process was stopped before that shell started it, this process is an orphan from birth),
    # else the parent
    parent = int(os.environ.get(JOB_PARENT_ENV) or 0) or os.getppid()
    os.environ[JOB_PARENT_ENV] = str(os.getpid())

    def on_signal():
        while True:
            for signum in os.read(read_end, 64):
                if signum in _JOB_SIGNALS:
                    stop(signum)

    def orphaned():
        while control.process_alive(parent):
            time.sleep(poll_s)
        control.request_stop(f"the job's parent process {parent} is gone (the cluster ended the job)")

    threading.Thread(target=on_signal, name="geldp-job-signals", daemon=True).start()
    threading.Thread(target=orphaned, name="geldp-orphan-watch", daemon=True).start()
    _JOB_WATCH["started"] = True


def _run_case(case, out, sets, log, *, write, provenance) -> dict:
    t_start = time.perf_counter()
    t_import = _import_engine()
    from ..engine.io import save_marker, save_result
    from ..engine.parameters import parse_assignments
    from ..study.runs import run

    command = "geldp simulate " + shlex.quote(case) + " --out " + shlex.quote(out) + "".join(
        f" --set {shlex.quote(s)}" for s in sets)
    overrides = parse_assignments(list(sets))  # bad input raises ParameterError: the job fails
    with integrator_messages() as printed:
        outcome = run(case, overrides)
    timing = {"import_s": t_import, **outcome.timing}
    summary = {"case": case, "status": "ok", "category": "ok", "cause": "", "t_fail": float("nan"), "reason": "",
               "stats": {}}
    if outcome.ok:
        result = outcome.result
        summary["stats"] = {k: v for k, v in result.stats.items() if isinstance(v, (int, float, str))}
        summary["h"], summary["t"] = result.h, result.t
        if write:
            t0 = time.perf_counter()
            extra = {"overrides": overrides, "command": command}
            if provenance is not None:
                extra["provenance"] = provenance
            # built and verified in memory, one atomic write; a stop request since the solve wins
            save_result(out, result, case, extra=extra, before_commit=control.raise_if_stopped)
            timing["write_s"] = time.perf_counter() - t0
    else:
        err = outcome.error
        summary.update(status="failed", category=err.category, cause=str(err.cause),
                       t_fail=float("nan") if err.t is None else float(err.t), reason=f"{err}")
        if write:
            t0 = time.perf_counter()
            save_marker(out, case, dict(s.split("=", 1) for s in sets), err, params=outcome.params.as_dict(),
                        before_commit=control.raise_if_stopped)
            timing["write_s"] = time.perf_counter() - t0
    timing["total_s"] = time.perf_counter() - t_start
    summary["timing"] = timing
    if log:
        _write_log(log, command, case, out, summary, printed)
    return summary


@contextlib.contextmanager
def integrator_messages():
    """What the integrators print while a run lasts, in a worker process of its own
    (:mod:`geldp.pipeline.pool`, one run at a time): SUNDIALS writes from C to file descriptors 1
    and 2, scikit-sundae's error handler to ``sys.stdout``, and both would reach the terminal
    Snakemake runs in. Collected instead (the case's log gets them); elsewhere (a job thread of
    the Snakemake process, where other jobs share the descriptors) and with GELDP_DEBUG=1 they
    pass. Yields a list that holds the text once the block has ended."""
    from . import pool

    printed: list[str] = []
    if not pool.in_worker() or os.environ.get("GELDP_DEBUG"):
        yield printed
        return
    import ctypes

    with tempfile.TemporaryFile() as aside:
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(OSError, ValueError, AttributeError):
                stream.flush()
        saved = {fd: os.dup(fd) for fd in (1, 2)}
        for fd in saved:
            os.dup2(aside.fileno(), fd)
        try:
            yield printed
        finally:
            for stream in (sys.stdout, sys.stderr):
                with contextlib.suppress(OSError, ValueError, AttributeError):
                    stream.flush()
            with contextlib.suppress(OSError, AttributeError):
                ctypes.CDLL(None).fflush(None)  # C stdio buffers, flushed to a file only at exit otherwise
            for fd, copy in saved.items():
                os.dup2(copy, fd)
                os.close(copy)
            aside.seek(0)
            printed.append(aside.read(1 << 20).decode("utf-8", "replace"))


def _write_log(log, command, case, out, summary, printed=()) -> None:
    timing = summary["timing"]
    Path(log).parent.mkdir(parents=True, exist_ok=True)
    with open(log, "w") as f:
        f.write(command + "\n")
        if summary["status"] == "ok":
            s = summary["stats"]
            f.write(f"{case}: h0 = {summary['h'][0]:.4f}, h_max = {summary['h'].max():.4f}, steps = {s.get('steps')}, "
                    f"rhs = {s.get('rhs_evaluations')}, integrator wall = {timing['integrator_s']:.3f} s -> {out}\n")
        else:
            f.write(f"geldp: simulation failed ({summary['category']}): {case}: {summary['reason']}\n")
            f.write(f"FAILED (marker written): {summary['reason']}\n")
        f.write("timing " + json.dumps({k: round(v, 5) for k, v in timing.items()}) + "\n")
        text = "".join(printed).strip()
        if text:
            f.write("integrator messages:\n" + text + "\n")
