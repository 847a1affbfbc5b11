"""The numerics of the performance studies (geldp.study.benchmarking, geldp.study.scaling): GCI,
errors, equal-error comparison, the sweep's order, slopes (small, synthetic)."""

import math

import numpy as np
import pytest

from geldp.study import benchmarking as B


# ----------------------------------------------------------------------------- GCI
def test_gci_recovers_known_order_and_limit():
    # f(N) = f_inf + C h^p with h = 1/N, p = 2: exact Richardson extrapolation
    f_inf, C, p = 1.25, 3.0, 2.0
    f = {n: f_inf + C * (1.0 / n) ** p for n in (16, 32, 64)}
    res = B.gci(f[64], f[32], f[16], ratio=2.0)
    assert res["order"] == pytest.approx(p, rel=1e-12)
    assert res["extrapolated"] == pytest.approx(f_inf, rel=1e-12)
    # GCI_fine = 1.25 |e21/f1| / (r^p - 1)
    e21 = (f[32] - f[64]) / f[64]
    assert res["gci_fine"] == pytest.approx(1.25 * abs(e21) / 3.0)
    assert res["asymptotic_ratio"] == pytest.approx(1.0, rel=1e-2)  # f2/f1 ~ 1
    assert res["oscillatory"] == 0.0


def test_gci_first_order_ratio_three():
    f = {n: 2.0 - 0.5 / n for n in (9, 27, 81)}
    res = B.gci(f[81], f[27], f[9], ratio=3.0)
    assert res["order"] == pytest.approx(1.0)
    assert res["extrapolated"] == pytest.approx(2.0)


def test_gci_degenerate_cases():
    # identical solutions: no order
    assert math.isnan(B.observed_order(1.0, 1.0, 1.0, 2.0))
    assert math.isnan(B.gci(1.0, 1.0, 1.0, 2.0)["gci_fine"])
    # diverging (coarse difference smaller than fine): p < 0, no GCI
    res = B.gci(1.0, 1.1, 1.15, 2.0)
    assert res["order"] < 0 and math.isnan(res["gci_fine"])
    # oscillatory convergence is flagged
    assert B.gci(1.0, 1.01, 0.97, 2.0)["oscillatory"] == 1.0


# ----------------------------------------------------------------------------- errors, work-precision
def test_max_error_same_and_different_times():
    t = np.linspace(0, 1, 11)
    assert B.max_error(t, t**2, t, t**2 + 0.001 * t) == pytest.approx(0.001)
    t_ref = np.linspace(0, 1, 101)
    assert B.max_error(t, 2 * t, t_ref, 2 * t_ref) == pytest.approx(0.0, abs=1e-14)


def test_fastest_within():
    rows = [
        {"solver": "cvode", "error": 5e-4, "integrator_s": 0.2, "status": "ok"},
        {"solver": "cvode", "error": 2e-3, "integrator_s": 0.05, "status": "ok"},   # misses the target
        {"solver": "cvode", "error": 1e-5, "integrator_s": 0.4, "status": "ok"},
        {"solver": "scipy_bdf", "error": 9e-4, "integrator_s": 0.9, "status": "ok"},
        {"solver": "scipy_bdf", "error": 1e-4, "integrator_s": 0.1, "status": "out of time"},  # failed: ignored
        {"solver": "dense", "error": float("nan"), "integrator_s": 0.01, "status": "ok"},
    ]
    best = B.fastest_within(rows, 1e-3)
    assert best["cvode"]["integrator_s"] == 0.2
    assert best["scipy_bdf"]["integrator_s"] == 0.9
    assert "dense" not in best


