"""The headline table: every claim of the registry (:mod:`geldp.study.claims`) judged.

Each row has the paper's value, ours, the relative difference and an outcome:

* ``reproduced`` / ``differs``: a number within / outside its stated tolerance
  (``headline.tolerance`` config: ``parameter`` for P1-P4, ``relative`` for numbers the paper
  prints with digits, ``approximate`` for "~" numbers, ``order_log10`` for orders of
  magnitude), or a qualitative claim whose computed check (``headline.checks``, stated in the
  row's criterion) holds / fails;
* ``absent``: the phenomenon the sentence is about did not occur (no copper released, no
  swelling): not reproduced, with what is missing;
* ``not computed``: a run it needs failed or is missing (the engine's reason), or the runs
  cannot tell (a window too short to see the end state);
* ``fitted``: the reading was fitted to this number (or to the constant it is), so it is no
  prediction: shown, counted apart;
* ``reported``: a value the paper does not give, shown for completeness.

:func:`judge` adds what a referee asks next: *marginal* (inside the last tenth of the band, or
flipped by an analysis choice within its stated range, ``headline.marginal``) and, for every
row a reading does not reproduce, its *causes*: the analysis choices and the counterfactual
runs (:data:`geldp.study.claims.COUNTERFACTUALS`) tried, each judged by the same criterion.
Nothing here is tuned to the paper: tolerances are fixed before looking, and the row says by
how much we differ.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from . import analysis as A
from .claims import (
    ABSENT,
    CLAIMS,
    DIFFERS,
    NOT_COMPUTED,
    PARAMETER_TABLE,
    REPRODUCED,
    Check,
    Evidence,
    Judgement,
    Number,
    format_value,
)

FITTED, REPORTED = "fitted", "reported"
OUTCOMES = (REPRODUCED, DIFFERS, ABSENT, NOT_COMPUTED, FITTED, REPORTED)
MISSES = (DIFFERS, ABSENT)  # not reproduced, and a measured cause is owed
COLUMNS = ["id", "quantity", "paper", "ours", "rel_diff", "tolerance", "verdict", "marginal", "cause", "caveat", "claim",
           "note"]
SHARES = ("m1_kept", "s2e_share")  # check thresholds that are shares: their complement is scaled


def relative_difference(paper: float | None, ours: float | None) -> float:
    if paper is None or ours is None or not A.finite(ours) or not A.finite(paper) or paper == 0:
        return float("nan")
    return (float(ours) - float(paper)) / abs(float(paper))


def numeric_row(cid: str, quantity: str, paper: float, ours: float | None, tol: float,
                tol_kind: str = "relative", note: str = "") -> dict[str, Any]:
    """Compare one number. ``tol_kind``: 'relative' (|ours/paper - 1| <= tol) or 'log10'.
    ``margin``: the deviation as a share of the band's half-width (1 at its edge)."""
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
        row["margin"] = dev / tol if tol else float("inf")
    else:
        ok = abs(row["rel_diff"]) <= tol
        row["tolerance"] = f"relative {tol:g}"
        row["band"] = [1.0 - tol, 1.0 + tol]
        row["margin"] = abs(row["rel_diff"]) / tol if tol else float("inf")
    row["ratio"] = float(ours) / float(paper) if paper else float("nan")  # the dashboard's axis
    row["verdict"] = REPRODUCED if ok else DIFFERS
    return row


def check_row(cid: str, judged: Judgement, paper: str = "qualitative") -> dict[str, Any]:
    return {"id": cid, "claim": CLAIMS[cid].text, "quantity": judged.quantity, "paper": paper, "ours": judged.ours,
            "rel_diff": float("nan"), "tolerance": judged.criterion, "verdict": judged.outcome, "note": judged.note}


