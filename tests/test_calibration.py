"""The joint calibration (geldp.study.calibration): fast checks on small grids (< 30 s in all)."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from geldp.engine.cases import case_parameters
from geldp.engine.model import GelDiffusiophoresisPDE
from geldp.study import claims
from geldp.study import headline as H
from geldp.study.calibration import fit as F
from geldp.study.calibration import forward as FW
from geldp.study.calibration import problem as P
from geldp.study.calibration import report as R
from geldp.study.calibration import targets as C
from geldp.study.calibration import verdict as V
from geldp.study.runs import run

TRUTH = {"mixing_prefactor": 500.0, "perm_scale": 2.0, "nu_dp": 2500.0, "release_threshold": 0.05}
IDS = ["S1a 1M", "S1a 5M", "S1c 1M", "S1c 5M", "S2a 3R", "S3a 5M"]
# Recovery tolerances in the fit coordinates x (log for c, nu, thr; log(1 + m/10) for m).
# nu_dp and the threshold are pinned tightly; m and c only through a combination (their
# correlation is -0.99: with exact data the chi^2 valley along dx_c ~ -0.75 dx_m is flat
# to ~1e-5 over dx_m ~ 0.1), hence the looser bounds for them.
TOL_X = {"mixing_prefactor": 0.15, "perm_scale": 0.10, "nu_dp": 0.02, "release_threshold": 0.01}
GRID = "all16"  # 12 cells flag early boundary layers of Scenario 3 as grid-scale structure
WINDOW = {"t_end": 0.6, "n_output": 61}
TARGETS = C.make_targets()  # the schema's tolerances
BY_ID = TARGETS.by_id


def test_targets_are_the_registry_numbers_marked_fit():
    keys = [n.key for n in claims.numbers(fit=True)]
    assert TARGETS.ids == keys
    assert {"S1a 1M", "S1a 2M", "S1a 5M", "S1c 1M", "S1c 5M", "E1", "S2a 3R", "S3a 5M"} == set(keys)
    assert BY_ID["E1"].sigma == pytest.approx(math.log1p(0.30)) and BY_ID["S2a 3R"].sigma == pytest.approx(math.log1p(0.10))
    assert [t.id for t in TARGETS if t.metric == "tau"] == ["S1a 1M", "S1a 2M", "S1a 5M"]
    # the config's tolerances are used, passed in (no module-level setting changes)
    assert C.make_targets({"relative": 0.2}).all[0].tol == 0.2 and TARGETS.all[0].tol == 0.1


def test_readings_compose_from_the_fidelity_registry():
    assert C.reading_options("inlet_flux+scale_copper") == {"inlet_condition": "flux", "scale_copper_diffusivity": True}
    assert C.is_flux("inlet_flux") and not C.is_flux("scale_copper_gel")
    assert C.flux_twin("inlet_flux+scale_copper", C.DEFAULT_READINGS) == "scale_copper"
    assert C.flux_twin("inlet_flux", C.DEFAULT_READINGS) == "default"
    with pytest.raises(KeyError):
        C.reading_options("default+nonsense")


def test_variable_transforms_round_trip():
    for v in C.VARIABLES:
        for val in (v.lo, v.table if v.table > 0 else v.lo, v.hi):
            assert v.from_x(v.to_x(val)) == pytest.approx(val, rel=1e-12, abs=1e-12)
        assert v.x_lo < v.x_hi


def test_perm_scale_is_exactly_kf_times_c_and_keeps_the_dp_velocity():
    """perm_b -> c perm_b (perm_a fixed) is k_f -> c k_f; with local-permeability nu_DP,
    nu_DP k_f (the DP velocity) is unchanged."""
    c = 3.7
    base = case_parameters("s1_1M", {"n_gel": 8, "n_supernatant": 8, **C.engine_overrides(
        {"mixing_prefactor": 0.0, "perm_scale": 1.0, "nu_dp": 900.0})})
    scaled = case_parameters("s1_1M", {"n_gel": 8, "n_supernatant": 8, **C.engine_overrides(
        {"mixing_prefactor": 0.0, "perm_scale": c, "nu_dp": 900.0})})
    assert scaled.perm_a == base.perm_a
    m0, m1 = GelDiffusiophoresisPDE(base), GelDiffusiophoresisPDE(scaled)
    y = m0.initial_vector()
    d0 = m0.rhs(0.0, y, detail=True)[1]
    d1 = m1.rhs(0.0, y, detail=True)[1]
    np.testing.assert_allclose(d1["permeability"], c * d0["permeability"], rtol=1e-14)
    np.testing.assert_allclose(d1["nu"] * d1["permeability"], d0["nu"] * d0["permeability"], rtol=1e-12)


def test_time_unit_reading_is_the_kf_scale_reading_at_c_nu():
    """Rates xi, r, D^(a) divided by c with times in the paper's tau == engine at (c, c nu)."""
    c, nu = 4.0, 600.0
    opts = {"n_gel": 8, "n_supernatant": 16, "profiles": "none", "store_trajectory": False, "mixing_prefactor": 300.0,
            "n_output": 21}
    rb = run("s1_5M", {**opts, "xi_copper": 60 / c, "xi_acid": 3000 / c, "reaction_rate": 5e4 / c,
                       "supernatant_copper_diffusivity": 100 / c, "supernatant_acid_diffusivity": 3000 / c,
                       "nu_dp": nu, "t_end": 0.3 * c}).result
    eq = C.time_unit_equivalent(c, nu)
    ra = run("s1_5M", {**opts, **C.engine_overrides({"mixing_prefactor": 300.0, **eq}), "t_end": 0.3}).result
    np.testing.assert_allclose(rb.t / c, ra.t, rtol=1e-12)
    np.testing.assert_allclose(rb.h, ra.h, rtol=1e-9, atol=1e-12)


