"""Time integration: py-pde solver classes around stiff BDF integrators.

The model is stiff (reaction rate 5e4, acid diffusivity 3000, nu_DP ~ 900):
py-pde's explicit and Picard-implicit steppers need time steps of ~1e-8 tau.  We
therefore plug Newton-based variable-order BDF integrators into py-pde's solver
framework (``pde.solvers.base.SolverBase``): the py-pde ``Controller`` drives the
run, calls the trackers (storage, progress bar, our diagnostics) at the output
times, and our stepper advances a persistent integrator between them.

* :class:`CVODESolver` -- SUNDIALS CVODE (scikit-sundae), BDF orders 1-5, banded
  direct linear solver with a finite-difference banded Jacobian (the compact state
  is cell-interleaved, so every local coupling lies in a band of half width
  2 n_vars - 1).  Default: fastest by measurement (``snakemake benchmark``, docs/performance.md).
* :class:`ScipyBDFSolver` -- ``scipy.integrate.BDF`` with the same banded sparsity
  pattern, or a dense finite-difference Jacobian (``sparse=False``, "plain" BDF).
* :class:`CompactEulerSolver` -- py-pde's explicit Euler (fixed step), for comparison.

Global couplings that lie outside the band (the interface velocity h_t in the
moving supernatant mesh, and the Scenario 3 flow U = k_f,min dp) are left out of
the Newton matrix; they are weak, and the Newton iteration converges regardless.
"""

from __future__ import annotations

import time

import numpy as np
from pde.solvers import EulerSolver
from pde.solvers.base import SolverBase

from .errors import FAILURE_CLASSES, SimulationError  # noqa: F401  (re-exported: the solvers raise it)


class WellPosednessMonitor:
    """Checks states at the output times; raises :class:`SimulationError` at the first bad one.

    :meth:`check` judges one state; :meth:`check_batch` judges a run of recorded states in
    one compiled pass (the solvers check their outputs in batches, so the per-output cost
    is a few microseconds) and reports the first failure in time order, exactly as one
    check per output would.
    """

    def __init__(self, model, oscillation_limit: float = 1.5, check_parabolicity: bool = True):
        self.model = model
        self.oscillation_limit = oscillation_limit
        self.check_parabolicity = check_parabolicity
        self.previous_oscillation = 0.0

    def check(self, t: float, y: np.ndarray) -> None:
        if not np.all(np.isfinite(y)):
            raise SimulationError(f"non-finite values in the state at t = {t:.6g}", t, "nan")
        self._judge(t, self.model.checks(y))

    def check_batch(self, ts, ys) -> None:
        if not len(ts):
            return
        Y = np.asarray(ys)
        finite = np.all(np.isfinite(Y), axis=1)
        infos = self.model.checks_batch(Y)
        for t, ok, info in zip(ts, finite, infos, strict=True):
            if not ok:
                raise SimulationError(f"non-finite values in the state at t = {t:.6g}", t, "nan")
            self._judge(t, info)

    def _judge(self, t: float, info) -> None:
        if info["min_J"] <= 0:
            raise SimulationError(f"loss of well-posedness at t = {t:.6g}: J <= 0 (min J = {info['min_J']:.3g})", t, "J<=0")
        if info["max_J"] > self.model.params.max_volume_change:
            raise SimulationError(
                f"unphysical state at t = {t:.6g}: J = {info['max_J']:.3g} > max_volume_change = "
                f"{self.model.params.max_volume_change:g} (local swelling runaway)", t, "J>max")
        if info["min_fluid"] <= 0:
            raise SimulationError(f"loss of well-posedness at t = {t:.6g}: Phi_f <= 0 (min = {info['min_fluid']:.3g})", t, "Phi_f<=0")
        if info["margin"] <= 0 and self.check_parabolicity:
            raise SimulationError(
                f"loss of parabolicity at t = {t:.6g}: dp/dJ at fixed true copper fraction = "
                f"{info['margin']:.3g} <= 0 at Z = {info['margin_Z']:.3f} (backward diffusion; "
                "the model is ill-posed there, e.g. nu_dp_mode or mixing_prefactor)",
                t,
                "parabolicity",
            )
        # grid-scale structure that persists over two outputs: a sawtooth or a one-cell
        # spike gives a ratio of 2, a boundary layer one or two cells wide about 1
        # (initial layers, unresolved for t < 1e-3, decay and are not flagged)
        osc = info["oscillation"]
        if osc > self.oscillation_limit and self.previous_oscillation > self.oscillation_limit:
            raise SimulationError(
                f"grid-scale structure in J persisting at t = {t:.6g} (second/first difference ratio "
                f"{osc:.3g}; oscillations or a one-cell spike: ill-posed or unresolved)", t, "oscillation"
            )
        self.previous_oscillation = osc


