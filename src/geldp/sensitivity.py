"""Reproduction fidelity: which reading of the paper reproduces its numbers.

The paper leaves several modelling choices open (NOTES.md, ambiguities 1-9). Each
is an engine option; a *reading* is a named set of option overrides on top of the
engine defaults. This module holds

* the registry of readings (:data:`READINGS`): the engine default, one alternative per
  ambiguity, and the reading "as printed" (the literal text everywhere);
* :func:`run_case` / :func:`run_reading`: run cases in this process (many cases per
  process: a fresh ``geldp`` process costs ~0.9 s of imports, a solve 0.05-0.3 s) and
  return result dicts in the layout of :func:`geldp.analysis.load_result`, or failure
  markers with the engine's failure class and message;
* :func:`mass_drift`: the conservation check (``series/copper_total``,
  ``series/acid_total`` minus ``series/acid_net_inflow``);
* :func:`reading_summary`: the headline rows of one reading, computed by the same
  :func:`geldp.report.evaluate_claims` as the default headline table;
* :func:`scan` and :func:`closest_account`: one-parameter scans and, for a published
  number no reading reproduces, the value of the parameter that would reproduce it
  (linear interpolation between scanned values), or how far the scan gets.

Readings are defined relative to the engine defaults, not to the pipeline's
``overrides``, so the study is the same whatever configuration the report is built
under; the table marks the reading the active configuration corresponds to.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import analysis as A
from . import report as R


# ---------------------------------------------------------------------------- readings
@dataclass(frozen=True)
class Reading:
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

_READINGS = [
    Reading("default", "engine defaults", "-", {},
            "k_f0 = 4e-19 for a, b only; no mixing-entropy stress (mixing_prefactor 0); physical interface flux; "
            "fixed-fraction inlet, no-flux outlet; unscaled xi_Cu; local-permeability nu_DP; "
            "D^(a)_+/D = 3000; moving supernatant"),
    Reading("kf0_table", "k_f0 = 1e-19 (Table) for a, b", "1", {"bare_permeability_m2": 1e-19},
            "alternative A: the Table's bare permeability in the estimation of a, b"),
    Reading("kf0_4e-19_everywhere", "k_f0 = 4e-19 everywhere (tau = 2.5 s)", "1", dict(_KF0_EVERYWHERE),
            "alternative B: every unitless rate of the Table divided by 4 (nu_DP = 900 unchanged)"),
    Reading("mixing_1000", "mixing prefactor 1000", "2", {"mixing_prefactor": 1000.0},
            "nu_DP/eta_DP with the caption's eta_DP = 0.9"),
    Reading("mixing_table_units", "mixing prefactor 4000 (Table units)", "2", {"mixing_prefactor": 4000.0},
            "kB T/(v_c pbar) from the Table's real units"),
    Reading("interface_literal", "interface flux literal", "3", {"interface_flux_scaling": "literal"},
            "Eq. ch2_dless_bc as printed (no factor alpha)"),
    Reading("inlet_flux", "S3 inlet: flux Q = phi_f U", "4", {"inlet_condition": "flux"},
            "the text's inlet condition"),
    Reading("outlet_outflow", "S3 top: outflow", "4", {"outlet_condition": "outflow"},
            "solute leaves with the solvent at the top"),
    Reading("scale_copper", "S2: xi_Cu scaled by R/R_e", "5", {"scale_copper_diffusivity": True},
            "Stokes-Einstein scaling of the copper diffusivities"),
    Reading("nu_dp_constant", "nu_DP constant", "6", {"nu_dp_mode": "constant"},
            "nu_DP without its permeability dependence"),
    Reading("acid_3083", "D^(a)_+/D = 3083 (Table 5.2e-3)", "8", {"supernatant_acid_diffusivity": 3083.0},
            "the Table's rounded xi^(a)_+"),
    Reading("supernatant_fixed", "fixed supernatant [1, 2]", "9", {"supernatant_domain": "fixed"},
            "the paper's approximation of the supernatant domain"),
    Reading("as_printed", "as printed (literal text everywhere)", "1-9", dict(AS_PRINTED),
            "config/as_printed.yaml"),
]
READINGS: dict[str, Reading] = {r.name: r for r in _READINGS}


def get_reading(name: str) -> Reading:
    try:
        return READINGS[name]
    except KeyError:
        raise KeyError(f"unknown reading {name!r}; known: {', '.join(READINGS)}") from None


def matching_reading(overrides: Mapping[str, Any]) -> str | None:
    """The registry reading whose overrides equal ``overrides`` (as resolved options)."""
    from .parameters import Parameters

    target = Parameters(dict(overrides or {})).as_dict()
    for name, reading in READINGS.items():
        if Parameters(dict(reading.overrides)).as_dict() == target:
            return name
    return None


# ------------------------------------------------------------------------------ running
def estimates(overrides: Mapping[str, Any] | None = None) -> dict[str, float]:
    """P1-P3 estimates under ``overrides`` (the values ``geldp estimate --json`` prints)."""
    from .parameters import Parameters

    p = Parameters(dict(overrides or {}))
    return {"gamma": p.gamma, "chi": p.chi, "perm_a": p.perm_a, "perm_b": p.perm_b,
            "mixing_prefactor": p.mixing_prefactor, "initial_height": p.initial_height}


def result_dict(result, case: str) -> dict[str, Any]:
    """An in-memory :class:`~geldp.simulation.Result` as a result dict (``analysis.load_result`` layout)."""
    from .io import profiles

    return {
        "status": A.STATUS_OK, "case": case, "t": np.asarray(result.t), "h": np.asarray(result.h),
        "series": {k: np.asarray(v) for k, v in result.series.items()},
        "profiles": profiles(result), "params": result.params.as_dict(),
        "estimated": result.params.estimated, "solver_stats": dict(result.stats),
    }


def run_case(case: str, overrides: Mapping[str, Any] | None = None,
             limits: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Run one case in this process; a failure comes back as a marker dict.

    The marker has ``status = "failed"``, ``category`` (the engine's failure class),
    ``t_fail`` and ``reason`` in the CLI's words: ``<category>: <message>``.
    ``limits``: engine options that bound one run (config ``sensitivity.limits``): a step
    budget ``max_steps`` classifies a run that crawls without a detector firing as
    ``step-size collapse`` whatever the machine's speed, ``max_wall_time`` only guards
    against a hang.
    """
    from .cases import case_parameters
    from .simulation import simulate
    from .solver import SimulationError

    start = time.perf_counter()
    ov = {**dict(overrides or {}), **dict(limits or {})}
    params = case_parameters(case, ov)
    try:
        res = simulate(params)
    except SimulationError as err:
        return {"status": A.STATUS_FAILED, "case": case, "category": err.category, "t_fail": err.t,
                "reason": f"{err.category}: {err}".strip(), "params": params.as_dict(),
                "wall_s": time.perf_counter() - start}
    out = result_dict(res, case)
    out["wall_s"] = time.perf_counter() - start
    return out


