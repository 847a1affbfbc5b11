"""Run one case: build the PDE, drive it with py-pde's Controller, collect results."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pde
from pde.trackers.interrupts import FixedInterrupts

from .control import RunGuard, RunInterrupted, stop_reason
from .model import GelDiffusiophoresisPDE
from .parameters import Parameters, output_times
from .solver import SOLVERS, CVODESolver, ScipyBDFSolver, SimulationError, WellPosednessMonitor


@dataclass
class Result:
    params: Parameters
    model: GelDiffusiophoresisPDE
    t: np.ndarray
    states: np.ndarray  # compact state vectors, one row per output time
    series: dict[str, np.ndarray]
    rates: dict[str, np.ndarray]
    stats: dict
    trajectory: pde.MemoryStorage | None = None  # the raw py-pde fields (store_trajectory)

    @property
    def h(self) -> np.ndarray:
        return self.series["height"]


def make_solver(model: GelDiffusiophoresisPDE, params: Parameters):
    """The py-pde solver of the run's ``solver`` option (:data:`geldp.engine.solver.SOLVERS`)."""
    return SOLVERS[params.solver](model, params)


def simulate(
    params: Parameters,
    *,
    storage: pde.storage.StorageBase | None = None,
    progress: bool = False,
) -> Result:
    """Solve one case.

    Args:
        params: the resolved options (:func:`geldp.engine.cases.case_parameters`).
        storage: a py-pde storage to fill at the output times (default: with
            ``store_trajectory``, the raw fields are kept in memory as ``Result.trajectory``).
        progress: show py-pde's progress bar.

    Returns:
        :class:`Result`: times, heights, series, profiles' raw material, solver statistics.

    Raises:
        SimulationError: the run failed or lost well-posedness, or its wall-clock budget
            ``max_wall_time`` (checked inside every step) was used up.
        RunInterrupted: a stop was requested (a signal, :mod:`geldp.engine.control`).
    """
    model = GelDiffusiophoresisPDE(params)
    state = model.get_initial_state()
    # the compiled kernels are loaded (or compiled, with a cold numba cache) on their first
    # call: do that before the run's clock starts, so the budget measures the run itself
    y0 = model.initial_vector()
    model.rhs(0.0, y0)
    model.jacobian_into(0.0, y0, np.zeros((model.size, model.size)), 1e-9)
    model.parabolicity_margin(y0[model.i_gel : model.i_gel + model.n_gel_state].reshape(model.N, model.nvg))
    model.checks(y0)
    guard = RunGuard(params.max_wall_time)
    guard.check(0.0)
    model.guard = guard
    times = output_times(params)
    solver = make_solver(model, params)
    compact = isinstance(solver, (CVODESolver, ScipyBDFSolver))
    trackers: list = []
    rows: list[np.ndarray] = []
    rec_t: list[float] = []
    if compact:
        # the solver records (and checks) every output itself: py-pde interrupts only where a
        # tracker needs the state (storage, progress bar)
        solver.set_outputs(times)
    else:
        # the explicit solver: py-pde's Controller stops at every output; the same checks there
        monitor = WellPosednessMonitor(model, check_parabolicity=params.check_parabolicity)

        def record(state, t):
            y = model.pack(state.data)
            monitor.check(float(t), y)
            rows.append(np.array(y, copy=True))
            rec_t.append(float(t))

        trackers.append(pde.CallbackTracker(record, interrupts=FixedInterrupts(times)))
    # store_trajectory: the raw fields at the output times are unpacked from the recorded
    # states after the run (the same states a storage tracker would see, without stopping
    # the integrator at every output); a storage passed in is filled as the run goes
    trajectory = pde.MemoryStorage() if storage is None and params.store_trajectory else None
    if trajectory is not None and not compact:
        storage = trajectory
    if storage is not None:
        trackers.append(storage.tracker(interrupts=FixedInterrupts(times)))
    if progress:
        trackers.append(pde.ProgressTracker(interrupts=float(times[-1]) / 100.0))

    controller = pde.Controller(solver, t_range=(0.0, float(times[-1])), tracker=trackers)
    start = time.perf_counter()
    controller.run(state, dt=None if compact else params.explicit_dt)
    wall = time.perf_counter() - start
    if not controller.info.get("successful", False):
        if controller.info.get("stop_reason") == "User interrupted simulation":  # py-pde caught Ctrl-C
            raise RunInterrupted(stop_reason() or "SIGINT (Ctrl-C)", guard.t)
        raise SimulationError(f"simulation stopped: {controller.info.get('stop_reason')}", None, "step-size")
    if compact:
        rec_t, rows = solver.out_t, solver.out_y
    if len(rec_t) < 2:
        raise SimulationError(f"only {len(rec_t)} output time(s) recorded (time step larger than the window?)",
                              None, "step-size")

    t = np.array(rec_t)
    states = np.array(rows)
    if trajectory is not None and compact:
        trajectory.start_writing(state, info=controller.diagnostics)
        trajectory.times, trajectory.data = list(t), list(model.unpack_all(states))
        trajectory.end_writing()
    series = dict(model.totals(states))
    gels = model.gel_states(states)
    series["parabolicity_margin"] = model.parabolicity_margin(gels).min(axis=1)
    # Rates come from time differences of the stored states (second order): the
    # right-hand side at an interpolated output state of this stiff system (rates
    # up to ~1e5) amplifies the integrator's tolerance-level error into cell-to-cell
    # noise, so it is used only for algebraic quantities (U, nu_DP).
    model.guard = None  # post-processing is not part of the run's budget
    flow_speed, mobility = model.details_all(states)
    series["flow_speed"] = flow_speed  # U of Eq. flow
    J = gels[:, :, 0]
    edge = 2 if len(t) > 2 else 1
    series["interface_velocity"] = np.gradient(series["height"], t, edge_order=edge)  # dh/dt
    rates = {
        "strain_rate": np.gradient(J, t, axis=0, edge_order=edge),  # d eps/dt = dJ/dt
        "mobility": mobility,  # nu_DP(Z, t)
    }
    if compact:
        stats = dict(solver.stats)
    else:
        stats = {"steps": int(solver.info.get("steps", 0)), "rhs_evaluations": int(solver.info.get("steps", 0)),
                 "jacobian_evaluations": 0, "wall_time_s": wall}
    stats["controller_wall_time_s"] = wall
    stats["method"] = solver.info.get("method", params.solver)
    return Result(params=params, model=model, t=t, states=states, series=series, rates=rates, stats=stats,
                  trajectory=trajectory)
