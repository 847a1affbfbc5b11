"""The paper's claims: the one registry.

Everything that compares this reproduction with the paper reads this module: the
headline table (:mod:`geldp.study.headline`), the fidelity study's columns and its
"where we differ" table (:mod:`geldp.study.fidelity`), the one-parameter scans
(:mod:`geldp.study.scans`), the joint calibration (:mod:`geldp.study.calibration`),
the report captions (:mod:`geldp.report`) and the configuration check (scan targets).
No paper value is written anywhere else.

* :data:`CLAIMS`: one :class:`Claim` per id of ``../shared/paper/NOTES.md`` (P1 ... E1):
  its text, the figure whose caption shows it, and the most likely cause when we differ.
* :data:`ROWS`: the headline rows, in order. A :class:`Number` is a value the paper
  prints, compared within a tolerance (its ``key``, e.g. ``"S1c 1M"``, names it in the
  fidelity table, the scans and the calibration); a :class:`Check` turns a qualitative
  claim into a computed criterion.

Adding a claim is one entry here: the headline, the fidelity table, the scans, the
calibration (``fit=True``) and the figure's caption in the report pick it up.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import analysis as A

MOLAR = 0.006  # 1 M acid as a volume fraction (paper, Sec. Results Model II)


@dataclass(frozen=True)
class Claim:
    """A claim of the paper, by its NOTES.md id."""

    id: str
    text: str
    figure: str  # the figure (or "parameters" table) whose caption shows the claim
    cause: str = ""  # the most likely cause when we differ (the report's "where we differ")


@dataclass(frozen=True)
class Evidence:
    """What a claim is judged on: loaded results and metrics (case -> dict), the parameter
    estimates, the configuration's ``figures``, ``headline`` and ``analysis`` sections."""

    results: Mapping[str, Mapping[str, Any]]
    metrics: Mapping[str, Mapping[str, Any]]
    estimates: Mapping[str, Any]
    figures: Mapping[str, Any]
    headline: Mapping[str, Any]
    analysis: Mapping[str, Any]

    def ok(self, case: str) -> bool:
        return A.is_ok(self.results.get(case))

    def metric(self, case: str, key: str) -> float | None:
        m = self.metrics.get(case)
        if not m or not A.is_ok(self.results.get(case)):
            return None
        value = m.get(key)
        return None if value is None else float(value)

    def why_missing(self, cases) -> list[str]:
        out = []
        for c in cases:
            r = self.results.get(c)
            if r is None:
                out.append(f"{c}: not simulated")
            elif not A.is_ok(r):
                out.append(f"{c}: failed ({r.get('reason', '')})")
        return out

    def figure_cases(self, figure: str) -> list[str]:
        return list(self.figures[figure]["cases"])

    def select(self, figure: str):
        """(ok results, 'case: reason' for the missing/failed) among a figure's cases."""
        cases = self.figure_cases(figure)
        return {c: self.results[c] for c in cases if self.ok(c)}, self.why_missing(cases)


@dataclass(frozen=True)
class Number:
    """A number the paper prints, compared within the tolerance ``tolerance`` (a key of the
    config's ``headline.tolerance``: parameter, relative, approximate, order_log10)."""

    key: str
    claim: str
    quantity: str  # may name the case it was computed from as "{case}" (see ``choose``)
    paper: float
    tolerance: str
    value: Callable[[Evidence], float | None]
    cases: tuple[str, ...] = ()  # the simulations it needs (scans and the calibration run these)
    note: str | Callable[[Evidence], str] = ""
    study: bool = True  # a column of the fidelity study
    fit: bool = False  # a residual of the joint calibration (printed values, not derived ratios)
    # for a number any of several cases can show: (evidence) -> the case to use; ``value`` and
    # ``note`` then take the case as a second argument
    choose: Callable[[Evidence], str | None] | None = None

    def label(self, ev: Evidence | None = None) -> str:
        """The headline row's quantity (with the chosen case filled in)."""
        case = self.choose(ev) if (self.choose is not None and ev is not None) else None
        return self.quantity.replace("{case}", case or (self.cases[0] if self.cases else "?"))

    def compute(self, ev: Evidence) -> float | None:
        """Our value alone (None when a needed case is missing or failed)."""
        if self.choose is not None:
            case = self.choose(ev)
            return None if case is None else self.value(ev, case)
        return None if ev.why_missing(self.cases) else self.value(ev)

    def evaluate(self, ev: Evidence) -> tuple[float | None, str]:
        """Our value (None when a needed case is missing or failed) and the row's note."""
        if self.choose is not None:
            case = self.choose(ev)
            if case is None:
                return None, "; ".join(ev.why_missing(self.cases)) or "no case ran"
            return self.value(ev, case), (self.note(ev, case) if callable(self.note) else self.note)
        missing = ev.why_missing(self.cases)
        ours = None if missing else self.value(ev)
        note = self.note(ev) if callable(self.note) else self.note
        if ours is None and missing:
            note = "; ".join(missing)
        return ours, note


