"""Reproduction fidelity: which reading of the paper reproduces its numbers.

The paper leaves several modelling choices open (NOTES.md, ambiguities 1-9). Each
is an engine option; a :class:`Choice` is a named set of option overrides on top of the
engine defaults (the study runs the cases under each and calls it a reading of the paper; a
reading the whole pipeline runs as a dimension, with its label and analysis, is
:class:`geldp.pipeline.readings.Reading`, built on one of these). This module holds

* the registry of choices (:data:`CHOICES`): the engine default, one alternative per
  ambiguity, and "as printed" (the literal text everywhere);
* :func:`run_reading`: every case of the study under one reading, in this process
  (:func:`geldp.study.runs.run`; a fresh ``geldp`` process costs ~0.9 s of imports, a
  solve 0.05-0.3 s), failures kept as markers with the engine's failure class;
* :func:`geldp.study.analysis.mass_drift`: the conservation check (``series/copper_total``,
  ``series/acid_total`` minus ``series/acid_net_inflow``);
* :func:`reading_summary`: the headline rows of one reading, judged by the same claims
  registry (:mod:`geldp.study.claims`) as the default headline table, and the study's
  columns: every registry entry with ``study=True``, in the claims' order of NOTES.md;
* :func:`recommend` and :func:`differences`: the best-supported reading, and "where we
  differ from the paper" for the active configuration.

Readings are defined relative to the engine defaults, not to the pipeline's
``overrides``, so the study is the same whatever configuration the report is built
under; the table marks the reading the active configuration corresponds to.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from . import analysis as A
from . import claims as C
from . import headline as H
from .runs import run
from .scans import closest_account


# ---------------------------------------------------------------------------- choices
@dataclass(frozen=True)
class Choice:
    """One named set of engine overrides at the paper's open points (NOTES items ``notes``)."""

    name: str
    label: str
    notes: str  # NOTES.md ambiguity number(s)
    overrides: dict[str, Any] = field(default_factory=dict)
    description: str = ""


# Alternative B of NOTES 1: k_f0 = 4e-19 everywhere -> tau = H^2/(k_f0 pbar/eta) is 2.5 s
# instead of 10 s, so every unitless rate the Table computed with tau = 10 s is /4.
_KF0_EVERYWHERE = {
    "xi_copper": 15.0, "xi_acid": 750.0, "reaction_rate": 12500.0,
    "supernatant_copper_diffusivity": 25.0, "supernatant_acid_diffusivity": 750.0,
    "xi_agent": 25.0, "supernatant_agent_diffusivity": 25.0,
}

AS_PRINTED = {
    "bare_permeability_m2": 1e-19,          # NOTES 1: the Table
    "mixing_prefactor": 4000.0,             # NOTES 2: kB T/(v_c pbar) from the Table's units
    "interface_flux_scaling": "literal",    # NOTES 3: Eq. ch2_dless_bc without alpha
    "inlet_condition": "flux",              # NOTES 4: Q+ = phi_f U (the text)
    "outlet_condition": "no_flux",          # NOTES 4: zero solute flux at the top (the text)
    "scale_copper_diffusivity": True,       # NOTES 5: the text argues Stokes-Einstein
    "nu_dp_mode": "local_permeability",     # NOTES 6: the text after Eq. ch_2_eta_DP
    "supernatant_acid_diffusivity": 3083.0,  # NOTES 8: the Table's 5.2e-3
    "supernatant_domain": "fixed",          # NOTES 9: [1, 2] as printed
}

