"""Headline table: every claim of the paper (NOTES.md, P1 ... E1) against our results.

Each row has the paper's value, ours, the relative difference and a verdict:

* ``reproduced`` / ``differs``: a number compared within a stated tolerance
  (``tolerance`` config: ``parameter`` for P1-P4, ``relative`` for numbers the paper
  prints with digits, ``approximate`` for "~" numbers, ``order_log10`` for orders of
  magnitude);
* ``check passed`` / ``check failed``: a qualitative claim turned into a computed
  check (thresholds in the ``checks`` config, stated in the row's ``criterion``);
* ``not computed``: a case it needs is missing or failed (the reason is given).

Nothing here is tuned to the paper: tolerances are fixed before looking, and the
row says by how much we differ.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from . import analysis as A

REPRODUCED, DIFFERS = "reproduced", "differs"
PASSED, FAILED, NOT_COMPUTED = "check passed", "check failed", "not computed"

MOLAR = 0.006  # 1 M acid as a volume fraction (paper, Sec. Results Model II)

# Claim texts (NOTES.md). figure: the figure whose caption shows the verdict.
CLAIMS: dict[str, dict[str, str]] = {
    "P1": {"claim": "gamma from the copper-laden equilibrium (h0 = 0.9057, Phi_b = 0.018)", "figure": "parameters"},
    "P2": {"claim": "chi from the acid-complexed equilibrium (Phi_b+ = 0.036)", "figure": "parameters"},
    "P3": {"claim": "permeability coefficients a, b (k_f -> H^2 as phi_s -> 0, k_f = k_f0 at phi_p0)", "figure": "parameters"},
    "P4": {"claim": "initial gel height h0", "figure": "parameters"},
    "M1": {"claim": "Model I: lower alpha gives larger strain and strain rate; the deformation is stored while the gradient persists", "figure": "model1"},
    "M2": {"claim": "Model I: phi0 starts linear, is slightly disturbed, returns to a linear profile across gel + supernatant (alpha = 20)", "figure": "model1"},
    "S1a": {"claim": "Scenario 1 release time of bound copper tau_total/tau", "figure": "ch2_figure1"},
    "S1b": {"claim": "Scenario 1 height spike ~0.1 H", "figure": "ch2_figure1"},
    "S1c": {"claim": "Scenario 1 average strain rate s = (h_max - h0)/(h0 t_max)", "figure": "ch2_figure1"},
    "S1d": {"claim": "Scenario 1: t_max slightly later than tau_total", "figure": "ch2_figure1"},
    "S2a": {"claim": "Scenario 2: s grows with R_e/R in [1, 3], linear to leading order; 10.89/tau at R_e = 3R, ~25x R_e = R", "figure": "ch2_figure5"},
    "S2b": {"claim": "Scenario 2: decay of bound copper independent of R_e", "figure": "ap_phi_varying_R"},
    "S2c": {"claim": "Scenario 2: f_DP > 0 damps the elastic relaxation driven by f_el (superdiffusive swelling, subdiffusive relaxation)", "figure": "diffusive_force_vs_diffusiophoretic_force"},
    "S3a": {"claim": "Scenario 3 (acid flow, dp = 0.1): s up to 19.30/tau (5 M), ~44x Scenario 1", "figure": "ch2_figure3"},
    "S3b": {"claim": "Scenario 3: 1-5 M relax to the same equilibrium height; 0 M reaches a flow-compressed equilibrium", "figure": "ch2_figure3"},
    "S3c": {"claim": "Scenario 3: U ~ 0.1 (unitless), Peclet ~ 1e-3 in the gel", "figure": "ch2_figure3"},
    "A1": {"claim": "F_DP(Z) and d eps/dt(Z) at t = 0.1, 0.15, 0.25: higher acid molarity gives a larger diffusiophoretic force and strain rate", "figure": "app_figure2"},
    "E1": {"claim": "measured 1 M strain rate (experiments) ~0.4/tau, compared to our Scenario 1, 1 M", "figure": "ch2_figure1"},
}

# The paper's Table "Simulation parameters" (+ appendix), against the options we use.
# (symbol, meaning, paper value, option key or None, how ours is computed, note)
PARAMETER_TABLE: list[tuple[str, str, float | None, str | None, str]] = [
    ("H", "gel height [m]", 1e-5, "gel_height_m", ""),
    ("k_f0", "bare permeability [m^2]", 1e-19, "bare_permeability_m2", "NOTES 1: the appendix uses 4e-19 to get a and b"),
    ("kB T", "thermal energy [J]", 4e-21, "thermal_energy_J", ""),
    ("v_c", "molecular volume [m^3]", 1e-29, "molecular_volume_m3", ""),
    ("pbar", "pressure scale 2 mu [Pa]", 1e5, "pressure_scale_Pa", ""),
    ("xi_+", "H+ diffusivity in the gel D_+/D", 3000.0, "xi_acid", ""),
    ("xi_Cu", "Cu2+ diffusivity in the gel D_Cu/D", 60.0, "xi_copper", ""),
    ("r", "reaction rate r~ tau", 5e4, "reaction_rate", ""),
    ("nu_DP", "diffusiophoretic mobility", 900.0, "nu_dp", "NOTES 1, 6"),
    ("gamma", "copper stress modulus (P1)", 6.08, "gamma", "estimated"),
    ("chi", "acid stress modulus (P2)", 3.04, "chi", "estimated"),
    ("phi*", "COO- volume fraction", 0.036, "carboxylate_fraction", ""),
    ("phi_p", "polymer volume fraction", 0.04, "polymer_fraction", ""),
    ("xi^(a)_Cu", "Cu2+ diffusivity, supernatant D^(a)_Cu/(alpha^2 D)", 1.6e-4, "supernatant_copper_diffusivity/alpha^2", "NOTES 8"),
    ("xi^(a)_+", "H+ diffusivity, supernatant D^(a)_+/(alpha^2 D)", 5.2e-3, "supernatant_acid_diffusivity/alpha^2", "NOTES 8: 3e-8 m^2/s gives 5.06e-3"),
    ("alpha", "supernatant height ratio H^(a)/H", 770.0, "alpha", ""),
    ("Gamma", "steepness of the initial acid profile", 125.0, "acid_front_steepness", ""),
    ("z_0", "position of the initial acid front", 1.05, "acid_front_position", ""),
    ("a", "permeability coefficient (P3)", 1.67e-10, "perm_a", "estimated"),
    ("b", "permeability coefficient (P3)", 2.5e8, "perm_b", "estimated"),
    ("h0", "initial gel height (P4)", 0.9057, "initial_height", ""),
    ("kB T/(v_c pbar)", "mixing-entropy prefactor", None, "mixing_prefactor", "NOTES 2: no unitless value in the paper"),
]


def parameter_rows(values: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The parameter table: paper value next to ours (``values``: every resolved option)."""
    rows = []
    for symbol, meaning, paper, key, note in PARAMETER_TABLE:
        if key is None:
            ours = None
        elif key.endswith("/alpha^2"):
            ours = float(values[key.split("/")[0]]) / float(values["alpha"]) ** 2
        else:
            ours = values.get(key)
        rel = relative_difference(paper, ours) if paper is not None and ours is not None else None
        rows.append({"symbol": symbol, "meaning": meaning, "paper": paper, "ours": ours,
                     "rel_diff": rel, "option": key or "", "note": note})
    return rows