def test_sweep_skips_only_settings_dominated_by_a_run_out_of_time():
    settings = B.sweep_settings([64, 16, 32], [1e-4, 1e-3, 1e-5])
    assert settings[:3] == [(16, 1e-3), (16, 1e-4), (16, 1e-5)]  # least demanding first
    assert len(settings) == 9
    failed = [(16, 1e-4)]
    # a finer grid and/or a tighter tolerance than a run out of time: skipped
    assert B.dominating_failure(16, 1e-5, failed) == (16, 1e-4)
    assert B.dominating_failure(32, 1e-4, failed) == (16, 1e-4)
    assert B.dominating_failure(64, 1e-6, failed) == (16, 1e-4)
    # less demanding in either direction: still run
    assert B.dominating_failure(16, 1e-3, failed) is None
    assert B.dominating_failure(64, 1e-3, failed) is None
    assert B.dominating_failure(8, 1e-6, failed) is None
    assert B.dominating_failure(64, 1e-6, []) is None
    # a sweep in this order, with a run time that grows with grid and tolerance: the skipped
    # settings are exactly those that would have run out of time too
    cost = {s: s[0] / s[1] for s in settings}  # grows with n and 1/rtol
    budget = 32 / 1e-4
    ran_out, skipped = [], []
    for s in settings:
        if B.dominating_failure(*s, ran_out):
            skipped.append(s)
        elif cost[s] > budget:
            ran_out.append(s)
    assert skipped and set(skipped) | set(ran_out) == {s for s in settings if cost[s] > budget}
    assert ran_out == [(16, 1e-5), (64, 1e-4)]  # the frontier was run, the rest skipped
    assert skipped == [(32, 1e-5), (64, 1e-5)]


def test_pareto_and_extrapolate():
    assert B.extrapolate(2.0, 1e-3, 2.0) == pytest.approx(4000.0)


def test_grid_and_tolerance_options_match_the_defaults():
    from geldp.engine.parameters import OPTIONS

    g = B.grid_options(32)
    assert g["n_gel"] == OPTIONS["n_gel"].default and g["n_supernatant"] == OPTIONS["n_supernatant"].default
    assert g["supernatant_first_cell"] == pytest.approx(OPTIONS["supernatant_first_cell"].default)
    tol = B.tolerance_options(OPTIONS["rtol"].default)
    assert tol["atol"] == pytest.approx(OPTIONS["atol"].default)


def test_case_quantities_model_ii_and_model_i():
    t = np.linspace(0, 2, 201)
    h = 1.0 + 0.1 * t * np.exp(-t / 0.3)  # maximum at t = 0.3
    q = B.case_quantities(t, h, "II")
    assert q["t_max"] == pytest.approx(0.3, abs=2e-3)
    assert q["s"] == pytest.approx((q["h_max"] - 1.0) / 0.3, rel=1e-2)
    rise = 1.0 + 0.05 * (1 - np.exp(-t / 0.2))
    q1 = B.case_quantities(t, rise, "I")
    assert q1["t_max"] == pytest.approx(0.2 * math.log(10), rel=2e-2)  # t at 90 % of the rise


def test_scaling_slopes_find_where_growth_stops_being_linear():
    import pandas as pd

    from geldp.study.scaling import summary as scaling_summary

    n = np.array([16, 32, 64, 128, 256])
    linear = 1e-3 * n
    steep = np.where(n > 64, 1e-3 * 64 * (n / 64) ** 3, 1e-3 * n)  # cubic beyond N = 64
    assert B.loglog_slope(n, linear) == pytest.approx(1.0)
    assert B.local_slopes(n, steep) == pytest.approx([1, 1, 3, 3])
    assert np.isnan(B.loglog_slope([16], [1.0]))
    rows = [{"axis": "n_gel", "value": v, "solver": s, "status": "ok", "integrator_s": t, "steps": 100}
            for s, ts in (("cvode", linear), ("scipy_bdf", steep)) for v, t in zip(n, ts, strict=True)]
    rows.append({"axis": "n_gel", "value": 512, "solver": "cvode", "status": "out-of-time", "integrator_s": np.nan,
                 "steps": np.nan})
    out = scaling_summary(pd.DataFrame(rows)).set_index("solver")
    assert out.loc["cvode", "first steeper than 1.5"] == "none" and out.loc["cvode", "points ok"] == "5/6"
    assert out.loc["scipy_bdf", "first steeper than 1.5"].startswith("64 -> 128")
    assert out.loc["scipy_bdf", "slope (upper half)"] == pytest.approx(3.0)