_CHOICES = [
    Choice("default", "engine defaults", "-", {},
            "k_f0 = 4e-19 for a, b only; no mixing-entropy stress (mixing_prefactor 0); physical interface flux; "
            "fixed-fraction inlet, no-flux outlet; unscaled xi_Cu; local-permeability nu_DP; "
            "D^(a)_+/D = 3000; moving supernatant"),
    Choice("kf0_table", "k_f0 = 1e-19 (Table) for a, b", "1", {"bare_permeability_m2": 1e-19},
            "alternative A: the Table's bare permeability in the estimation of a, b"),
    Choice("kf0_4e-19_everywhere", "k_f0 = 4e-19 everywhere (tau = 2.5 s)", "1", dict(_KF0_EVERYWHERE),
            "alternative B: every unitless rate of the Table divided by 4 (nu_DP = 900 unchanged)"),
    Choice("mixing_1000", "mixing prefactor 1000", "2", {"mixing_prefactor": 1000.0},
            "nu_DP/eta_DP with the caption's eta_DP = 0.9"),
    Choice("mixing_table_units", "mixing prefactor 4000 (Table units)", "2", {"mixing_prefactor": 4000.0},
            "kB T/(v_c pbar) from the Table's real units"),
    Choice("interface_literal", "interface flux literal", "3", {"interface_flux_scaling": "literal"},
            "Eq. ch2_dless_bc as printed (no factor alpha)"),
    Choice("inlet_flux", "S3 inlet: flux Q = phi_f U", "4", {"inlet_condition": "flux"},
            "the text's inlet condition"),
    Choice("outlet_outflow", "S3 top: outflow", "4", {"outlet_condition": "outflow"},
            "solute leaves with the solvent at the top"),
    Choice("scale_copper", "S2: xi_Cu scaled by R/R_e", "5", {"scale_copper_diffusivity": True},
            "Stokes-Einstein scaling of the copper diffusivities"),
    Choice("scale_copper_gel", "S2: gel xi_Cu scaled by R/R_e", "5",
            {"scale_copper_diffusivity": True, "scaled_copper_diffusivities": "gel"},
            "Stokes-Einstein scaling of the gel's copper diffusivity only (D^(a)_Cu kept)"),
    Choice("nu_dp_constant", "nu_DP constant", "6", {"nu_dp_mode": "constant"},
            "nu_DP without its permeability dependence"),
    Choice("acid_3083", "D^(a)_+/D = 3083 (Table 5.2e-3)", "8", {"supernatant_acid_diffusivity": 3083.0},
            "the Table's rounded xi^(a)_+"),
    Choice("supernatant_fixed", "fixed supernatant [1, 2]", "9", {"supernatant_domain": "fixed"},
            "the paper's approximation of the supernatant domain"),
    Choice("as_printed", "as printed (literal text everywhere)", "1-9", dict(AS_PRINTED),
            "the literal text at every open point (AS_PRINTED above)"),
]
CHOICES: dict[str, Choice] = {r.name: r for r in _CHOICES}


# ------------------------------------------------------------------------- the open points
@dataclass(frozen=True)
class OpenPoint:
    """A choice the paper leaves open (NOTES.md "Where the text is ambiguous"): the paper's words,
    the engine options (and analysis keys) that make it, why the engine's default is what it is,
    and ``matched``: the published result the default was picked to reproduce ("" when it was
    picked on other grounds), so that a row it decides is not counted as predicted blindly."""

    notes: str
    title: str
    paper: str
    options: tuple[str, ...]
    default_why: str
    matched: str = ""
    matched_keys: tuple[str, ...] = ()  # the registry rows that default was picked to reproduce


