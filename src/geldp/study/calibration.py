"""Joint least-squares calibration of the paper's unstated constants (issue 11).

Question: is there any combination of the constants the paper leaves open that
reproduces *every* published number within its printed precision, and if not, which
numbers are mutually inconsistent under this model?

Pure Python (no Snakemake); the pipeline job is
:func:`geldp.pipeline.study_jobs.calibrate`, the tables
:mod:`geldp.study.calibration_report`, the profile figure
:func:`geldp.plotting.plot_calibration_profiles`.

Free constants (``VARIABLES``; fitted in transformed coordinates ``x``):

* ``mixing_prefactor`` m in [0, 4000] (NOTES 2; the Table's units give 4000),
  ``x = log(1 + m/10)``: logarithmic above ~10, linear (and flat: the numbers do not
  move) below;
* ``perm_scale`` c in [1/8, 8] (NOTES 1), ``x = log c``, applied as
  ``perm_b -> c * perm_b`` with ``perm_a`` fixed. In this engine k_f/k_f0 =
  b tanh(a (1 - phi_s)/phi_s) is linear in b, so this is exactly k_f -> c k_f
  (elastic, chemical and mixing rates and the Scenario 3 flow U = k_f,min dp scale
  with c; with ``nu_dp_mode = local_permeability`` nu_DP ~ 1/k_f, so the DP velocity
  k_f nu_DP does not). The alternative, a time-unit factor (every non-poroelastic
  rate xi, r, D^(a) divided by c, times converted back to the paper's tau), is
  *exactly* the engine at (c, c nu_dp): a re-parametrisation of nu_dp, not a new
  model (``time_unit_equivalent``; checked to round-off in the tests);
* ``nu_dp`` in [90, 9000] (Table: 900), ``x = log nu``;
* ``release_threshold`` in [1e-3, 0.5] (defines tau_total, claim S1a; the paper gives
  none; config default 0.01), ``x = log thr``. Analysis only: it never re-runs a
  simulation. In a fit it is eliminated by variable projection (for given simulation
  constants the best threshold of the tau residuals is a 1-D problem on cached series).

Residuals (``TARGETS``): the claims registry's numbers with ``fit=True``
(:func:`geldp.study.claims.numbers`: S1a x3, S1c 1 M and 5 M, E1, S2a 3R, S3a 5M), each
computed from the run results by the registry's own value function
(:func:`geldp.study.scans.target_value`, as the headline does), ``r_i = log(ours_i/paper_i)
/ log(1 + tol_i)`` with tol_i the config's ``headline.tolerance`` of the number's kind.
|r_i| <= 1 means ours/paper in [1/(1+tol), 1+tol]; the verdict column also applies the
headline's own test |ours/paper - 1| <= tol. The ratios (S1c 4.59, S2a ~25, S3a ~44), the
S2a linearity and the other registry entries are quotients of the same published numbers
or qualitative checks: they are reported (judged by the registry, :func:`predict_all`),
not fitted.

Discrete readings: names of :data:`geldp.study.fidelity.READINGS`, composed with ``+``
(``inlet_flux+scale_copper``); the list is config ``calibration.readings``.

A failed run (ill-posed, unphysical, out of steps) gives every residual it feeds a graded
barrier ``FAIL_LOG (2 - t_fail)/sigma``, larger than any regular residual (regular
log-ratios are clipped to +-``LOG_CLIP``): a barrier the trust region backs away from.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import threading
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import least_squares, minimize_scalar

from . import analysis as A
from . import claims as C
from . import headline as H
from .fidelity import READINGS as FIDELITY_READINGS
from .scans import target_value

# ----------------------------------------------------------------------------- targets
# the tolerances of config headline.tolerance (the schema's defaults; study() takes the config's)
DEFAULT_TOLERANCE = {"parameter": 0.01, "relative": 0.10, "approximate": 0.30, "order_log10": 0.5}
# the claims whose numbers the release threshold acts on (tau_total is defined by it)
THRESHOLD_CLAIMS = ("S1a",)
# the analysis section the numbers are evaluated under (the threshold is set per evaluation)
BASE_ANALYSIS = {"release_threshold": 0.01, "release_thresholds_extra": [], "profile_times": [0.1, 0.15, 0.25],
                 "model1_rise_fraction": 0.9}


@dataclass(frozen=True)
class Target:
    id: str  # the registry key, e.g. "S1c 1M"
    case: str  # the case it is computed from (the registry's ``cases``; one for every fitted number)
    metric: str  # "tau" (acted on by the release threshold) or "s" (a strain rate)
    paper: float
    tol: float  # the headline tolerance (relative) of the number's kind
    group: str  # "S1", "S2", "S3": the scenario of its case
    label: str

    @property
    def sigma(self) -> float:
        """Width of the residual in log units: |r| <= 1 <=> ours/paper in [1/(1+tol), 1+tol]."""
        return math.log1p(self.tol)


def _scenario(case: str) -> int:
    from ..engine.cases import get_case

    return int(get_case(case).overrides.get("scenario", 1))


def build_targets(tolerance: Mapping[str, float] | None = None) -> tuple[Target, ...]:
    """The calibration's residuals: the claims registry's numbers with ``fit=True``."""
    tol = {**DEFAULT_TOLERANCE, **dict(tolerance or {})}
    out = []
    for n in C.numbers(fit=True):
        if len(n.cases) != 1 or n.choose is not None:
            raise ValueError(f"claims entry {n.key!r}: a fitted number must be computed from one named case")
        out.append(Target(n.key, n.cases[0], "tau" if n.claim in THRESHOLD_CLAIMS else "s", float(n.paper),
                          float(tol[n.tolerance]), f"S{_scenario(n.cases[0])}", n.label()))
    return tuple(out)


TARGETS: tuple[Target, ...] = build_targets()
TARGET_BY_ID = {t.id: t for t in TARGETS}
S1_IDS = tuple(t.id for t in TARGETS if t.group == "S1")


def use_headline(tolerance: Mapping[str, float] | None, checks: Mapping[str, float] | None = None) -> None:
    """Use the config's ``headline.tolerance`` and ``headline.checks`` (before any fit)."""
    global TARGETS, S1_IDS
    TOLERANCE.update(dict(tolerance or {}))
    CHECKS.update(dict(checks or {}))
    TARGETS = build_targets(TOLERANCE)
    TARGET_BY_ID.clear()
    TARGET_BY_ID.update({t.id: t for t in TARGETS})
    S1_IDS = tuple(t.id for t in TARGETS if t.group == "S1")


# the registry entries reported (not fitted) at every optimum: every number and check the
# calibration's cases can show (ratios, S1b, S3c, S1d, the S2a linearity)
S2_LINEARITY_CASES = tuple(f"s2_R{1.0 + 0.25 * k:.2f}" for k in range(9))
REPORTED_FIGURES = {"ch2_figure1": {"cases": ["s1_1M", "s1_2M", "s1_5M"]},
                    "ch2_figure5": {"cases": list(S2_LINEARITY_CASES)},
                    "ch2_figure3": {"cases": ["s3_5M"]}}
REPORTED = ("S1c ratio", "S2a ratio", "S3a ratio", "S2a lin", "S1b 1M", "S1b 2M", "S1b 5M", "S1d", "S3c U", "S3c Pe")
HELD_OUT = ("S2a 3R", "S2a ratio", "S2a lin", "S3a 5M", "S3a ratio")  # predicted from Scenario 1 alone
# the config's headline.tolerance and headline.checks (schema defaults; study() takes the config's)
TOLERANCE = dict(DEFAULT_TOLERANCE)
CHECKS = {"s2a_min_r2": 0.95, "s2b_max_spread": 0.05, "m2_linear_tol": 0.02, "s2c_force_floor": 0.01,
          "s3b_equal_tol": 0.005, "s3b_differ_min": 0.005}

LOG_CLIP = math.log(1e5)
FAIL_LOG = math.log(1e6)
T_FAIL_REF = 1.0  # failure time at which the barrier is lowest

# ---------------------------------------------------------------------------- variables


@dataclass(frozen=True)
class Variable:
    name: str
    lo: float
    hi: float
    table: float  # the Table value / engine default
    kind: str  # "log" or "log1p"
    scale: float = 1.0  # log1p: x = log(1 + v/scale)
    unit: str = ""

    def to_x(self, v: float) -> float:
        if self.kind == "log1p":
            return math.log1p(max(float(v), 0.0) / self.scale)
        return math.log(float(v))

    def from_x(self, x: float) -> float:
        if self.kind == "log1p":
            return self.scale * math.expm1(float(x))
        return math.exp(float(x))

    @property
    def x_lo(self) -> float:
        return self.to_x(self.lo)

    @property
    def x_hi(self) -> float:
        return self.to_x(self.hi)