class _CompactSolver(SolverBase):
    """Common part: the compact state, the output times, statistics, the py-pde state.

    The solver records the states at every output time itself (``set_outputs``; read back
    as ``out_t``, ``out_y``), between as few py-pde interrupts as the trackers need, and
    checks them with the monitor in batches of :data:`CHECK_BATCH`.
    """

    CHECK_BATCH = 16

    def __init__(self, pde, *, rtol=1e-5, atol=1e-9, max_steps=200000, max_order=5, monitor=True,
                 check_parabolicity=True, backend="numpy"):
        super().__init__(pde, backend=backend)
        self.rtol, self.atol, self.max_steps, self.max_order = rtol, atol, max_steps, max_order
        self.monitor = WellPosednessMonitor(pde, check_parabolicity=check_parabolicity) if monitor else None
        self.y = None  # compact state at the last output time
        self.stats = {"steps": 0, "rhs_evaluations": 0, "jacobian_evaluations": 0, "wall_time_s": 0.0,
                      "min_step": np.inf, "max_step": 0.0}
        self.info["stats"] = self.stats
        self.set_outputs(np.array([]))

    def set_outputs(self, times) -> None:
        """The times at which the solver records the state (``out_t``, ``out_y``)."""
        self.outputs = np.asarray(times, dtype=float)
        self.out_t: list[float] = []
        self.out_y: list[np.ndarray] = []
        self._next = 0
        self._checked = 0

    def _record(self, t: float, y: np.ndarray) -> None:
        self.y = y
        self.out_t.append(float(t))
        self.out_y.append(y)
        if len(self.out_t) - self._checked >= self.CHECK_BATCH:
            self._check_pending()

    def _check_pending(self) -> None:
        if self.monitor is not None:
            self.monitor.check_batch(self.out_t[self._checked:], self.out_y[self._checked:])
        self._checked = len(self.out_t)

    def _due(self, t_end: float) -> float | None:
        """The next output time within the interval ending at ``t_end``, if any."""
        if self._next < len(self.outputs) and self.outputs[self._next] <= t_end * (1 + 1e-12) + 1e-300:
            return float(self.outputs[self._next])
        return None

    def _record_initial(self, t_start: float, y0: np.ndarray) -> None:
        """At the first step: the initial state is an output when the first output time is t_start."""
        if self._due(t_start) is not None:
            self._record(t_start, np.array(y0))
            self._next += 1

    def _targets(self, t_end: float):
        """(output time or None, time to reach) for each stop within the interval ending at
        ``t_end``: every output time due, then ``t_end`` itself unless it was the last output."""
        while True:
            t_out = self._due(t_end)
            if t_out is None and self.out_t and t_end <= self.out_t[-1]:
                return  # the interval ends at the output just recorded
            yield t_out, (t_end if t_out is None else t_out)
            if t_out is None:
                return

    def _rhs_counted(self, t, y):
        """scipy's right-hand side: a new array (scipy keeps it), the rest as CVODE's path
        (:meth:`rhs_into`, the model's scratch arrays reused), so the comparison times the
        integrators, not different wrappers around one kernel (1-3 us a call less than
        ``model.rhs``, which allocates its five scratch arrays per call)."""
        self.stats["rhs_evaluations"] += 1
        out = np.empty(self.pde.size)
        self.pde.rhs_into(t, np.ascontiguousarray(y, dtype=float), out)
        return out

    def _finish_interval(self, state, t, y):
        self._check_pending()
        self.pde.unpack(y, out=state.data)  # the py-pde state, for the trackers
        self.info["steps"] = self.stats["steps"]
        return t

    def _fail(self, message, t, y):
        self._check_pending()  # an earlier output that is already bad is the first failure
        cause = ""
        if y is not None and self.monitor is not None:
            try:
                self.monitor.check(float(t), np.asarray(y))
            except SimulationError as err:
                raise SimulationError(f"{err} (last accepted step; integrator: {message})", err.t, err.cause) from None
            cause = " (state still well-posed: tighten tolerances or refine the grid)"
        raise SimulationError(f"time integrator failed at t = {float(t):.6g}: {message}{cause}", float(t), "step-size")

    def _initial_vector(self, state):
        y0 = self.pde.pack(state.data)
        if self.y is not None and len(self.y) == len(y0):
            idx = self.pde.extra_indices()
            y0[idx] = self.y[idx]
        return y0


