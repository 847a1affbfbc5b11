"""Run a case in this process: the one "simulate and summarise" wrapper.

The fidelity study, the scans, the calibration, the benchmarks and the pipeline's
simulate job all run cases through :func:`run`, which returns an :class:`Outcome`:
the engine's :class:`~geldp.engine.simulation.Result` or its
:class:`~geldp.engine.solver.SimulationError`, with the timings. ``Outcome.as_dict()``
is the plain-dict layout of a loaded file (:func:`geldp.engine.io.load`), so results
computed in memory and results read from disk go through the same analysis.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..engine.cases import case_parameters
from ..engine.errors import SimulationError
from ..engine.io import STATUS_FAILED, STATUS_OK, profiles
from ..engine.parameters import Parameters

if TYPE_CHECKING:  # the engine (py-pde, the compiled kernels) loads on the first run, not on import
    from ..engine.simulation import Result


@dataclass
class Outcome:
    """One run: ``result`` (success) or ``error`` (a failed or ill-posed run), and timings."""

    case: str
    params: Parameters
    result: Result | None = None
    error: SimulationError | None = None
    timing: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.result is not None

    def as_dict(self) -> dict[str, Any]:
        """A result dict, or a failure marker dict (``status``, ``category``, ``t_fail``,
        ``reason`` as ``<category>: <message>``, ``params``), as :func:`geldp.engine.io.load` returns."""
        if self.result is None:
            err = self.error
            return {"status": STATUS_FAILED, "case": self.case, "category": err.category, "t_fail": err.t,
                    "reason": f"{err.category}: {err}".strip(), "params": self.params.as_dict(),
                    "wall_s": self.timing.get("total_s", float("nan"))}
        out = result_dict(self.result, self.case)
        out["wall_s"] = self.timing.get("total_s", float("nan"))
        return out

    def summary(self) -> dict[str, Any]:
        """Status, timings and solver work of the run (benchmarks, logs)."""
        if self.result is None:
            return {"status": self.error.category, "reason": str(self.error).splitlines()[0], **self.timing}
        s = self.result.stats
        return {"status": "ok", **self.timing, "steps": s["steps"], "rhs": s["rhs_evaluations"],
                "jac": s["jacobian_evaluations"]}


def result_dict(result: Result, case: str) -> dict[str, Any]:
    """An in-memory result as the plain dict :func:`geldp.engine.io.load` returns for a file."""
    return {
        "status": STATUS_OK, "case": case, "t": np.asarray(result.t), "h": np.asarray(result.h),
        "series": {k: np.asarray(v) for k, v in result.series.items()},
        "profiles": profiles(result), "params": result.params.as_dict(),
        "estimated": result.params.estimated, "solver_stats": dict(result.stats),
    }


def run(case: str, overrides: Mapping[str, Any] | None = None, limits: Mapping[str, Any] | None = None) -> Outcome:
    """Run a case in this process.

    Args:
        case: a case name.
        overrides: engine options on top of the case's own.
        limits: engine options that bound the run (e.g. ``max_steps``, ``max_wall_time``).

    Returns:
        :class:`Outcome`: the result, or the error of a failed or ill-posed run, and timings.

    Raises:
        ParameterError: bad input.
        RunInterrupted: a stop was requested.
    """
    from ..engine.simulation import simulate

    start = time.perf_counter()
    params = case_parameters(case, {**dict(overrides or {}), **dict(limits or {})})
    outcome = Outcome(case, params, timing={"setup_s": time.perf_counter() - start})
    t0 = time.perf_counter()
    try:
        outcome.result = simulate(params)
    except SimulationError as err:
        outcome.error = err
    outcome.timing["run_s"] = time.perf_counter() - t0
    if outcome.result is not None:
        stats = outcome.result.stats
        outcome.timing["integrator_s"] = float(stats.get("wall_time_s", float("nan")))
        outcome.timing["controller_s"] = float(stats.get("controller_wall_time_s", float("nan")))
    outcome.timing["total_s"] = time.perf_counter() - start
    return outcome


def estimates(overrides: Mapping[str, Any] | None = None) -> dict[str, float]:
    """P1-P3 estimates under ``overrides`` (the values ``geldp estimate --json`` prints)."""
    return Parameters(dict(overrides or {})).estimates()