def row_of(entry: Number | Check, ev: Evidence) -> dict[str, Any] | None:
    """The headline row of one registry entry (None: the entry does not apply here)."""
    if isinstance(entry, Number):
        ours, note = entry.evaluate(ev)
        tol = float(ev.headline["tolerance"][entry.tolerance])
        kind = "log10" if entry.tolerance == "order_log10" else "relative"
        gone = entry.absent_why(ev)
        row = numeric_row(entry.claim, entry.label(ev), entry.paper, None if gone else ours, tol, kind, note=note)
        if gone:
            row.update(verdict=ABSENT, note=gone, ours="" if ours is None or not A.finite(ours) else format_value(ours))
        row["kind"] = "number"
    else:
        judged = entry.evaluate(ev)
        if judged is None:
            return None
        row = check_row(entry.claim, judged, paper="not given" if entry.reported else "qualitative")
        if entry.reported and judged.outcome != NOT_COMPUTED:
            row["verdict"] = REPORTED
    row.setdefault("kind", "check")
    row["key"] = entry.key
    row.setdefault("marginal", "")
    row.setdefault("cause", "")
    return row


def evidence(results: Mapping[str, Mapping[str, Any]], estimates: Mapping[str, Any], figures: Mapping[str, Any],
             headline_cfg: Mapping[str, Any], analysis_cfg: Mapping[str, Any],
             metrics: Mapping[str, Mapping[str, Any]] | None = None) -> Evidence:
    """The :class:`~geldp.study.claims.Evidence` the claims are judged on.

    Args:
        results: case -> loaded result or failure marker (:func:`geldp.engine.io.load`).
        estimates: the P1-P3 estimates (``results/readings/<reading>/parameters.json``).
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


# ------------------------------------------------------------------ a referee's questions
def analysis_variants(results, estimates, figures, headline_cfg, analysis_cfg) -> list[tuple[str, Evidence]]:
    """The analysis choices within their stated ranges (config ``headline.marginal``): the
    release threshold times each factor (the metrics recomputed) and every check threshold
    times each factor (a share's complement scaled). (label, evidence) each."""
    marg = headline_cfg["marginal"]
    out = []
    for f in marg["release_threshold_factors"]:
        thr = float(analysis_cfg["release_threshold"]) * float(f)
        if not 0 < thr < 1:
            continue
        ana = {**dict(analysis_cfg), "release_threshold": thr}
        out.append((f"release threshold {thr:.3g} ({f:g} x)", evidence(results, estimates, figures, headline_cfg, ana)))
    base = evidence(results, estimates, figures, headline_cfg, analysis_cfg)
    for f in marg["check_factors"]:
        checks = {k: (1.0 - (1.0 - float(v)) * float(f) if k in SHARES else float(v) * float(f))
                  for k, v in headline_cfg["checks"].items()}
        cfg = {**dict(headline_cfg), "checks": checks}
        out.append((f"every check threshold {f:g} x", Evidence(base.results, base.metrics, estimates, figures, cfg,
                                                               analysis_cfg)))
    return out


def counterfactual_evidence(results, runs: Mapping[str, Mapping[str, Any]], estimates, figures, headline_cfg,
                            analysis_cfg) -> dict[str, tuple[str, Evidence]]:
    """name -> (label, evidence) for the counterfactual runs (``runs``: name -> case -> result):
    the reading's results with the runs in place of their cases, and every figure the runs cover
    in part showing only their cases (a check never mixes runs of two choices)."""
    from .claims import COUNTERFACTUALS

    out = {}
    for name, swapped in runs.items():
        shown = {fig: ({**spec, "cases": [c for c in spec["cases"] if c in swapped]}
                       if any(c in swapped for c in spec["cases"]) else spec) for fig, spec in figures.items()}
        out[name] = (COUNTERFACTUALS[name].label,
                     evidence({**results, **swapped}, estimates, shown, headline_cfg, analysis_cfg))
    return out


def _fitted(entry, fitted_numbers: bool, fitted_options: Sequence[str]) -> str:
    """Why ``entry`` is fitted under a reading (empty: it is a prediction)."""
    from . import claims

    if isinstance(entry, Number):
        if fitted_numbers and entry.fit:
            return "the reading was fitted to this number"
        if fitted_numbers and entry.derived and all(claims.entry(k).fit for k in entry.derived):
            return "a ratio of numbers the reading was fitted to (" + ", ".join(entry.derived) + ")"
        if entry.option and entry.option in fitted_options:
            return f"the reading's {entry.option} was fitted (not the appendix's estimate)"
    return ""


def judge(ev: Evidence, variants: Sequence[tuple[str, Evidence]] = (),
          counterfactuals: Mapping[str, tuple[str, Evidence]] | None = None, fitted_numbers: bool = False,
          fitted_options: Sequence[str] = (), entries=None, matched: Mapping[str, str] | None = None
          ) -> list[dict[str, Any]]:
    """Every row (:func:`evaluate`) with what a referee asks next:

    * ``fitted``: a number the reading was fitted to (``fitted_numbers``: the registry's
      ``fit=True`` numbers, and ratios of them), that is a fitted constant (``fitted_options``)
      or that a choice of the reading was picked to reproduce (``matched``: key -> why,
      :func:`geldp.study.fidelity.matched_rows`) gets the outcome ``fitted``, its comparison kept
      in the note;
    * ``marginal``: what flips the outcome among ``variants`` (analysis choices within their
      stated range, :func:`analysis_variants`), or that a number lies inside the last
      ``headline.marginal.band_edge`` of its band;
    * ``causes`` / ``cause``: for a row not reproduced (differs, absent; or not computed with every
      run it reads ok: the runs cannot tell), each analysis variant
      and each of its counterfactual runs (``counterfactuals``: name -> (label, evidence with
      the run's results)) that the row lists, judged by the same criterion, and one line saying
      which move it into its band, or that none of those tried does."""
    from . import claims

    entries = list(claims.ROWS if entries is None else entries)
    counterfactuals = counterfactuals or {}
    edge = float(ev.headline["marginal"]["band_edge"])
    out = []
    for entry in entries:
        row = row_of(entry, ev)
        if row is None:
            continue
        flips = []
        tried = []
        for label, vev in variants:
            other = row_of(entry, vev)
            if other is None:
                continue
            if (other["verdict"], other["ours"]) != (row["verdict"], row["ours"]):  # a choice this row depends on
                tried.append({"what": label, "verdict": other["verdict"], "ours": other["ours"], "kind": "analysis"})
            if other["verdict"] != row["verdict"] and {other["verdict"], row["verdict"]} <= {REPRODUCED, DIFFERS, ABSENT}:
                flips.append(f"{other['verdict']} at {label}")
        marks = []
        if row["verdict"] == REPRODUCED and row.get("kind") == "number" and A.finite(row.get("margin")) \
                and row["margin"] >= 1.0 - edge:
            marks.append(f"inside the last {edge:.0%} of its band ({row['rel_diff']:+.1%} against "
                         f"{row['tolerance'].replace('relative ', '+-')})")
        if flips:
            marks.append("flips to " + "; ".join(flips))
        row["marginal"] = "; ".join(marks)
        row["cases"] = claims.row_cases(entry, ev)
        row["caveat"] = _unphysical(row["cases"], ev)
        why_fitted = _fitted(entry, fitted_numbers, fitted_options) or (matched or {}).get(entry.key, "")
        if why_fitted and row["verdict"] in (REPRODUCED, DIFFERS):
            row["note"] = (f"{why_fitted}: ours {row['ours']} against {row['paper']} ({row['verdict']} within "
                           f"{row['tolerance']}) is no prediction" + (f"; {row['note']}" if row["note"] else ""))
            row["verdict"] = FITTED
            row["marginal"] = ""
        # a row whose runs all ran but cannot tell (a window too short to see the end state) is
        # owed a measured cause as a miss is: what its counterfactual runs (a longer window) tell
        undecided = row["verdict"] == NOT_COMPUTED and bool(row["cases"]) and all(ev.ok(c) for c in row["cases"])
        if row["verdict"] in MISSES or undecided:
            for name in getattr(entry, "counterfactuals", ()):
                if name not in counterfactuals:
                    continue
                label, cev = counterfactuals[name]
                other = row_of(entry, cev)
                if other is not None:
                    tried.append({"what": label, "verdict": other["verdict"], "ours": other["ours"],
                                  "kind": "counterfactual", "counterfactual": name})
            row["causes"] = tried
            row["cause"] = cause_line(row, tried)
        out.append(row)
    return out


def _unphysical(cases: Sequence[str], ev: Evidence) -> str:
    """Where a row rests on a state the engine's default calls unphysical: a local J above the
    default cap (``max_volume_change``, 10), reached because this reading raised the cap."""
    from ..engine.parameters import OPTIONS

    cap = float(OPTIONS["max_volume_change"].default)
    over = {c: ev.metric(c, "J_max") for c in cases if (ev.metric(c, "J_max") or 0.0) > cap}
    if not over:
        return ""
    raised = {float(ev.results[c]["params"].get("max_volume_change", cap)) for c in over}
    return ("rests on J up to " + ", ".join(f"{v:.3g} ({c})" for c, v in over.items())
            + f": the engine's default cap of {cap:g} stops a run there as an unphysical state; this reading raises the "
            f"cap to {', '.join(f'{x:g}' for x in sorted(raised))}")


def _shown(t: Mapping[str, Any]) -> str:
    value = f"ours {t['ours']}" if t.get("ours") not in (None, "") and len(str(t["ours"])) <= 40 else t["verdict"]
    return f"{t['what']} ({value})" if value != t["verdict"] else f"{t['what']} ({t['verdict']})"


def cause_line(row: Mapping[str, Any], tried: Sequence[Mapping[str, Any]]) -> str:
    """One line from what was tried for a row a reading does not reproduce: which choices move
    it into its band (measured), or that none of those tried does (each with its outcome)."""
    moves = [t for t in tried if t["verdict"] == REPRODUCED]
    if moves:  # a row whose runs cannot tell is told by them; a miss moves into its band
        lead = "told by " if row.get("verdict") == NOT_COMPUTED else "moves into its band with "
        return lead + "; ".join(_shown(t) for t in moves)
    if not tried:
        return "nothing was tried for this row (no analysis choice or counterfactual run applies)"
    return "none of the choices tried moves it into its band: " + "; ".join(
        f"{t['what']}: {t['verdict']}" + (f", ours {t['ours']}" if t.get("ours") not in (None, "") and
                                           len(str(t["ours"])) <= 40 else "") for t in tried)


def across_readings(rows_by_reading: Mapping[str, list[Mapping[str, Any]]]) -> dict[str, list[dict[str, Any]]]:
    """Every reading's rows, a row a reading does not reproduce told which other readings do
    (their choices differ at the open points the readings' choices table lists): a measured
    fact added to its cause."""
    keyed = {r: {row["key"]: row for row in rows} for r, rows in rows_by_reading.items()}
    out = {}
    for r, rows in rows_by_reading.items():
        out[r] = []
        for row in rows:
            row = dict(row)
            if row["verdict"] in MISSES:
                others = [o for o in keyed if o != r and keyed[o].get(row["key"], {}).get("verdict") in (REPRODUCED, FITTED)]
                if others:
                    said = ", ".join(f"{o} ({keyed[o][row['key']]['verdict']}, ours {keyed[o][row['key']]['ours']})"
                                     if len(str(keyed[o][row["key"]]["ours"])) <= 40 else f"{o} ({keyed[o][row['key']]['verdict']})"
                                     for o in others)
                    row["cause"] = (row.get("cause") or "") + f"; under reading {said}"
                    row["other_readings"] = others
            out[r].append(row)
    return out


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
    """One claim under one reading, from the outcomes of its rows: ``yes`` (every predicted row
    reproduced), ``partly (k of n)``, ``no``, ``fitted`` (every judged row fitted), ``not
    computed`` or ``reported``; fitted rows are no prediction and count for neither."""
    judged = [v for v in verdicts if v not in (REPORTED, FITTED)]
    if not judged:
        return FITTED if FITTED in verdicts else (REPORTED if verdicts else NOT_COMPUTED)
    good = sum(v == REPRODUCED for v in judged)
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
    order = [REPRODUCED, DIFFERS, ABSENT, NOT_COMPUTED, FITTED, REPORTED]
    shown = ", ".join(f"{counts[v]} {v}" for v in order if counts.get(v))
    predicted = [r for r in rows if r["verdict"] not in (FITTED, REPORTED)]
    good = sum(r["verdict"] == REPRODUCED for r in predicted)
    marginal = sum(bool(r.get("marginal")) for r in predicted if r["verdict"] == REPRODUCED)
    return (f"{reading} ({label}; grid gel/supernatant cells {grid}): predicted {good} of {len(predicted)} reproduced"
            + (f" ({marginal} marginal)" if marginal else "") + f"; {shown} (of {len(rows)} rows)")