@dataclass(frozen=True)
class Check:
    """A qualitative claim turned into a computed check; ``evaluate`` returns the row's
    (passed, quantity, ours, criterion, note), ``None`` when the row does not apply, or
    ``(None, quantity, why)`` when it cannot be computed."""

    key: str
    claim: str
    evaluate: Callable[[Evidence], tuple | None]
    study: bool = True
    reported: bool = False  # a value the paper does not give: shown, not judged
    failed_verdict: str = "check failed"  # "differs" where the claim is a sign the paper states
    quantity: str = ""  # how its rows' quantity starts, where a claim has more than one check


# ------------------------------------------------------------------------------ claims
_CLAIM_LIST = [
    Claim("P1", "gamma from the copper-laden equilibrium (h0 = 0.9057, Phi_b = 0.018)", "parameters"),
    Claim("P2", "chi from the acid-complexed equilibrium (Phi_b+ = 0.036)", "parameters"),
    Claim("P3", "permeability coefficients a, b (k_f -> H^2 as phi_s -> 0, k_f = k_f0 at phi_p0)", "parameters",
          "a, b follow from k_f0 (NOTES 1): the printed values need 4e-19, the Table says 1e-19"),
    Claim("P4", "initial gel height h0", "parameters"),
    Claim("M1", "Model I: lower alpha gives larger strain and strain rate; the deformation is stored while the gradient persists", "model1"),
    Claim("M2", "Model I: phi0 starts linear, is slightly disturbed, returns to a linear profile across gel + supernatant (alpha = 20)", "model1"),
    Claim("S1a", "Scenario 1 release time of bound copper tau_total/tau", "ch2_figure1",
          "the paper does not define tau_total; the release time scales with the release threshold and "
          "the reaction rate r (scans), and no single value of either fits 1, 2 and 5 M at once"),
    Claim("S1b", "Scenario 1 height spike ~0.1 H", "ch2_figure1",
          "the paper gives one '~0.1 H' for every molarity; without the mixing stress the spike grows with "
          "molarity, with it (prefactor 250-1000, mixing scan) the spike is ~0.1 H but s(1 M) falls"),
    Claim("S1c", "Scenario 1 average strain rate s = (h_max - h0)/(h0 t_max)", "ch2_figure1",
          "s(5 M)/s(1 M) = 4.6 needs the mixing stress (prefactor ~1900, mixing scan), s(1 M) = 0.44 needs it "
          "absent (<= ~10); nu_DP scales both rates alike, so no single parameter gives both"),
    Claim("S1d", "Scenario 1: t_max slightly later than tau_total", "ch2_figure1",
          "with the mixing stress the swelling peaks before the threshold-based tau_total"),
    Claim("S2a", "Scenario 2: s grows with R_e/R in [1, 3], linear to leading order; 10.89/tau at R_e = 3R, ~25x R_e = R",
          "ch2_figure5",
          "no scanned nu_DP or mixing prefactor reaches s(3R) = 10.89: a larger nu_DP drives R_e = 3R past the "
          "engine's cap on J (unphysical state), and the mixing stress lowers s(3R); the ratio 25 is reached only with "
          "the mixing stress in the Table's units; Stokes-Einstein scaling of xi_Cu (NOTES 5) also passes the cap on "
          "J from R_e = 2.5R"),
    Claim("S2b", "Scenario 2: decay of bound copper independent of R_e", "ap_phi_varying_R"),
    Claim("S2c", "Scenario 2: f_DP > 0 damps the elastic relaxation driven by f_el (superdiffusive swelling, subdiffusive relaxation)",
          "diffusive_force_vs_diffusiophoretic_force",
          "without the mixing stress f_DP turns negative after t_max at R_e = 2R and 3R; with it "
          "(prefactor 4000) the check passes"),
    Claim("S3a", "Scenario 3 (acid flow, dp = 0.1): s up to 19.30/tau (5 M), ~44x Scenario 1", "ch2_figure3",
          "the rate is limited by the acid supply at Z = 0 (NOTES 4): no scanned parameter reaches 19.3; "
          "a fixed-fraction inlet is already the fastest reading (the text's flux inlet gives 0.002-0.02)"),
    Claim("S3b", "Scenario 3: 1-5 M relax to the same equilibrium height; 0 M (flow only) reaches a steady "
          "equilibrium of its own, with the bound copper constant", "ch2_figure3",
          "the 0 M gel is still moving at t_end, or ends within headline.checks.s3b_differ_min of the 1-5 M height"),
    Claim("S3c", "Scenario 3: U ~ 0.1 (unitless), Peclet ~ 1e-3 in the gel", "ch2_figure3",
          "U = k_f,min dp with dp = 0.1 is set by the permeability a, b (NOTES 1)"),
    Claim("A1", "F_DP(Z) and d eps/dt(Z) at t = 0.1, 0.15, 0.25: higher acid molarity gives a larger diffusiophoretic force and strain rate",
          "app_figure2"),
    Claim("E1", "measured 1 M strain rate (experiments) ~0.4/tau, compared to our Scenario 1, 1 M", "ch2_figure1",
          "the same strain rate as S1c (1 M)"),
]
CLAIMS: dict[str, Claim] = {c.id: c for c in _CLAIM_LIST}