def run_reading(overrides: Mapping[str, Any], cases: Iterable[str],
                limits: Mapping[str, Any] | None = None) -> dict[str, dict[str, Any]]:
    """case -> result dict (or failure marker) for every case under one reading."""
    return {c: run_case(c, overrides, limits) for c in cases}


def mass_drift(result: Mapping[str, Any]) -> dict[str, float]:
    """Largest relative drift of total copper and of acid (total minus net inflow).

    ``copper``: max_t |C(t) - C(0)| / C(0) with C = ``series/copper_total``, only where
    copper is closed in (Model II, and not Scenario 3 with the ``outflow`` top, where
    copper leaves untracked; Model I has fixed fractions at both ends, so it is open);
    ``acid``: the same for ``acid_total - acid_net_inflow``, relative to the largest
    acid amount present or delivered. NaN where the check does not apply.
    """
    out = {"copper": float("nan"), "acid": float("nan")}
    if not A.is_ok(result):
        return out
    s = result["series"]
    p = result.get("params", {})
    closed = p.get("model") == "II" and not (int(p.get("scenario", 1)) == 3 and p.get("outlet_condition") == "outflow")
    if closed and "copper_total" in s:
        c = np.asarray(s["copper_total"], float)
        if c[0] > 0:
            out["copper"] = float(np.max(np.abs(c - c[0])) / c[0])
    if "acid_total" in s:
        a = np.asarray(s["acid_total"], float)
        inflow = np.asarray(s.get("acid_net_inflow", np.zeros_like(a)), float)
        net = a - inflow
        scale = max(float(np.max(np.abs(a))), float(np.max(np.abs(inflow))))
        if scale > 1e-9:  # no acid at all (Scenario 3, 0 M): nothing to conserve
            out["acid"] = float(np.max(np.abs(net - net[0])) / scale)
    return out


