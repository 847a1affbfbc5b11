"""The calibration's least-squares problem: scaled residuals of the published numbers, with a
graded barrier for failed runs, and their Jacobian by finite differences.

A failed run (ill-posed, unphysical, out of steps) gives every residual it feeds a graded
barrier ``FAIL_LOG (2 - t_fail)/sigma``, larger than any regular residual (regular log-ratios
are clipped to +-``LOG_CLIP``): a barrier the trust region backs away from.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..scans import target_value
from .forward import Forward
from .targets import BASE_ANALYSIS, SIM_VARS, THR, VAR, Target, Targets, reading_options

LOG_CLIP = math.log(1e5)
FAIL_LOG = math.log(1e6)
T_FAIL_REF = 1.0  # failure time at which the barrier is lowest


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
    """Least-squares problem: one reading, the targets ``ids`` of ``targets`` (default all),
    some constants held fixed.

    ``free``: the constants fitted (default all four). With ``project_threshold`` the
    release threshold is eliminated by variable projection; otherwise it is an
    ordinary coordinate (its Jacobian column costs no simulation: the runs are cached).
    """

    def __init__(self, forward: Forward, reading: str | Mapping[str, Any], targets: Targets,
                 ids: Sequence[str] | None = None, fixed: Mapping[str, float] | None = None,
                 project_threshold: bool = True, fd_step: float = 0.02,
                 paper_values: Mapping[str, float] | None = None, exact_jacobian: bool = False,
                 bounds: Mapping[str, tuple[float, float]] | None = None):
        self.forward = forward
        self.bounds = {k: (VAR[k].to_x(lo), VAR[k].to_x(hi)) for k, (lo, hi) in (bounds or {}).items()}
        self.exact_jacobian = exact_jacobian
        self.reading_name = reading if isinstance(reading, str) else "custom"
        self.reading = dict(reading_options(reading)) if isinstance(reading, str) else dict(reading)
        self.paper_values = {k: float(v) for k, v in (paper_values or {}).items()}
        by_id = targets.by_id
        self.fit_set = targets
        self.targets = [replace_paper(by_id[i], self.paper_values) for i in (ids or targets.ids)]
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
        from scipy.optimize import minimize_scalar  # here: the workflow imports this package to plan the parts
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