OPEN_POINTS = [
    OpenPoint("1", "bare permeability k_f0", "the Table says k_f0 = 1e-19 m^2; the appendix uses 4e-19 m^2 to get a and b",
              ("bare_permeability_m2",),
              "4e-19 m^2 for a and b, as the appendix computes them (tau = 10 s keeps the Table's 1e-19 elsewhere)",
              "P3 (a, b as printed)"),
    OpenPoint("2", "mixing-entropy stress kB T/(v_c pbar)", "the term carries kB T/(v_c pbar); no unitless value is given "
              "(4000 from the Table's units)", ("mixing_prefactor",),
              "0, no mixing stress: the fidelity study's best reading", "S1c 1 M (s = 0.444 against 0.44)",
              ("S1c 1M", "E1")),
    OpenPoint("3", "interface flux at Z = 1", "the supernatant is scaled by alpha H, yet Eq. ch2_dless_bc and the "
              "advection are written without alpha", ("interface_flux_scaling",),
              "physical: the factor alpha that conserves mass across the interface"),
    OpenPoint("4", "Scenario 3 inlet and outlet", "the inlet acid flux Q+ = phi_f U with U ~ 0.1; zero solute flux at the top",
              ("inlet_condition", "outlet_condition"),
              "a fixed acid fraction at Z = 0 (no-flux top, as the text)", "S3a (a rapid transient swelling; the flux inlet gives none)"),
    OpenPoint("5", "Stokes-Einstein scaling of xi_Cu with R_e", "the text says D ~ 1/R_e; whether xi_Cu was scaled is not stated",
              ("scale_copper_diffusivity", "scaled_copper_diffusivities"),
              "not scaled: the Table gives one xi_Cu (with scaling the sweep turns ill-posed from R_e = 2.5 R)"),
    OpenPoint("6", "nu_DP with the local permeability", "eta_DP = R_e^2/(2 k_f(phi_s)) depends on the local permeability",
              ("nu_dp_mode",), "local permeability, as the text after Eq. ch_2_eta_DP"),
    OpenPoint("7", "'up to three times' and 'linear' against ~25x", "s(5 M)/s(1 M) is 'up to three times' (4.6 by the numbers; "
              "the abstract: four); Scenario 2 'linear in R_e' yet 10.89 is ~25x", (),
              "no option: the headline judges the printed numbers and says which of the paper's words they contradict"),
    OpenPoint("8", "supernatant acid diffusivity", "xi^(a)_+ computes to 5.06e-3; the Table prints 5.2e-3",
              ("supernatant_acid_diffusivity",), "3000 (D^(a)_+ = 3e-8 m^2/s, the Table's physical value)"),
    OpenPoint("9", "the supernatant domain", "[1 + u(1)/alpha, 2] is approximated as [1, 2]", ("supernatant_domain",),
              "moving: the true supernatant [h(t), 1 + alpha] (exact conservation)"),
    OpenPoint("10", "time windows, grids, tolerances, the alphas of Fig. model1",
              "not given", ("n_gel", "n_supernatant", "rtol"),
              "32/96 cells and rtol 1e-5 (within 1e-3 of a 4x finer grid, snakemake accuracy); windows long enough to end "
              "steady (src/geldp/engine/cases.py)"),
    OpenPoint("-", "the release time tau_total", "tau_total/tau ~ 0.27, 0.18, 0.12, with no definition",
              ("release_threshold",), "phi_b_total down to 1 % of its start (analysis.release_threshold)"),
    OpenPoint("-", "the engine's cap on J (not a point of the paper)", "the paper's strains stay below 1.3",
              ("max_volume_change",), "10: a gel with J > 10 somewhere is stopped as an unphysical state"),
]


def reading_choices(name: str, resolved: Mapping[str, Any], defaults: Mapping[str, Any], base: str,
                    own: Sequence[str], fitted: Sequence[str], description: str = "") -> list[dict[str, Any]]:
    """One reading's choice at every open point (:data:`OPEN_POINTS`): its values (``resolved``:
    every option and analysis key of the reading; ``defaults``: the engine's), beside the
    paper's words, and why: fitted, the engine default (with the result it was picked to
    match), set by the reading's ``base`` (registry readings joined by "+") or by its ``own``
    overrides."""
    out = []
    for point in OPEN_POINTS:
        values = {k: resolved.get(k) for k in point.options}
        shown = ", ".join(f"{k} = {v}" for k, v in values.items()) or "-"
        changed = [k for k in point.options if resolved.get(k) != defaults.get(k)]
        if any(k in fitted for k in point.options):
            why, matched = "fitted to the paper's numbers (snakemake calibrate)", "the fitted numbers"
        elif not point.options or not changed:
            why, matched = f"the engine default: {point.default_why}", point.matched
        elif any(k in own for k in changed):
            why, matched = "this reading's own setting" + (f" ({description})" if description else ""), ""
        else:
            parts = [p for p in base.split("+") if p in CHOICES and any(k in CHOICES[p].overrides for k in changed)]
            why = "its base " + (", ".join(f"{p} ({CHOICES[p].description})" for p in parts) or base)
            matched = ""
        out.append({"reading": name, "notes": point.notes, "open point": point.title, "the paper": point.paper,
                    "choice": shown, "why": why, "picked to match": matched})
    return out


def matched_rows(resolved: Mapping[str, Any], defaults: Mapping[str, Any]) -> dict[str, str]:
    """The registry rows a reading's choices were picked to reproduce: for every open point
    where the reading keeps the engine default and that default was picked because a published
    number then holds (``OpenPoint.matched_keys``), row key -> why (the headline counts them as
    fitted, not predicted)."""
    out = {}
    for point in OPEN_POINTS:
        if point.matched_keys and all(resolved.get(k) == defaults.get(k) for k in point.options):
            for key in point.matched_keys:
                out[key] = (f"the reading's {', '.join(f'{k} = {resolved.get(k)}' for k in point.options)} was picked "
                            f"because this number then holds ({point.matched})")
    return out


def get_choice(name: str) -> Choice:
    try:
        return CHOICES[name]
    except KeyError:
        raise KeyError(f"unknown reading {name!r}; known: {', '.join(CHOICES)}") from None