# ----------------------------------------------------------------------------- helpers
def relative_difference(paper: float | None, ours: float | None) -> float:
    if paper is None or ours is None or not A.finite(ours) or not A.finite(paper) or paper == 0:
        return float("nan")
    return (float(ours) - float(paper)) / abs(float(paper))


def _fmt(x: Any, digits: int = 4) -> str:
    if x is None:
        return ""
    if isinstance(x, str):
        return x
    if isinstance(x, (bool, np.bool_)):
        return str(bool(x))
    try:
        xf = float(x)
    except (TypeError, ValueError):
        return str(x)
    if not math.isfinite(xf):
        return "nan"
    return f"{xf:.{digits}g}"


def numeric_row(cid: str, quantity: str, paper: float, ours: float | None, tol: float,
                tol_kind: str = "relative", note: str = "") -> dict[str, Any]:
    """Compare one number. ``tol_kind``: 'relative' (|ours/paper - 1| <= tol) or 'log10'."""
    row = {"id": cid, "claim": CLAIMS[cid]["claim"], "quantity": quantity, "paper": _fmt(paper),
           "ours": _fmt(ours), "rel_diff": relative_difference(paper, ours), "note": note}
    if ours is None or not A.finite(ours):
        row.update(tolerance="", verdict=NOT_COMPUTED)
        return row
    if tol_kind == "log10":
        dev = abs(math.log10(float(ours) / float(paper))) if float(ours) > 0 else float("inf")
        ok = dev <= tol
        row["tolerance"] = f"|log10(ours/paper)| <= {tol:g} (is {dev:.2f})"
    else:
        ok = abs(row["rel_diff"]) <= tol
        row["tolerance"] = f"relative {tol:g}"
    row["verdict"] = REPRODUCED if ok else DIFFERS
    return row


