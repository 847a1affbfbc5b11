"""Run one case with the engine, in the calling process, and handle its outcome.

Used by the ``simulate`` rule's ``run:`` directive (and the benchmark and stress
rules): Snakemake executes it in its own process (``workflow/rules/simulate.smk``
sets ``use_threads``), so py-pde, numba and scipy are imported once per workflow
run instead of once per job (~0.6 s each against ~0.1 s of solving).

Outcomes, as with ``geldp simulate``:

* success: the result file is built in memory, verified from those bytes
  (:func:`geldp.io.save_result`) and written with one atomic rename;
* the run failed or the model is ill-posed there (the CLI's exit status 3): a
  *failure marker* is written instead: an HDF5 file with attributes
  ``status="failed"``, ``category`` (ill-posed, step-size collapse, unphysical state,
  out of time), ``cause`` (the detector), ``t_fail``, ``reason`` (the engine's
  one-line message), ``case``, ``overrides`` and no datasets, so tables and figures
  show the gap and its reason;
* bad input (the CLI's exit status 2: unknown option, value out of range) raises,
  failing the job; so does an interruption (:class:`geldp.control.RunInterrupted`,
  raised inside the run's current step when Snakemake receives SIGINT/SIGTERM/SIGHUP).

Every job's log ends with one line ``timing {json}``: import, set-up, integrator,
controller, write and verify seconds (``workflow/scripts/pipeline_timing.py`` sums
them over a run).
"""

from __future__ import annotations

import json
import shlex
import threading
import time
from pathlib import Path

_IMPORTED = {}


_IMPORT_LOCK = threading.Lock()


def _engine():
    """Import the engine once per process; return (modules, seconds spent importing)."""
    with _IMPORT_LOCK:
        return _engine_locked()


def _engine_locked():
    if not _IMPORTED:
        t0 = time.perf_counter()
        from geldp import __version__
        from geldp.cases import case_parameters
        from geldp.control import RunInterrupted
        from geldp.io import save_marker, save_result
        from geldp.parameters import parse_assignments
        from geldp.simulation import simulate
        from geldp.solver import SimulationError

        _IMPORTED.update(
            version=__version__, case_parameters=case_parameters, RunInterrupted=RunInterrupted,
            save_marker=save_marker, save_result=save_result, parse_assignments=parse_assignments,
            simulate=simulate, SimulationError=SimulationError,
        )
        return _IMPORTED, time.perf_counter() - t0
    return _IMPORTED, 0.0


# --- the consumers table: what each simulation stores and how long it runs ----------------
def case_window(case: str) -> float:
    """The case's own window t_end (cases.py, else the engine default)."""
    from geldp.cases import CASES
    from geldp.parameters import OPTIONS

    return float(CASES[case].overrides.get("t_end", OPTIONS["t_end"].default))


def consumer_cases(config: dict, name: str, spec: dict, figure_cases: dict, all_cases: list) -> list:
    """Cases a consumer reads: 'all', a list, 'figures.<fig>.<key>', or its own figure's."""
    sel = spec.get("cases")
    if sel is None:
        if name not in figure_cases:
            raise ValueError(f"config consumers.{name}: no 'cases' and not a figure label")
        return list(figure_cases[name])
    if sel == "all":
        return list(all_cases)
    if isinstance(sel, str):
        parts = sel.split(".")
        if len(parts) != 3 or parts[0] != "figures" or parts[1] not in config.get("figures", {}):
            raise ValueError(f"config consumers.{name}.cases: {sel!r} is not 'all', a list or figures.<fig>.<key>")
        value = config["figures"][parts[1]][parts[2]]
        return [value] if isinstance(value, str) else list(value)
    return list(sel)


def consumer_needs(config: dict, figure_cases: dict, all_cases: list) -> dict:
    """case -> {'profiles': set, 't_end': float, 'trajectory': bool, 'consumers': [names]}.

    The union over the consumers (config ``consumers``) that read the case; the window
    is the longest one they need (``t_end`` omitted = the case's own window).
    """
    from geldp.cases import CASES
    from geldp.parameters import PROFILE_NAMES

    needs: dict = {}
    for name, spec in (config.get("consumers") or {}).items():
        spec = spec or {}
        bad = set(spec.get("profiles", [])) - set(PROFILE_NAMES)
        if bad:
            raise ValueError(f"config consumers.{name}: unknown profile(s) {sorted(bad)} (engine: {', '.join(PROFILE_NAMES)})")
        for case in consumer_cases(config, name, spec, figure_cases, all_cases):
            if case not in CASES:
                raise ValueError(f"config consumers.{name}: unknown case {case!r}")
            n = needs.setdefault(case, {"profiles": set(), "t_end": 0.0, "trajectory": False, "consumers": []})
            n["profiles"].update(spec.get("profiles", []))
            window = spec.get("t_end")
            n["t_end"] = max(n["t_end"], case_window(case) if window is None else float(window))
            n["trajectory"] = n["trajectory"] or bool(spec.get("trajectory", False))
            n["consumers"].append(name)
    return needs