def test_numbers_are_evaluated_as_the_headline_evaluates_them():
    """The slim run summary of the calibration gives the headline's own value (claims registry,
    headline rows) for a fitted number, at any release threshold."""
    fw = FW.Forward(grid="tiny", window={"t_end": 0.6, "n_output": 61})
    sim = {"mixing_prefactor": 300.0, "perm_scale": 1.0, "nu_dp": 1500.0}
    summ = fw.predict(["s1_1M"], {}, sim)["s1_1M"]
    full = run("s1_1M", fw.overrides("s1_1M", {}, sim)).as_dict()
    for thr in (0.01, 0.05):
        analysis = {**C.BASE_ANALYSIS, "release_threshold": thr}
        ev = H.evidence({"s1_1M": full}, {}, {}, {"tolerance": C.DEFAULT_TOLERANCE, "checks": C.DEFAULT_CHECKS},
                        analysis)
        for key in ("S1a 1M", "S1c 1M", "E1"):
            ours, _ = claims.entry(key).evaluate(ev)
            assert P.metric_value(summ, BY_ID[key], thr) == pytest.approx(ours, rel=1e-12)


def test_failure_barrier_exceeds_every_regular_residual():
    t = BY_ID["S3a 5M"]
    params = {"model": "II", "scenario": 3, "acid_fraction": 0.03}

    def summary(h_peak):
        return {"ok": True, "status": "ok", "case": "s3_5M", "t": np.array([0.0, 0.5, 1.0]),
                "h": np.array([1.0, h_peak, 1.0]), "series": {"bound_copper": np.array([1.0, 0.5, 0.0])}, "params": params}

    failed = {"ok": False, "status": "failed", "t_fail": 0.5}
    tiny, huge = summary(1.0 + 1e-30), summary(1e30)
    assert P.residual(failed, t, 0.01) > abs(P.residual(tiny, t, 0.01))
    assert P.residual(failed, t, 0.01) > abs(P.residual(huge, t, 0.01))
    earlier = {"ok": False, "status": "failed", "t_fail": 0.1}
    assert P.residual(earlier, t, 0.01) > P.residual(failed, t, 0.01)  # graded: pushes back out


