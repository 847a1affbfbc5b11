"""Every check of the claims registry can fail, and does not pass on nothing.

For each check: an input that satisfies the paper's sentence passes (``reproduced``), inputs
that violate it fail (``differs``), and an input in which the phenomenon the sentence is about
never happens is ``absent``, never passed. The inputs are synthetic result dicts (the layout
:func:`geldp.engine.io.load` returns), judged through the headline's own path
(:func:`geldp.study.headline.row_of`). Among the counter-examples: s ~ R_e^2 for S2a's
"linear to leading order" (which an R^2 criterion passed), M2 judged at t = 0 (the imposed
profile), M1's "stored" fraction of a gel still rising at t_end, and S2b, S3b passing with no
copper released.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
import wfutil

from geldp.study import claims as C
from geldp.study import headline as H

CFG = wfutil.base_config()
MOLAR = 0.006


def _result(case, t, h, params, bound=None, profiles=None, series=None):
    t = np.asarray(t, float)
    out = {"status": "ok", "case": case, "t": t, "h": np.asarray(h, float),
           "series": {"bound_copper": np.asarray(bound if bound is not None else np.exp(-20 * t), float), **(series or {})},
           "profiles": {"Z": np.linspace(0.025, 0.975, 20), **(profiles or {})},
           "params": {"model": "II", "scenario": 1, "acid_fraction": MOLAR, "exclusion_radius_ratio": 1.0,
                      "max_volume_change": 10.0, **params}, "solver_stats": {}}
    return out


def _ev(results, figures=None, checks=None):
    figs = copy.deepcopy(CFG["figures"])
    for name, cases in (figures or {}).items():
        figs[name]["cases"] = list(cases)
    headline = copy.deepcopy(CFG["headline"])
    headline["checks"].update(checks or {})
    return H.evidence(results, {}, figs, headline, CFG["analysis"])


def _outcome(key, ev):
    row = H.row_of(C.entry(key), ev)
    return row["verdict"], row


T = np.linspace(0.0, 2.0, 201)


def _spike(peak_t=0.3, height=0.1, h0=0.9057, decay=2.0, rise=2.0, t=T):
    """A swelling spike: h0 -> h0 + height at peak_t (rising as t^rise), then exp decay back."""
    h = np.where(t <= peak_t, h0 + height * (t / peak_t) ** rise, h0 + height * np.exp(-decay * (t - peak_t)))
    return h


def _flat(h0=0.9057, t=T):
    return np.full(len(t), h0)


# ------------------------------------------------------------------------------ Model I
T_MODEL1 = np.linspace(0, 20, 201)
T_AGENT = np.linspace(0, 20, 101)
T_NOMINAL = np.linspace(0, 5, 51)
T_S3 = np.linspace(0, 10, 201)


def _model1(alpha, strain_end, t_rise=1.0, t=T_MODEL1, still_rising=False, relax=False):
    grow = 1 - np.exp(-3 * t / t_rise)
    h = 1.0 + strain_end * (t / t[-1] if still_rising else grow)
    if relax:
        h = 1.0 + strain_end * grow * np.exp(-0.3 * t)
    return _result(f"model1_alpha{alpha}", t, h, {"model": "I", "alpha": float(alpha)})


def test_m1_order():
    good = {f"model1_alpha{a}": _model1(a, 0.5 / a ** 0.5) for a in (10, 20, 80)}
    assert _outcome("M1", _ev(good, {"model1": list(good)}))[0] == C.REPRODUCED
    bad = dict(good, model1_alpha80=_model1(80, 0.4))  # a larger strain at a larger alpha
    assert _outcome("M1", _ev(bad, {"model1": list(bad)}))[0] == C.DIFFERS
    none = {f"model1_alpha{a}": _model1(a, 0.0) for a in (10, 20, 80)}
    assert _outcome("M1", _ev(none, {"model1": list(none)}))[0] == C.ABSENT


def test_m1_limit_permanent_and_steady():
    good = {f"model1_alpha{a}": _model1(a, 0.1 / a ** 0.5) for a in (10, 20)}
    assert _outcome("M1 limit", _ev(good, {"model1": list(good)}))[0] == C.REPRODUCED
    relaxing = {f"model1_alpha{a}": _model1(a, 0.1, relax=True) for a in (10, 20)}
    assert _outcome("M1 limit", _ev(relaxing, {"model1": list(relaxing)}))[0] == C.DIFFERS
    # still rising at t_end: its "stored" share is 1, and the runs cannot tell (not passed)
    rising = {f"model1_alpha{a}": _model1(a, 0.1, still_rising=True) for a in (10, 20)}
    assert _outcome("M1 limit", _ev(rising, {"model1": list(rising)}))[0] == C.NOT_COMPUTED


def _agent(bump, where=0.9, alpha=20.0, n_sup=30, t=T_AGENT, swell=0.0):
    """Model I agent profiles: the line phi_in (1 - z/(1 + alpha)) plus ``bump(t)`` x a dip of unit
    depth centred at z = where (lab frame); the gel swells to 1 + swell."""
    Z = np.linspace(0.025, 0.975, 20)
    J = np.ones((len(t), len(Z))) * (1.0 + swell * (1 - np.exp(-t)))[:, None]
    zg = np.cumsum(J * 0.05, axis=1) - 0.5 * J * 0.05
    h = zg[:, -1] + 0.5 * J[:, -1] * 0.05
    zs = h[:, None] + np.geomspace(0.05, alpha, n_sup)[None, :]

    def phi(z, k):
        return 0.018 * (1 - z / (1 + alpha)) - 0.018 * bump(t[k]) * np.exp(-((z - where) / 0.2) ** 2)

    free = np.array([phi(zg[k], k) * J[k] for k in range(len(t))])
    sup = np.array([phi(zs[k], k) for k in range(len(t))])
    r = _result("model1_alpha20", t, h, {"model": "I", "alpha": alpha, "agent_inlet_fraction": 0.018,
                                         "agent_outlet_fraction": 0.0},
                profiles={"Z": Z, "J": J, "free_copper": free, "supernatant_copper": sup, "z_supernatant": zs})
    return {"model1_alpha20": r}


def _slight(t):
    return 0.05 * np.exp(-((t - 1.0) / 0.5) ** 2)  # 5 % of phi_in around t = 1, gone by t_end


def test_m2_slightly_disturbed_then_linear():
    assert _outcome("M2", _ev(_agent(_slight)))[0] == C.REPRODUCED
    # stays disturbed: never recovers the line
    assert _outcome("M2", _ev(_agent(lambda t: 0.05 * (1 - np.exp(-t)))))[0] == C.DIFFERS
    # not slight: half of phi_in
    assert _outcome("M2", _ev(_agent(lambda t: 10 * _slight(t))))[0] == C.DIFFERS
    # never disturbed (the old criterion judged t = 0, the imposed line, and passed this)
    assert _outcome("M2", _ev(_agent(lambda t: 0.0 * t)))[0] == C.ABSENT


def test_m2_dilution_near_the_interface():
    assert _outcome("M2 dilution", _ev(_agent(_slight, where=0.9)))[0] == C.REPRODUCED
    assert _outcome("M2 dilution", _ev(_agent(lambda t: -_slight(t), where=0.9)))[0] == C.DIFFERS  # an excess
    assert _outcome("M2 dilution", _ev(_agent(_slight, where=0.1)))[0] == C.DIFFERS  # deep in the gel


def _nominal(curv, t=T_NOMINAL):
    """Phi0(Z) in the gel: the line plus curv(t) Z (1 - Z) below it (convex for curv > 0); J grows."""
    Z = np.linspace(0.025, 0.975, 20)
    base = 0.018 * (1 - 0.05 * Z)
    free = np.array([base - 0.018 * curv(tk) * Z * (1 - Z) for tk in t])
    J = 1.0 + 0.1 * (1 - np.exp(-t))[:, None] * np.ones((1, len(Z)))
    return {"model1_alpha20": _result("model1_alpha20", t, 1.0 + 0.1 * (1 - np.exp(-t)), {"model": "I", "alpha": 20.0},
                                      profiles={"Z": Z, "free_copper": free, "J": J})}


def test_m3_convexity_pronounced():
    assert _outcome("M3", _ev(_nominal(lambda t: 0.2 * (1 - np.exp(-t)))))[0] == C.REPRODUCED
    assert _outcome("M3", _ev(_nominal(lambda t: -0.2 * (1 - np.exp(-t)))))[0] == C.DIFFERS  # concave
    assert _outcome("M3", _ev(_nominal(lambda t: 0.2 * np.exp(-t))))[0] == C.DIFFERS  # it flattens


# --------------------------------------------------------------------------- Scenario 1
def _s1(peaks, taus, spikes=(0.1, 0.1, 0.1), back=True):
    out = {}
    for mol, peak_t, tau, spike in zip((1, 2, 5), peaks, taus, spikes, strict=True):
        bound = np.exp(-np.log(100) * T / tau)  # 1 % left at tau
        h = _spike(peak_t, spike, decay=4.0 if back else 0.0)
        out[f"s1_{mol}M"] = _result(f"s1_{mol}M", T, h, {"acid_fraction": MOLAR * mol}, bound=bound)
    return out


def test_s1d_slightly_later():
    assert _outcome("S1d", _ev(_s1((0.3, 0.2, 0.13), (0.27, 0.18, 0.12))))[0] == C.REPRODUCED
    assert _outcome("S1d", _ev(_s1((0.2, 0.15, 0.1), (0.27, 0.18, 0.12))))[0] == C.DIFFERS  # before the release
    assert _outcome("S1d", _ev(_s1((0.9, 0.9, 0.9), (0.27, 0.18, 0.12))))[0] == C.DIFFERS  # far later
    none = _s1((0.3, 0.2, 0.13), (0.27, 0.18, 0.12))
    for r in none.values():
        r["series"]["bound_copper"] = np.full(len(T), 0.018)
    assert _outcome("S1d", _ev(none))[0] == C.ABSENT


def _s2(values, back=True):
    out = {}
    for R, s in values.items():
        peak_t = 0.3
        out[f"s2_R{R:.2f}"] = _result(f"s2_R{R:.2f}", T, _spike(peak_t, s * 0.9057 * peak_t, decay=4.0 if back else 0.3),
                                      {"scenario": 2, "exclusion_radius_ratio": R})
    return out


def test_s1e_back_to_h0():
    figs = {"ch2_figure5": ["s2_R1.00", "s2_R2.00"]}
    good = {**_s1((0.3, 0.2, 0.13), (0.27, 0.18, 0.12)), **_s2({1.0: 0.4, 2.0: 1.0})}
    assert _outcome("S1e", _ev(good, figs))[0] == C.REPRODUCED
    stays = dict(good)
    t = T
    stays["s1_1M"] = _result("s1_1M", t, np.where(t < 0.3, 0.9057 + 0.1 * t / 0.3, 0.9557), {"acid_fraction": MOLAR})
    assert _outcome("S1e", _ev(stays, figs))[0] == C.DIFFERS  # steady, swollen


def test_a_row_whose_runs_cannot_tell_gets_the_cause_its_longer_window_measures():
    """A gel still relaxing at t_end with most of its spike left: S1e cannot tell (not computed,
    though every run ran); its long_window counterfactual (the same case at t_end = 10) is tried
    by the same criterion and is the row's cause: back at h0 tells it, still swollen does not."""
    figs = {"ch2_figure5": ["s2_R1.00", "s2_R3.00"]}
    results = {**_s1((0.3, 0.2, 0.13), (0.27, 0.18, 0.12)), **_s2({1.0: 0.4, 3.0: 1.0})}
    slow = _spike(peak_t=0.3, height=1.0, decay=0.2)  # 0.7 of its spike left at t = 2, falling fast
    results["s2_R3.00"] = _result("s2_R3.00", T, slow, {"scenario": 2, "exclusion_radius_ratio": 3.0})
    ev = _ev(results, figs)
    assert _outcome("S1e", ev)[0] == C.NOT_COMPUTED and "too short to tell" in _outcome("S1e", ev)[1]["note"]
    t10 = np.linspace(0.0, 10.0, 201)
    for late, verdict, cause in ((_spike(peak_t=0.3, height=1.0, decay=0.9, t=t10), C.REPRODUCED, "told by a window of t_end = 10"),
                                 (np.where(t10 < 0.3, 0.9057 + t10 / 0.3, 1.9057), C.DIFFERS, "none of the choices")):
        run = {"s2_R3.00": _result("s2_R3.00", t10, late, {"scenario": 2, "exclusion_radius_ratio": 3.0, "t_end": 10.0})}
        cfs = H.counterfactual_evidence(results, {"long_window": run}, {}, ev.figures, ev.headline, ev.analysis)
        (row,) = H.judge(ev, counterfactuals=cfs, entries=[C.entry("S1e")])
        assert row["verdict"] == C.NOT_COMPUTED, row
        assert [t["verdict"] for t in row["causes"] if t.get("counterfactual") == "long_window"] == [verdict], row
        assert row["cause"].startswith(cause), row["cause"]