class BandedJacobian:
    """Finite-difference banded Jacobian, 2 bw + 1 RHS evaluations (column groups).

    Unlike CVODE's built-in difference quotient it evaluates the right-hand side
    with the global quantities frozen (the Scenario 3 flow U = k_f,min dp, the
    supernatant length L and mesh speed h_t), so out-of-band dependences never
    leak into band entries; the Newton matrix then satisfies the mass balances
    exactly (c^T J = 0) and total copper and acid are conserved to round-off.
    """

    def __init__(self, model, n, bw, atol, stats):
        self.model, self.n, self.bw, self.stats = model, n, bw, stats
        self.floor = max(float(atol), 1e-12) * 1e3

    def __call__(self, t, y, yp, JJ):
        self.stats["jacobian_evaluations"] += 1
        self.model.jacobian_into(t, y, JJ, self.floor)  # compiled: one call for every column group
        self.stats["rhs_evaluations"] += min(2 * self.bw + 1, self.n) + 1


class CVODESolver(_CompactSolver):
    """SUNDIALS CVODE BDF with a banded Newton matrix, as a py-pde solver."""

    name = "geldp_cvode"

    def make_stepper(self, state, dt=None):
        from sksundae.cvode import CVODE

        model = self.pde
        bw = model.bandwidth()
        self._select_backend(state)

        def rhsfn(t, y, yp):
            self.stats["rhs_evaluations"] += 1
            model.rhs_into(t, y, yp)  # straight into CVODE's vector

        y0 = self._initial_vector(state)
        self.y = y0
        jacfn = BandedJacobian(model, len(y0), bw, self.atol, self.stats)
        solver = CVODE(
            rhsfn, method="BDF", rtol=self.rtol, atol=self.atol, linsolver="band",
            lband=bw, uband=bw, max_num_steps=self.max_steps, max_step=0.0, jacfn=jacfn, max_order=self.max_order,
        )
        self.info.update(dt_adaptive=True, method="CVODE BDF (band Newton)", bandwidth=bw)
        initialised = {}

        def stepper(state, t_start, t_end):
            start = time.perf_counter()
            if not initialised:
                solver.init_step(t_start, y0)
                initialised["t"] = t_start
                self._t_last = t_start
                self._record_initial(t_start, y0)
            t = self._t_last
            y_end = self.y
            for t_out, target in self._targets(t_end):
                last_good = self.y
                # one internal step at a time: counts steps and sees the step size
                while t < target:
                    res = solver.step(target, method="onestep")
                    if not res.success:
                        self._fail(res.message, t, last_good)
                    last_good = np.array(res.y)
                    h = res.t - t
                    t = res.t
                    self.stats["steps"] += 1
                    if h > 0:
                        self.stats["min_step"] = min(self.stats["min_step"], h)
                        self.stats["max_step"] = max(self.stats["max_step"], h)
                    if self.stats["steps"] > self.max_steps:
                        self._fail(f"more than max_steps = {self.max_steps} steps", t, last_good)
                res = solver.step(target)  # interpolate back to the output (or interval end) time
                if not res.success:
                    self._fail(res.message, target, self.y)
                y_end = np.array(res.y)
                if t_out is not None:
                    self._record(t_out, y_end)
                    self._next += 1
            self._t_last = t
            self.stats["wall_time_s"] += time.perf_counter() - start
            return self._finish_interval(state, t_end, y_end)

        return stepper


