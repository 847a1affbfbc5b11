"""Run one case with the engine, in the calling process, and handle its outcome.

Used by the ``simulate`` rule's ``run:`` directive (and the benchmark and stress
rules): Snakemake executes it in its own process (``workflow/rules/simulate.smk``
sets ``use_threads``), so py-pde, numba and scipy are imported once per workflow
run instead of once per job (~0.6 s each against ~0.1 s of solving).

Outcomes, as with ``geldp simulate``:

* success: the result file is written under a temporary name, read back with
  :func:`geldp.io.verify_result` (a truncated or inconsistent file fails the job)
  and renamed;
* the run failed or the model is ill-posed there (the CLI's exit status 3): a
  *failure marker* is written instead: an HDF5 file with attributes
  ``status="failed"``, ``category`` (ill-posed, step-size collapse, unphysical state,
  out of time), ``cause`` (the detector), ``t_fail``, ``reason`` (the engine's
  one-line message), ``case``, ``overrides`` and no datasets, so tables and figures
  show the gap and its reason;
* bad input (the CLI's exit status 2: unknown option, value out of range) raises,
  failing the job.

Every job's log ends with one line ``timing {json}``: import, set-up, integrator,
controller, write and verify seconds (``workflow/scripts/pipeline_timing.py`` sums
them over a run).
"""

from __future__ import annotations

import json
import re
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
        import h5py
        import pde

        from geldp import __version__
        from geldp.cases import case_parameters
        from geldp.io import CorruptResultError, atomic_path, verify_result, write_result
        from geldp.parameters import parse_assignments
        from geldp.simulation import simulate
        from geldp.solver import SimulationError

        _IMPORTED.update(
            h5py=h5py, pde=pde, version=__version__, case_parameters=case_parameters,
            CorruptResultError=CorruptResultError, atomic_path=atomic_path, verify_result=verify_result,
            write_result=write_result, parse_assignments=parse_assignments, simulate=simulate,
            SimulationError=SimulationError,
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


# "geldp: simulation failed (<category>): <case>: <message>" (geldp.cli)
CLI_FAILURE = re.compile(r"simulation failed \((?P<category>[^)]*)\):\s*(?:(?P<case>[^:\s]+):\s*)?(?P<message>.*)")


def parse_cli_failure(text: str) -> dict[str, str] | None:
    """Category, case and message of the CLI's failure line in ``text`` (None if absent)."""
    for line in reversed(text.splitlines()):
        m = CLI_FAILURE.search(line)
        if m:
            return {"category": m["category"].strip(), "case": (m["case"] or "").strip(), "message": m["message"].strip()}
    return None


def write_marker(path, case: str, sets: dict, error) -> None:
    """Failure marker for a run that raised :class:`geldp.solver.SimulationError`."""
    eng, _ = _engine()
    with eng["atomic_path"](path) as tmp:
        with eng["h5py"].File(tmp, "w") as f:
            f.attrs["status"] = "failed"
            f.attrs["exit_status"] = 3
            f.attrs["category"] = error.category
            f.attrs["cause"] = str(error.cause)
            f.attrs["t_fail"] = float("nan") if error.t is None else float(error.t)
            f.attrs["reason"] = str(error)
            f.attrs["case"] = case
            f.attrs["overrides"] = json.dumps(sets)
            f.attrs["code_version"] = eng["version"]


def run_case(case: str, out: str, sets: list[str], log: str | None = None, *, write: bool = True) -> dict:
    """See :func:`_run_case`; an exception (bad input, corrupt file) is logged, then re-raised."""
    try:
        return _run_case(case, out, sets, log, write=write)
    except Exception as err:
        if log:
            Path(log).parent.mkdir(parents=True, exist_ok=True)
            with open(log, "a") as f:
                f.write(f"geldp simulate {case}: error: {type(err).__name__}: {err}\n")
        raise


def _run_case(case: str, out: str, sets: list[str], log: str | None = None, *, write: bool = True) -> dict:
    """Simulate ``case`` with ``KEY=VALUE`` overrides ``sets`` into ``out``.

    Returns a summary dict: ``status`` (``ok`` or ``failed``), ``category``,
    ``cause``, ``t_fail``, ``reason``, ``stats`` (the engine's solver statistics),
    ``h`` (the height series, successful runs), ``timing``. ``write=False`` skips the
    result file (markers are still written for failures).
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
        with eng["atomic_path"](out) as tmp:
            storage = eng["pde"].FileStorage(str(tmp), write_mode="truncate") if (write and params.store_trajectory) else None
            t0 = time.perf_counter()
            result = eng["simulate"](params, storage=storage)
            timing["run_s"] = time.perf_counter() - t0
            timing["integrator_s"] = float(result.stats.get("wall_time_s", float("nan")))
            timing["controller_s"] = float(result.stats.get("controller_wall_time_s", float("nan")))
            summary["stats"] = {k: v for k, v in result.stats.items() if isinstance(v, (int, float, str))}
            summary["h"] = result.h
            summary["t"] = result.t
            t0 = time.perf_counter()
            if write:
                if storage is not None:
                    storage.close()
                with eng["h5py"].File(tmp, "a") as f:
                    eng["write_result"](f, result, case, extra={"overrides": overrides, "command": command})
                timing["write_s"] = time.perf_counter() - t0
                t0 = time.perf_counter()
                eng["verify_result"](tmp)  # CorruptResultError fails the job before the rename
                timing["verify_s"] = time.perf_counter() - t0
            else:
                raise _NoWrite
    except _NoWrite:
        pass
    except eng["SimulationError"] as err:
        timing.setdefault("run_s", time.perf_counter() - t_setup)
        summary.update(status="failed", category=err.category, cause=str(err.cause),
                       t_fail=float("nan") if err.t is None else float(err.t),
                       reason=f"{err}")
        if write:
            t0 = time.perf_counter()
            write_marker(out, case, dict(s.split("=", 1) for s in sets), err)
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


class _NoWrite(Exception):
    """Internal: leave the atomic_path block without renaming a result file."""
