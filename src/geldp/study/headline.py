"""The headline table: every claim of the registry (:mod:`geldp.study.claims`) judged.

Each row has the paper's value, ours, the relative difference and a verdict:

* ``reproduced`` / ``differs``: a number compared within a stated tolerance
  (``headline.tolerance`` config: ``parameter`` for P1-P4, ``relative`` for numbers the paper
  prints with digits, ``approximate`` for "~" numbers, ``order_log10`` for orders of
  magnitude);
* ``check passed`` / ``check failed``: a qualitative claim turned into a computed check
  (thresholds in the ``headline.checks`` config, stated in the row's ``tolerance``);
* ``reported``: a value the paper does not give, shown for completeness;
* ``not computed``: a case it needs is missing or failed (the reason is given).

Nothing here is tuned to the paper: tolerances are fixed before looking, and the row says
by how much we differ.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from . import analysis as A
from .claims import CLAIMS, PARAMETER_TABLE, Check, Evidence, Number, format_value

REPRODUCED, DIFFERS = "reproduced", "differs"
PASSED, FAILED, NOT_COMPUTED, REPORTED = "check passed", "check failed", "not computed", "reported"
GOOD = (REPRODUCED, PASSED)
COLUMNS = ["id", "quantity", "paper", "ours", "rel_diff", "tolerance", "verdict", "claim", "note"]


def relative_difference(paper: float | None, ours: float | None) -> float:
    if paper is None or ours is None or not A.finite(ours) or not A.finite(paper) or paper == 0:
        return float("nan")
    return (float(ours) - float(paper)) / abs(float(paper))


def numeric_row(cid: str, quantity: str, paper: float, ours: float | None, tol: float,
                tol_kind: str = "relative", note: str = "") -> dict[str, Any]:
    """Compare one number. ``tol_kind``: 'relative' (|ours/paper - 1| <= tol) or 'log10'."""
    row = {"id": cid, "claim": CLAIMS[cid].text, "quantity": quantity, "paper": format_value(paper),
           "ours": format_value(ours), "rel_diff": relative_difference(paper, ours), "note": note}
    if ours is None or not A.finite(ours):
        row.update(tolerance="", verdict=NOT_COMPUTED)
        return row
    if tol_kind == "log10":
        dev = abs(math.log10(float(ours) / float(paper))) if float(ours) > 0 else float("inf")
        ok = dev <= tol
        row["tolerance"] = f"|log10(ours/paper)| <= {tol:g} (is {dev:.2f})"
        row["band"] = [10.0 ** -tol, 10.0 ** tol]
    else:
        ok = abs(row["rel_diff"]) <= tol
        row["tolerance"] = f"relative {tol:g}"
        row["band"] = [1.0 - tol, 1.0 + tol]
    row["ratio"] = float(ours) / float(paper) if paper else float("nan")  # the dashboard's axis
    row["verdict"] = REPRODUCED if ok else DIFFERS
    return row


def check_row(cid: str, quantity: str, passed: bool | None, ours: str, criterion: str,
              note: str = "", paper: str = "qualitative") -> dict[str, Any]:
    verdict = NOT_COMPUTED if passed is None else (PASSED if passed else FAILED)
    return {"id": cid, "claim": CLAIMS[cid].text, "quantity": quantity, "paper": paper, "ours": ours,
            "rel_diff": float("nan"), "tolerance": criterion, "verdict": verdict, "note": note}


def missing_row(cid: str, quantity: str, why: str, paper: str = "") -> dict[str, Any]:
    return {"id": cid, "claim": CLAIMS[cid].text, "quantity": quantity, "paper": paper, "ours": "",
            "rel_diff": float("nan"), "tolerance": "", "verdict": NOT_COMPUTED, "note": why}


def row_of(entry: Number | Check, ev: Evidence) -> dict[str, Any] | None:
    """The headline row of one registry entry (None: the entry does not apply here)."""
    if isinstance(entry, Number):
        ours, note = entry.evaluate(ev)
        tol = float(ev.headline["tolerance"][entry.tolerance])
        kind = "log10" if entry.tolerance == "order_log10" else "relative"
        row = numeric_row(entry.claim, entry.label(ev), entry.paper, ours, tol, kind, note=note)
        row["kind"] = "number"
    else:
        out = entry.evaluate(ev)
        if out is None:
            return None
        if out[0] is None and len(out) == 3:
            row = missing_row(entry.claim, out[1], out[2])
        else:
            passed, quantity, ours, criterion, note = out
            row = check_row(entry.claim, quantity, passed, ours, criterion, note,
                            paper="not given" if entry.reported else "qualitative")
            if entry.reported:
                row["verdict"] = REPORTED
            elif passed is False:
                row["verdict"] = entry.failed_verdict
    row.setdefault("kind", "check")
    row["key"] = entry.key
    return row


def evidence(results: Mapping[str, Mapping[str, Any]], estimates: Mapping[str, Any], figures: Mapping[str, Any],
             headline_cfg: Mapping[str, Any], analysis_cfg: Mapping[str, Any],
             metrics: Mapping[str, Mapping[str, Any]] | None = None) -> Evidence:
    """The :class:`~geldp.study.claims.Evidence` the claims are judged on.

    Args:
        results: case -> loaded result or failure marker (:func:`geldp.engine.io.load`).
        estimates: the P1-P3 estimates (``results/parameters.json``).
        figures, headline_cfg, analysis_cfg: the configuration's sections of those names.
        metrics: case -> :func:`geldp.study.analysis.case_metrics` (computed when omitted).
    """
    if metrics is None:
        metrics = {c: A.case_metrics(r, analysis_cfg) for c, r in results.items()}
    return Evidence(results, metrics, estimates, figures, headline_cfg, analysis_cfg)


def evaluate(ev: Evidence, entries=None) -> list[dict[str, Any]]:
    """Every headline row, in the registry's order.

    Args:
        ev: the evidence (:func:`evidence`).
        entries: registry entries to judge (default: all of :data:`geldp.study.claims.ROWS`).

    Returns:
        One dict per row with :data:`COLUMNS` (and ``key``, the registry entry's name).
    """
    from . import claims

    return [row for row in (row_of(e, ev) for e in (claims.ROWS if entries is None else entries)) if row is not None]


def verdict_summary(rows: list[dict[str, Any]]) -> dict[str, str]:
    """claim id -> 'verdict1; verdict2 ...' (one entry per row, with the quantity)."""
    out: dict[str, list[str]] = {}
    for r in rows:
        rel = r.get("rel_diff")
        diff = f" ({rel:+.1%})" if isinstance(rel, float) and math.isfinite(rel) else ""
        out.setdefault(r["id"], []).append(f"[{r['verdict']}] {r['quantity']}: paper {r['paper']}, ours {r['ours']}{diff}")
    return {k: " | ".join(v) for k, v in out.items()}


def parameter_rows(values: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The parameter table: the paper's value next to ours (``values``: every resolved option)."""
    rows = []
    for symbol, meaning, paper, key, note in PARAMETER_TABLE:
        if key.endswith("/alpha^2"):
            ours = float(values[key.split("/")[0]]) / float(values["alpha"]) ** 2
        else:
            ours = values.get(key)
        rel = relative_difference(paper, ours) if paper is not None and ours is not None else None
        rows.append({"symbol": symbol, "meaning": meaning, "paper": paper, "ours": ours,
                     "rel_diff": rel, "option": key, "note": note})
    return rows


# ------------------------------------------------------------------ readings side by side
def side_by_side(rows_by_reading: Mapping[str, list[Mapping[str, Any]]]):
    """The headline rows of every reading in one frame: ``id``, ``quantity``, ``paper`` once,
    then a column group (``ours``, ``verdict``) per reading; columns are (group, column)
    pairs, the group empty for the shared columns. Rows in the registry's order."""
    import pandas as pd

    keyed = {r: {row["key"]: row for row in rows} for r, rows in rows_by_reading.items()}
    order: list[str] = []
    for rows in rows_by_reading.values():
        order += [row["key"] for row in rows if row["key"] not in order]
    records = []
    for key in order:
        first = next(k[key] for k in keyed.values() if key in k)
        rec = {("", "id"): first["id"], ("", "quantity"): first["quantity"], ("", "paper"): first["paper"]}
        for reading, by_key in keyed.items():
            row = by_key.get(key)
            rec[(reading, "ours")] = "" if row is None else row["ours"]
            rec[(reading, "verdict")] = NOT_COMPUTED if row is None else row["verdict"]
        records.append(rec)
    frame = pd.DataFrame.from_records(records)
    frame.columns = pd.MultiIndex.from_tuples(frame.columns)
    return frame


def claim_outcome(verdicts: list[str]) -> str:
    """One claim under one reading, from the verdicts of its rows: ``yes`` (every judged row
    reproduced or passed), ``partly (k of n)``, ``no``, ``not computed`` or ``reported``."""
    judged = [v for v in verdicts if v != REPORTED]
    if not judged:
        return REPORTED if verdicts else NOT_COMPUTED
    good = sum(v in GOOD for v in judged)
    if good == len(judged):
        return "yes"
    if all(v == NOT_COMPUTED for v in judged):
        return NOT_COMPUTED
    return f"partly ({good} of {len(judged)})" if good else "no"


def claims_by_reading(rows_by_reading: Mapping[str, list[Mapping[str, Any]]]):
    """Which claims each reading reproduces: one row per claim of the registry (``id``,
    ``claim``), one column per reading (:func:`claim_outcome`)."""
    import pandas as pd

    records = []
    for cid, claim in CLAIMS.items():
        rec = {("", "id"): cid, ("", "claim"): claim.text}
        for reading, rows in rows_by_reading.items():
            rec[(reading, "reproduced")] = claim_outcome([r["verdict"] for r in rows if r["id"] == cid])
        records.append(rec)
    frame = pd.DataFrame.from_records(records)
    frame.columns = pd.MultiIndex.from_tuples(frame.columns)
    return frame


def reading_line(reading: str, label: str, grid: str, rows: list[Mapping[str, Any]]) -> str:
    """The summary line of one reading: its label, grid and verdict counts."""
    counts: dict[str, int] = {}
    for r in rows:
        counts[r["verdict"]] = counts.get(r["verdict"], 0) + 1
    order = [REPRODUCED, PASSED, DIFFERS, FAILED, REPORTED, NOT_COMPUTED]
    shown = ", ".join(f"{counts[v]} {v}" for v in order if counts.get(v))
    return f"{reading} ({label}; grid gel/supernatant cells {grid}): {shown} (of {len(rows)} rows)"