def composed_overrides(name: str) -> dict[str, Any]:
    """The engine options of registry readings joined by ``+`` (merged left to right)."""
    out: dict[str, Any] = {}
    for part in name.split("+"):
        out.update(get_choice(part).overrides)
    return out


def matching_reading(overrides: Mapping[str, Any]) -> str | None:
    """The registry reading whose overrides equal ``overrides`` (as resolved options)."""
    from ..engine.parameters import Parameters

    target = Parameters(dict(overrides or {})).as_dict()
    for name, reading in CHOICES.items():
        if Parameters(dict(reading.overrides)).as_dict() == target:
            return name
    return None


# ------------------------------------------------------------------------------ running
def run_reading(overrides: Mapping[str, Any], cases: Iterable[str],
                limits: Mapping[str, Any] | None = None) -> dict[str, dict[str, Any]]:
    """case -> result dict (or failure marker) for every case under one reading.

    ``limits``: engine options that bound each run (config ``sensitivity.limits``): a step
    budget ``max_steps`` classifies a run that crawls without a detector firing as
    ``step-size collapse`` whatever the machine's speed; ``max_wall_time`` only guards
    against a hang.
    """
    return {c: run(c, overrides, limits).as_dict() for c in cases}


# ------------------------------------------------------------------------------ summary
def _by_notes_order(entries):
    order = list(C.CLAIMS)
    return sorted(entries, key=lambda e: order.index(e.claim))  # stable within a claim


def study_numbers() -> list[str]:
    """The study's number columns: the registry's numbers with ``study=True``, in NOTES order."""
    return [n.key for n in _by_notes_order(C.numbers(study=True))]


def study_checks() -> list[str]:
    """The study's check columns: the registry's checks with ``study=True``, in NOTES order."""
    return [c.key for c in _by_notes_order(C.checks(study=True))]


def reading_summary(name: str, results: Mapping[str, Mapping[str, Any]], estimates: Mapping[str, Any],
                    figures: Mapping[str, Any], headline_cfg: Mapping[str, Any],
                    analysis_cfg: Mapping[str, Any]) -> dict[str, Any]:
    """Headline rows, tabulated numbers, checks, failures and mass drift of one reading."""
    ev = H.evidence(results, estimates, figures, headline_cfg, analysis_cfg)
    rows = H.evaluate(ev)
    by_key = {r["key"]: r for r in rows}
    numbers = {}
    for key in study_numbers():
        row = by_key.get(key)
        numbers[key] = None if row is None else {
            "paper": row["paper"], "ours": row["ours"], "rel_diff": row["rel_diff"], "verdict": row["verdict"]}
    checks = {key: by_key[key]["verdict"] if key in by_key else H.NOT_COMPUTED for key in study_checks()}
    failures = {c: {"category": r.get("category", ""), "reason": r.get("reason", ""), "t_fail": r.get("t_fail")}
                for c, r in results.items() if not A.is_ok(r)}
    drift = {c: A.mass_drift(r) for c, r in results.items() if A.is_ok(r)}
    cop = [d["copper"] for d in drift.values() if A.finite(d["copper"])]
    acid = [d["acid"] for d in drift.values() if A.finite(d["acid"])]
    verdicts = [r["verdict"] for r in rows]
    return {
        "reading": name, "rows": rows, "numbers": numbers, "checks": checks, "failures": failures,
        "drift": drift,
        "max_copper_drift": max(cop) if cop else float("nan"),
        "max_acid_drift": max(acid) if acid else float("nan"),
        "n_reproduced": sum(v == H.REPRODUCED for v in verdicts),
        "n_rows": len(verdicts),
        "metrics": {c: {k: v for k, v in m.items() if isinstance(v, (int, float, str, type(None)))}
                    for c, m in ev.metrics.items()},
        "wall_s": float(sum(r.get("wall_s", 0.0) for r in results.values())),
    }


CONSERVATION_TOL = 1e-6


def conservation_label(summary: Mapping[str, Any], tol: float = CONSERVATION_TOL) -> str:
    cu, ac = summary.get("max_copper_drift"), summary.get("max_acid_drift")
    bad = []
    if A.finite(cu) and cu > tol:
        bad.append(f"copper drifts {cu:.2g}")
    if A.finite(ac) and ac > tol:
        bad.append(f"acid drifts {ac:.2g}")
    return "NOT conserved: " + ", ".join(bad) if bad else f"conserved (<= {tol:g})"