def check_row(cid: str, quantity: str, passed: bool | None, ours: str, criterion: str,
              note: str = "", paper: str = "qualitative") -> dict[str, Any]:
    verdict = NOT_COMPUTED if passed is None else (PASSED if passed else FAILED)
    return {"id": cid, "claim": CLAIMS[cid]["claim"], "quantity": quantity, "paper": paper, "ours": ours,
            "rel_diff": float("nan"), "tolerance": criterion, "verdict": verdict, "note": note}


def missing_row(cid: str, quantity: str, why: str, paper: str = "") -> dict[str, Any]:
    return {"id": cid, "claim": CLAIMS[cid]["claim"], "quantity": quantity, "paper": paper, "ours": "",
            "rel_diff": float("nan"), "tolerance": "", "verdict": NOT_COMPUTED, "note": why}


def _select(results: Mapping[str, Mapping[str, Any]], cases: list[str]):
    """(ok results, list of 'case: reason' for missing/failed) among ``cases``."""
    ok, bad = {}, []
    for c in cases:
        r = results.get(c)
        if r is None:
            bad.append(f"{c}: not simulated")
        elif not A.is_ok(r):
            bad.append(f"{c}: failed ({r.get('reason', '')})")
        else:
            ok[c] = r
    return ok, bad


def _by_param(ok: Mapping[str, Mapping[str, Any]], key: str, scale: float = 1.0) -> dict[float, str]:
    """Map round(param/scale) -> case name."""
    out = {}
    for c, r in ok.items():
        out[round(float(r["params"][key]) / scale, 3)] = c
    return dict(sorted(out.items()))


# ------------------------------------------------------------------------------ claims
def evaluate_claims(results: Mapping[str, Mapping[str, Any]], metrics: Mapping[str, Mapping[str, Any]],
                    estimates: Mapping[str, Any], figures: Mapping[str, Any],
                    headline_cfg: Mapping[str, Any], analysis_cfg: Mapping[str, Any]) -> list[dict[str, Any]]:
    """All headline rows. ``results``/``metrics``: case -> loaded result / metrics row."""
    tol = headline_cfg["tolerance"]
    chk = headline_cfg["checks"]
    rows: list[dict[str, Any]] = []

    # --- P1-P4: parameter estimation
    rows.append(numeric_row("P1", "gamma", 6.08, estimates.get("gamma"), tol["parameter"]))
    rows.append(numeric_row("P2", "chi", 3.04, estimates.get("chi"), tol["parameter"]))
    rows.append(numeric_row("P3", "a", 1.67e-10, estimates.get("perm_a"), tol["parameter"],
                            note="with k_f0 = 4e-19 m^2 (appendix; NOTES 1)"))
    rows.append(numeric_row("P3", "b", 2.5e8, estimates.get("perm_b"), tol["parameter"]))
    h0 = None
    for m in metrics.values():
        if m.get("status") == A.STATUS_OK and m.get("model") == "II":
            h0 = m["h0"]
            break
    rows.append(numeric_row("P4", "h(0) of the Model II simulations", 0.9057, h0, tol["parameter"]))

    rows += _model1_rows(results, metrics, figures, chk)
    rows += _scenario1_rows(results, metrics, figures, tol, analysis_cfg)
    rows += _scenario2_rows(results, metrics, figures, tol, chk)
    rows += _scenario3_rows(results, metrics, figures, tol, chk)
    rows += _a1_rows(results, figures, analysis_cfg)
    return rows