VARIABLES: tuple[Variable, ...] = (
    Variable("mixing_prefactor", 0.0, 4000.0, 0.0, "log1p", 10.0),
    Variable("perm_scale", 1.0 / 8.0, 8.0, 1.0, "log"),
    Variable("nu_dp", 90.0, 9000.0, 900.0, "log"),
    Variable("release_threshold", 1e-3, 0.5, 0.01, "log"),
)
VAR = {v.name: v for v in VARIABLES}
SIM_VARS = ("mixing_prefactor", "perm_scale", "nu_dp")
THR = "release_threshold"

# ----------------------------------------------------------------------------- readings
# The discrete readings: names of the fidelity registry (geldp.study.fidelity.READINGS),
# composed with "+" (overrides merged left to right); config calibration.readings lists
# them (these are the schema's default: the readings that conserve mass; the fixed
# supernatant leaks copper, docs/fidelity.md, and is only evaluated at the best constants).
# inlet_condition acts on Scenario 3 only, the copper scaling on Scenario 2 only (R_e/R = 1
# elsewhere): only the options that act on a case enter its run, so the Scenario 1 runs are
# shared by every reading through the cache.
DEFAULT_READINGS = ("default", "scale_copper", "inlet_flux", "inlet_flux+scale_copper", "scale_copper_gel")
S1_READING = "default"  # the Scenario 1 runs are the same under every reading of the list
EXTRA_READINGS: dict[str, dict[str, Any]] = {}  # temporary readings of a study (the fixed supernatant)
ACTS_ON = {"inlet_condition": "scenario3", "outlet_condition": "scenario3",
           "scale_copper_diffusivity": "radius", "scaled_copper_diffusivities": "radius"}

# grids per scenario (1, 2, 3). Scenario 2 at R_e = 3R reaches local J ~ 30-100 near the
# optimum, where 16 gel cells are 5-9 % off (32 cells: ~1 %); elsewhere 16 cells are
# within 0.3 % of the default grid (measured: REPORT.md, grid check).
GRIDS: dict[str, dict[Any, dict[str, Any]]] = {
    "coarse": {1: {"n_gel": 16, "n_supernatant": 48}, 2: {"n_gel": 32, "n_supernatant": 96},
               3: {"n_gel": 16, "n_supernatant": 48}},
    "all16": {1: {"n_gel": 16, "n_supernatant": 48}, 2: {"n_gel": 16, "n_supernatant": 48},
              3: {"n_gel": 16, "n_supernatant": 48}},
    "default": {1: {"n_gel": 32, "n_supernatant": 96}, 2: {"n_gel": 32, "n_supernatant": 96},
                3: {"n_gel": 32, "n_supernatant": 96}},
    "fine": {1: {"n_gel": 64, "n_supernatant": 128}, 2: {"n_gel": 64, "n_supernatant": 128},
             3: {"n_gel": 64, "n_supernatant": 128}},
    "tiny": {1: {"n_gel": 12, "n_supernatant": 32}, 2: {"n_gel": 12, "n_supernatant": 32},
             3: {"n_gel": 12, "n_supernatant": 32}},  # tests only
}
# output windows per scenario with the default's linear spacing (0.01); a run whose
# maximum lies past 0.9 t_end, or whose bound copper is still above the lowest threshold
# (1e-3 of its initial value) at t_end, is re-run on the default window (t_end 2)
WINDOWS: dict[str, dict[Any, dict[str, Any]]] = {
    # Scenarios 1, 2: t <= 0.6 (peaks at t_max <= 0.4, release below 1e-3 by ~0.45 near the
    # optima); Scenario 3: t <= 1, whose mixed output times (log-spaced up to 0.05 t_end)
    # resolve its early peak (t_max ~ 0.03: 0.6 would cost 1-2 % in s)
    "short": {1: {"t_end": 0.6, "n_output": 61}, 2: {"t_end": 0.6, "n_output": 61}, 3: {"t_end": 1.0, "n_output": 101}},
    "default": {k: {"t_end": 2.0, "n_output": 201} for k in (1, 2, 3)},
}
ENGINE_KEYS = ("mixing_prefactor", "perm_b", "nu_dp")
READING_KEYS = (*ACTS_ON, "supernatant_domain")
FALLBACK_GRID = {"n_gel": 32, "n_supernatant": 96}
# A run is capped by its number of integrator steps (deterministic, unlike a wall-clock
# budget on a shared machine). Healthy runs take 300-1500 steps (median 340-540 over the
# corners of the box), but CVODE occasionally struggles through a stretch of the Scenario 2
# run and needs ~10x more at one parameter point and not at its neighbours (5235 steps at
# a point of the unscaled optimum, 595 at nu_dp x (1 + 1e-6), s equal to 1e-4): a cap of
# 4000 turned such points into spurious failures. 20000 lets them finish (~0.3 s);
# max_wall_time (10 s) is only a net.
MAX_STEPS = 20000
FIXED_OPTIONS = {"profiles": "none", "store_trajectory": False, "supernatant_domain": "moving"}
# The engine stops a run as 'unphysical' where J > max_volume_change (default 10, "the
# paper's strains stay below 1.3"). The paper's own S2a number needs more: s(3R) = 10.89
# at t_max ~ 0.3 is h_max/h0 ~ 4.3, and our S2 runs at R_e = 3R reach local J > 10 on
# every grid while h(t) stays smooth and grid-converged (coarse vs default within 0.2 %).
# The calibration therefore runs with a cap of 1000 (the J reached near the optima is 30-120,
# grid-converged to a few %; genuine runaways are still caught);
# the driver repeats the main fit with the engine's 10 for comparison.
MAX_VOLUME_CHANGE = 1000.0


def reading_options(name: str) -> dict[str, Any]:
    """Engine options of a reading: a fidelity registry name, or names joined by "+"."""
    if name in EXTRA_READINGS:
        return dict(EXTRA_READINGS[name])
    out: dict[str, Any] = {}
    for part in name.split("+"):
        if part not in FIDELITY_READINGS:
            raise KeyError(f"unknown reading {part!r} in {name!r}; known: {', '.join(FIDELITY_READINGS)}")
        out.update(FIDELITY_READINGS[part].overrides)
    return out


def is_flux(name: str) -> bool:
    """A reading with the text's flux inlet in Scenario 3."""
    return reading_options(name).get("inlet_condition") == "flux"


def flux_twin(name: str, readings: Sequence[str]) -> str | None:
    """The reading of ``readings`` that differs from the flux reading ``name`` only in its inlet."""
    own = {k: v for k, v in reading_options(name).items() if k != "inlet_condition"}
    for rd in readings:
        if not is_flux(rd) and {k: v for k, v in reading_options(rd).items() if k != "inlet_condition"} == own:
            return rd
    return None


def base_perm_b() -> float:
    """perm_b of the appendix estimate (k_f0 = 4e-19 m^2): 2.5e8."""
    from ..engine.parameters import Parameters

    return float(Parameters().perm_b)


def engine_overrides(sim: Mapping[str, float]) -> dict[str, float]:
    """Engine options for simulation constants {mixing_prefactor, perm_scale, nu_dp}."""
    return {"mixing_prefactor": float(sim["mixing_prefactor"]),
            "perm_b": float(sim["perm_scale"]) * base_perm_b(),
            "nu_dp": float(sim["nu_dp"])}


def time_unit_equivalent(perm_scale: float, nu_dp_time_unit: float) -> dict[str, float]:
    """The time-unit reading (rates xi, r, D^(a) divided by c, times in the paper's tau)
    at (c, nu) is the k_f-scale reading at (c, c nu): returns the latter's constants."""
    return {"perm_scale": perm_scale, "nu_dp": perm_scale * nu_dp_time_unit}


# ------------------------------------------------------------------------------ running
def _round(v: Any) -> Any:
    if isinstance(v, float):
        return float(f"{v:.12g}")
    return v


# the run parameters the registry's value functions and the analysis read
PARAM_KEYS = ("model", "scenario", "alpha", "exclusion_radius_ratio", "acid_fraction", "n_gel", "xi_copper")
SERIES_KEYS = ("bound_copper", "flow_speed")