RADII = (1.0, 1.5, 2.0, 2.5, 3.0)


@pytest.mark.parametrize("law,outcome", [(lambda R: 5.2 * R - 4.8, C.REPRODUCED),    # linear, the paper's 0.44 -> 10.89
                                         (lambda R: 0.44 * R ** 2, C.DIFFERS),         # quadratic: R^2 of a line 0.98
                                         (lambda R: 0.44 * R ** 1.9, C.DIFFERS),
                                         (lambda R: 0.5 + 10 / (1 + np.exp(-6 * (R - 2))), C.DIFFERS)])  # S-shaped
def test_s2a_linear_to_leading_order(law, outcome):
    ev = _ev(_s2({R: law(R) for R in RADII}), {"ch2_figure5": [f"s2_R{R:.2f}" for R in RADII]})
    verdict, row = _outcome("S2a lin", ev)
    assert verdict == outcome, row


def test_s2a_linearity_of_r_squared_was_not_enough():
    """The counter-example of the old criterion: s ~ R_e^2 has R^2 = 0.98 for a line over these radii."""
    from geldp.study import analysis as A

    assert A.linear_fit(list(RADII), [R ** 2 for R in RADII])["r2"] > 0.95
    assert A.leading_order_ratio(list(RADII), [R ** 2 for R in RADII]) == pytest.approx(0.25, rel=0.05)