def _model1_rows(results, metrics, figures, chk):
    rows = []
    ok, bad = _select(results, list(figures["model1"]["cases"]))
    if len(ok) < 2:
        rows.append(missing_row("M1", "strain, strain rate vs alpha", "; ".join(bad) or "fewer than 2 alphas"))
    else:
        by_alpha = _by_param(ok, "alpha")
        alphas = list(by_alpha)
        strain = [metrics[by_alpha[a]]["strain_end"] for a in alphas]
        rate = [metrics[by_alpha[a]]["s_rise"] for a in alphas]
        stored = [metrics[by_alpha[a]]["stored_fraction"] for a in alphas]
        mono = A.is_monotone(strain, increasing=False) and A.is_monotone(rate, increasing=False)
        kept = all(A.finite(x) and x >= 0.95 for x in stored)
        ours = ("alpha " + ", ".join(f"{a:g}" for a in alphas) + ": strain_end " + ", ".join(_fmt(x, 3) for x in strain)
                + "; s_rise " + ", ".join(_fmt(x, 3) for x in rate)
                + "; (h_end-h0)/(h_max-h0) " + ", ".join(_fmt(x, 3) for x in stored))
        rows.append(check_row("M1", "strain and strain rate vs alpha", mono and kept, ours,
                              "strain_end and s_rise strictly decreasing in alpha, and (h_end - h0)/(h_max - h0) >= 0.95 at every alpha",
                              note=("; ".join(bad) + "; " if bad else "") + "s_rise = strain_end / t_rise (t_rise: 90% of the rise; h(t) has no interior maximum)"))
    case = figures["model1"]["profile_case"]
    r = results.get(case)
    if not A.is_ok(r):
        rows.append(missing_row("M2", "phi0 linearity", f"{case}: " + ("not simulated" if r is None else f"failed ({r.get('reason')})")))
    else:
        p = r["params"]
        z_end = 1.0 + float(p["alpha"])
        devs = []
        for k in range(len(r["t"])):
            prof = A.agent_profile(r, float(r["t"][k]))
            devs.append(A.linearity_deviation(prof["z"], prof["phi"], z_end, p["agent_inlet_fraction"], p["agent_outlet_fraction"]))
        devs = np.array(devs)
        tol_lin = chk["m2_linear_tol"]
        passed = devs[0] <= tol_lin and devs[-1] <= tol_lin
        ours = (f"max|phi0 - line|/phi_in: t=0 {devs[0]:.3g}, max over t {devs.max():.3g} (t = {r['t'][int(devs.argmax())]:.3g}), "
                f"t_end={r['t'][-1]:.3g} {devs[-1]:.3g}")
        rows.append(check_row("M2", f"phi0 linearity ({case})", bool(passed), ours,
                              f"deviation from the line (0, phi_in)-(1 + alpha, phi_out) <= {tol_lin:g} at t = 0 and at t_end"))
    return rows