def _run_case(args: tuple[str, dict[str, Any], dict[str, Any]]) -> dict[str, Any]:
    """Worker: one run (:func:`geldp.study.runs.run`) -> a slim result dict (t, h, the
    series ``SERIES_KEYS``, the parameters ``PARAM_KEYS``: what the registry's numbers read,
    in the layout of :func:`geldp.engine.io.load`) plus a few summaries, or a failure marker."""
    from ..engine.io import STATUS_FAILED, STATUS_OK
    from .runs import run

    case, overrides, long_window = args
    start = time.perf_counter()
    out: dict[str, Any] = {"case": case, "extended": False, "fallback": False}
    ov = dict(overrides)
    for _attempt in range(3):
        outcome = run(case, ov)
        if not outcome.ok:
            err = outcome.error
            coarse = ov.get("n_gel", 32) < FALLBACK_GRID["n_gel"]
            if coarse and err.category != "out of time" and not out["fallback"]:
                # confirm a failure of a coarse grid on the default grid (early boundary
                # layers can be flagged as grid-scale structure on 16 cells)
                ov.update(FALLBACK_GRID)
                out["fallback"] = True
                out["coarse_failure"] = f"{err.category}: {err}"[:160]
                continue
            out.update(ok=False, status=STATUS_FAILED, category=err.category, message=str(err), t_fail=err.t,
                       reason=f"{err.category}: {err}".strip()[:300])
            break
        res = outcome.result
        t = np.asarray(res.t, float)
        h = np.asarray(res.h, float)
        sr = A.strain_rate(t, h)
        bound = np.asarray(res.series["bound_copper"], float)
        unreleased = bound[-1] > VAR[THR].lo * bound[0] and int(res.params.scenario) != 3
        late = sr["t_max"] > 0.9 * t[-1]
        if not out["extended"] and (late or unreleased) and float(t[-1]) < long_window["t_end"]:
            ov.update(long_window)  # the maximum may lie past the window: re-run longer
            out["extended"] = True
            continue
        model = res.model
        J = res.states[:, model.i_gel: model.i_gel + model.n_gel_state: model.nvg]
        params = res.params.as_dict()
        series = {k: np.asarray(res.series[k], float) for k in SERIES_KEYS if k in res.series}
        U = series.get("flow_speed", np.zeros(1))
        out.update(ok=True, status=STATUS_OK, t=t, h=h, series=series, params={k: params.get(k) for k in PARAM_KEYS},
                   J_max=float(J.max()), U_median=float(np.median(U)),
                   s=float(sr["s"]), t_max=float(sr["t_max"]), h_max=float(sr["h_max"]), h0=float(sr["h0"]),
                   solver_wall=float(res.stats.get("wall_time_s", float("nan"))), steps=int(res.stats.get("steps", 0)))
        break
    out["wall"] = time.perf_counter() - start
    return out


def _warm_up() -> None:
    """Import and load the compiled kernel once (before forking workers)."""
    _run_case(("s1_1M", {**FIXED_OPTIONS, **GRIDS["tiny"][1], "t_end": 0.05, "n_output": 3}, {"t_end": 0.05,
                                                                                            "n_output": 3}))


class Forward:
    """The forward model, in process, with a cache of runs keyed by their options.

    ``grid``: a name of ``GRIDS`` (per-scenario grids) or one dict for every case.
    ``workers > 1`` runs batches on a pool of forked processes; ``run_many`` may be
    called from several threads at once (independent fits share the pool and the
    cache). Counts: ``n_runs`` (simulations executed), ``n_hits`` (requests served from
    the cache), ``run_wall`` (sum of the runs' wall times).
    """

    def __init__(self, grid: str | Mapping[str, Any] = "coarse", window: str | Mapping[str, Any] = "short",
                 workers: int = 1, max_wall_time: float = 10.0, max_steps: int = MAX_STEPS,
                 max_volume_change: float = MAX_VOLUME_CHANGE):
        self.max_steps = int(max_steps)
        g = GRIDS[grid] if isinstance(grid, str) else grid
        self.grids = {k: dict(g[k]) for k in (1, 2, 3)} if 1 in g else {k: dict(g) for k in (1, 2, 3)}
        self.grid_name = grid if isinstance(grid, str) else "custom"
        self.max_volume_change = float(max_volume_change)
        w = WINDOWS[window] if isinstance(window, str) else window
        self.windows = {k: dict(w[k]) for k in (1, 2, 3)} if 1 in w else {k: dict(w) for k in (1, 2, 3)}
        self.long_window = dict(WINDOWS["default"][1])
        self.max_wall_time = float(max_wall_time)
        self.workers = int(workers)
        self.cache: dict[tuple, dict[str, Any]] = {}
        self.n_runs = 0
        self.n_hits = 0
        self.n_failed = 0
        self.n_extended = 0
        self.n_fallback = 0
        self.run_wall = 0.0
        self.failures: list[dict[str, Any]] = []
        self._pool = None
        self._lock = threading.Lock()

    # -- options and keys
    @staticmethod
    def _case_info(case: str) -> tuple[int, float]:
        from ..engine.cases import get_case

        ov = get_case(case).overrides
        return int(ov.get("scenario", 1)), float(ov.get("exclusion_radius_ratio", 1.0))

    def overrides(self, case: str, reading: Mapping[str, Any], sim: Mapping[str, float]) -> dict[str, Any]:
        scenario, radius = self._case_info(case)
        ov: dict[str, Any] = {**FIXED_OPTIONS, **self.grids[scenario], **engine_overrides(sim),
                              "max_wall_time": self.max_wall_time, "max_steps": self.max_steps,
                              "max_volume_change": self.max_volume_change}
        # only the options that act on this case enter (shared cache across readings)
        for k, v in reading.items():
            acts = ACTS_ON.get(k)
            if acts is None or (acts == "scenario3" and scenario == 3) or (acts == "radius" and radius != 1.0):
                ov[k] = v
        # the window depends on the request alone, never on what ran before: a run that needs
        # the long window is extended by itself (_run_case), so a result is a function of its
        # key and the fit does not depend on the order in which threads asked
        ov.update(self.windows[scenario])
        return ov

    @staticmethod
    def key(case: str, ov: Mapping[str, Any]) -> tuple:
        return (case,) + tuple(sorted((k, _round(v)) for k, v in ov.items() if k != "max_wall_time"))

    # -- execution
    def _pool_get(self):
        with self._lock:
            if self._pool is None:
                from concurrent.futures import ProcessPoolExecutor

                _warm_up()
                self._pool = ProcessPoolExecutor(self.workers, mp_context=mp.get_context("fork"))
            return self._pool

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def run_many(self, requests: Sequence[tuple[str, Mapping[str, Any]]]) -> list[dict[str, Any]]:
        keys = [self.key(c, ov) for c, ov in requests]
        todo: dict[tuple, tuple[str, dict[str, Any]]] = {}
        hits = 0
        for k, (c, ov) in zip(keys, requests, strict=True):
            if k in self.cache or k in todo:
                hits += 1
            else:
                todo[k] = (c, dict(ov))
        if todo:
            args = [(c, ov, self.long_window) for c, ov in todo.values()]
            if self.workers > 1:
                outs = list(self._pool_get().map(_run_case, args))
            else:
                outs = [_run_case(a) for a in args]
            with self._lock:
                for k, (c, ov), out in zip(todo, todo.values(), outs, strict=True):
                    self.cache[k] = out
                    self.n_runs += 1
                    self.run_wall += out["wall"]
                    if not out["ok"]:
                        self.n_failed += 1
                        if len(self.failures) < 2000:
                            self.failures.append({"case": c, "category": out.get("category"),
                                                  "t_fail": out.get("t_fail"), "message": out.get("message", "")[:160],
                                                  "options": {k: ov[k] for k in ENGINE_KEYS if k in ov},
                                                  "discrete": {k: v for k, v in ov.items()
                                                               if isinstance(v, (bool, str)) and k in READING_KEYS}})
                    self.n_fallback += 1 if out.get("fallback") else 0
                    if out.get("extended"):
                        self.n_extended += 1
                        self.cache[self.key(c, {**ov, **self.long_window})] = out
        with self._lock:
            self.n_hits += hits
        return [self.cache[k] for k in keys]

    def predict(self, cases: Iterable[str], reading: Mapping[str, Any], sim: Mapping[str, float]) -> dict[str, dict]:
        cases = list(dict.fromkeys(cases))
        outs = self.run_many([(c, self.overrides(c, reading, sim)) for c in cases])
        return dict(zip(cases, outs, strict=True))

    def counters(self) -> dict[str, float]:
        return {"runs": self.n_runs, "cache_hits": self.n_hits, "failed": self.n_failed,
                "extended": self.n_extended, "fallback": self.n_fallback, "run_wall_s": round(self.run_wall, 2)}


def parallel(fn, items: Sequence[Any], threads: int = 1) -> list[Any]:
    """``[fn(i) for i in items]`` on ``threads`` threads (fits sharing one Forward)."""
    items = list(items)
    if threads <= 1 or len(items) <= 1:
        return [fn(i) for i in items]
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(threads) as ex:
        return list(ex.map(fn, items))


