"""One-parameter scans of the headline numbers, and what it would take to reproduce them.

:func:`scan` runs the cases a set of registry numbers needs (their ``cases`` in
:mod:`geldp.study.claims`) for each value of one engine option, or once when the option is
a post-processing definition (``analysis.<key>``, e.g. the release threshold), and
evaluates each number with the registry's own ``value`` function, the one the headline
uses. :func:`closest_account` turns a scan into a sentence: the value that would reproduce
the paper's number (linear interpolation between scanned values), or how close it gets.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from . import analysis as A
from . import claims as C
from .runs import run


def scan_cases(target: str) -> list[str]:
    """The cases a scan target (a registry number's key) needs."""
    return list(C.entry(target).cases)


def target_value(target: str, results: Mapping[str, Mapping[str, Any]], analysis_cfg: Mapping[str, Any]) -> float:
    """A registry number computed from run results (NaN when it cannot be computed)."""
    number = C.entry(target)
    metrics = {c: A.case_metrics(results[c], analysis_cfg) for c in number.cases}
    ev = C.Evidence(results, metrics, {}, {}, {}, analysis_cfg)
    return _float(number.compute(ev))


def scan(option: str, values: Sequence[Any], targets: Sequence[str], base: Mapping[str, Any] | None,
         analysis_cfg: Mapping[str, Any], limits: Mapping[str, Any] | None = None) -> list[dict[str, Any]]:
    """One-parameter scan: for each value, the registry numbers ``targets``.

    ``option`` is an engine option (each needed case runs once per value, on top of the
    ``base`` overrides) or ``analysis.<key>``, a post-processing definition (the cases
    run once under ``base``; only the analysis changes). Rows: option, value,
    base_value (the option's value under ``base``), target, case, paper, metric,
    status and reason, copper drift.
    """
    from ..engine.parameters import Parameters

    cases = sorted({c for t in targets for c in scan_cases(t)})
    analysis_key = option.split(".", 1)[1] if option.startswith("analysis.") else None
    if analysis_key:
        base_value = analysis_cfg.get(analysis_key)
        fixed = {c: run(c, base, limits).as_dict() for c in cases}
    else:
        base_value = Parameters(dict(base or {})).as_dict().get(option)
    rows = []
    for v in values:
        if analysis_key:
            res, cfg = fixed, {**analysis_cfg, analysis_key: v}
        else:
            res = {c: run(c, {**dict(base or {}), option: v}, limits).as_dict() for c in cases}
            cfg = analysis_cfg
        for t in targets:
            need = scan_cases(t)
            row = {"option": option, "value": v, "base_value": base_value, "target": t, "case": "/".join(need),
                   "paper": C.entry(t).paper}
            bad = [res[c] for c in need if not A.is_ok(res[c])]
            if bad:
                row.update(metric=float("nan"), status="failed", reason="; ".join(f"{b['case']}: {b['reason']}" for b in bad),
                           copper_drift=float("nan"))
            else:
                row.update(metric=target_value(t, res, cfg), status="ok", reason="",
                           copper_drift=max(A.mass_drift(res[c])["copper"] for c in need))
            rows.append(row)
    return rows


def _float(x):
    return float(x) if A.finite(x) else float("nan")


def crossing(values: Sequence[float], metric: Sequence[float], target: float) -> float | None:
    """First scanned parameter value where ``metric`` crosses ``target`` (linear interpolation)."""
    x = np.asarray(values, float)
    y = np.asarray(metric, float) - target
    for i in range(len(x) - 1):
        if not (np.isfinite(y[i]) and np.isfinite(y[i + 1])):
            continue
        if y[i] == 0:
            return float(x[i])
        if y[i] * y[i + 1] < 0:
            return float(x[i] + (x[i + 1] - x[i]) * (-y[i]) / (y[i + 1] - y[i]))
    if len(y) and np.isfinite(y[-1]) and y[-1] == 0:
        return float(x[-1])
    return None


def closest_account(scan_rows: Sequence[Mapping[str, Any]], tol: float) -> list[dict[str, Any]]:
    """Per (option, target): the metric at the base value, the best scanned value, the crossing.

    ``tol``: relative tolerance for "reproduced" at the best scanned value. The crossing
    is where the scanned metric passes the paper's value (linear interpolation); the
    account says by how much the option would have to change from its base value.
    """
    out = []
    by_target: dict[tuple[str, str], list[Mapping[str, Any]]] = {}
    for r in scan_rows:
        by_target.setdefault((r["option"], r["target"]), []).append(r)
    for (option, target), rows in by_target.items():
        rows = sorted(rows, key=lambda r: float(r["value"]))
        vals = [float(r["value"]) for r in rows]
        met = [float(r["metric"]) for r in rows]
        paper = float(rows[0]["paper"])
        rel = [abs(m / paper - 1) if math.isfinite(m) else float("inf") for m in met]
        k = int(np.argmin(rel))
        default_value = rows[0].get("base_value")
        at_default = next((m for v, m in zip(vals, met, strict=True) if _same(v, default_value)), float("nan"))
        x = crossing(vals, met, paper)
        failed = [f"{r['value']:g}: {r['reason']}" for r in rows if r["status"] != "ok"]
        if x is not None:
            factor = ""
            if A.finite(default_value) and float(default_value) != 0:
                factor = f", {x / float(default_value):.3g} x its base value {float(default_value):g}"
            what = f"{option} = {x:.4g} reproduces {paper:g}{factor} (linear interpolation between scanned values)"
        else:
            what = (f"no scanned {option} in [{min(vals):g}, {max(vals):g}] reaches {paper:g}; closest "
                    f"{met[k]:.4g} at {option} = {vals[k]:g} ({met[k] / paper - 1:+.0%})")
        out.append({"option": option, "base": rows[0].get("base", ""), "target": target, "paper": paper,
                    "default_value": default_value,
                    "at_default": at_default,
                    "best_value": vals[k], "best_metric": met[k], "best_rel_diff": met[k] / paper - 1 if math.isfinite(met[k]) else float("nan"),
                    "best_within_tol": bool(rel[k] <= tol), "crossing": x, "account": what,
                    "failed": "; ".join(failed)})
    return out


def _same(a, b) -> bool:
    try:
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
    except (TypeError, ValueError):
        return a == b