def _scenario1_rows(results, metrics, figures, tol, analysis_cfg):
    rows = []
    ok, bad = _select(results, list(figures["ch2_figure1"]["cases"]))
    by_m = _by_param(ok, "acid_fraction", MOLAR)
    note_bad = "; ".join(bad)
    thr = analysis_cfg["release_threshold"]
    for molar, paper in ((1.0, 0.27), (2.0, 0.18), (5.0, 0.12)):
        c = by_m.get(molar)
        m = metrics.get(c) if c else None
        extra = ""
        if m:
            alts = [f"{k.split('@')[1]}: {m[k]:.3g}" for k in m if k.startswith("tau_total@")]
            extra = f"threshold {thr:g} of phi_b_total(0); other thresholds " + ", ".join(alts) if alts else ""
        rows.append(numeric_row("S1a", f"tau_total, {molar:g} M", paper, m["tau_total"] if m else None, tol["relative"],
                                note=extra or note_bad))
    for molar in (1.0, 2.0, 5.0):
        c = by_m.get(molar)
        m = metrics.get(c) if c else None
        rows.append(numeric_row("S1b", f"h_max - h0, {molar:g} M", 0.1, (m["h_max"] - m["h0"]) if m else None,
                                tol["approximate"], note="" if m else note_bad))
    s1 = metrics[by_m[1.0]]["s"] if 1.0 in by_m else None
    s5 = metrics[by_m[5.0]]["s"] if 5.0 in by_m else None
    rows.append(numeric_row("S1c", "s, 1 M", 0.44, s1, tol["relative"]))
    if 2.0 in by_m:
        rows.append(check_row("S1c", "s, 2 M", None if not A.finite(metrics[by_m[2.0]]["s"]) else True,
                              _fmt(metrics[by_m[2.0]]["s"]), "reported only (the paper gives no 2 M value)", paper="not given"))
        rows[-1]["verdict"] = "reported"
    rows.append(numeric_row("S1c", "s, 5 M", 2.02, s5, tol["relative"]))
    ratio = s5 / s1 if (s1 and s5 and A.finite(s1) and A.finite(s5) and s1 != 0) else None
    rows.append(numeric_row("S1c", "s(5 M)/s(1 M)", 2.02 / 0.44, ratio, tol["relative"],
                            note="the text says 'up to three times', the abstract 'up to four times' (NOTES 7)"))
    if len(by_m) == 0:
        rows.append(missing_row("S1d", "t_max vs tau_total", note_bad))
    else:
        diffs = {mol: metrics[c]["t_max"] - metrics[c]["tau_total"] for mol, c in by_m.items()}
        passed = all(A.finite(d) and d > 0 for d in diffs.values())
        ours = "; ".join(f"{mol:g} M: t_max {metrics[c]['t_max']:.3g}, tau_total {metrics[c]['tau_total']:.3g}" for mol, c in by_m.items())
        rows.append(check_row("S1d", "t_max - tau_total", passed, ours, f"t_max > tau_total (threshold {thr:g}) for every molarity", note=note_bad))
    rows.append(numeric_row("E1", "s, 1 M (vs experiment)", 0.4, s1, tol["approximate"],
                            note="experimental value converted to tau units by the paper"))
    return rows


