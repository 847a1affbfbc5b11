"""The calibration's forward model: runs of the engine in this process, one after the other, a
cache of runs keyed by their full option set (which a part of the study hands on to the parts
that need its runs: :meth:`Forward.export`, :meth:`Forward.load`), and the grids and windows of
the fit.

A failed run is kept (its class, time and message), never retried blindly: a coarse-grid
failure of a detector is confirmed on the default grid, and a run whose maximum or release lies
past its short window is re-run on the default window, so a result depends on its request
alone, never on what ran before.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from .. import analysis as A
from .targets import ACTS_ON, THR, VAR, engine_overrides

# grids per scenario (1, 2, 3). Scenario 2 at R_e = 3R reaches local J ~ 30-100 near the
# optimum, where 16 gel cells are 5-9 % off (32 cells: ~1 %); elsewhere 16 cells are
# within 0.3 % of the default grid (the calibration's grid check, results/calibration/).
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
    from ...engine.io import STATUS_FAILED, STATUS_OK
    from ..runs import run

    case, overrides, long_window = args
    start = time.perf_counter()
    out: dict[str, Any] = {"case": case, "extended": False, "fallback": False}
    ov = dict(overrides)
    integrator = 0.0  # every attempt's (a run re-run on a longer window or a finer grid counts twice)
    for _attempt in range(3):
        outcome = run(case, ov)
        integrator += float(outcome.timing.get("integrator_s", outcome.timing.get("run_s", 0.0)))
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
                   steps=int(res.stats.get("steps", 0)))
        break
    out["wall"] = time.perf_counter() - start
    out["solver_wall"] = integrator
    return out


class Forward:
    """The forward model, in this process, with a cache of runs keyed by their options.

    ``grid``: a name of ``GRIDS`` (per-scenario grids) or one dict for every case. Runs are
    made one after the other: the parallelism of the study is its parts, each a Snakemake
    job (:mod:`.parts`). Counts: ``n_runs`` (simulations executed), ``n_hits`` (requests
    served from the cache), ``run_wall`` and ``solver_wall`` (sums of the runs' wall times and
    of their integrators' time), ``rest_ratios`` (per run: (wall - integrator)/integrator).
    """

    def __init__(self, grid: str | Mapping[str, Any] = "coarse", window: str | Mapping[str, Any] = "short",
                 max_wall_time: float = 10.0, max_steps: int = MAX_STEPS,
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
        self.cache: dict[tuple, dict[str, Any]] = {}
        self.used: dict[tuple, None] = {}  # the keys requested here, in order (what export() hands on)
        self.n_runs = 0
        self.n_hits = 0
        self.n_failed = 0
        self.n_extended = 0
        self.n_fallback = 0
        self.run_wall = 0.0
        self.solver_wall = 0.0
        self.rest_ratios: list[float] = []
        self.failures: list[dict[str, Any]] = []

    # -- options and keys
    @staticmethod
    def _case_info(case: str) -> tuple[int, float]:
        from ...engine.cases import get_case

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
        # key and the fit does not depend on the order of the requests
        ov.update(self.windows[scenario])
        return ov

    @staticmethod
    def key(case: str, ov: Mapping[str, Any]) -> tuple:
        return (case,) + tuple(sorted((k, _round(v)) for k, v in ov.items() if k != "max_wall_time"))

    # -- the cache between parts of the study
    def export(self) -> list[list[Any]]:
        """The runs requested here, as JSON-able ``[key, result]`` pairs (:meth:`load`)."""
        return [[[k[0], [list(kv) for kv in k[1:]]], _plain(self.cache[k])] for k in self.used if k in self.cache]

    def load(self, entries: Iterable[Sequence[Any]]) -> None:
        """Runs of another part (:meth:`export`) into this cache: a request for the same full
        option set is served from them (a run is a function of its key)."""
        for (case, items), out in entries:
            key = (case,) + tuple((k, v) for k, v in items)
            if key not in self.cache:
                self.cache[key] = _arrays(out)

    # -- execution
    def run_many(self, requests: Sequence[tuple[str, Mapping[str, Any]]]) -> list[dict[str, Any]]:
        keys = [self.key(c, ov) for c, ov in requests]
        for k, (c, ov) in zip(keys, requests, strict=True):
            self.used[k] = None
            if k in self.cache:
                self.n_hits += 1
                continue
            out = _run_case((c, dict(ov), self.long_window))
            self.cache[k] = out
            self.n_runs += 1
            self.run_wall += out["wall"]
            self.solver_wall += out["solver_wall"]
            if out["solver_wall"] > 0:
                self.rest_ratios.append((out["wall"] - out["solver_wall"]) / out["solver_wall"])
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
        return [self.cache[k] for k in keys]

    def predict(self, cases: Iterable[str], reading: Mapping[str, Any], sim: Mapping[str, float]) -> dict[str, dict]:
        cases = list(dict.fromkeys(cases))
        outs = self.run_many([(c, self.overrides(c, reading, sim)) for c in cases])
        return dict(zip(cases, outs, strict=True))

    def counters(self) -> dict[str, float]:
        return {"runs": self.n_runs, "cache_hits": self.n_hits, "failed": self.n_failed,
                "extended": self.n_extended, "fallback": self.n_fallback, "run_wall_s": round(self.run_wall, 2),
                "solver_wall_s": round(self.solver_wall, 2)}


def _plain(value: Any) -> Any:
    """A run result as JSON-able values (arrays as lists)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _arrays(out: Mapping[str, Any]) -> dict[str, Any]:
    """A run result read back (:func:`_plain`): its series as arrays again."""
    res = dict(out)
    for k in ("t", "h"):
        if k in res:
            res[k] = np.asarray(res[k], float)
    if "series" in res:
        res["series"] = {k: np.asarray(v, float) for k, v in res["series"].items()}
    return res