def test_cache_shares_scenario1_runs_across_readings():
    fw = FW.Forward(grid="tiny", window={"t_end": 0.05, "n_output": 6})
    sim = {"mixing_prefactor": 0.0, "perm_scale": 1.0, "nu_dp": 900.0}
    for rd in C.DEFAULT_READINGS:
        fw.predict(["s1_1M"], C.reading_options(rd), sim)
    assert fw.n_runs == 1 and fw.n_hits == len(C.DEFAULT_READINGS) - 1


def _fake_study(ours_by_reading):
    """A minimal study result: one fit per reading with the given values of the fitted numbers."""
    vals = {"mixing_prefactor": 4000.0, "perm_scale": 0.8, "nu_dp": 3400.0, "release_threshold": 0.06}
    fits, preds, unc = {}, {}, {}
    for rd, ours in ours_by_reading.items():
        rows = {t.id: {"ours": ours[t.id], "paper": t.paper, "tol": t.tol, "fitted": True,
                       "within": P.within(ours[t.id], t.paper, t.tol),
                       "r": math.log(ours[t.id] / t.paper) / t.sigma} for t in TARGETS}
        cost = 0.5 * sum(r["r"] ** 2 for r in rows.values())
        fits[rd] = [{"cost": cost, "values": vals, "residuals": {k: r["r"] for k, r in rows.items()}}]
        preds[rd] = {"rows": rows, "cost": cost}
        unc[rd] = {"reduced_chi2": 2 * cost / 4}
    best = min(fits, key=lambda r: fits[r][0]["cost"])
    s1 = {"cost": 0.1}
    return {"fits": fits, "predictions": preds, "uncertainty": unc, "best_reading": best, "loo": {},
            "heldout": copy.deepcopy(preds), "heldout_fits": [s1], "readings": {rd: {} for rd in fits},
            "targets": [t.__dict__ for t in TARGETS]}


def test_verdict_and_residual_bookkeeping():
    """r = log(ours/paper)/log(1 + tol); 'within' is the headline's |ours/paper - 1| <= tol; the
    verdict says yes only when one reading has every number within, and names the misses."""
    paper = {t.id: t.paper for t in TARGETS}
    t = BY_ID["S2a 3R"]
    assert P.within(t.paper * 1.099, t.paper, t.tol) and not P.within(t.paper * 1.101, t.paper, t.tol)
    # one reading 12 % over on S2a, one 20 % under on S3a: no reading reproduces everything
    off = {**paper, "S2a 3R": paper["S2a 3R"] * 1.12}
    res = _fake_study({"scale_copper": off, "default": {**paper, "S3a 5M": paper["S3a 5M"] * 0.8}})
    text = V.verdict(res)
    assert text.startswith("**No.**") and "S2a 3R" in text and "+12.0%" in text and "S3a 5M" in text
    assert "Every reading misses" in text and "other" not in text  # no reading fits: none is "the other"
    alone = V.verdict(_fake_study({"default": off}))
    assert "It misses at least one number: `default`" in alone and "other" not in alone
    rows = {r["number"]: r for r in R.residual_rows(res, "scale_copper")}
    assert rows["S2a 3R"]["r"] == pytest.approx(math.log(1.12) / math.log(1.1))
    assert not rows["S2a 3R"]["within"] and rows["S1c 1M"]["within"]
    res = _fake_study({"scale_copper_gel": {**paper, "S3a 5M": paper["S3a 5M"] * 0.95}, "scale_copper": off})
    text = V.verdict(res)
    assert text.startswith("**Yes") and "scale_copper_gel" in text
    assert "Every other reading misses at least one number: `scale_copper`" in text
    assert [r["within_tol"] for r in R.readings_rows(res)] == [f"{len(TARGETS)}/{len(TARGETS)}",
                                                                f"{len(TARGETS) - 1}/{len(TARGETS)}"]