def test_s2d_swelling_strain_grows_with_r_e():
    figs = {"ch2_figure5": ["s2_R1.00", "s2_R2.00", "s2_R3.00"]}
    assert _outcome("S2d", _ev(_s2({1.0: 0.4, 2.0: 2.0, 3.0: 8.0}), figs))[0] == C.REPRODUCED
    assert _outcome("S2d", _ev(_s2({1.0: 0.4, 2.0: 0.2, 3.0: 8.0}), figs))[0] == C.DIFFERS


def test_s2b_independent_decay_and_no_pass_without_release():
    figs = {"ap_phi_varying_R": ["s2_R1.00", "s2_R2.00"]}
    same = _s2({1.0: 0.4, 2.0: 1.0})
    assert _outcome("S2b", _ev(same, figs))[0] == C.REPRODUCED
    apart = copy.deepcopy(same)
    apart["s2_R2.00"]["series"]["bound_copper"] = np.exp(-5 * T)
    assert _outcome("S2b", _ev(apart, figs))[0] == C.DIFFERS
    none = copy.deepcopy(same)
    for r in none.values():
        r["series"]["bound_copper"] = np.full(len(T), 0.018)  # as_printed: nothing released, all curves alike
    assert _outcome("S2b", _ev(none, figs))[0] == C.ABSENT