# ------------------------------------------------------------------------------ summary
# headline numbers tabulated per reading: (key, claim id, quantity in the headline row)
HEADLINE_NUMBERS: list[tuple[str, str, str]] = [
    ("S1a 1M", "S1a", "tau_total, 1 M"),
    ("S1a 2M", "S1a", "tau_total, 2 M"),
    ("S1a 5M", "S1a", "tau_total, 5 M"),
    ("S1b 1M", "S1b", "h_max - h0, 1 M"),
    ("S1b 2M", "S1b", "h_max - h0, 2 M"),
    ("S1b 5M", "S1b", "h_max - h0, 5 M"),
    ("S1c 1M", "S1c", "s, 1 M"),
    ("S1c 5M", "S1c", "s, 5 M"),
    ("S1c ratio", "S1c", "s(5 M)/s(1 M)"),
    ("S2a 3R", "S2a", "s at R_e = 3R"),
    ("S2a ratio", "S2a", "s(3R)/s(R)"),
    ("S3a 5M", "S3a", "s, 5 M flow"),
    ("S3a ratio", "S3a", "s(S3, 5 M)/s(S1, 1 M)"),
    ("S3c U", "S3c", "U (median"),
    ("S3c Pe", "S3c", "Pe = U/xi_Cu"),
    ("E1", "E1", "s, 1 M (vs experiment)"),
]
# qualitative checks: claim id -> column
HEADLINE_CHECKS = ["M1", "M2", "S1d", "S2a lin", "S2b", "S2c", "S3b", "A1"]


def _find_row(rows, cid, prefix):
    for r in rows:
        if r["id"] == cid and str(r["quantity"]).startswith(prefix):
            return r
    return None