# ------------------------------------------------------------------------ value helpers
def format_value(x: Any, digits: int = 4) -> str:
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


def _estimate(key):
    return lambda ev: ev.estimates.get(key)


def _metric(case, key):
    return lambda ev: ev.metric(case, key)


def _spike(case):
    def value(ev):
        h_max, h0 = ev.metric(case, "h_max"), ev.metric(case, "h0")
        return None if h_max is None or h0 is None else h_max - h0

    return value


def _ratio(num, den, key="s"):
    def value(ev):
        a, b = ev.metric(num, key), ev.metric(den, key)
        if a is None or b is None or not (A.finite(a) and A.finite(b)) or b == 0:
            return None
        return a / b

    return value


def _initial_height(ev):
    """h(0) of the Model II simulations (the first one that ran)."""
    for c, m in ev.metrics.items():
        if ev.ok(c) and m.get("model") == "II":
            return m["h0"]
    return None


def _release_note(case):
    def note(ev):
        m = ev.metrics.get(case) if ev.ok(case) else None
        if not m:
            return ""
        alts = [f"{k.split('@')[1]}: {m[k]:.3g}" for k in m if k.startswith("tau_total@")]
        thr = ev.analysis["release_threshold"]
        return f"threshold {thr:g} of phi_b_total(0); other thresholds " + ", ".join(alts) if alts else ""

    return note


def _flow_case(ev):
    """The Scenario 3 case whose flow speed is shown: 1 M, or the first one of the figure that ran."""
    if ev.ok("s3_1M"):
        return "s3_1M"
    ok, _ = ev.select("ch2_figure3") if "ch2_figure3" in ev.figures else ({}, [])
    return next(iter(ok), None)


def _flow_speed(ev, case):
    return float(np.median(A.flow_speed(ev.results[case])))


def _peclet(ev, case):
    r = ev.results[case]
    return float(np.median(A.flow_speed(r))) / float(r["params"]["xi_copper"])


def _flow_note(ev, case):
    U = A.flow_speed(ev.results[case])
    return f"U ranges {U.min():.3g}-{U.max():.3g}; U = dp min_Z k_f (Eq. flow)"


def _by_param(ok: Mapping[str, Mapping[str, Any]], key: str, scale: float = 1.0) -> dict[float, str]:
    """round(param/scale) -> case name, sorted."""
    out = {}
    for c, r in ok.items():
        out[round(float(r["params"][key]) / scale, 3)] = c
    return dict(sorted(out.items()))


def _s3_rates_note(ev):
    ok, bad = ev.select("ch2_figure3")
    by_m = _by_param(ok, "acid_fraction", MOLAR)
    others = ", ".join(f"{mol:g} M: {ev.metrics[c]['s']:.3g}" for mol, c in by_m.items() if mol > 0)
    return f"all: {others}" + (f"; {'; '.join(bad)}" if bad else "")


