"""The numerics of the performance studies: grids, errors, equal-error comparison, GCI, slopes.

Pure library (no Snakemake): the benchmark rules (``workflow/rules/benchmark.smk``) reach it
through :mod:`geldp.study.workprecision` and :mod:`geldp.study.scaling`; the tests exercise it
on synthetic inputs.

* grids and the reference: :func:`grid_options` refines gel and supernatant together
  through the engine's default grid (as ``benchmarks/convergence.py``); the reference
  is the finest grid at the tightest tolerances;
* :func:`max_error` is max_t |h - h_ref| on the common output times;
* :func:`fastest_within`: the fastest run of each solver whose error
  meets a target, and the ratios between solvers at that equal error;
  :func:`sweep_settings`, :func:`dominating_failure`: the sweep's order, and the settings
  it need not run because a less demanding one of the same solver ran out of time;
* :func:`observed_order`, :func:`gci`: Roache's grid convergence index for three
  grids with a constant refinement ratio (Roache 1994; Celik et al. 2008, J. Fluids
  Eng. 130, 078001), with the Richardson-extrapolated value and the asymptotic-range
  ratio;
* :func:`planned_runs`: every run the benchmark and scaling studies make, with the options
  each passes (the jobs and the configuration check both read it).

The stability stress map is :mod:`geldp.study.stress`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import Any

import numpy as np


# ----------------------------------------------------------------------------- grids, errors
def grid_options(n_gel: int) -> dict[str, Any]:
    """Options of the N-cell grid of the refinement family through the engine's default grid.

    Gel and supernatant are refined together: the supernatant cell count and the first
    supernatant cell scale with N so that N = the default n_gel gives exactly the default
    grid (3N supernatant cells, the first 4/N wide with the engine's defaults)."""
    from ..engine.parameters import OPTIONS

    n = int(n_gel)
    n0 = OPTIONS["n_gel"].default
    return {"n_gel": n, "n_supernatant": max(4, round(n * OPTIONS["n_supernatant"].default / n0)),
            "supernatant_first_cell": OPTIONS["supernatant_first_cell"].default * n0 / n}


def tolerance_options(rtol: float, atol_ratio: float = 1e-4) -> dict[str, Any]:
    """rtol and atol = atol_ratio * rtol (the defaults 1e-5, 1e-9 have ratio 1e-4)."""
    return {"rtol": float(rtol), "atol": float(rtol) * float(atol_ratio)}


# --------------------------------------------------------------------- the runs of the studies
# One place says which engine options each run of the work-precision study, the GCI, the
# explicit-Euler probe and the scaling study passes: the jobs run them, and the configuration
# check resolves every one of them with the engine before any job starts.
QUIET = {"profiles": "none", "store_trajectory": False}


def run_options(cfg: Mapping[str, Any], n_gel: int, rtol: float, **extra: Any) -> dict[str, Any]:
    """A benchmark run on grid ``n_gel`` at ``rtol`` (config ``benchmark``: atol_ratio,
    max_wall_time), nothing stored but t, h and the series."""
    out = {**grid_options(n_gel), **tolerance_options(rtol, cfg["atol_ratio"]), **QUIET,
           "max_wall_time": cfg["max_wall_time"]}
    out.update(extra)
    return out


def reference_options(cfg: Mapping[str, Any], n_gel: int | None = None, rtol: float | None = None) -> dict[str, Any]:
    """The converged reference (or a GCI grid): tight tolerance, 10x the sweep's wall-clock budget."""
    ref = cfg["reference"]
    return run_options(cfg, ref["n_gel"] if n_gel is None else n_gel, ref["rtol"] if rtol is None else rtol,
                       max_wall_time=10 * cfg["max_wall_time"])


def explicit_base(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The short window of the explicit-Euler probe (config ``benchmark.explicit``)."""
    return {**QUIET, "t_end": float(cfg["explicit"]["window"]), "n_output": 3, "output_spacing": "linear"}


def explicit_options(cfg: Mapping[str, Any], dt: float) -> dict[str, Any]:
    return {**explicit_base(cfg), "solver": "explicit", "explicit_dt": float(dt)}


def scaling_settings(scfg: Mapping[str, Any], atol_ratio: float, t_end: float) -> list[tuple[str, float, dict[str, Any]]]:
    """(axis, value, options) of the scaling study (config ``benchmark.scaling``) for a case
    whose window is ``t_end``: the grids at rtol, then the windows."""
    settings = [("n_gel", n, {**grid_options(n), **tolerance_options(scfg["rtol"], atol_ratio)}) for n in scfg["n_gel"]]
    settings += [("window", w, {"t_end": w * t_end}) for w in scfg["windows"]]
    return settings


def scaling_options(scfg: Mapping[str, Any], options: Mapping[str, Any], solver: str) -> dict[str, Any]:
    return {**options, **QUIET, "solver": solver, "max_wall_time": scfg["max_wall_time"]}


def planned_runs(cfg: Mapping[str, Any]) -> Iterator[tuple[str, str, dict[str, Any]]]:
    """Every (where, case, options) the benchmark and scaling studies of config ``benchmark``
    will run: ``where`` names the setting in one line for a refusal."""
    from ..engine.cases import case_parameters

    for case in cfg["cases"]:
        yield f"benchmark.reference (case {case})", case, reference_options(cfg)
        for n in cfg["gci"]["n_gel"]:
            yield f"benchmark.gci.n_gel={n} (case {case})", case, reference_options(cfg, n, cfg["gci"]["rtol"])
        for n, rtol in sweep_settings(cfg["n_gel"], cfg["rtol"]):
            for solver in cfg["solvers"]:
                if solver == "scipy_bdf_dense" and n > cfg["dense_max_n_gel"]:
                    continue
                yield (f"benchmark.n_gel={n}, rtol={rtol:g}, solver {solver} (case {case})", case,
                       run_options(cfg, n, rtol, solver=solver))
        yield f"benchmark.explicit.window (case {case})", case, explicit_base(cfg)
        for key in ("dt_start", "dt_min"):
            yield f"benchmark.explicit.{key} (case {case})", case, explicit_options(cfg, cfg["explicit"][key])
    scfg = cfg["scaling"]
    t_end = case_parameters(scfg["case"]).t_end
    for axis, value, opts in scaling_settings(scfg, cfg["atol_ratio"], t_end):
        for solver in scfg["solvers"]:
            yield (f"benchmark.scaling.{axis}={value:g}, solver {solver} (case {scfg['case']})", scfg["case"],
                   scaling_options(scfg, opts, solver))


def max_error(t: Sequence[float], h: Sequence[float], t_ref: Sequence[float], h_ref: Sequence[float]) -> float:
    """max_t |h(t) - h_ref(t)| over the times of ``t`` (h_ref linearly interpolated where
    the output times differ; identical output times are compared directly)."""
    t, h = np.asarray(t, float), np.asarray(h, float)
    t_ref, h_ref = np.asarray(t_ref, float), np.asarray(h_ref, float)
    if t.shape == t_ref.shape and np.allclose(t, t_ref, rtol=0, atol=1e-12):
        ref = h_ref
    else:
        inside = (t >= t_ref[0] - 1e-12) & (t <= t_ref[-1] + 1e-12)
        t, h = t[inside], h[inside]
        ref = np.interp(t, t_ref, h_ref)
    if len(h) == 0:
        return float("nan")
    return float(np.max(np.abs(h - ref)))


def local_slopes(x: Sequence[float], y: Sequence[float]) -> list[float]:
    """d log y / d log x between neighbouring points (nan where either is missing)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.diff(np.log(y)) / np.diff(np.log(x))
    return [float(v) if math.isfinite(v) else float("nan") for v in out]


def loglog_slope(x: Sequence[float], y: Sequence[float]) -> float:
    """Least-squares slope of log y against log x over the finite points (nan below two)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)[0])


# ----------------------------------------------------------------------------- work-precision
def fastest_within(rows: Iterable[Mapping[str, Any]], tol: float, time_key: str = "integrator_s",
                   group_key: str = "solver") -> dict[str, dict[str, Any]]:
    """group -> the fastest successful row whose ``error`` is <= ``tol``."""
    best: dict[str, dict[str, Any]] = {}
    for row in rows:
        if row.get("status", "ok") != "ok":
            continue
        err, wall = row.get("error"), row.get(time_key)
        if err is None or wall is None or not (math.isfinite(float(err)) and math.isfinite(float(wall))):
            continue
        if float(err) <= tol:
            g = row[group_key]
            if g not in best or float(wall) < float(best[g][time_key]):
                best[g] = dict(row)
    return best


def sweep_settings(n_gel: Iterable[int], rtol: Iterable[float]) -> list[tuple[int, float]]:
    """The (grid, tolerance) settings of a sweep, least demanding first: coarse grids before
    fine ones, loose tolerances before tight ones (the order :func:`dominating_failure` needs)."""
    return [(int(n), float(r)) for n in sorted(set(n_gel)) for r in sorted(set(rtol), reverse=True)]


def dominating_failure(n_gel: int, rtol: float, out_of_time: Iterable[tuple[int, float]]) -> tuple[int, float] | None:
    """A setting among ``out_of_time`` (runs of the same solver that used up their wall-clock
    budget) that is no more demanding than (``n_gel``, ``rtol``): a grid no finer and a tolerance
    no tighter. Its cost is a lower bound of this setting's (more unknowns and more steps cost
    more), so this one would run out of time too; ``None`` when there is none."""
    for n, r in out_of_time:
        if n <= n_gel and r >= rtol:
            return n, r
    return None


def extrapolate(wall_s: float, window: float, t_end: float) -> float:
    """Wall time of a fixed-step run over ``t_end`` from one over ``window`` (linear in steps)."""
    return float(wall_s) * float(t_end) / float(window)


# ----------------------------------------------------------------------------- GCI
def observed_order(f_fine: float, f_medium: float, f_coarse: float, ratio: float) -> float:
    """p = ln|(f3 - f2)/(f2 - f1)| / ln r for a constant refinement ratio r (1 = finest).

    NaN when the two differences vanish or the grids do not converge (|f3 - f2| <= |f2 - f1|
    gives p <= 0). Oscillatory convergence (differences of opposite sign) uses |.|, as Roache.
    """
    e21, e32 = f_medium - f_fine, f_coarse - f_medium
    if e21 == 0 or e32 == 0 or not (math.isfinite(e21) and math.isfinite(e32)):
        return float("nan")
    return math.log(abs(e32 / e21)) / math.log(ratio)


def gci(f_fine: float, f_medium: float, f_coarse: float, ratio: float, safety: float = 1.25) -> dict[str, float]:
    """Roache's grid convergence index of three solutions on grids refined by ``ratio``.

    Returns ``order`` p, ``extrapolated`` f_ext = f1 + (f1 - f2)/(r^p - 1), ``gci_fine`` =
    Fs |(f2 - f1)/f1| / (r^p - 1) (relative; the error band of the finest value),
    ``gci_medium`` likewise for grids 2-3, ``asymptotic_ratio`` = GCI_23 / (r^p GCI_12)
    (~1 in the asymptotic range), ``oscillatory`` (1.0 when the differences change sign).
    """
    p = observed_order(f_fine, f_medium, f_coarse, ratio)
    out = {"order": p, "extrapolated": float("nan"), "gci_fine": float("nan"), "gci_medium": float("nan"),
           "asymptotic_ratio": float("nan"),
           "oscillatory": float((f_medium - f_fine) * (f_coarse - f_medium) < 0)}
    if not math.isfinite(p) or p <= 0:
        return out
    rp = ratio**p
    out["extrapolated"] = f_fine + (f_fine - f_medium) / (rp - 1.0)
    if f_fine != 0 and f_medium != 0:
        out["gci_fine"] = safety * abs((f_medium - f_fine) / f_fine) / (rp - 1.0)
        out["gci_medium"] = safety * abs((f_coarse - f_medium) / f_medium) / (rp - 1.0)
        if out["gci_fine"] > 0:
            out["asymptotic_ratio"] = out["gci_medium"] / (rp * out["gci_fine"])
    return out


def case_quantities(t: Sequence[float], h: Sequence[float], model: str, rise_fraction: float = 0.9) -> dict[str, float]:
    """h_max, t_max and s = (h_max - h0)/(h0 t_max) (geldp.analysis definitions).

    Model I heights rise monotonically (no interior maximum), so there t_max is replaced
    by t_rise (time to 90 % of the rise) and s by s_rise = strain_end / t_rise, as in the
    headline table; ``t_kind`` says which."""
    from . import analysis as A

    t, h = np.asarray(t, float), np.asarray(h, float)
    if model == "I":
        t_rise = A.rise_time(t, h, rise_fraction)
        strain_end = (h[-1] - h[0]) / h[0]
        return {"h_max": float(h.max()), "t_max": float(t_rise), "s": float(strain_end / t_rise) if t_rise else float("nan"),
                "t_kind": "t_rise, s_rise (Model I: h rises monotonically)"}
    sr = A.strain_rate(t, h)
    return {"h_max": float(sr["h_max"]), "t_max": float(sr["t_max"]), "s": float(sr["s"]), "t_kind": "t_max, s"}