def _forces(fdp_after, fel_after, R=1.0):
    peak_t = 0.3
    r = _s2({R: 0.4})[f"s2_R{R:.2f}"]
    after = T > peak_t
    fdp = np.where(after, fdp_after, 1.0)
    fel = np.where(after, fel_after, -0.5)
    n = len(r["profiles"]["Z"])
    r["profiles"].update(diffusiophoretic_force=np.repeat(fdp[:, None], n, axis=1),
                         elastic_force=np.repeat(fel[:, None], n, axis=1))
    return {f"s2_R{R:.2f}": r}


def test_s2c_f_dp_damps_f_el_restores():
    figs = {"diffusive_force_vs_diffusiophoretic_force": ["s2_R1.00"]}
    assert _outcome("S2c", _ev(_forces(0.1, -0.5), figs))[0] == C.REPRODUCED
    assert _outcome("S2c", _ev(_forces(-0.3, -0.5), figs))[0] == C.DIFFERS  # f_DP turns negative
    assert _outcome("S2c", _ev(_forces(0.1, 0.5), figs))[0] == C.DIFFERS   # f_el does not restore


def test_s2e_f_el_predominates():
    figs = {"diffusive_force_vs_diffusiophoretic_force": ["s2_R1.00"]}
    assert _outcome("S2e", _ev(_forces(0.1, -0.5), figs))[0] == C.REPRODUCED
    assert _outcome("S2e", _ev(_forces(0.9, -0.5), figs))[0] == C.DIFFERS  # f_DP outweighs it