# ------------------------------------------------------------------------------- checks
def _check_m1(ev):
    ok, bad = ev.select("model1")
    if len(ok) < 2:
        return None, "strain, strain rate vs alpha", "; ".join(bad) or "fewer than 2 alphas"
    by_alpha = _by_param(ok, "alpha")
    alphas = list(by_alpha)
    m = ev.metrics
    strain = [m[by_alpha[a]]["strain_end"] for a in alphas]
    rate = [m[by_alpha[a]]["s_rise"] for a in alphas]
    stored = [m[by_alpha[a]]["stored_fraction"] for a in alphas]
    mono = A.is_monotone(strain, increasing=False) and A.is_monotone(rate, increasing=False)
    kept = all(A.finite(x) and x >= 0.95 for x in stored)
    ours = ("alpha " + ", ".join(f"{a:g}" for a in alphas) + ": strain_end " + ", ".join(format_value(x, 3) for x in strain)
            + "; s_rise " + ", ".join(format_value(x, 3) for x in rate)
            + "; (h_end-h0)/(h_max-h0) " + ", ".join(format_value(x, 3) for x in stored))
    return (mono and kept, "strain and strain rate vs alpha", ours,
            "strain_end and s_rise strictly decreasing in alpha, and (h_end - h0)/(h_max - h0) >= 0.95 at every alpha",
            ("; ".join(bad) + "; " if bad else "") + "s_rise = strain_end / t_rise (t_rise: 90% of the rise; h(t) has no interior maximum)")


def _check_m2(ev):
    case = ev.figures["model1"]["profile_case"]
    r = ev.results.get(case)
    if not A.is_ok(r):
        return None, "phi0 linearity", f"{case}: " + ("not simulated" if r is None else f"failed ({r.get('reason')})")
    p = r["params"]
    z_end = 1.0 + float(p["alpha"])
    devs = []
    for k in range(len(r["t"])):
        prof = A.agent_profile(r, float(r["t"][k]))
        devs.append(A.linearity_deviation(prof["z"], prof["phi"], z_end, p["agent_inlet_fraction"], p["agent_outlet_fraction"]))
    devs = np.array(devs)
    tol_lin = ev.headline["checks"]["m2_linear_tol"]
    passed = devs[0] <= tol_lin and devs[-1] <= tol_lin
    ours = (f"max|phi0 - line|/phi_in: t=0 {devs[0]:.3g}, max over t {devs.max():.3g} (t = {r['t'][int(devs.argmax())]:.3g}), "
            f"t_end={r['t'][-1]:.3g} {devs[-1]:.3g}")
    return (bool(passed), f"phi0 linearity ({case})", ours,
            f"deviation from the line (0, phi_in)-(1 + alpha, phi_out) <= {tol_lin:g} at t = 0 and at t_end", "")


def _report_s1_2m(ev):
    """The 2 M strain rate: the paper gives none; reported only when it was simulated."""
    s = ev.metric("s1_2M", "s")
    if s is None or "s1_2M" not in ev.figure_cases("ch2_figure1"):
        return None
    return (None if not A.finite(s) else True, "s, 2 M", format_value(s), "reported only (the paper gives no 2 M value)", "")


def _check_s1d(ev):
    ok, bad = ev.select("ch2_figure1")
    note_bad = "; ".join(bad)
    by_m = _by_param(ok, "acid_fraction", MOLAR)
    if len(by_m) == 0:
        return None, "t_max vs tau_total", note_bad
    m = ev.metrics
    diffs = {mol: m[c]["t_max"] - m[c]["tau_total"] for mol, c in by_m.items()}
    passed = all(A.finite(d) and d > 0 for d in diffs.values())
    ours = "; ".join(f"{mol:g} M: t_max {m[c]['t_max']:.3g}, tau_total {m[c]['tau_total']:.3g}" for mol, c in by_m.items())
    thr = ev.analysis["release_threshold"]
    return passed, "t_max - tau_total", ours, f"t_max > tau_total (threshold {thr:g}) for every molarity", note_bad


