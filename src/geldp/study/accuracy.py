"""The accuracy of each reading's grid: every case against a 4x finer grid.

A case's error is ``max_t |h - h_ref| / max_t h_ref``, where ``h_ref`` is the same case under
the same options on a grid ``factor`` times finer (gel and supernatant cells times ``factor``,
the first supernatant cell divided by it) at the same tolerances: the spatial error of the
grid the reading runs on (its time error at the default tolerances is two orders of magnitude
smaller, docs/performance.md). Where the finer grid's run fails at those tolerances (the
engine's grid-scale monitor flags fine grids at loose tolerances), it is run again at 10x
tighter tolerances with 10x the step budget; the row says which reference it is. The pipeline runs it for every reading's cases
(``snakemake accuracy``); each reading's grid is chosen so that every case meets
``max_relative_error`` (config ``accuracy``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .runs import run

COLUMNS = ["reading", "case", "grid", "ref_grid", "ref_rtol", "max_h", "max_abs_error_h", "rel_error", "meets",
           "wall_s", "ref_wall_s", "status"]
# the reference's tolerances and step budget, tried in turn: (tolerance divisor, step budget factor)
REFERENCE_TRIES = ((1, 1), (10, 10))


def refined(params, factor: int) -> dict[str, Any]:
    """The options of the grid ``factor`` times finer than ``params``'."""
    return {"n_gel": int(params.n_gel) * factor, "n_supernatant": int(params.n_supernatant) * factor,
            "supernatant_first_cell": float(params.supernatant_first_cell) / factor}


def case_error(reading: str, case: str, options: Mapping[str, Any], factor: int = 4,
               max_relative_error: float = 1e-3, limits: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """One row of :data:`COLUMNS`: the case under ``options`` and on the grid ``factor`` times finer."""
    base = run(case, options, limits)
    row: dict[str, Any] = {"reading": reading, "case": case, "grid": f"{base.params.n_gel}/{base.params.n_supernatant}",
                           "wall_s": base.timing.get("total_s")}
    fine_opts = {**dict(options), **refined(base.params, factor)}
    row["ref_grid"] = f"{fine_opts['n_gel']}/{fine_opts['n_supernatant']}"
    if not base.ok:
        return {**row, "status": f"not computed: {base.error.category}: {str(base.error).splitlines()[0]}",
                "meets": None}
    for tol_div, steps in REFERENCE_TRIES:
        tries = {**fine_opts, "rtol": base.params.rtol / tol_div, "atol": base.params.atol / tol_div,
                 "max_steps": int(base.params.max_steps) * steps}
        ref = run(case, tries, limits)
        if ref.ok:
            break
    row.update(ref_wall_s=ref.timing.get("total_s"), ref_rtol=tries["rtol"])
    if not ref.ok:
        return {**row, "status": f"reference failed: {ref.error.category}: {str(ref.error).splitlines()[0]}",
                "meets": None}
    h, h_ref = np.asarray(base.result.h), np.asarray(ref.result.h)
    if h.shape != h_ref.shape:  # the same output times: the same case and window
        raise ValueError(f"{case}: {h.shape} heights against {h_ref.shape} on the finer grid")
    err = float(np.max(np.abs(h - h_ref)))
    max_h = float(np.max(h_ref))
    rel = err / max_h
    return {**row, "max_h": max_h, "max_abs_error_h": err, "rel_error": rel, "meets": bool(rel <= max_relative_error),
            "status": "ok"}


def worst_by_reading(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per reading: the worst relative error, its case, how many cases meet the target, and
    the cases that could not be judged."""
    out = []
    for reading in dict.fromkeys(r["reading"] for r in rows):
        mine = [r for r in rows if r["reading"] == reading]
        judged = [r for r in mine if r.get("status") == "ok"]
        worst = max(judged, key=lambda r: r["rel_error"], default=None)
        out.append({"reading": reading, "cases": len(mine), "judged": len(judged),
                    "meet": sum(bool(r["meets"]) for r in judged),
                    "worst_rel_error": None if worst is None else worst["rel_error"],
                    "worst_case": "" if worst is None else worst["case"],
                    "grids": ", ".join(sorted({r["grid"] for r in mine})),
                    "not_judged": "; ".join(f"{r['case']}: {r['status']}" for r in mine if r.get("status") != "ok")})
    return out