def _scenario2_rows(results, metrics, figures, tol, chk):
    rows = []
    ok, bad = _select(results, list(figures["ch2_figure5"]["cases"]))
    note_bad = "; ".join(bad)
    by_r = _by_param(ok, "exclusion_radius_ratio")
    s = {R: metrics[c]["s"] for R, c in by_r.items()}
    rows.append(numeric_row("S2a", "s at R_e = 3R", 10.89, s.get(3.0), tol["relative"], note=note_bad))
    ratio = s[3.0] / s[1.0] if 3.0 in s and 1.0 in s and s[1.0] else None
    rows.append(numeric_row("S2a", "s(3R)/s(R)", 25.0, ratio, tol["approximate"], note="paper: '~25 times'; 10.89/0.44 = 24.8"))
    if len(s) >= 3:
        fit = A.linear_fit(list(s), list(s.values()))
        mono = A.is_monotone(list(s.values()), increasing=True)
        ours = f"R^2 = {fit['r2']:.4f}, slope {fit['slope']:.3g}/tau, intercept {fit['intercept']:.3g}; increasing: {mono}"
        rows.append(check_row("S2a", "linearity of s(R_e/R)", bool(mono and fit["r2"] >= chk["s2a_min_r2"]), ours,
                              f"s strictly increasing and R^2 of a linear fit >= {chk['s2a_min_r2']:g}", note=note_bad))
    else:
        rows.append(missing_row("S2a", "linearity of s(R_e/R)", note_bad or "fewer than 3 radii"))

    ok_b, bad_b = _select(results, list(figures["ap_phi_varying_R"]["cases"]))
    if len(ok_b) >= 2:
        t_ref = next(iter(ok_b.values()))["t"]
        curves = []
        for r in ok_b.values():
            b = r["series"]["bound_copper"]
            curves.append(np.interp(t_ref, r["t"], b / b[0]))
        curves = np.array(curves)
        spread = float(np.max(curves.max(0) - curves.min(0)))
        rows.append(check_row("S2b", "spread of phi_b_total/phi_b_total(0) across R_e", spread <= chk["s2b_max_spread"],
                              f"max_t spread = {spread:.3g} over {len(ok_b)} radii",
                              f"max over t of (max_R - min_R) <= {chk['s2b_max_spread']:g}", note="; ".join(bad_b)))
    else:
        rows.append(missing_row("S2b", "spread across R_e", "; ".join(bad_b) or "fewer than 2 radii"))

    ok_f, bad_f = _select(results, list(figures["diffusive_force_vs_diffusiophoretic_force"]["cases"]))
    if not ok_f:
        rows.append(missing_row("S2c", "f_DP and f_el after t_max", "; ".join(bad_f)))
    else:
        parts, passed = [], True
        for c, r in _by_param_items(ok_f, "exclusion_radius_ratio"):
            fo = A.body_forces(r)
            t_max = metrics[c]["t_max"]
            after = fo["t"] > t_max
            scale = float(np.max(np.abs(fo["f_dp"])))
            fdp_pos = bool(np.all(fo["f_dp"][after] > -chk["s2c_force_floor"] * scale))
            # where the elastic force is significant, it must pull back (f_el < 0) against f_DP
            sig = after & (np.abs(fo["f_el"]) > chk["s2c_force_floor"] * np.max(np.abs(fo["f_el"])))
            opposed = bool(np.all(fo["f_el"][sig] < 0)) if sig.any() else False
            lam = A.relaxation_rate(r["t"], r["h"], t_max)
            passed &= fdp_pos and opposed
            parts.append(f"R_e/R={r['params']['exclusion_radius_ratio']:g}: f_DP>0 after t_max {fdp_pos}, "
                         f"f_el<0 {opposed}, relaxation rate {lam:.3g} (pi^2/4 = {math.pi**2 / 4:.3g})")
        rows.append(check_row("S2c", "f_DP vs f_el after t_max", passed, "; ".join(parts),
                              f"f_DP > -{chk['s2c_force_floor']:g} max|f_DP| and f_el < 0 (where significant) for t > t_max, "
                              "i.e. f_DP opposes the elastic restoring force",
                              note=("; ".join(bad_f) + "; " if bad_f else "")
                              + "relaxation rate (fit of log(h - h_end)) shown for information; pi^2/4 is the slowest linear poroelastic mode at k_f = k_f0"))
    return rows


def _by_param_items(ok, key):
    return sorted(ok.items(), key=lambda kv: float(kv[1]["params"][key]))


def _scenario3_rows(results, metrics, figures, tol, chk):
    rows = []
    ok, bad = _select(results, list(figures["ch2_figure3"]["cases"]))
    note_bad = "; ".join(bad)
    by_m = _by_param(ok, "acid_fraction", MOLAR)
    s5 = metrics[by_m[5.0]]["s"] if 5.0 in by_m else None
    others = ", ".join(f"{mol:g} M: {metrics[c]['s']:.3g}" for mol, c in by_m.items() if mol > 0)
    rows.append(numeric_row("S3a", "s, 5 M flow", 19.30, s5, tol["relative"], note=f"all: {others}" + (f"; {note_bad}" if note_bad else "")))
    s1_1m = None
    for m in metrics.values():
        if m.get("status") == A.STATUS_OK and m.get("model") == "II" and m.get("scenario") == 1 and m.get("acid_fraction") == MOLAR:
            s1_1m = m["s"]
    ratio = s5 / s1_1m if s5 and s1_1m else None
    rows.append(numeric_row("S3a", "s(S3, 5 M)/s(S1, 1 M)", 19.30 / 0.44, ratio, tol["approximate"], note="paper: 'about 44 times'"))
    acid = [c for mol, c in by_m.items() if mol > 0]
    if acid and 0.0 in by_m:
        ends = np.array([metrics[c]["h_end"] for c in acid])
        spread = float(ends.max() - ends.min())
        diff0 = float(abs(metrics[by_m[0.0]]["h_end"] - ends.mean()))
        passed = spread <= chk["s3b_equal_tol"] and diff0 >= chk["s3b_differ_min"]
        ours = (f"h_end 1-5 M spread {spread:.3g} (mean {ends.mean():.4f}); h_end(0 M) {metrics[by_m[0.0]]['h_end']:.4f}, "
                f"differs by {diff0:.3g}; h0 {metrics[by_m[0.0]]['h0']:.4f} "
                f"(0 M: h_end - h0 = {metrics[by_m[0.0]]['h_end'] - metrics[by_m[0.0]]['h0']:+.3g}; compressed would be < 0)")
        rows.append(check_row("S3b", "end heights", passed, ours,
                              f"spread of the 1-5 M end heights <= {chk['s3b_equal_tol']:g} H and |h_end(0 M) - their mean| >= {chk['s3b_differ_min']:g} H",
                              note=note_bad))
    else:
        rows.append(missing_row("S3b", "end heights", note_bad or "needs 0 M and at least one acid case"))
    if ok:
        c = by_m.get(1.0, next(iter(ok)))
        r = ok[c]
        U = A.flow_speed(r)
        u_med = float(np.median(U))
        pe = u_med / float(r["params"]["xi_copper"])
        rows.append(numeric_row("S3c", f"U (median over t, {c})", 0.1, u_med, tol["order_log10"], "log10",
                                note=f"U ranges {U.min():.3g}-{U.max():.3g}; U = dp min_Z k_f (Eq. flow)"))
        rows.append(numeric_row("S3c", f"Pe = U/xi_Cu ({c})", 1e-3, pe, tol["order_log10"], "log10",
                                note="Pe = U H / D^(0) with D^(0) = D_Cu in the gel"))
    else:
        rows.append(missing_row("S3c", "U, Pe", note_bad))
    return rows