def _check_s2a_linear(ev):
    chk = ev.headline["checks"]
    ok, bad = ev.select("ch2_figure5")
    note_bad = "; ".join(bad)
    by_r = _by_param(ok, "exclusion_radius_ratio")
    s = {R: ev.metrics[c]["s"] for R, c in by_r.items()}
    if len(s) < 3:
        return None, "linearity of s(R_e/R)", note_bad or "fewer than 3 radii"
    fit = A.linear_fit(list(s), list(s.values()))
    mono = A.is_monotone(list(s.values()), increasing=True)
    ours = f"R^2 = {fit['r2']:.4f}, slope {fit['slope']:.3g}/tau, intercept {fit['intercept']:.3g}; increasing: {mono}"
    return (bool(mono and fit["r2"] >= chk["s2a_min_r2"]), "linearity of s(R_e/R)", ours,
            f"s strictly increasing and R^2 of a linear fit >= {chk['s2a_min_r2']:g}", note_bad)


def _check_s2b(ev):
    chk = ev.headline["checks"]
    ok, bad = ev.select("ap_phi_varying_R")
    if len(ok) < 2:
        return None, "spread across R_e", "; ".join(bad) or "fewer than 2 radii"
    t_ref = next(iter(ok.values()))["t"]
    curves = []
    for r in ok.values():
        b = r["series"]["bound_copper"]
        curves.append(np.interp(t_ref, r["t"], b / b[0]))
    curves = np.array(curves)
    spread = float(np.max(curves.max(0) - curves.min(0)))
    return (spread <= chk["s2b_max_spread"], "spread of phi_b_total/phi_b_total(0) across R_e",
            f"max_t spread = {spread:.3g} over {len(ok)} radii", f"max over t of (max_R - min_R) <= {chk['s2b_max_spread']:g}",
            "; ".join(bad))


def _check_s2c(ev):
    chk = ev.headline["checks"]
    ok, bad = ev.select("diffusive_force_vs_diffusiophoretic_force")
    if not ok:
        return None, "f_DP and f_el after t_max", "; ".join(bad)
    parts, passed = [], True
    for c, r in sorted(ok.items(), key=lambda kv: float(kv[1]["params"]["exclusion_radius_ratio"])):
        fo = A.body_forces(r)
        t_max = ev.metrics[c]["t_max"]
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
    return (passed, "f_DP vs f_el after t_max", "; ".join(parts),
            f"f_DP > -{chk['s2c_force_floor']:g} max|f_DP| and f_el < 0 (where significant) for t > t_max, "
            "i.e. f_DP opposes the elastic restoring force",
            ("; ".join(bad) + "; " if bad else "")
            + "relaxation rate (fit of log(h - h_end)) shown for information; pi^2/4 is the slowest linear poroelastic mode at k_f = k_f0")


def _s3b_heights(ev):
    """(1-5 M end heights, the 0 M case's metrics, why not) of Scenario 3's figure."""
    ok, bad = ev.select("ch2_figure3")
    by_m = _by_param(ok, "acid_fraction", MOLAR)
    acid = [c for mol, c in by_m.items() if mol > 0]
    if not (acid and 0.0 in by_m):
        return None, None, "; ".join(bad) or "needs 0 M and at least one acid case"
    return np.array([ev.metrics[c]["h_end"] for c in acid]), ev.metrics[by_m[0.0]], "; ".join(bad)


def _check_s3b(ev):
    """1-5 M relax to the same equilibrium height."""
    chk = ev.headline["checks"]
    ends, _zero, note = _s3b_heights(ev)
    if ends is None:
        return None, "1-5 M end heights", note
    spread = float(ends.max() - ends.min())
    return (spread <= chk["s3b_equal_tol"], "1-5 M end heights",
            f"spread {spread:.3g} (mean {ends.mean():.4f})",
            f"spread of the 1-5 M end heights <= {chk['s3b_equal_tol']:g} H", note)


def _steady_rate(t, h) -> tuple[float, float]:
    """(|dh/dt| over the last 10 % of the window, a least-squares slope; the largest |dh/dt|
    of the run, from differences of the stored heights)."""
    t, h = np.asarray(t, float), np.asarray(h, float)
    last = t >= t[0] + 0.9 * (t[-1] - t[0])
    if last.sum() < 2:
        last = slice(-2, None)
    end = abs(float(np.polyfit(t[last], h[last], 1)[0]))
    peak = float(np.max(np.abs(np.diff(h) / np.diff(t)))) if len(t) > 1 else 0.0
    return end, peak