# ---------------------------------------------------------------------------- residuals
def metric_value(summary: Mapping[str, Any], target: Target, threshold: float) -> float:
    """Our value of a target from a run summary (NaN for a failed run), computed by the
    claims registry's own value function (:func:`geldp.study.scans.target_value`)."""
    if not summary.get("ok"):
        return float("nan")
    return target_value(target.id, {target.case: summary}, {**BASE_ANALYSIS, "release_threshold": float(threshold)})


def residual(summary: Mapping[str, Any], target: Target, threshold: float) -> float:
    """Scaled residual log(ours/paper)/log(1 + tol), with the failure barrier."""
    if not summary.get("ok"):
        # graded barrier: a run that fails earlier is further inside the failing region
        t_fail = summary.get("t_fail")
        frac = 1.0 if t_fail is None or not math.isfinite(t_fail) else min(max(t_fail / T_FAIL_REF, 0.0), 1.0)
        lr = FAIL_LOG * (2.0 - frac)
    else:
        v = metric_value(summary, target, threshold)
        if target.metric == "tau" and not math.isfinite(v):
            v = float(summary["t"][-1])  # not released within the window: tau > t_end
        if not math.isfinite(v) or v <= 0:
            lr = -LOG_CLIP  # no swelling
        else:
            lr = min(max(math.log(v / target.paper), -LOG_CLIP), LOG_CLIP)
    return lr / target.sigma


def replace_paper(target: Target, paper_values: Mapping[str, float]) -> Target:
    """The target with its published value replaced (synthetic 'paper numbers')."""
    if target.id not in paper_values:
        return target
    return Target(target.id, target.case, target.metric, float(paper_values[target.id]), target.tol, target.group,
                  target.label)


def within(value: float, target_paper: float, tol: float) -> bool:
    """The headline's test: |ours/paper - 1| <= tol."""
    return bool(math.isfinite(value) and abs(value / target_paper - 1.0) <= tol)


@dataclass
class Evaluation:
    r: np.ndarray
    threshold: float
    summaries: dict[str, dict]
    sim: dict[str, float]


class Problem:
    """Least-squares problem: one reading, a set of targets, some constants held fixed.

    ``free``: the constants fitted (default all four). With ``project_threshold`` the
    release threshold is eliminated by variable projection; otherwise it is an
    ordinary coordinate (its Jacobian column costs no simulation: the runs are cached).
    """

    def __init__(self, forward: Forward, reading: str | Mapping[str, Any], targets: Sequence[str] | None = None,
                 fixed: Mapping[str, float] | None = None, project_threshold: bool = True, fd_step: float = 0.02,
                 paper_values: Mapping[str, float] | None = None, exact_jacobian: bool = False,
                 bounds: Mapping[str, tuple[float, float]] | None = None):
        self.forward = forward
        self.bounds = {k: (VAR[k].to_x(lo), VAR[k].to_x(hi)) for k, (lo, hi) in (bounds or {}).items()}
        self.exact_jacobian = exact_jacobian
        self.reading_name = reading if isinstance(reading, str) else "custom"
        self.reading = dict(reading_options(reading)) if isinstance(reading, str) else dict(reading)
        self.paper_values = {k: float(v) for k, v in (paper_values or {}).items()}
        self.targets = [replace_paper(TARGET_BY_ID[i], self.paper_values) for i in (targets or [t.id for t in TARGETS])]
        self.fixed = {k: float(v) for k, v in (fixed or {}).items()}
        self.has_tau = any(t.metric == "tau" for t in self.targets)
        thr_free = THR not in self.fixed and self.has_tau
        self.project = bool(project_threshold and thr_free)
        self.outer = [n for n in SIM_VARS if n not in self.fixed]
        if thr_free and not self.project:
            self.outer.append(THR)
        self.cases = list(dict.fromkeys(t.case for t in self.targets))
        self.fd_step = fd_step
        self.n_eval = 0

    @property
    def lo(self) -> np.ndarray:
        return np.array([self.bounds.get(n, (VAR[n].x_lo, 0))[0] for n in self.outer])

    @property
    def hi(self) -> np.ndarray:
        return np.array([self.bounds.get(n, (0, VAR[n].x_hi))[1] for n in self.outer])

    def values(self, x: Sequence[float]) -> dict[str, float]:
        vals = {n: VAR[n].from_x(xi) for n, xi in zip(self.outer, x, strict=True)}
        vals.update(self.fixed)
        return vals

    def x_of(self, values: Mapping[str, float]) -> np.ndarray:
        x = np.array([VAR[n].to_x(values[n]) for n in self.outer])
        return np.clip(x, self.lo, self.hi)

    def best_threshold(self, summaries: Mapping[str, dict]) -> float:
        """Variable projection: the threshold that minimises the tau residuals."""
        taus = [t for t in self.targets if t.metric == "tau"]
        v = VAR[THR]

        def f(lthr):
            thr = math.exp(lthr)
            return sum(residual(summaries[t.case], t, thr) ** 2 for t in taus)

        grid = np.linspace(v.x_lo, v.x_hi, 33)
        vals = [f(g) for g in grid]
        k = int(np.argmin(vals))
        a, b = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
        res = minimize_scalar(f, bounds=(a, b), method="bounded", options={"xatol": 1e-6})
        return math.exp(res.x if res.fun <= vals[k] else grid[k])

    def evaluate_many(self, X: Sequence[Sequence[float]]) -> list[Evaluation]:
        return self.evaluate_frozen(X, {})

    def fun(self, x: Sequence[float]) -> np.ndarray:
        return self.evaluate_many([np.asarray(x, float)])[0].r

    def evaluate_frozen(self, X: Sequence[Sequence[float]], frozen: Mapping[str, dict]) -> list[Evaluation]:
        """Like ``evaluate_many`` with the runs of the cases in ``frozen`` taken as given."""
        sims = [self.values(x) for x in X]
        cases = [c for c in self.cases if c not in frozen]
        reqs = []
        for sim in sims:
            reqs += [(c, self.forward.overrides(c, self.reading, sim)) for c in cases]
        outs = self.forward.run_many(reqs)
        evals = []
        n = len(cases)
        for j, sim in enumerate(sims):
            summ = dict(frozen)
            summ.update(zip(cases, outs[j * n:(j + 1) * n], strict=True))
            thr = self.best_threshold(summ) if self.project else sim.get(THR, VAR[THR].table)
            r = np.array([residual(summ[t.case], t, thr) for t in self.targets])
            evals.append(Evaluation(r=r, threshold=thr, summaries=summ, sim=sim))
        self.n_eval += len(X)
        return evals

    def tau_only_cases(self) -> list[str]:
        """Cases that feed only release times (s1_2M): tau_total moves by < 0.3 % over
        the whole box of the mechanical constants (d log tau/d log c ~ 1e-3), so the fit's
        Jacobian holds their runs fixed (``exact_jacobian=False``)."""
        s_cases = {t.case for t in self.targets if t.metric == "s"}
        return [c for c in self.cases if c not in s_cases]

    def jac(self, x: Sequence[float], exact: bool | None = None) -> np.ndarray:
        """Forward differences (backward at an upper bound, or where the forward point
        fails and the backward one does not); every perturbed point in one batch."""
        x = np.asarray(x, float)
        exact = self.exact_jacobian if exact is None else exact
        h = self.fd_step
        lo, hi = self.lo, self.hi
        steps = np.where(x + h <= hi, h, -h)
        pts = []
        for j in range(len(x)):
            xj = x.copy()
            xj[j] += steps[j]
            pts.append(xj)
        base = self.evaluate_many([x])[0]
        frozen = {} if exact else {c: base.summaries[c] for c in self.tau_only_cases()}
        ev = self.evaluate_frozen(pts, frozen)
        r0 = base.r
        J = np.empty((len(r0), len(x)))
        retry = []
        for j in range(len(x)):
            failed_new = any(not ev[j].summaries[c]["ok"] and base.summaries[c]["ok"] for c in self.cases)
            if failed_new and lo[j] <= x[j] - steps[j] <= hi[j]:
                retry.append(j)
            J[:, j] = (ev[j].r - r0) / steps[j]
        if retry:
            pts2 = []
            for j in retry:
                xj = x.copy()
                xj[j] -= steps[j]
                pts2.append(xj)
            ev2 = self.evaluate_frozen(pts2, frozen)
            for j, e in zip(retry, ev2, strict=True):
                if all(e.summaries[c]["ok"] for c in self.cases):
                    J[:, j] = (e.r - r0) / (-steps[j])
        return J