def table_rows(summaries: Sequence[Mapping[str, Any]], active: str | None = None) -> list[dict[str, Any]]:
    """One row per reading: the headline numbers, checks, failures, conservation."""
    out = []
    for s in summaries:
        reading = CHOICES.get(s["reading"])
        row: dict[str, Any] = {
            "reading": s["reading"] + (" (active config)" if s["reading"] == active else ""),
            "label": reading.label if reading else "", "notes": reading.notes if reading else "",
        }
        for key in study_numbers():
            n = s["numbers"].get(key)
            row[key] = "" if n is None else _cell(n)
        for key in study_checks():
            row[key] = _short(s["checks"].get(key, ""))
        row["reproduced"] = f"{s['n_reproduced']}/{s['n_rows']}"
        row["conservation"] = conservation_label(s)
        fails = s["failures"]
        cats = sorted({f["category"] for f in fails.values()})
        row["failed runs"] = (f"{len(fails)} ({', '.join(cats)}): " + ", ".join(sorted(fails))) if fails else "0"
        out.append(row)
    return out


def paper_row() -> dict[str, Any]:
    """The first row of the study's table: the paper's values (from the claims registry)."""
    row: dict[str, Any] = {"reading": "PAPER", "label": "published value", "notes": ""}
    for key in study_numbers():
        row[key] = f"{C.entry(key).paper:.4g}"
    for key in study_checks():
        row[key] = "claimed"
    row.update({"reproduced": "", "conservation": "", "failed runs": ""})
    return row


def _cell(n: Mapping[str, Any]) -> str:
    mark = {H.REPRODUCED: "ok", H.DIFFERS: "x", H.NOT_COMPUTED: "n/c"}.get(n["verdict"], n["verdict"])
    if n["verdict"] == H.NOT_COMPUTED or n["ours"] in ("", "nan"):
        return "n/c"
    return f"{n['ours']} {mark}"


def _short(v: str) -> str:
    return {H.REPRODUCED: "yes", H.DIFFERS: "NO", H.ABSENT: "absent", H.NOT_COMPUTED: "n/c"}.get(v, v)


def table_columns() -> list[str]:
    """The columns of the study's table."""
    return ["reading", "label", "notes", *study_numbers(), *study_checks(), "reproduced", "conservation", "failed runs"]


# ------------------------------------------------------------------------ recommendation
def conserves(summary: Mapping[str, Any], tol: float = CONSERVATION_TOL) -> bool:
    return conservation_label(summary, tol).startswith("conserved")


def recommend(summaries: Sequence[Mapping[str, Any]], tol: float = CONSERVATION_TOL) -> str | None:
    """The reading the study supports best: most headline rows reproduced/passed among
    the readings that conserve mass and have no failed run (ties: registry order)."""
    ok = [s for s in summaries if conserves(s, tol) and not s["failures"]]
    if not ok:
        return None
    order = list(CHOICES)
    ok.sort(key=lambda s: (-s["n_reproduced"], order.index(s["reading"]) if s["reading"] in order else 999))
    return ok[0]["reading"]


# ------------------------------------------------------------- where we differ from the paper
def study_key(row: Mapping[str, Any]) -> str | None:
    """The study's column for a headline row (None if the study does not tabulate it)."""
    entry = C.entry_for_row(row)
    return entry.key if entry is not None and entry.study else None


def differences(headline_rows: Sequence[Mapping[str, Any]], summaries: Sequence[Mapping[str, Any]],
                accounts: Sequence[Mapping[str, Any]],
                tol: float = CONSERVATION_TOL) -> list[dict[str, Any]]:
    """Every headline row not reproduced under the active configuration, with both numbers,
    the readings (if any) that reproduce it, the closest scan account and the cause the
    headline measured for it (:func:`geldp.study.headline.judge`)."""
    out = []
    for row in headline_rows:
        if str(row["verdict"]) in (H.REPRODUCED, H.REPORTED, H.FITTED):
            continue
        key = study_key(row)
        reproducing, conserving_repro = [], []
        if key is not None:
            for s in summaries:
                v = (s["numbers"].get(key) or {}).get("verdict") if key in s["numbers"] else s["checks"].get(key)
                if v == H.REPRODUCED:
                    reproducing.append(s["reading"])
                    if conserves(s, tol):
                        conserving_repro.append(s["reading"])
        acc = [a for a in accounts if a["target"] == key]
        acc_text = "; ".join(f"scan of {a['option']} (from reading {a.get('base', '?')}): {a['account']}" for a in acc)
        if key is None:
            cause = "not tabulated by the study"
        elif conserving_repro:
            cause = "reproduced under reading(s) " + ", ".join(conserving_repro) + " (mass-conserving)"
        elif reproducing:
            cause = "reproduced only under non-conserving reading(s) " + ", ".join(reproducing)
        else:
            cause = "no reading of the study reproduces it"
        out.append({
            "id": row["id"], "quantity": row["quantity"], "paper": row["paper"], "ours": row["ours"],
            "rel_diff": row["rel_diff"], "verdict": row["verdict"],
            "readings that reproduce it": cause, "what it would take (scan)": acc_text or "not scanned",
            "measured cause (headline)": row.get("cause", ""),
        })
    return out