def _check_s3b_zero(ev):
    """0 M (solvent flow only) reaches a steady equilibrium, with the bound copper constant, at
    a height apart from the 1-5 M one (the paper: "reaches equilibrium where the flow induced
    stress is balanced by the gel elasticity and contractile stress by the constant bound agent
    profile"). The sign of h_end - h0 is reported for information: the text gives none."""
    chk = ev.headline["checks"]
    ends, zero, note = _s3b_heights(ev)
    if ends is None:
        return None, "0 M steady equilibrium", note
    case = zero["case"]
    r = ev.results[case]
    rate, peak = _steady_rate(r["t"], r["h"])
    bound = np.asarray(r["series"].get("bound_copper", [np.nan]), float)
    drift = float(np.max(np.abs(bound - bound[0])) / bound[0]) if bound[0] > 0 else float("nan")
    apart = float(abs(zero["h_end"] - ends.mean()))
    change = float(zero["h_end"] - zero["h0"])
    steady = rate <= chk["s3b_steady_rate"] * peak
    constant = A.finite(drift) and drift <= chk["s3b_bound_tol"]
    passed = steady and constant and apart >= chk["s3b_differ_min"]
    sign = "swells" if change > 0 else "compresses" if change < 0 else "unchanged"
    return (passed, "0 M steady equilibrium, apart from 1-5 M",
            f"|dh/dt| at t_end {rate:.2g} ({rate / peak if peak else float('nan'):.2g} of its peak {peak:.2g}); "
            f"bound copper drift {drift:.2g}; h_end(0 M) {zero['h_end']:.4f}, {apart:.3g} from the 1-5 M mean; "
            f"for information: h_end - h0 = {change:+.3g} ({sign}; the text gives no sign)",
            f"|dh/dt| over the last 10 % of the window <= {chk['s3b_steady_rate']:g} x its peak, bound copper "
            f"constant within {chk['s3b_bound_tol']:g}, |h_end(0 M) - mean h_end(1-5 M)| >= {chk['s3b_differ_min']:g} H",
            note)


def _check_a1(ev):
    """At each time the paper names (0.1, 0.15, 0.25; config analysis.profile_times), max_Z F_DP
    and the gel average of d eps/dt increase with molarity. A time no simulation stored (outside
    its window, or between its output times) is not judged on another one: the row is not
    computed, naming the time and the window."""
    ok, bad = ev.select("app_figure2")
    by_m = _by_param(ok, "acid_fraction", MOLAR)
    times = list(ev.analysis["profile_times"])
    label = "profiles at t = " + ", ".join(f"{x:g}" for x in times)
    if len(by_m) < 2:
        return None, label, "; ".join(bad) or "fewer than 2 molarities"
    parts, passed = [], True
    for when in times:
        fmax, rmax, used = [], [], set()
        for mol, c in by_m.items():
            r = ok[c]
            k = A.stored_index(r["t"], when)
            if k is None:
                t = np.asarray(r["t"], float)
                return None, label, (f"{mol:g} M: t = {when:g} lies outside the simulated window [{t[0]:g}, {t[-1]:g}]; "
                                     "not judged at another time")
            used.add(float(r["t"][k]))
            fmax.append(float(np.max(r["profiles"]["diffusiophoretic_force"][k])))
            rmax.append(float(A.gel_integral(r["profiles"]["Z"], r["profiles"]["strain_rate"][k])))  # = dh/dt
        here = A.is_monotone(fmax) and A.is_monotone(rmax)
        passed &= here
        at = "" if all(abs(u - when) <= 1e-9 * max(when, 1e-300) for u in used) else (
            " (nearest stored t = " + ", ".join(f"{u:.4g}" for u in sorted(used)) + ")")
        parts.append(f"t = {when:g}{at} ({'increasing' if here else 'not increasing'}): max_Z F_DP "
                     + ", ".join(f"{m:g} M {v:.3g}" for m, v in zip(by_m, fmax, strict=True))
                     + "; mean_Z d eps/dt " + ", ".join(f"{m:g} M {v:.3g}" for m, v in zip(by_m, rmax, strict=True)))
    return (passed, label, "; ".join(parts),
            "at every t of " + ", ".join(f"{x:g}" for x in times) + ": max_Z F_DP and the gel average of d eps/dt "
            "(= dh/dt) increase with molarity", "; ".join(bad))


# --------------------------------------------------------------------------------- rows
def _s1(molar: int) -> str:
    return f"s1_{molar}M"


