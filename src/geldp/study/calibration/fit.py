"""Fitting the calibration problem: bounded trust-region least squares from several starts,
standard errors and correlations at the optimum, profiles of the cost, every published number
at given constants (judged as the headline does), the Scenario 1 valley and the failure audit.
Every function takes the :class:`~geldp.study.calibration.targets.Targets` it fits.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import analysis as A
from .. import claims as C
from .. import headline as H
from .forward import Forward
from .problem import Problem, metric_value, residual, within
from .targets import (
    BASE_ANALYSIS,
    REPORTED,
    REPORTED_FIGURES,
    S1_READING,
    S2_LINEARITY_CASES,
    SIM_VARS,
    THR,
    VAR,
    Targets,
    base_perm_b,
    reading_options,
)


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
    from scipy.optimize import least_squares  # here: the workflow imports this module to plan the parts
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


# -------------------------------------------------------------------------- uncertainty
def uncertainty(forward: Forward, best: FitResult, targets: Targets, fd_step: float = 0.02) -> dict[str, Any]:
    """Standard errors and correlations from the Jacobian at the optimum.

    All four constants (the threshold as an ordinary coordinate) in the fit's
    transformed units x. ``cov = (J^T J)^+`` treats the tolerance as one standard
    deviation (Delta chi^2 = 1); ``cov_scaled`` multiplies by the reduced chi^2
    chi^2/(m - n) when that exceeds 1 (the published numbers scatter more than their
    precision). Directions with eigenvalue < 1e-8 max of J^T J are unidentified.
    """
    prob = Problem(forward, best.reading, targets, best.targets, fixed=best.fixed, project_threshold=False,
                   fd_step=fd_step, paper_values=best.paper_values)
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
def predict_all(forward: Forward, reading: str | Mapping[str, Any], values: Mapping[str, float], targets: Targets,
                linearity: bool = True, name: str | None = None) -> dict[str, Any]:
    """Every published number at the given constants: the fitted ones (``targets``, with
    their residuals) and the registry entries of ``REPORTED`` (ratios, S1b, S1d, S3c and,
    with ``linearity``, the S2a linearity over the nine radii), each judged by the claims
    registry and the headline's verdict logic (:func:`geldp.study.headline.row_of`)."""
    rd = reading_options(reading)
    sim = {n: float(values[n]) for n in SIM_VARS}
    thr = float(values.get(THR, VAR[THR].table))
    if not math.isfinite(thr):
        thr = VAR[THR].table
    cases = [t.case for t in targets] + (list(S2_LINEARITY_CASES) if linearity else ["s2_R1.00"])
    summ = forward.predict(cases, rd, sim)
    ours = {t.id: metric_value(summ[t.case], t, thr) for t in targets}
    rows = {t.id: {"ours": ours[t.id], "paper": t.paper, "tol": t.tol, "within": within(ours[t.id], t.paper, t.tol),
                   "r": residual(summ[t.case], t, thr), "fitted": True, "label": t.label} for t in targets}
    analysis = {**BASE_ANALYSIS, "release_threshold": thr}
    figures = {k: dict(v) for k, v in REPORTED_FIGURES.items()}
    if not linearity:
        figures["ch2_figure5"] = {"cases": [c for c in S2_LINEARITY_CASES if c in summ]}
    ev = H.evidence(summ, {}, figures, {"tolerance": targets.tolerance, "checks": targets.checks}, analysis)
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
            tol = float(targets.tolerance[entry.tolerance])
            r = (math.log10(val / entry.paper) / tol if entry.tolerance == "order_log10"
                 else math.log(val / entry.paper) / math.log1p(tol)) if val > 0 else float("nan")
            rows[key] = {"ours": val, "paper": entry.paper, "tol": tol, "within": row["verdict"] == H.REPRODUCED, "r": r,
                         "fitted": False, "label": row["quantity"], "verdict": row["verdict"]}
        else:
            rows[key] = {"ours": row["ours"], "paper": row["paper"], "tol": row["tolerance"],
                         "within": row["verdict"] == H.REPRODUCED, "fitted": False, "label": row["quantity"],
                         "verdict": row["verdict"]}
    failed = sorted(c for c, x in summ.items() if not x["ok"])
    cases_info = {c: ({k: x.get(k) for k in ("s", "h0", "h_max", "t_max", "J_max", "steps")} if x["ok"]
                      else {"failed": x.get("category"), "t_fail": x.get("t_fail")}) for c, x in summ.items()}
    return {"reading": name or reading, "values": {**sim, THR: thr}, "rows": rows, "failed_cases": failed,
            "cases": cases_info, "cost": 0.5 * sum(rows[t.id]["r"] ** 2 for t in targets)}


# ---------------------------------------------------------------------- synthetic data
def synthetic_targets(forward: Forward, reading: str, values: Mapping[str, float], targets: Targets,
                      ids: Sequence[str] | None = None) -> dict[str, float]:
    """'Paper numbers' made by the engine itself at ``values`` (for the recovery test)."""
    by_id = targets.by_id
    ids = list(ids or targets.ids)
    sim = {n: float(values[n]) for n in SIM_VARS}
    summ = forward.predict([by_id[i].case for i in ids], reading_options(reading), sim)
    return {i: metric_value(summ[by_id[i].case], by_id[i], float(values[THR])) for i in ids}