class ScipyBDFSolver(_CompactSolver):
    """scipy's BDF (Newton, variable order) with a banded or a dense Jacobian."""

    name = "geldp_scipy_bdf"

    def __init__(self, pde, *, sparse=True, **kwargs):
        super().__init__(pde, **kwargs)
        self.sparse = sparse

    def make_stepper(self, state, dt=None):
        from scipy import sparse as sp
        from scipy.integrate import BDF

        model = self.pde
        self._select_backend(state)
        y0 = self._initial_vector(state)
        self.y = y0
        n = len(y0)
        pattern = None
        if self.sparse:
            bw = model.bandwidth()
            pattern = sp.diags([np.ones(n - abs(k)) for k in range(-bw, bw + 1)], list(range(-bw, bw + 1)), format="csc")
        self.info.update(dt_adaptive=True, method="scipy BDF " + ("(banded sparse Jacobian)" if self.sparse else "(dense Jacobian)"))
        holder = {}

        def stepper(state, t_start, t_end):
            with np.errstate(all="ignore"):  # overflow on trial states is the integrator's business
                return _stepper(state, t_start, t_end)

        def _stepper(state, t_start, t_end):
            start = time.perf_counter()
            if "bdf" not in holder:
                try:
                    holder["bdf"] = BDF(self._rhs_counted, t_start, y0, t_bound=np.inf, rtol=self.rtol,
                                        atol=self.atol, jac_sparsity=pattern)
                except SimulationError:  # the run's budget, from inside the right-hand side
                    raise
                except (RuntimeError, ValueError, ArithmeticError, np.linalg.LinAlgError) as err:
                    self._fail(f"{type(err).__name__}: {err}", t_start, y0)
            bdf = holder["bdf"]
            if not holder.get("started"):
                holder["started"] = True
                self._record_initial(t_start, y0)
            y_end = self.y
            for t_out, target in self._targets(t_end):
                while bdf.t < target:
                    t_old = bdf.t
                    y_old = bdf.y
                    try:
                        msg = bdf.step()
                    except SimulationError:
                        raise
                    except (RuntimeError, ValueError, ArithmeticError, np.linalg.LinAlgError) as err:
                        # e.g. 'Factor is exactly singular' from the sparse LU on a runaway state
                        self._fail(f"{type(err).__name__}: {err}", t_old, y_old)
                    if bdf.status == "failed":
                        self._fail(msg, bdf.t, y_old)
                    self.stats["steps"] += 1
                    self.stats["min_step"] = min(self.stats["min_step"], bdf.t - t_old)
                    self.stats["max_step"] = max(self.stats["max_step"], bdf.t - t_old)
                    if self.stats["steps"] > self.max_steps:
                        raise SimulationError(f"more than max_steps = {self.max_steps} steps", bdf.t, "step-size")
                y_end = bdf.dense_output()(target)
                if t_out is not None:
                    self._record(t_out, y_end)
                    self._next += 1
            self.stats["jacobian_evaluations"] = bdf.njev
            self.stats["wall_time_s"] += time.perf_counter() - start
            return self._finish_interval(state, t_end, y_end)

        return stepper


class CompactEulerSolver(EulerSolver):
    """py-pde's explicit Euler with a fixed step (its stepping loop, trackers and interrupts),
    the right-hand side taken on the field data directly.

    A step takes the PDE's ``field_rate``, the rate ``evolution_rate`` wraps in a collection
    (pack the fields into the compact vector, the compiled right-hand side, unpack the rate
    into a zeroed field array), so the states are bit for bit those of ``EulerSolver(model, backend="numpy")``
    (tests/test_engine.py). It leaves out the two FieldCollections py-pde's numpy backend
    builds around every call (``state.copy()`` for the rate and the state view): ~90 % of a
    step's time (0.34 ms a step against 0.08 ms for s1_1M, timed in one process).
    """

    name = "geldp_explicit"

    def __init__(self, model, **kwargs):
        super().__init__(model, adaptive=False, backend="numpy", **kwargs)

    def _make_single_step_fixed_dt(self, state, dt: float):
        model = self.pde

        def single_step(state_data: np.ndarray, t: float) -> np.ndarray:
            state_data += dt * model.field_rate(state_data, t)
            return state_data

        return single_step


def _compact_options(params) -> dict:
    return dict(rtol=params.rtol, atol=params.atol, max_steps=params.max_steps,
                check_parabolicity=params.check_parabolicity)


# The engine option ``solver`` (geldp.engine.parameters: its choices are these names): each
# value's py-pde solver, made for a model under the run's options; the one place a solver is
# added (tests/test_engine.py checks the option's choices against it)
SOLVERS = {
    "cvode": lambda model, params: CVODESolver(model, max_order=params.bdf_max_order, **_compact_options(params)),
    "scipy_bdf": lambda model, params: ScipyBDFSolver(model, sparse=True, **_compact_options(params)),
    "scipy_bdf_dense": lambda model, params: ScipyBDFSolver(model, sparse=False, **_compact_options(params)),
    "explicit": lambda model, params: CompactEulerSolver(model),
}