# ------------------------------------------------------------------------------ fitting
@dataclass
class FitResult:
    reading: str
    targets: list[str]
    fixed: dict[str, float]
    values: dict[str, float]  # all four constants (threshold: projected, fixed or None)
    x: list[float]
    outer: list[str]
    cost: float  # 0.5 sum r^2
    residuals: dict[str, float]
    ours: dict[str, float]
    nfev: int
    njev: int
    status: int
    message: str
    wall_s: float
    start: dict[str, float] = field(default_factory=dict)
    failed_cases: list[str] = field(default_factory=list)
    paper_values: dict[str, float] = field(default_factory=dict)

    @property
    def chi2(self) -> float:
        return 2.0 * self.cost

    def as_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in ("reading", "targets", "fixed", "values", "x", "outer", "cost",
                                              "residuals", "ours", "nfev", "njev", "status", "message",
                                              "wall_s", "start", "failed_cases", "paper_values")}


def _result(problem: Problem, x: np.ndarray, nfev: int, njev: int, status: int, message: str, wall: float,
            start: Mapping[str, float]) -> FitResult:
    ev = problem.evaluate_many([x])[0]
    vals = dict(ev.sim)
    vals[THR] = ev.threshold if problem.has_tau else float("nan")
    ours = {t.id: metric_value(ev.summaries[t.case], t, ev.threshold) for t in problem.targets}
    return FitResult(
        reading=problem.reading_name, targets=[t.id for t in problem.targets], fixed=dict(problem.fixed),
        values={k: float(v) for k, v in vals.items()}, x=[float(v) for v in x], outer=list(problem.outer),
        cost=float(0.5 * np.sum(ev.r**2)),
        residuals={t.id: float(r) for t, r in zip(problem.targets, ev.r, strict=True)}, ours=ours,
        nfev=int(nfev), njev=int(njev), status=int(status), message=str(message), wall_s=float(wall),
        start=dict(start), failed_cases=[c for c, s in ev.summaries.items() if not s["ok"]],
        paper_values=dict(problem.paper_values))


def fit(problem: Problem, start: Mapping[str, float], max_nfev: int = 30, ftol: float = 1e-4,
        xtol: float = 1e-3) -> FitResult:
    """Bounded trust-region least squares (scipy 'trf') from ``start`` (natural units)."""
    t0 = time.perf_counter()
    full = {**{n: VAR[n].table for n in VAR}, **dict(start)}
    x0 = problem.x_of(full)
    if not problem.outer:
        return _result(problem, x0, 1, 0, 0, "nothing to fit", time.perf_counter() - t0, start)
    res = least_squares(problem.fun, x0, jac=problem.jac, bounds=(problem.lo, problem.hi), method="trf",
                        x_scale=1.0, ftol=ftol, xtol=xtol, gtol=1e-8, max_nfev=max_nfev)
    return _result(problem, res.x, res.nfev, res.njev or 0, res.status, res.message, time.perf_counter() - t0, start)


# multi-start: the engine default, the Table's units, and points spread over the box
STARTS: tuple[dict[str, float], ...] = (
    {"mixing_prefactor": 0.0, "perm_scale": 1.0, "nu_dp": 900.0},     # engine default reading
    {"mixing_prefactor": 4000.0, "perm_scale": 4.0, "nu_dp": 3600.0},  # Table units + appendix k_f0 (nu = 0.9 m)
    {"mixing_prefactor": 300.0, "perm_scale": 4.0, "nu_dp": 2500.0},
    {"mixing_prefactor": 2000.0, "perm_scale": 0.5, "nu_dp": 1500.0},
)
# (a fifth start, m 1000, c 1, nu 900 -- the caption's eta_DP = 0.9 -- converged to the same
# optima as the engine default in every reading and was dropped for time)


def multistart(forward: Forward, reading: str, targets: Sequence[str] | None = None,
               starts: Sequence[Mapping[str, float]] = STARTS, fixed: Mapping[str, float] | None = None,
               max_nfev: int = 40, paper_values: Mapping[str, float] | None = None) -> list[FitResult]:
    """Fits from every start, best first."""
    out = []
    for s in starts:
        prob = Problem(forward, reading, targets, fixed=fixed, paper_values=paper_values)
        out.append(fit(prob, s, max_nfev=max_nfev))
    return sorted(out, key=lambda f: f.cost)


# -------------------------------------------------------------------------- uncertainty
def uncertainty(forward: Forward, best: FitResult, fd_step: float = 0.02) -> dict[str, Any]:
    """Standard errors and correlations from the Jacobian at the optimum.

    All four constants (the threshold as an ordinary coordinate) in the fit's
    transformed units x. ``cov = (J^T J)^+`` treats the tolerance as one standard
    deviation (Delta chi^2 = 1); ``cov_scaled`` multiplies by the reduced chi^2
    chi^2/(m - n) when that exceeds 1 (the published numbers scatter more than their
    precision). Directions with eigenvalue < 1e-8 max of J^T J are unidentified.
    """
    prob = Problem(forward, best.reading, best.targets, fixed=best.fixed, project_threshold=False, fd_step=fd_step,
                   paper_values=best.paper_values)
    vals = dict(best.values)
    x = prob.x_of(vals)
    J = prob.jac(x, exact=True)
    r = prob.fun(x)
    m, n = J.shape
    JTJ = J.T @ J
    w, V = np.linalg.eigh(JTJ)
    keep = w > 1e-8 * max(w.max(), 1e-300)
    cov = (V[:, keep] / w[keep]) @ V[:, keep].T
    se = np.sqrt(np.clip(np.diag(cov), 0, None))
    for j in range(n):  # a coordinate in an unidentified direction has no finite error
        if np.any(np.abs(V[j, ~keep]) > 1e-3):
            se[j] = float("inf")
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    chi2 = float(np.sum(r**2))
    dof = m - n
    scale = max(1.0, chi2 / dof) if dof > 0 else float("nan")
    at_bound = {name: bool(abs(xj - VAR[name].x_lo) < 1e-3 or abs(xj - VAR[name].x_hi) < 1e-3)
                for name, xj in zip(prob.outer, x, strict=True)}
    return {
        "names": list(prob.outer), "x": x.tolist(), "jacobian": J.tolist(), "residuals": r.tolist(),
        "target_ids": [t.id for t in prob.targets],
        "se_x": se.tolist(), "se_x_scaled": (se * math.sqrt(scale)).tolist() if math.isfinite(scale) else None,
        "corr": np.where(np.isfinite(corr), corr, np.nan).tolist(), "chi2": chi2, "dof": dof,
        "reduced_chi2": chi2 / dof if dof > 0 else float("nan"), "scale": scale,
        "eigenvalues": w.tolist(), "eigenvectors": V.tolist(), "at_bound": at_bound,
        "condition": float(w.max() / w.min()) if w.min() > 0 else float("inf"),
    }


# ----------------------------------------------------------------------------- profiles
def profile_interval(rows: Sequence[Mapping[str, Any]], name: str, delta_chi2: float = 1.0) -> dict[str, Any]:
    """Range of values whose profile Delta chi^2 <= ``delta_chi2`` (sqrt(Delta chi^2)
    interpolated linearly in x between grid points, exact for a quadratic profile; an end
    at a bound is reported as that bound)."""
    v = VAR[name]
    xs = np.array([r["x"] for r in rows])
    d = np.array([r["delta_chi2"] for r in rows])
    inside = d <= delta_chi2
    if not inside.any():
        return {"lo": float("nan"), "hi": float("nan"), "lo_at_bound": False, "hi_at_bound": False}
    i0, i1 = int(np.argmax(inside)), len(inside) - 1 - int(np.argmax(inside[::-1]))

    q = np.sqrt(np.clip(d, 0.0, None))
    level = math.sqrt(delta_chi2)

    def cross(i, j):
        if q[j] == q[i]:
            return xs[i]
        return xs[i] + (level - q[i]) * (xs[j] - xs[i]) / (q[j] - q[i])

    xlo = xs[0] if i0 == 0 else cross(i0, i0 - 1)
    xhi = xs[-1] if i1 == len(xs) - 1 else cross(i1, i1 + 1)
    return {"lo": v.from_x(xlo), "hi": v.from_x(xhi), "lo_at_bound": bool(i0 == 0 and abs(xs[0] - v.x_lo) < 1e-3),
            "hi_at_bound": bool(i1 == len(xs) - 1 and abs(xs[-1] - v.x_hi) < 1e-3),
            "min_delta_chi2_at_lo_end": float(d[0]), "min_delta_chi2_at_hi_end": float(d[-1])}