def reading_summary(name: str, results: Mapping[str, Mapping[str, Any]], estimates: Mapping[str, Any],
                    figures: Mapping[str, Any], headline_cfg: Mapping[str, Any],
                    analysis_cfg: Mapping[str, Any]) -> dict[str, Any]:
    """Headline rows, tabulated numbers, checks, failures and mass drift of one reading."""
    metrics = {c: A.case_metrics(r, analysis_cfg) for c, r in results.items()}
    rows = R.evaluate_claims(results, metrics, estimates, figures, headline_cfg, analysis_cfg)
    numbers = {}
    for key, cid, prefix in HEADLINE_NUMBERS:
        row = _find_row(rows, cid, prefix)
        numbers[key] = None if row is None else {
            "paper": row["paper"], "ours": row["ours"], "rel_diff": row["rel_diff"], "verdict": row["verdict"]}
    checks = {}
    for key in HEADLINE_CHECKS:
        cid = key.split()[0]
        cand = [r for r in rows if r["id"] == cid and (key != "S2a lin" or str(r["quantity"]).startswith("linearity"))]
        checks[key] = cand[0]["verdict"] if cand else R.NOT_COMPUTED
    failures = {c: {"category": r.get("category", ""), "reason": r.get("reason", ""), "t_fail": r.get("t_fail")}
                for c, r in results.items() if not A.is_ok(r)}
    drift = {c: mass_drift(r) for c, r in results.items() if A.is_ok(r)}
    cop = [d["copper"] for d in drift.values() if A.finite(d["copper"])]
    acid = [d["acid"] for d in drift.values() if A.finite(d["acid"])]
    verdicts = [r["verdict"] for r in rows]
    return {
        "reading": name, "rows": rows, "numbers": numbers, "checks": checks, "failures": failures,
        "drift": drift,
        "max_copper_drift": max(cop) if cop else float("nan"),
        "max_acid_drift": max(acid) if acid else float("nan"),
        "n_reproduced": sum(v in (R.REPRODUCED, R.PASSED) for v in verdicts),
        "n_rows": len(verdicts),
        "metrics": {c: {k: v for k, v in m.items() if isinstance(v, (int, float, str, type(None)))}
                    for c, m in metrics.items()},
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
        reading = READINGS.get(s["reading"])
        row: dict[str, Any] = {
            "reading": s["reading"] + (" (active config)" if s["reading"] == active else ""),
            "label": reading.label if reading else "", "notes": reading.notes if reading else "",
        }
        for key, _, _ in HEADLINE_NUMBERS:
            n = s["numbers"].get(key)
            row[key] = "" if n is None else _cell(n)
        for key in HEADLINE_CHECKS:
            row[key] = _short(s["checks"].get(key, ""))
        row["reproduced"] = f"{s['n_reproduced']}/{s['n_rows']}"
        row["conservation"] = conservation_label(s)
        fails = s["failures"]
        cats = sorted({f["category"] for f in fails.values()})
        row["failed runs"] = (f"{len(fails)} ({', '.join(cats)}): " + ", ".join(sorted(fails))) if fails else "0"
        out.append(row)
    return out


def paper_row() -> dict[str, Any]:
    row: dict[str, Any] = {"reading": "PAPER", "label": "published value", "notes": ""}
    paper = {"S1a 1M": 0.27, "S1a 2M": 0.18, "S1a 5M": 0.12, "S1b 1M": 0.1, "S1b 2M": 0.1, "S1b 5M": 0.1, "S1c 1M": 0.44,
             "S1c 5M": 2.02, "S1c ratio": 2.02 / 0.44, "S2a 3R": 10.89, "S2a ratio": 25.0, "S3a 5M": 19.30,
             "S3a ratio": 19.30 / 0.44, "S3c U": 0.1, "S3c Pe": 1e-3, "E1": 0.4}
    for key, _, _ in HEADLINE_NUMBERS:
        row[key] = f"{paper[key]:.4g}"
    for key in HEADLINE_CHECKS:
        row[key] = "claimed"
    row.update({"reproduced": "", "conservation": "", "failed runs": ""})
    return row


PAPER_VALUES = {k: float(v) for k, v in paper_row().items() if k in {n for n, _, _ in HEADLINE_NUMBERS}}


def _cell(n: Mapping[str, Any]) -> str:
    mark = {R.REPRODUCED: "ok", R.DIFFERS: "x", R.NOT_COMPUTED: "n/c"}.get(n["verdict"], n["verdict"])
    if n["verdict"] == R.NOT_COMPUTED or n["ours"] in ("", "nan"):
        return "n/c"
    return f"{n['ours']} {mark}"


def _short(v: str) -> str:
    return {R.PASSED: "pass", R.FAILED: "FAIL", R.NOT_COMPUTED: "n/c"}.get(v, v)


TABLE_COLUMNS = (["reading", "label", "notes"] + [k for k, _, _ in HEADLINE_NUMBERS] + HEADLINE_CHECKS
                 + ["reproduced", "conservation", "failed runs"])


# --------------------------------------------------------------------------------- scans
# scan metric -> (case, metric key in analysis.case_metrics, headline key)
SCAN_METRICS: dict[str, tuple[str, str]] = {
    "S1c 1M": ("s1_1M", "s"),
    "S1c 5M": ("s1_5M", "s"),
    "S1a 1M": ("s1_1M", "tau_total"),
    "S1a 2M": ("s1_2M", "tau_total"),
    "S1a 5M": ("s1_5M", "tau_total"),
    "S1b 1M": ("s1_1M", "strain_abs"),
    "S2a 3R": ("s2_R3.00", "s"),
    "S3a 5M": ("s3_5M", "s"),
}
# ratios of two cases' metrics: target -> ((case, key) numerator, (case, key) denominator)
SCAN_RATIOS: dict[str, tuple[tuple[str, str], tuple[str, str]]] = {
    "S1c ratio": (("s1_5M", "s"), ("s1_1M", "s")),
    "S2a ratio": (("s2_R3.00", "s"), ("s2_R1.00", "s")),
    "S3a ratio": (("s3_5M", "s"), ("s1_1M", "s")),
}


def scan_cases(target: str) -> list[str]:
    if target in SCAN_RATIOS:
        return [SCAN_RATIOS[target][0][0], SCAN_RATIOS[target][1][0]]
    return [SCAN_METRICS[target][0]]


def scan(option: str, values: Sequence[Any], targets: Sequence[str], base: Mapping[str, Any] | None,
         analysis_cfg: Mapping[str, Any], limits: Mapping[str, Any] | None = None) -> list[dict[str, Any]]:
    """One-parameter scan: for each value, the scan metrics of ``targets`` (keys of :data:`SCAN_METRICS`).

    ``option`` is an engine option (each needed case runs once per value, on top of the
    ``base`` overrides) or ``analysis.<key>``, a post-processing definition (the cases
    run once under ``base``; only the analysis changes). Rows: option, value,
    base_value (the option's value under ``base``), target, case, metric, paper,
    status and reason, copper drift.
    """
    from .parameters import Parameters

    cases = sorted({c for t in targets for c in scan_cases(t)})
    analysis_key = option.split(".", 1)[1] if option.startswith("analysis.") else None
    if analysis_key:
        base_value = analysis_cfg.get(analysis_key)
        fixed = {c: run_case(c, base, limits) for c in cases}
    else:
        base_value = Parameters(dict(base or {})).as_dict().get(option)
    rows = []
    for v in values:
        if analysis_key:
            res, cfg = fixed, {**analysis_cfg, analysis_key: v}
        else:
            res, cfg = {c: run_case(c, {**dict(base or {}), option: v}, limits) for c in cases}, analysis_cfg
        for t in targets:
            need = scan_cases(t)
            row = {"option": option, "value": v, "base_value": base_value, "target": t, "case": "/".join(need),
                   "paper": PAPER_VALUES[t]}
            bad = [res[c] for c in need if not A.is_ok(res[c])]
            if bad:
                row.update(metric=float("nan"), status="failed", reason="; ".join(f"{b['case']}: {b['reason']}" for b in bad),
                           copper_drift=float("nan"))
            else:
                mets = {c: A.case_metrics(res[c], cfg) for c in need}
                if t in SCAN_RATIOS:
                    (cn, kn), (cd, kd) = SCAN_RATIOS[t]
                    val = mets[cn][kn] / mets[cd][kd] if A.finite(mets[cd][kd]) and mets[cd][kd] else float("nan")
                else:
                    c, key = SCAN_METRICS[t]
                    m = mets[c]
                    val = (m["h_max"] - m["h0"]) if key == "strain_abs" else m.get(key)
                row.update(metric=_float(val), status="ok", reason="",
                           copper_drift=max(mass_drift(res[c])["copper"] for c in need))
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


# ------------------------------------------------------------------------------ output
def to_markdown(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> str:
    return R.to_markdown(list(rows), list(columns))


# ------------------------------------------------------------------------ recommendation
def conserves(summary: Mapping[str, Any], tol: float = CONSERVATION_TOL) -> bool:
    return conservation_label(summary, tol).startswith("conserved")


def recommend(summaries: Sequence[Mapping[str, Any]], tol: float = CONSERVATION_TOL) -> str | None:
    """The reading the study supports best: most headline rows reproduced/passed among
    the readings that conserve mass and have no failed run (ties: registry order)."""
    ok = [s for s in summaries if conserves(s, tol) and not s["failures"]]
    if not ok:
        return None
    order = list(READINGS)
    ok.sort(key=lambda s: (-s["n_reproduced"], order.index(s["reading"]) if s["reading"] in order else 999))
    return ok[0]["reading"]


# ------------------------------------------------------------- where we differ from the paper
# Short, physics-level notes on the likely cause, per claim; the numbers next to them are
# computed (readings, scans). Keys: headline-number / check keys of the study.
CAUSE_NOTES: dict[str, str] = {
    "S1a": "the paper does not define tau_total; the release time scales with the release threshold and "
           "the reaction rate r (scans), and no single value of either fits 1, 2 and 5 M at once",
    "S1b": "the paper gives one '~0.1 H' for every molarity; without the mixing stress the spike grows with "
           "molarity, with it (prefactor 250-1000, mixing scan) the spike is ~0.1 H but s(1 M) falls",
    "S1c": "s(5 M)/s(1 M) = 4.6 needs the mixing stress (prefactor ~1900, mixing scan), s(1 M) = 0.44 needs it "
           "absent (<= ~10); nu_DP scales both rates alike, so no single parameter gives both",
    "S2a": "s(3R) needs a ~8x larger nu_DP (nu_dp scan), the ratio 25 needs the mixing stress (21.7 at 4000); "
           "Stokes-Einstein scaling of xi_Cu (NOTES 5) raises s(3R) only to ~5",
    "S3a": "the rate is limited by the acid supply at Z = 0 (NOTES 4): no scanned parameter reaches 19.3; "
           "a fixed-fraction inlet is already the fastest reading (the text's flux inlet gives 0.002-0.02)",
    "S3b": "with the mixing stress the 1-5 M and 0 M end heights lie within 0.005 H of each other",
    "S3c": "U = k_f,min dp with dp = 0.1 is set by the permeability a, b (NOTES 1)",
    "E1": "the same strain rate as S1c (1 M)",
    "S1d": "with the mixing stress the swelling peaks before the threshold-based tau_total",
    "S2c": "without the mixing stress f_DP turns negative after t_max at R_e = 2R and 3R; with it "
           "(prefactor 4000) the check passes",
    "M1": "", "M2": "", "A1": "", "S2b": "", "S2a lin": "",
    "P3": "a, b follow from k_f0 (NOTES 1): the printed values need 4e-19, the Table says 1e-19",
    "P1": "", "P2": "", "P4": "",
}


def study_key(row: Mapping[str, Any]) -> str | None:
    """The study's column for a headline row (None if the study does not tabulate it)."""
    for key, cid, prefix in HEADLINE_NUMBERS:
        if row["id"] == cid and str(row["quantity"]).startswith(prefix):
            return key
    if row["id"] == "S2a" and str(row["quantity"]).startswith("linearity"):
        return "S2a lin"
    if row["id"] in HEADLINE_CHECKS:
        return row["id"]
    return None


def _good(v: str) -> bool:
    return v in (R.REPRODUCED, R.PASSED)


def differences(headline_rows: Sequence[Mapping[str, Any]], summaries: Sequence[Mapping[str, Any]],
                accounts: Sequence[Mapping[str, Any]],
                tol: float = CONSERVATION_TOL) -> list[dict[str, Any]]:
    """Every headline row not reproduced under the active configuration, with both numbers,
    the readings (if any) that reproduce it, the closest scan account and the likely cause."""
    out = []
    for row in headline_rows:
        if _good(str(row["verdict"])) or row["verdict"] == "reported":
            continue
        key = study_key(row)
        reproducing, conserving_repro = [], []
        if key is not None:
            for s in summaries:
                v = (s["numbers"].get(key) or {}).get("verdict") if key in s["numbers"] else s["checks"].get(key)
                if v is not None and _good(v):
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
        note = CAUSE_NOTES.get(key or row["id"], "") or CAUSE_NOTES.get(row["id"], "")
        out.append({
            "id": row["id"], "quantity": row["quantity"], "paper": row["paper"], "ours": row["ours"],
            "rel_diff": row["rel_diff"], "verdict": row["verdict"],
            "readings that reproduce it": cause, "what it would take (scan)": acc_text or "not scanned",
            "most likely cause": note,
        })
    return out


DIFF_COLUMNS = ["id", "quantity", "paper", "ours", "rel_diff", "verdict", "readings that reproduce it",
                "what it would take (scan)", "most likely cause"]


# --------------------------------------------------------------------------------- figure
def plot_scans(scan_rows: Sequence[Mapping[str, Any]], path) -> None:
    """One panel per scanned option: metric / paper value against the option (1 = the paper)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    options = list(dict.fromkeys(r["option"] for r in scan_rows))
    n = max(len(options), 1)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.6), squeeze=False)
    for ax, option in zip(axes[0], options, strict=False):
        rows = [r for r in scan_rows if r["option"] == option]
        base = rows[0].get("base_value")
        for target in dict.fromkeys(r["target"] for r in rows):
            pts = sorted(((float(r["value"]), float(r["metric"]) / float(r["paper"])) for r in rows
                          if r["target"] == target), key=lambda p: p[0])
            x = [p[0] for p in pts]
            y = [p[1] for p in pts]
            ax.plot(x, y, "o-", ms=3, label=target)
            bad = [p[0] for p, r in zip(pts, sorted((r for r in rows if r["target"] == target), key=lambda r: float(r["value"])), strict=False)
                   if r["status"] != "ok"]
            for xb in bad:
                ax.axvline(xb, color="red", lw=0.8, ls=":")
        ax.axhline(1.0, color="k", lw=0.8)
        if A.finite(base):
            ax.axvline(float(base), color="gray", lw=0.8, ls="--")
        xs = [float(r["value"]) for r in rows]
        if min(xs) > 0 and max(xs) / min(xs) > 20:
            ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(option + " (dashed: base)")
        ax.set_ylabel("ours / paper")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