def test_calibration_recovers_known_constants_from_synthetic_numbers():
    """'Paper numbers' made by the engine at TRUTH; the fit from the engine default
    must return TRUTH within TOL_X and reproduce every number."""
    fw = FW.Forward(grid=GRID, window=WINDOW)
    paper = F.synthetic_targets(fw, "default", TRUTH, TARGETS, IDS)
    assert all(math.isfinite(v) and v > 0 for v in paper.values())
    prob = P.Problem(fw, "default", TARGETS, IDS, paper_values=paper)
    f = F.fit(prob, F.STARTS[0], max_nfev=40)  # from the engine default (0, 1, 900)
    for name, tol in TOL_X.items():
        v = C.VAR[name]
        assert abs(v.to_x(f.values[name]) - v.to_x(TRUTH[name])) < tol, (name, f.values[name], TRUTH[name])
    assert 2 * f.cost < 1e-3
    assert fw.n_runs < 400
    assert not f.failed_cases


# --- the study as a graph of parts (one Snakemake job each) --------------------------------
FULL = {"readings": list(C.DEFAULT_READINGS), "grid": "coarse", "starts": 4, "n_profile": 3, "m_max_relaxed": 64000}


@pytest.mark.parametrize("cfg", [FULL, {**FULL, "readings": ["default"], "starts": 1},
                                 {**FULL, "readings": ["inlet_flux", "scale_copper"], "starts": 2}])
def test_the_parts_form_a_graph_each_after_what_it_needs(cfg):
    from geldp.study.calibration import study as S

    names = S.names(cfg)
    assert len(names) == len(set(names))
    seen = set()
    for name in names:
        assert set(S.needs(name, cfg)) <= seen, name  # a part comes after every part it reads
        assert all(S.stage(n) <= S.stage(name) for n in S.needs(name, cfg)), name
        seen.add(name)
    assert names[-1] == "audit" and set(S.needs("audit", cfg)) == {n for n in names if S.kind(n) in S.COARSE}
    fixed = [rd for rd in cfg["readings"] if not C.is_flux(rd)]
    assert sum(n.startswith("fit/") for n in names) == len(fixed) * cfg["starts"]
    assert [n for n in names if n.startswith("reading/")] == [f"reading/{rd}" for rd in cfg["readings"]]
    # the parts at the best reading read every reading's optimum (the best is known only then)
    assert set(S.needs("profile/nu_dp", cfg)) == {f"reading/{rd}" for rd in cfg["readings"]}
    assert S.needs(f"reading/{fixed[0]}", cfg) == [f"fit/{fixed[0]}/{k}" for k in range(cfg["starts"])]


def test_runs_handed_to_another_part_are_the_same_runs():
    """A part's runs, written as JSON and read back by another part, serve its requests for the
    same full option set: no run repeated, the same numbers."""
    import json

    window = {"t_end": 0.05, "n_output": 6}
    sim = {"mixing_prefactor": 0.0, "perm_scale": 1.0, "nu_dp": 900.0}
    first = FW.Forward(grid="tiny", window=window)
    ran = first.predict(["s1_1M", "s3_1M"], C.reading_options("default"), sim)
    second = FW.Forward(grid="tiny", window=window)
    second.load(json.loads(json.dumps(first.export())))
    got = second.predict(["s1_1M", "s3_1M"], C.reading_options("default"), sim)
    assert second.n_runs == 0 and second.n_hits == 2
    for case in ran:
        assert np.array_equal(got[case]["h"], ran[case]["h"]) and got[case]["s"] == ran[case]["s"]
        assert np.array_equal(got[case]["series"]["bound_copper"], ran[case]["series"]["bound_copper"])
    other = FW.Forward(grid="tiny", window=window)
    other.load(first.export())
    other.predict(["s1_1M"], C.reading_options("default"), {**sim, "nu_dp": 901.0})  # another option set: a run
    assert other.n_runs == 1