# --------------------------------------------------------------------------- predicting
def predict_all(forward: Forward, reading: str, values: Mapping[str, float],
                linearity: bool = True) -> dict[str, Any]:
    """Every published number at the given constants: the fitted ones (``TARGETS``, with
    their residuals) and the registry entries of ``REPORTED`` (ratios, S1b, S1d, S3c and,
    with ``linearity``, the S2a linearity over the nine radii), each judged by the claims
    registry and the headline's verdict logic (:func:`geldp.study.headline.row_of`)."""
    rd = reading_options(reading)
    sim = {n: float(values[n]) for n in SIM_VARS}
    thr = float(values.get(THR, VAR[THR].table))
    if not math.isfinite(thr):
        thr = VAR[THR].table
    cases = [t.case for t in TARGETS] + (list(S2_LINEARITY_CASES) if linearity else ["s2_R1.00"])
    summ = forward.predict(cases, rd, sim)
    ours = {t.id: metric_value(summ[t.case], t, thr) for t in TARGETS}
    rows = {t.id: {"ours": ours[t.id], "paper": t.paper, "tol": t.tol, "within": within(ours[t.id], t.paper, t.tol),
                   "r": residual(summ[t.case], t, thr), "fitted": True, "label": t.label} for t in TARGETS}
    analysis = {**BASE_ANALYSIS, "release_threshold": thr}
    figures = {k: dict(v) for k, v in REPORTED_FIGURES.items()}
    if not linearity:
        figures["ch2_figure5"] = {"cases": [c for c in S2_LINEARITY_CASES if c in summ]}
    ev = H.evidence(summ, {}, figures, {"tolerance": TOLERANCE, "checks": CHECKS}, analysis)
    for key in REPORTED:
        entry = C.entry(key)
        if isinstance(entry, C.Number) and entry.choose is None and any(c not in summ for c in entry.cases):
            continue
        if key == "S2a lin" and not linearity:
            continue
        row = H.row_of(entry, ev)
        if row is None:
            continue
        if isinstance(entry, C.Number):
            val, _ = entry.evaluate(ev)
            val = float(val) if A.finite(val) else float("nan")
            tol = float(TOLERANCE[entry.tolerance])
            r = (math.log10(val / entry.paper) / tol if entry.tolerance == "order_log10"
                 else math.log(val / entry.paper) / math.log1p(tol)) if val > 0 else float("nan")
            rows[key] = {"ours": val, "paper": entry.paper, "tol": tol, "within": row["verdict"] in H.GOOD, "r": r,
                         "fitted": False, "label": row["quantity"], "verdict": row["verdict"]}
        else:
            rows[key] = {"ours": row["ours"], "paper": row["paper"], "tol": row["tolerance"],
                         "within": row["verdict"] in H.GOOD, "fitted": False, "label": row["quantity"],
                         "verdict": row["verdict"]}
    failed = sorted(c for c, x in summ.items() if not x["ok"])
    cases_info = {c: ({k: x.get(k) for k in ("s", "h0", "h_max", "t_max", "J_max", "steps")} if x["ok"]
                      else {"failed": x.get("category"), "t_fail": x.get("t_fail")}) for c, x in summ.items()}
    return {"reading": reading, "values": {**sim, THR: thr}, "rows": rows, "failed_cases": failed,
            "cases": cases_info, "cost": 0.5 * sum(rows[t.id]["r"] ** 2 for t in TARGETS)}


# ---------------------------------------------------------------------- synthetic data
def synthetic_targets(forward: Forward, reading: str, values: Mapping[str, float],
                      ids: Sequence[str] | None = None) -> dict[str, float]:
    """'Paper numbers' made by the engine itself at ``values`` (for the recovery test)."""
    ids = list(ids or [t.id for t in TARGETS])
    sim = {n: float(values[n]) for n in SIM_VARS}
    summ = forward.predict([TARGET_BY_ID[i].case for i in ids], reading_options(reading), sim)
    return {i: metric_value(summ[TARGET_BY_ID[i].case], TARGET_BY_ID[i], float(values[THR])) for i in ids}


# ------------------------------------------------------------------------------- study
def s1_valley(forward: Forward, values: Sequence[float], max_nfev: int = 30,
              start: Mapping[str, float] | None = None) -> list[FitResult]:
    """The Scenario 1 numbers fitted with the mixing prefactor held at each of
    ``values`` (perm_scale, nu_dp and the threshold free): the one-parameter family of
    constants that Scenario 1 alone allows (it has two independent strain rates for
    three mechanical constants)."""
    out = []
    warm = dict(start or STARTS[0])
    for m in values:
        prob = Problem(forward, S1_READING, S1_IDS, fixed={"mixing_prefactor": float(m)})
        f = fit(prob, warm, max_nfev=max_nfev)
        out.append(f)
        warm = {k: v for k, v in f.values.items() if k != "mixing_prefactor" and math.isfinite(v)}
    return out


class _Timer:
    def __init__(self, forward: Forward, log: dict, name: str):
        self.forward, self.log, self.name = forward, log, name

    def __enter__(self):
        self.t0 = time.perf_counter()
        self.c0 = self.forward.counters()
        return self

    def __exit__(self, *exc):
        c1 = self.forward.counters()
        self.log[self.name] = {"wall_s": round(time.perf_counter() - self.t0, 2),
                               **{k: round(c1[k] - self.c0[k], 2) for k in c1}}


def profile_point(forward: Forward, best: FitResult, name: str, x: float, warm: Mapping[str, float] | None = None,
                  max_nfev: int = 10) -> dict:
    """One profile point: ``name`` held at ``from_x(x)``, the other constants refitted."""
    v = VAR[name]
    val = v.from_x(x)
    t0 = time.perf_counter()
    start = {k: w for k, w in (warm or best.values).items() if k != name and math.isfinite(w)}
    prob = Problem(forward, best.reading, best.targets, fixed={**best.fixed, name: val},
                   paper_values=best.paper_values)
    f = fit(prob, start, max_nfev=max_nfev, ftol=1e-3, xtol=3e-3)
    return {"x": float(x), "value": val, "cost": f.cost, "values": f.values, "residuals": f.residuals,
            "nfev": f.nfev, "wall_s": round(time.perf_counter() - t0, 2)}


def profiles(forward: Forward, best: FitResult, names: Sequence[str], n_points: int = 3,
             threads: int = 1, se_x: Mapping[str, float] | None = None) -> dict[str, list[dict]]:
    """1-D profiles of the cost for every constant in ``names`` (others refitted).

    Points: uniform in x over the bounds (``n_points``), two at +-1.5 linearised standard
    errors around the optimum (``se_x``; +-8 % of the range where it is unknown or wider),
    and the optimum. Every point is warm-started at the optimum and all points run in
    parallel (independent points pack the workers better than chains)."""
    jobs = []
    for name in names:
        v = VAR[name]
        xb = v.to_x(best.values[name])
        span = v.x_hi - v.x_lo
        se = (se_x or {}).get(name, float("inf"))
        d = 1.5 * se if math.isfinite(se) and 1.5 * se < 0.08 * span else 0.08 * span
        near = [g for g in (xb - d, xb + d) if v.x_lo <= g <= v.x_hi]
        grid = np.union1d(np.linspace(v.x_lo, v.x_hi, n_points), near)
        jobs += [(name, float(g)) for g in grid if abs(g - xb) > 0.02 * span]
    done = parallel(lambda j: profile_point(forward, best, j[0], j[1]), jobs, threads)
    out: dict[str, list[dict]] = {}
    for name in names:
        out[name] = [{"x": VAR[name].to_x(best.values[name]), "value": best.values[name], "cost": best.cost,
                      "values": dict(best.values), "residuals": dict(best.residuals), "nfev": 0, "wall_s": 0.0}]
    for (name, _), row in zip(jobs, done, strict=True):
        out[name].append(row)
    for rows in out.values():
        rows.sort(key=lambda r: r["x"])
        c0 = min(r["cost"] for r in rows)
        for r in rows:
            r["delta_cost"] = r["cost"] - c0
            r["delta_chi2"] = 2.0 * (r["cost"] - c0)
    return out