ROWS: list[Number | Check] = [
    # P1-P4: parameter estimation (appendix "Determination of simulation parameters")
    Number("P1", "P1", "gamma", 6.08, "parameter", _estimate("gamma"), study=False),
    Number("P2", "P2", "chi", 3.04, "parameter", _estimate("chi"), study=False),
    Number("P3 a", "P3", "a", 1.67e-10, "parameter", _estimate("perm_a"),
           note="with k_f0 = 4e-19 m^2 (appendix; NOTES 1)", study=False),
    Number("P3 b", "P3", "b", 2.5e8, "parameter", _estimate("perm_b"), study=False),
    Number("P4", "P4", "h(0) of the Model II simulations", 0.9057, "parameter", _initial_height, study=False),
    # Model I
    Check("M1", "M1", _check_m1),
    Check("M2", "M2", _check_m2),
    # Scenario 1
    *[Number(f"S1a {m}M", "S1a", f"tau_total, {m:g} M", paper, "relative", _metric(_s1(m), "tau_total"), (_s1(m),),
             note=_release_note(_s1(m)), fit=True)
      for m, paper in ((1, 0.27), (2, 0.18), (5, 0.12))],
    *[Number(f"S1b {m}M", "S1b", f"h_max - h0, {m:g} M", 0.1, "approximate", _spike(_s1(m)), (_s1(m),))
      for m in (1, 2, 5)],
    Number("S1c 1M", "S1c", "s, 1 M", 0.44, "relative", _metric("s1_1M", "s"), ("s1_1M",), fit=True),
    Check("S1c 2M", "S1c", _report_s1_2m, study=False, reported=True),
    Number("S1c 5M", "S1c", "s, 5 M", 2.02, "relative", _metric("s1_5M", "s"), ("s1_5M",), fit=True),
    Number("S1c ratio", "S1c", "s(5 M)/s(1 M)", 2.02 / 0.44, "relative", _ratio("s1_5M", "s1_1M"), ("s1_5M", "s1_1M"),
           note="the text says 'up to three times', the abstract 'up to four times' (NOTES 7)"),
    Check("S1d", "S1d", _check_s1d),
    Number("E1", "E1", "s, 1 M (vs experiment)", 0.4, "approximate", _metric("s1_1M", "s"), ("s1_1M",),
           note="experimental value converted to tau units by the paper", fit=True),
    # Scenario 2
    Number("S2a 3R", "S2a", "s at R_e = 3R", 10.89, "relative", _metric("s2_R3.00", "s"), ("s2_R3.00",), fit=True),
    Number("S2a ratio", "S2a", "s(3R)/s(R)", 25.0, "approximate", _ratio("s2_R3.00", "s2_R1.00"), ("s2_R3.00", "s2_R1.00"),
           note="paper: '~25 times'; 10.89/0.44 = 24.8"),
    Check("S2a lin", "S2a", _check_s2a_linear),
    Check("S2b", "S2b", _check_s2b),
    Check("S2c", "S2c", _check_s2c),
    # Scenario 3
    Number("S3a 5M", "S3a", "s, 5 M flow", 19.30, "relative", _metric("s3_5M", "s"), ("s3_5M",), note=_s3_rates_note, fit=True),
    Number("S3a ratio", "S3a", "s(S3, 5 M)/s(S1, 1 M)", 19.30 / 0.44, "approximate", _ratio("s3_5M", "s1_1M"),
           ("s3_5M", "s1_1M"), note="paper: 'about 44 times'"),
    Check("S3b", "S3b", _check_s3b, quantity="1-5 M end heights"),
    Check("S3b 0 M", "S3b", _check_s3b_zero, quantity="0 M steady equilibrium"),
    Number("S3c U", "S3c", "U (median over t, {case})", 0.1, "order_log10", _flow_speed, ("s3_1M",),
           note=_flow_note, choose=_flow_case),
    Number("S3c Pe", "S3c", "Pe = U/xi_Cu ({case})", 1e-3, "order_log10", _peclet, ("s3_1M",),
           note="Pe = U H / D^(0) with D^(0) = D_Cu in the gel", choose=_flow_case),
    # appendix profiles
    Check("A1", "A1", _check_a1),
]

ENTRIES: dict[str, Number | Check] = {e.key: e for e in ROWS}


def entry(key: str) -> Number | Check:
    """The registry entry named ``key`` (read at call time)."""
    for e in ROWS:
        if e.key == key:
            return e
    raise KeyError(f"no claim entry {key!r}; known: {', '.join(e.key for e in ROWS)}")