def test_superdiffusive_swelling_subdiffusive_relaxation():
    figs = {"ch2_figure1": ["s1_1M"]}

    def one(rise, decay):
        return {"s1_1M": _result("s1_1M", T, _spike(0.3, 0.1, rise=rise, decay=decay), {})}

    assert _outcome("SD S1", _ev(one(2.0, 1.5), figs))[0] == C.REPRODUCED
    assert _outcome("SD S1", _ev(one(0.5, 1.5), figs))[0] == C.DIFFERS  # a diffusive t^(1/2) rise
    assert _outcome("SD S1", _ev(one(2.0, 8.0), figs))[0] == C.DIFFERS  # relaxes faster than pi^2/4
    assert _outcome("SD S1", _ev({"s1_1M": _result("s1_1M", T, _flat(), {})}, figs))[0] == C.ABSENT


# --------------------------------------------------------------------------- Scenario 3
def _s3(ends, transient=0.1, t=T_S3, zero_bound=None):
    out = {}
    for mol, end in zip((0, 1, 2, 5), ends, strict=True):
        settle = 1 - np.exp(-3 * t)
        spike = transient * (t / 0.05) * np.exp(1 - t / 0.05) if mol else 0 * t
        h = 0.9057 + (end - 0.9057) * settle + spike
        bound = np.full(len(t), 0.018) if mol == 0 else 0.018 * np.exp(-50 * t)
        if mol == 0 and zero_bound is not None:
            bound = zero_bound(t)
        out[f"s3_{mol}M"] = _result(f"s3_{mol}M", t, h, {"scenario": 3, "acid_fraction": MOLAR * mol}, bound=bound)
    return out


def test_s3b_one_equilibrium_height():
    assert _outcome("S3b", _ev(_s3((0.944, 0.942, 0.942, 0.942))))[0] == C.REPRODUCED
    # the 0 M gel apart from 1-5 M (what the inverted check of the past wanted): fails
    assert _outcome("S3b", _ev(_s3((0.90, 0.942, 0.942, 0.942))))[0] == C.DIFFERS
    # the 0 M bound copper changes
    drift = _s3((0.944, 0.942, 0.942, 0.942), zero_bound=lambda t: 0.018 * (1 - 0.01 * t / 10))
    assert _outcome("S3b", _ev(drift))[0] == C.DIFFERS
    # no transient swelling under acid flow (as_printed): absent, not passed
    assert _outcome("S3b", _ev(_s3((0.944, 0.942, 0.942, 0.942), transient=0.0)))[0] == C.ABSENT
    # a window too short to see the gels steady: cannot tell
    short = _s3((0.944, 0.942, 0.942, 0.942), t=np.linspace(0, 0.5, 51))
    assert _outcome("S3b", _ev(short))[0] == C.NOT_COMPUTED


def test_s3d_scenario_3_releases_faster():
    s3 = _s3((0.944, 0.942, 0.942, 0.942))
    s1 = _s1((0.3, 0.2, 0.13), (0.27, 0.18, 0.12))
    assert _outcome("S3d", _ev({**s3, **s1}))[0] == C.REPRODUCED
    slow = copy.deepcopy(s3)
    for m in (1, 2, 5):
        slow[f"s3_{m}M"]["series"]["bound_copper"] = 0.018 * np.exp(-0.5 * slow[f"s3_{m}M"]["t"])
    assert _outcome("S3d", _ev({**slow, **s1}))[0] in (C.DIFFERS, C.ABSENT)