# ------------------------------------------------------------------------------- study
def s1_valley(forward: Forward, values: Sequence[float], targets: Targets, max_nfev: int = 30,
              start: Mapping[str, float] | None = None) -> list[FitResult]:
    """The Scenario 1 numbers fitted with the mixing prefactor held at each of
    ``values`` (perm_scale, nu_dp and the threshold free): the one-parameter family of
    constants that Scenario 1 alone allows (it has two independent strain rates for
    three mechanical constants)."""
    out = []
    warm = dict(start or STARTS[0])
    for m in values:
        prob = Problem(forward, S1_READING, targets, targets.s1_ids, fixed={"mixing_prefactor": float(m)})
        f = fit(prob, warm, max_nfev=max_nfev)
        out.append(f)
        warm = {k: v for k, v in f.values.items() if k != "mixing_prefactor" and math.isfinite(v)}
    return out


def profile_point(forward: Forward, best: FitResult, targets: Targets, name: str, x: float,
                  warm: Mapping[str, float] | None = None, max_nfev: int = 10) -> dict:
    """One profile point: ``name`` held at ``from_x(x)``, the other constants refitted."""
    v = VAR[name]
    val = v.from_x(x)
    t0 = time.perf_counter()
    start = {k: w for k, w in (warm or best.values).items() if k != name and math.isfinite(w)}
    prob = Problem(forward, best.reading, targets, best.targets, fixed={**best.fixed, name: val},
                   paper_values=best.paper_values)
    f = fit(prob, start, max_nfev=max_nfev, ftol=1e-3, xtol=3e-3)
    return {"x": float(x), "value": val, "cost": f.cost, "values": f.values, "residuals": f.residuals,
            "nfev": f.nfev, "wall_s": round(time.perf_counter() - t0, 2)}


def profile(forward: Forward, best: FitResult, targets: Targets, name: str, n_points: int = 3,
            se_x: float | None = None) -> list[dict]:
    """The 1-D profile of the cost for the constant ``name`` (the others refitted).

    Points: uniform in x over the bounds (``n_points``), two at +-1.5 linearised standard
    errors around the optimum (``se_x``; +-8 % of the range where it is unknown or wider),
    and the optimum. Every point is warm-started at the optimum (independent points: each
    profile is a job of its own, :mod:`.parts`)."""
    v = VAR[name]
    xb = v.to_x(best.values[name])
    span = v.x_hi - v.x_lo
    se = float("inf") if se_x is None else se_x
    d = 1.5 * se if math.isfinite(se) and 1.5 * se < 0.08 * span else 0.08 * span
    near = [g for g in (xb - d, xb + d) if v.x_lo <= g <= v.x_hi]
    grid = np.union1d(np.linspace(v.x_lo, v.x_hi, n_points), near)
    rows = [{"x": xb, "value": best.values[name], "cost": best.cost, "values": dict(best.values),
             "residuals": dict(best.residuals), "nfev": 0, "wall_s": 0.0}]
    rows += [profile_point(forward, best, targets, name, float(g)) for g in grid if abs(g - xb) > 0.02 * span]
    rows.sort(key=lambda r: r["x"])
    c0 = min(r["cost"] for r in rows)
    for r in rows:
        r["delta_cost"] = r["cost"] - c0
        r["delta_chi2"] = 2.0 * (r["cost"] - c0)
    return rows


def failure_audit(failures: Sequence[Mapping[str, Any]], n_max: int = 24) -> dict[str, Any]:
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
    fl = Forward(grid="default", window="default", max_steps=20000, max_wall_time=20.0)

    def longer(f):
        sim = {"mixing_prefactor": f["options"]["mixing_prefactor"],
               "perm_scale": f["options"]["perm_b"] / base_perm_b(), "nu_dp": f["options"]["nu_dp"]}
        r = fl.predict([f["case"]], dict(f["discrete"]), sim)[f["case"]]
        return {"case": f["case"], "sim": sim, "discrete": dict(f["discrete"]), "coarse": f["category"] + " (max_steps)",
                "coarse_t_fail": f["t_fail"], "coarse_message": f["message"],
                "default_grid": ("ok, " + str(r.get("steps")) + " steps") if r["ok"] else r["category"],
                "default_message": "" if r["ok"] else r.get("message", "")[:160]}

    rerun += [longer(f) for f in steplimited]
    fd = Forward(grid="default", window="default")

    def one(f):
        sim = {"mixing_prefactor": f["options"]["mixing_prefactor"],
               "perm_scale": f["options"]["perm_b"] / base_perm_b(), "nu_dp": f["options"]["nu_dp"]}
        r = fd.predict([f["case"]], dict(f["discrete"]), sim)[f["case"]]
        return {"case": f["case"], "sim": sim, "discrete": dict(f["discrete"]), "coarse": f["category"],
                "coarse_t_fail": f["t_fail"], "coarse_message": f["message"],
                "default_grid": "ok" if r["ok"] else r["category"],
                "default_message": "" if r["ok"] else r.get("message", "")[:160]}

    rerun += [one(f) for f in sample]
    persist = sum(not str(r["default_grid"]).startswith("ok") for r in rerun)
    return {"n_failed_runs": len(failures), "n_unique": len(items), "by_case_class": counts, "sample": rerun,
            "n_rerun": len(rerun), "n_persist": persist, "wall_s": round(time.perf_counter() - t0, 2)}