def numbers(*, study: bool | None = None, fit: bool | None = None) -> list[Number]:
    """The registry's numbers, optionally only the fidelity study's columns or the calibration's residuals."""
    out = [e for e in ROWS if isinstance(e, Number)]  # ROWS read at call time: a test may extend it
    if study is not None:
        out = [e for e in out if e.study == study]
    if fit is not None:
        out = [e for e in out if e.fit == fit]
    return out


def checks(*, study: bool | None = None) -> list[Check]:
    out = [e for e in ROWS if isinstance(e, Check)]
    return [e for e in out if study is None or e.study == study]


def scan_targets() -> list[str]:
    """Keys of the numbers a scan (or the calibration) can target: those computed from named simulations."""
    return [n.key for n in numbers() if n.cases and n.choose is None]


def entry_for_row(row: Mapping[str, Any]) -> Number | Check | None:
    """The registry entry a headline row came from (a number by its claim and quantity, with
    any case in place of ``{case}``, else the claim's check)."""
    import re

    for n in numbers():
        pattern = re.escape(n.quantity).replace(re.escape("{case}"), r"[\w.]+")
        if n.claim == row["id"] and re.fullmatch(pattern, str(row["quantity"])):
            return n
    cands = [c for c in checks() if c.claim == row["id"]]
    if len(cands) > 1:
        cands = [c for c in cands if c.quantity and str(row["quantity"]).startswith(c.quantity)]
    return cands[0] if len(cands) == 1 else None


# The paper's Table "Simulation parameters" (+ appendix) against the options we use:
# (symbol, meaning, paper value, option key or "<option>/alpha^2", note). The estimated
# parameters take their paper values from the P1-P4 rows above (defined once).
PARAMETER_TABLE: list[tuple[str, str, float | None, str, str]] = [
    ("H", "gel height [m]", 1e-5, "gel_height_m", ""),
    ("k_f0", "bare permeability [m^2]", 1e-19, "bare_permeability_m2", "NOTES 1: the appendix uses 4e-19 to get a and b"),
    ("kB T", "thermal energy [J]", 4e-21, "thermal_energy_J", ""),
    ("v_c", "molecular volume [m^3]", 1e-29, "molecular_volume_m3", ""),
    ("pbar", "pressure scale 2 mu [Pa]", 1e5, "pressure_scale_Pa", ""),
    ("xi_+", "H+ diffusivity in the gel D_+/D", 3000.0, "xi_acid", ""),
    ("xi_Cu", "Cu2+ diffusivity in the gel D_Cu/D", 60.0, "xi_copper", ""),
    ("r", "reaction rate r~ tau", 5e4, "reaction_rate", ""),
    ("nu_DP", "diffusiophoretic mobility", 900.0, "nu_dp", "NOTES 1, 6"),
    ("gamma", "copper stress modulus (P1)", ENTRIES["P1"].paper, "gamma", "estimated"),
    ("chi", "acid stress modulus (P2)", ENTRIES["P2"].paper, "chi", "estimated"),
    ("phi*", "COO- volume fraction", 0.036, "carboxylate_fraction", ""),
    ("phi_p", "polymer volume fraction", 0.04, "polymer_fraction", ""),
    ("xi^(a)_Cu", "Cu2+ diffusivity, supernatant D^(a)_Cu/(alpha^2 D)", 1.6e-4, "supernatant_copper_diffusivity/alpha^2", "NOTES 8"),
    ("xi^(a)_+", "H+ diffusivity, supernatant D^(a)_+/(alpha^2 D)", 5.2e-3, "supernatant_acid_diffusivity/alpha^2", "NOTES 8: 3e-8 m^2/s gives 5.06e-3"),
    ("alpha", "supernatant height ratio H^(a)/H", 770.0, "alpha", ""),
    ("Gamma", "steepness of the initial acid profile", 125.0, "acid_front_steepness", ""),
    ("z_0", "position of the initial acid front", 1.05, "acid_front_position", ""),
    ("a", "permeability coefficient (P3)", ENTRIES["P3 a"].paper, "perm_a", "estimated"),
    ("b", "permeability coefficient (P3)", ENTRIES["P3 b"].paper, "perm_b", "estimated"),
    ("h0", "initial gel height (P4)", ENTRIES["P4"].paper, "initial_height", ""),
    ("kB T/(v_c pbar)", "mixing-entropy prefactor", None, "mixing_prefactor", "NOTES 2: no unitless value in the paper"),
]