def _a1_rows(results, figures, analysis_cfg):
    ok, bad = _select(results, list(figures["app_figure2"]["cases"]))
    by_m = _by_param(ok, "acid_fraction", MOLAR)
    if len(by_m) < 2:
        return [missing_row("A1", "F_DP, strain-rate profiles", "; ".join(bad) or "fewer than 2 molarities")]
    times = list(analysis_cfg["profile_times"])
    when = times[0]
    fmax, rmax = [], []
    for c in by_m.values():
        r = ok[c]
        _, F = A.profile_at(r["t"], r["profiles"]["diffusiophoretic_force"], when)
        _, S = A.profile_at(r["t"], r["profiles"]["strain_rate"], when)
        fmax.append(float(np.max(F)))
        rmax.append(float(A.gel_integral(r["profiles"]["Z"], S)))  # gel average of d eps/dt = dh/dt
    passed = A.is_monotone(fmax) and A.is_monotone(rmax)
    ours = (f"t = {when:g}: max_Z F_DP " + ", ".join(f"{m:g} M {v:.3g}" for m, v in zip(by_m, fmax, strict=False))
            + "; mean_Z d eps/dt " + ", ".join(f"{m:g} M {v:.3g}" for m, v in zip(by_m, rmax, strict=False)))
    return [check_row("A1", "profiles at t = " + ", ".join(f"{x:g}" for x in times), passed, ours,
                      f"max_Z F_DP and the gel average of d eps/dt (= dh/dt) at t = {when:g} increase with molarity",
                      note="; ".join(bad))]


# ------------------------------------------------------------------------------ output
COLUMNS = ["id", "quantity", "paper", "ours", "rel_diff", "tolerance", "verdict", "claim", "note"]


def to_markdown(rows: list[dict[str, Any]], columns: list[str] = COLUMNS) -> str:
    def cell(v):
        if isinstance(v, float):
            v = "" if not math.isfinite(v) else f"{v:+.3g}"
        return str(v).replace("|", "\\|").replace("\n", " ")

    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for r in rows:
        lines.append("| " + " | ".join(cell(r.get(c, "")) for c in columns) + " |")
    return "\n".join(lines) + "\n"


def verdict_summary(rows: list[dict[str, Any]]) -> dict[str, str]:
    """claim id -> 'verdict1; verdict2 ...' (one entry per row, with the quantity)."""
    out: dict[str, list[str]] = {}
    for r in rows:
        rel = r.get("rel_diff")
        diff = f" ({rel:+.1%})" if isinstance(rel, float) and math.isfinite(rel) else ""
        out.setdefault(r["id"], []).append(f"[{r['verdict']}] {r['quantity']}: paper {r['paper']}, ours {r['ours']}{diff}")
    return {k: " | ".join(v) for k, v in out.items()}