def failure_audit(failures: Sequence[Mapping[str, Any]], workers: int = 1, threads: int = 1,
                  n_max: int = 24) -> dict[str, Any]:
    """Failed runs of the calibration grid, by case and class, and a sample re-run on the
    default grid (32/96 cells, t_end 2): does the failure persist (a property of the
    model at those constants) or is it a coarse-grid artefact?"""
    t0 = time.perf_counter()
    uniq: dict[tuple, Mapping[str, Any]] = {}
    for f in failures:
        uniq.setdefault((f["case"], tuple(sorted(f["options"].items())), tuple(sorted(f["discrete"].items()))), f)
    items = list(uniq.values())
    counts: dict[str, int] = {}
    for f in items:
        k = f"{f['case']}: {f['category']}"
        counts[k] = counts.get(k, 0) + 1
    # detector-based failures can be grid artefacts; out-of-time and step-limit failures are
    # not re-run (they cost the full budget again)
    rerunnable = [f for f in items if f["category"] in ("ill-posed", "unphysical state")
                  or (f["category"] == "step-size collapse" and "max_steps" not in f["message"])]
    sample = rerunnable[:: max(1, len(rerunnable) // n_max)][:n_max]
    steplimited = [f for f in items if "max_steps" in f["message"]][:3]
    rerun = []
    with Forward(grid="default", window="default", workers=workers, max_steps=20000, max_wall_time=20.0) as fl:
        def longer(f):
            sim = {"mixing_prefactor": f["options"]["mixing_prefactor"],
                   "perm_scale": f["options"]["perm_b"] / base_perm_b(), "nu_dp": f["options"]["nu_dp"]}
            r = fl.predict([f["case"]], dict(f["discrete"]), sim)[f["case"]]
            return {"case": f["case"], "sim": sim, "discrete": dict(f["discrete"]), "coarse": f["category"] + " (max_steps)",
                    "coarse_t_fail": f["t_fail"], "coarse_message": f["message"],
                    "default_grid": ("ok, " + str(r.get("steps")) + " steps") if r["ok"] else r["category"],
                    "default_message": "" if r["ok"] else r.get("message", "")[:160]}
        rerun += parallel(longer, steplimited, threads)
    with Forward(grid="default", window="default", workers=workers) as fd:
        def one(f):
            sim = {"mixing_prefactor": f["options"]["mixing_prefactor"],
                   "perm_scale": f["options"]["perm_b"] / base_perm_b(), "nu_dp": f["options"]["nu_dp"]}
            r = fd.predict([f["case"]], dict(f["discrete"]), sim)[f["case"]]
            return {"case": f["case"], "sim": sim, "discrete": dict(f["discrete"]), "coarse": f["category"],
                    "coarse_t_fail": f["t_fail"], "coarse_message": f["message"],
                    "default_grid": "ok" if r["ok"] else r["category"],
                    "default_message": "" if r["ok"] else r.get("message", "")[:160]}
        rerun += parallel(one, sample, threads)
    persist = sum(not str(r["default_grid"]).startswith("ok") for r in rerun)
    return {"n_failed_runs": len(failures), "n_unique": len(items), "by_case_class": counts, "sample": rerun,
            "n_rerun": len(rerun), "n_persist": persist, "wall_s": round(time.perf_counter() - t0, 2)}


ETA_DP_TABLE = 0.899  # R_e^2/(2 k_f0) with R_e = 4.24e-10 m, k_f0 = 1e-19 m^2 (the Table)


def study(workers: int = 2, grid: str = "coarse", n_profile: int = 3, starts: Sequence[Mapping[str, float]] = STARTS,
          readings: Sequence[str] = DEFAULT_READINGS, m_max_relaxed: float = 64000.0, progress=None,
          tolerance: Mapping[str, float] | None = None, checks: Mapping[str, float] | None = None) -> dict[str, Any]:
    """Everything the calibration report needs (the pipeline job :func:`geldp.pipeline.study_jobs.calibrate`).

    Parts (timed; forward runs counted): 1 joint multi-start fits under every reading;
    2 standard errors, correlations and every number at each optimum; 3 profiles (best
    reading); 4 held out (Scenario 1 only, its valley, predictions of Scenarios 2, 3);
    5 leave one out (best reading and the runner-up); 6 group fits; 7 constrained
    fits (the Table's physics: m = 4000, nu_dp = 0.899 m) and the mixing bound relaxed;
    8 failure audit, grid and sampling check; 9 the engine's J cap 10; fixed supernatant.
    """
    say = progress or (lambda *a: None)
    use_headline(tolerance, checks)
    threads = workers + 1
    t_start = time.perf_counter()
    timing: dict[str, Any] = {}
    out: dict[str, Any] = {"grid": {str(k): v for k, v in GRIDS[grid].items()},
                           "window": {str(k): v for k, v in WINDOWS["short"].items()},
                           "max_volume_change": MAX_VOLUME_CHANGE, "max_steps": MAX_STEPS,
                           "variables": [v.__dict__ for v in VARIABLES], "targets": [t.__dict__ for t in TARGETS],
                           "starts": [dict(s) for s in starts], "workers": workers, "threads": threads,
                           "readings": {rd: reading_options(rd) for rd in readings},
                           "flux_readings": [rd for rd in readings if is_flux(rd)]}
    fixed_rds = [rd for rd in readings if not is_flux(rd)]
    with Forward(grid=grid, workers=workers) as fw:
        # 1. joint fit under every discrete reading, multi-start (parallel fits). The flux
        # readings (stage 2) differ from their fixed-fraction twins only in Scenario 3; they
        # start from the twin's optimum only (in every earlier run, 2-5 starts per flux
        # reading, all of them engine default included, ended in the same corner, c at its
        # upper bound, within chi^2 3713-3716 / 3788-3906; they cost ~300 runs each, so they are
        # capped at 15 evaluations: chi^2 ~ 3700 whatever the last digits)
        fits: dict[str, list[FitResult]] = {}
        with _Timer(fw, timing, "1 joint fits (all readings, multi-start)"):
            stage1 = [(rd, s) for rd in fixed_rds for s in starts]
            def one_start(job):
                f = fit(Problem(fw, job[0]), job[1])
                say(f"fit {job[0]} from m {job[1]['mixing_prefactor']:g}, c {job[1]['perm_scale']:g}, "
                    f"nu {job[1]['nu_dp']:g}: chi2 {2 * f.cost:.3f} ({f.nfev} evaluations, {f.wall_s:.1f} s; "
                    f"{fw.n_runs} runs so far)")
                return f

            res = parallel(one_start, stage1, threads)
            for (rd, _), f in zip(stage1, res, strict=True):
                fits.setdefault(rd, []).append(f)
            stage2 = []
            for rd in readings:
                if is_flux(rd):
                    twin = flux_twin(rd, fixed_rds)
                    warm = (min(fits[twin], key=lambda f: f.cost).values if twin in fits else STARTS[2])
                    stage2 += [(rd, {k: v for k, v in warm.items() if k != THR})]
            def one_flux(job):
                f = fit(Problem(fw, job[0]), job[1], max_nfev=15)
                say(f"fit {job[0]} from its twin's optimum: chi2 {2 * f.cost:.1f} ({f.nfev} evaluations, "
                    f"{f.wall_s:.1f} s; {fw.n_runs} runs so far)")
                return f

            res = parallel(one_flux, stage2, threads)
            for (rd, _), f in zip(stage2, res, strict=True):
                fits.setdefault(rd, []).append(f)
            for rd in fits:
                fits[rd].sort(key=lambda f: f.cost)
        fits = {rd: fits[rd] for rd in readings}
        say("fits (chi2 per reading)", {rd: round(2 * fl[0].cost, 3) for rd, fl in fits.items()}, timing)
        best_rd = min(fits, key=lambda k: fits[k][0].cost)
        runner_up = sorted((rd for rd in fits if not is_flux(rd)), key=lambda k: fits[k][0].cost)[:2][-1]
        best = fits[best_rd][0]
        out["best_reading"] = best_rd
        out["runner_up_reading"] = runner_up
        out["fits"] = {rd: [f.as_dict() for f in fl] for rd, fl in fits.items()}
        # 2. uncertainty and every number at each reading's optimum
        with _Timer(fw, timing, "2 uncertainty + predictions"):
            unc = parallel(lambda rd: uncertainty(fw, fits[rd][0]), list(fits), threads)
            out["uncertainty"] = dict(zip(fits, unc, strict=True))
            prd = parallel(lambda rd: predict_all(fw, rd, fits[rd][0].values), list(fits), threads)
            out["predictions"] = dict(zip(fits, prd, strict=True))
        # 3. profiles (best reading)
        with _Timer(fw, timing, "3 profiles (best reading)"):
            u = out["uncertainty"][best_rd]
            out["profiles"] = profiles(fw, best, list(VAR), n_points=n_profile, threads=threads,
                                       se_x=dict(zip(u["names"], u["se_x"], strict=True)))
            out["profile_intervals"] = {n: profile_interval(r, n) for n, r in out["profiles"].items()}
        say("profiles", timing["3 profiles (best reading)"])
        # 4. held out: Scenario 1 only, then predict Scenarios 2 and 3 (every reading)
        with _Timer(fw, timing, "4 held-out (S1-only fits, valley, predictions)"):
            s1 = parallel(lambda st: fit(Problem(fw, S1_READING, S1_IDS), st), list(starts[:3]),
                          threads)
            s1.sort(key=lambda f: f.cost)
            out["heldout_fits"] = [f.as_dict() for f in s1]
            out["heldout"] = dict(zip(readings, parallel(lambda rd: predict_all(fw, rd, s1[0].values), list(readings),
                                                         threads), strict=True))
            m_vals = [0.0, 30.0, 100.0, 300.0, 1000.0, 2000.0, 4000.0]
            mb = s1[0].values["mixing_prefactor"]
            up = [m for m in m_vals if m >= mb]
            down = [m for m in reversed(m_vals) if m < mb]
            chains = parallel(lambda ms: s1_valley(fw, ms, start=s1[0].values), [up, down], threads)
            valley = sorted(chains[0] + chains[1], key=lambda f: f.values["mixing_prefactor"])
            preds = parallel(lambda f: {rd: predict_all(fw, rd, f.values, linearity=False) for rd in readings},
                             valley, threads)
            out["s1_valley"] = [{"fit": f.as_dict(), "predictions": p} for f, p in zip(valley, preds, strict=True)]
        say("held-out", timing["4 held-out (S1-only fits, valley, predictions)"])
        # 5. leave one out, warm start at the full optimum (best reading, best engine reading)
        with _Timer(fw, timing, "5 leave-one-out"):
            loo_rds = list(dict.fromkeys([best_rd, runner_up]))

            def loo_one(job):
                rd, t = job
                keep = [i.id for i in TARGETS if i.id != t.id]
                f = fit(Problem(fw, rd, keep), fits[rd][0].values, max_nfev=30)
                pred = predict_all(fw, rd, f.values, linearity=False)
                return {"fit": f.as_dict(), "left_out": pred["rows"][t.id],
                        "others_within": all(pred["rows"][i]["within"] for i in keep)}
            jobs = [(rd, t) for rd in loo_rds for t in TARGETS]
            done = parallel(loo_one, jobs, threads)
            out["loo"] = {rd: {} for rd in loo_rds}
            for (rd, t), d in zip(jobs, done, strict=True):
                out["loo"][rd][t.id] = d
        # 6. group fits: which subsets are consistent (best reading)
        with _Timer(fw, timing, "6 group fits (best reading)"):
            groups = {"S1+S2": list(S1_IDS) + [t.id for t in TARGETS if t.group == "S2"],
                      "S1+S3": list(S1_IDS) + [t.id for t in TARGETS if t.group == "S3"],
                      "s only (no tau)": [t.id for t in TARGETS if t.metric == "s"]}

            def group_one(ids):
                f = fit(Problem(fw, best_rd, ids), best.values, max_nfev=30)
                return {"fit": f.as_dict(), "predictions": predict_all(fw, best_rd, f.values, linearity=False)}
            out["groups"] = dict(zip(groups, parallel(group_one, list(groups.values()), threads), strict=True))
        say("loo+groups", timing["5 leave-one-out"], timing["6 group fits (best reading)"])
        # 7. the Table's physics (m = kB T/(v_c pbar) = 4000, nu_dp = m R_e^2/(2 k_f0) = 0.899 m):
        # only c and the threshold free; and the mixing bound relaxed (best reading)
        with _Timer(fw, timing, "7 constrained fits (Table physics) and relaxed mixing bound"):
            table = {"mixing_prefactor": 4000.0, "nu_dp": ETA_DP_TABLE * 4000.0}

            def constrained(rd):
                f = fit(Problem(fw, rd, fixed=table), {**fits[rd][0].values, **table})
                return {"fit": f.as_dict(), "predictions": predict_all(fw, rd, f.values, linearity=False)}
            out["table_physics"] = dict(zip(fixed_rds, parallel(constrained, fixed_rds, threads), strict=True))
            rel = fit(Problem(fw, best_rd, bounds={"mixing_prefactor": (0.0, m_max_relaxed)}), best.values)
            out["relaxed_mixing"] = {"m_max": m_max_relaxed, "fit": rel.as_dict(),
                                     "predictions": predict_all(fw, best_rd, rel.values, linearity=False)}
        say("constrained", timing["7 constrained fits (Table physics) and relaxed mixing bound"])
        timing["coarse-grid parts"] = {"wall_s": round(time.perf_counter() - t_start, 2), **fw.counters()}
        failures = list(fw.failures)
    # 8a. failures of the calibration grid, re-run on the default grid
    out["failures"] = failure_audit(failures, workers=workers, threads=threads)
    timing["8a failure audit (failed runs re-run on the default grid)"] = {"wall_s": out["failures"]["wall_s"],
                                                                          "runs": out["failures"]["n_rerun"]}
    # 8b. grid and output-sampling error at each optimum
    t0 = time.perf_counter()
    with Forward(grid="default", window="default", workers=workers) as fd, \
            Forward(grid="fine", window="default", workers=workers) as ff, \
            Forward(grid=grid, window={"t_end": 1.0, "n_output": 1001}, workers=workers) as fs:
        jobs = [(f, rd) for rd in fits for f in (fd, ff, fs)]
        checks = parallel(lambda job: predict_all(job[0], job[1], fits[job[1]][0].values, linearity=False), jobs,
                          threads)
        out["grid_check"] = {}
        for k, rd in enumerate(fits):
            coarse = out["predictions"][rd]["rows"]
            d, fn, ds = (checks[3 * k + i]["rows"] for i in range(3))
            out["grid_check"][rd] = {
                t.id: {"coarse": coarse[t.id]["ours"], "default_grid": d[t.id]["ours"], "fine_grid": fn[t.id]["ours"],
                       "dense_output": ds[t.id]["ours"],
                       "grid_rel_err": coarse[t.id]["ours"] / d[t.id]["ours"] - 1.0,
                       "fine_rel_err": coarse[t.id]["ours"] / fn[t.id]["ours"] - 1.0,
                       "sampling_rel_err": coarse[t.id]["ours"] / ds[t.id]["ours"] - 1.0,
                       "grid_dr": coarse[t.id]["r"] - d[t.id]["r"]} for t in TARGETS}
            out["grid_check"][rd]["_cost"] = {"coarse": out["predictions"][rd]["cost"],
                                              "default_grid": checks[3 * k]["cost"],
                                              "fine_grid": checks[3 * k + 1]["cost"]}
            out["grid_check"][rd]["_J_max"] = {"coarse": out["predictions"][rd]["cases"]["s2_R3.00"].get("J_max"),
                                               "default_grid": checks[3 * k]["cases"]["s2_R3.00"].get("J_max"),
                                               "fine_grid": checks[3 * k + 1]["cases"]["s2_R3.00"].get("J_max")}
        timing["8b grid check (default, fine grid; dense outputs)"] = {
            "wall_s": round(time.perf_counter() - t0, 2), "runs": fd.n_runs + ff.n_runs + fs.n_runs}
    # 9. the engine's own J cap (10) for comparison, and the non-conserving fixed supernatant
    t0 = time.perf_counter()
    with Forward(grid=grid, workers=workers, max_volume_change=10.0) as f10:
        # fitted where the cap leaves a feasible start (the unscaled reading); under the
        # scaled readings Scenario 2 at 3R passes J = 10 already at the engine default
        cap_rds = [rd for rd in fixed_rds if predict_all(f10, rd, {**starts[0], THR: 0.01},
                                                         linearity=False)["cases"]["s2_R3.00"].get("failed") is None]
        cap = parallel(lambda rd: fit(Problem(f10, rd), starts[0], max_nfev=15), cap_rds, threads)
        out["cap10"] = {rd: f.as_dict() for rd, f in zip(cap_rds, cap, strict=True)}
        out["cap10_infeasible_at_default"] = [rd for rd in fixed_rds if rd not in cap_rds]
        out["cap10_at_optima"] = {rd: predict_all(f10, rd, fits[rd][0].values, linearity=False)["cases"]["s2_R3.00"]
                                  for rd in fixed_rds}
        timing["9 fits with the engine's J cap 10"] = {"wall_s": round(time.perf_counter() - t0, 2),
                                                       **f10.counters()}
    with Forward(grid=grid, workers=1) as ffix:
        EXTRA_READINGS["_fixed_supernatant"] = {**reading_options(best_rd), "supernatant_domain": "fixed"}
        try:
            out["fixed_supernatant"] = predict_all(ffix, "_fixed_supernatant", best.values, linearity=False)
        finally:
            EXTRA_READINGS.pop("_fixed_supernatant", None)
    say("grid+cap", timing)
    timing["total"] = {"wall_s": round(time.perf_counter() - t_start, 2)}
    out["timing"] = timing
    return out