# ------------------------------------------------------------------------------ numbers
def test_a_number_of_a_phenomenon_that_did_not_occur_is_absent():
    """No copper released: tau_total is undefined, the row is absent (not 'not computed', which
    is a failed run); no swelling: the spike and s are absent."""
    none = {"s1_1M": _result("s1_1M", T, _flat(), {}, bound=np.full(len(T), 0.018))}
    ev = _ev(none)
    assert _outcome("S1a 1M", ev)[0] == C.ABSENT and "no copper is released" in _outcome("S1a 1M", ev)[1]["note"]
    assert _outcome("S1b 1M", ev)[0] == C.ABSENT and _outcome("S1c 1M", ev)[0] == C.ABSENT
    failed = {"s1_1M": {"status": "failed", "case": "s1_1M", "reason": "step-size collapse"}}
    assert _outcome("S1a 1M", _ev(failed))[0] == C.NOT_COMPUTED


def test_fitted_numbers_are_counted_apart():
    good = _s1((0.3, 0.2, 0.13), (0.27, 0.18, 0.12))
    rows = {r["key"]: r for r in H.judge(_ev(good), fitted_numbers=True, fitted_options=("perm_b",),
                                        entries=[C.entry(k) for k in ("S1a 1M", "S1c ratio", "S1b 1M", "P3 b")])}
    assert rows["S1a 1M"]["verdict"] == H.FITTED and "fitted to this number" in rows["S1a 1M"]["note"]
    assert rows["S1c ratio"]["verdict"] == H.FITTED  # a ratio of two fit targets
    assert rows["S1b 1M"]["verdict"] != H.FITTED      # not a fit target: a prediction
    plain = {r["key"]: r for r in H.judge(_ev(good), entries=[C.entry("S1a 1M")])}
    assert plain["S1a 1M"]["verdict"] in (H.REPRODUCED, H.DIFFERS)


def test_marginal_verdicts_say_what_flips_them():
    """A number inside the last tenth of its band is marked; so is a check that an analysis
    choice within its stated range flips."""
    s1 = _s1((0.3, 0.2, 0.13), (0.27, 0.18, 0.12), spikes=(0.128, 0.1, 0.1))  # +28 % of a +-30 % band
    results = s1
    ev = _ev(results)
    variants = H.analysis_variants(results, {}, ev.figures, ev.headline, ev.analysis)
    rows = {r["key"]: r for r in H.judge(ev, variants, entries=[C.entry("S1b 1M"), C.entry("S1b 2M")])}
    assert "last 10% of its band" in rows["S1b 1M"]["marginal"] and rows["S1b 2M"]["marginal"] == ""


def test_a_number_a_choice_was_picked_for_is_fitted():
    """The physical reading keeps no mixing stress because s(1 M) then matches 0.44 (the open
    point's matched_keys): under it S1c 1M and E1 are fitted, not predicted; a reading with the
    mixing stress on predicts them."""
    from geldp.engine.parameters import Parameters
    from geldp.study import fidelity as F

    good = _s1((0.3, 0.2, 0.13), (0.27, 0.18, 0.12))
    default = Parameters().as_dict()
    entries = [C.entry(k) for k in ("S1c 1M", "E1", "S1c 5M")]
    rows = {r["key"]: r for r in H.judge(_ev(good), entries=entries, matched=F.matched_rows(default, default))}
    assert rows["S1c 1M"]["verdict"] == rows["E1"]["verdict"] == H.FITTED and rows["S1c 5M"]["verdict"] != H.FITTED
    mixing = Parameters({"mixing_prefactor": 4000.0}).as_dict()
    assert F.matched_rows(mixing, default) == {}


def test_the_physical_reading_counts_its_matched_numbers_as_fitted():
    """The pipeline's headline job with the physical reading's estimation options (none: every
    default) and with the calibrated reading's mixing stress: the first marks S1c 1M and E1
    fitted, the second does not."""
    from geldp.pipeline import jobs

    assert {"S1c 1M", "E1"} <= set(jobs._matched([]))
    assert jobs._matched(["mixing_prefactor=3998.63"]) == {}