def simulation_sets(case: str, needs: dict, user_sets: list) -> list:
    """KEY=VALUE options of one pipeline simulation: what its consumers need (profiles,
    trajectory, window), then the user's ``overrides``/``case_overrides`` on top."""
    from geldp.parameters import PROFILE_NAMES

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


def run_case(case: str, out: str, sets: list[str], log: str | None = None, *, write: bool = True,
             provenance: dict | None = None) -> dict:
    """See :func:`_run_case`; an exception (bad input, an interruption, a full disk) is logged,
    then re-raised (the job fails; nothing is left under ``out``)."""
    try:
        return _run_case(case, out, sets, log, write=write, provenance=provenance)
    except BaseException as err:
        if log:
            Path(log).parent.mkdir(parents=True, exist_ok=True)
            with open(log, "a") as f:
                f.write(f"geldp simulate {case}: error: {type(err).__name__}: {err}\n")
        raise


def _run_case(case: str, out: str, sets: list[str], log: str | None = None, *, write: bool = True,
              provenance: dict | None = None) -> dict:
    """Simulate ``case`` with ``KEY=VALUE`` overrides ``sets`` into ``out``.

    Returns a summary dict: ``status`` (``ok`` or ``failed``), ``category``,
    ``cause``, ``t_fail``, ``reason``, ``stats`` (the engine's solver statistics),
    ``h`` (the height series, successful runs), ``timing``. ``write=False`` writes
    nothing (the stress map keeps only the summary). ``provenance`` (code version, config
    hash, package versions of the workflow run) is stored as the result's attribute.
    """
    t_start = time.perf_counter()
    eng, t_import = _engine()
    command = "geldp simulate " + shlex.quote(case) + " --out " + shlex.quote(out) + "".join(
        f" --set {shlex.quote(s)}" for s in sets)
    overrides = eng["parse_assignments"](list(sets))  # bad input raises ParameterError: the job fails
    params = eng["case_parameters"](case, overrides)
    t_setup = time.perf_counter()
    summary = {"case": case, "status": "ok", "category": "ok", "cause": "", "t_fail": float("nan"), "reason": "", "stats": {}}
    timing = {"import_s": t_import, "setup_s": t_setup - t_start - t_import}
    try:
        t0 = time.perf_counter()
        result = eng["simulate"](params)
        timing["run_s"] = time.perf_counter() - t0
        timing["integrator_s"] = float(result.stats.get("wall_time_s", float("nan")))
        timing["controller_s"] = float(result.stats.get("controller_wall_time_s", float("nan")))
        summary["stats"] = {k: v for k, v in result.stats.items() if isinstance(v, (int, float, str))}
        summary["h"] = result.h
        summary["t"] = result.t
        if write:
            t0 = time.perf_counter()
            # built and verified in memory, then one atomic write (geldp.io): no HDF5 lock is ever held
            extra = {"overrides": overrides, "command": command}
            if provenance is not None:
                extra["provenance"] = provenance
            eng["save_result"](out, result, case, extra=extra)
            timing["write_s"] = time.perf_counter() - t0
    except eng["SimulationError"] as err:
        timing.setdefault("run_s", time.perf_counter() - t_setup)
        summary.update(status="failed", category=err.category, cause=str(err.cause),
                       t_fail=float("nan") if err.t is None else float(err.t),
                       reason=f"{err}")
        if write:
            t0 = time.perf_counter()
            eng["save_marker"](out, case, dict(s.split("=", 1) for s in sets), err)
            timing["write_s"] = time.perf_counter() - t0
    timing["total_s"] = time.perf_counter() - t_start
    summary["timing"] = timing
    if log:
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
    return summary


def stress_job(run_id: str, case: str, sets: list[str], meta: dict, out: str, log: str) -> dict:
    """One run of the stability stress map: simulate without writing a result file and
    record its class (ok or the engine's failure category) and evidence as JSON."""
    from geldp.benchmarking import classify

    summary = run_case(case, out, sets, log, write=False)
    row = {"id": run_id, "block": meta["block"], "case": case, "axes": meta["axes"], "options": meta["options"],
           "sets": sets, **classify(summary), "reason": summary["reason"],
           "wall_s": summary["timing"].get("total_s"), "integrator_s": summary["timing"].get("integrator_s"),
           "steps": summary["stats"].get("steps"), "h_max": float(max(summary["h"])) if "h" in summary else None,
           "h_end": float(summary["h"][-1]) if "h" in summary else None}
    tmp = Path(out).with_suffix(".json.part")
    tmp.parent.mkdir(parents=True, exist_ok=True)
    tmp.write_text(json.dumps(row, indent=1, default=str))
    tmp.replace(out)
    return row