DIFF_COLUMNS = ["id", "quantity", "paper", "ours", "rel_diff", "verdict", "readings that reproduce it",
                "what it would take (scan)", "measured cause (headline)"]


# ------------------------------------------------------------------------- the study's result
ACCOUNT_COLUMNS = ["target", "option", "base", "paper", "at_default", "best_value", "best_metric", "best_rel_diff",
                   "crossing", "account", "failed"]


@dataclass
class FidelityStudy:
    """What the fidelity study's pages show (:func:`study`); :mod:`geldp.pipeline.render` writes them."""

    rows: list[dict[str, Any]]           # the paper, then one row per reading (table_columns())
    accounts: list[dict[str, Any]]       # per scanned number: what it would take
    differences: list[dict[str, Any]]    # every headline row the active configuration does not reproduce
    scan_rows: list[dict[str, Any]]
    head: str                            # the active and the best reading
    legend: str
    intro: str                           # of the differences page
    readings: list[str]                  # one line per reading: its notes, description, overrides
    failures: list[str]                  # reading / case: reason
    summary: dict[str, Any]              # sensitivity.json


def study(summaries: Sequence[Mapping[str, Any]], scan_rows: Sequence[Mapping[str, Any]],
          headline_rows: Sequence[Mapping[str, Any]], overrides: Mapping[str, Any], tolerance: float,
          conservation_tol: float) -> FidelityStudy:
    """The fidelity study from the readings' summaries (:func:`reading_summary`), the scans'
    rows (:func:`geldp.study.scans.scan`) and the headline's rows, for the active ``overrides``."""
    import json


    active = matching_reading(overrides)
    best = recommend(summaries, conservation_tol)
    rows = [paper_row()] + table_rows(summaries, active)
    accounts = closest_account(list(scan_rows), tolerance)
    diff = differences(headline_rows, summaries, accounts, conservation_tol)
    failed = {s["reading"]: s["failures"] for s in summaries if s["failures"]}
    legend = ("Cells: our value, then `ok` (within the headline tolerance) or `x`; `n/c` = not computed "
              "(a needed case failed or never swelled). Checks: pass / FAIL. `reproduced` counts every "
              "headline row (P1-E1) reproduced or passed. Conservation: max relative drift of "
              "series/copper_total and of series/acid_total - series/acid_net_inflow over the closed-system "
              f"cases (tolerance {conservation_tol:g}).")
    head = (f"Active configuration (config `overrides` = {json.dumps(dict(overrides))}): reading "
            f"**{active or 'none of the registry'}**. Best supported reading (most rows reproduced among the "
            f"mass-conserving readings without failed runs): **{best}**.")
    readings = [f"`{s['reading']}` (NOTES {CHOICES[s['reading']].notes if s['reading'] in CHOICES else '?'}): "
                f"{CHOICES[s['reading']].description if s['reading'] in CHOICES else ''}; "
                f"overrides `{json.dumps(s.get('overrides', {}))}`" for s in summaries]
    failures = [f"{name} / {case}: {info['reason']}" for name, fl in failed.items() for case, info in fl.items()]
    intro = (f"Every headline claim (P1-E1) that the active configuration (reading {active or 'custom'}) does "
             "not reproduce, with the paper's number and ours, the readings of the sensitivity study that do "
             "reproduce it, what a one-parameter scan says it would take, and the most likely cause.")
    summary = {"active": active, "best": best,
               "conservation": {s["reading"]: conservation_label(s, conservation_tol) for s in summaries},
               "process_wall_s": {s["reading"]: s.get("process_wall_s") for s in summaries},
               "reproduced": {s["reading"]: f"{s['n_reproduced']}/{s['n_rows']}" for s in summaries},
               "accounts": accounts}
    return FidelityStudy(rows, accounts, diff, list(scan_rows), head, legend, intro, readings, failures, summary)
