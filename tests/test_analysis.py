"""Unit tests of geldp.study.analysis and geldp.study.headline on synthetic data with known answers."""

import math

import h5py
import numpy as np
import pytest

from geldp.engine.io import load
from geldp.study import analysis as A
from geldp.study import claims as C
from geldp.study import headline as R


def test_peak_refines_parabola_between_samples():
    t = np.linspace(0.0, 1.0, 11)  # spacing 0.1; true maximum at 0.43
    y = 2.0 - 5.0 * (t - 0.43) ** 2
    t_max, y_max = A.peak(t, y)
    assert t_max == pytest.approx(0.43, abs=1e-12)
    assert y_max == pytest.approx(2.0, abs=1e-12)
    t_raw, _ = A.peak(t, y, refine=False)
    assert t_raw == pytest.approx(0.4)


def test_peak_at_the_end_is_not_extrapolated():
    t = np.linspace(0, 1, 5)
    assert A.peak(t, t**2) == (1.0, 1.0)


def test_strain_rate_definition():
    t = np.linspace(0.0, 2.0, 201)
    h0, hmax, tmax = 0.9, 1.0, 0.5
    h = h0 + (hmax - h0) * np.exp(-((t - tmax) ** 2) / 0.01)
    h[0] = h0
    m = A.strain_rate(t, h)
    assert m["t_max"] == pytest.approx(tmax, abs=1e-3)
    assert m["s"] == pytest.approx((hmax - h0) / (h0 * tmax), rel=1e-3)
    flat = A.strain_rate(t, np.full_like(t, 0.9))
    assert math.isnan(flat["s"])


def test_release_time_exponential_decay():
    t = np.linspace(0.0, 1.0, 1001)
    b = 0.018 * np.exp(-10.0 * t)
    # phi_b = thr * phi_b(0) at t = -ln(thr)/10
    for thr in (0.01, 0.1, 0.5):
        assert A.release_time(t, b, thr) == pytest.approx(-math.log(thr) / 10.0, abs=2e-4)
    assert math.isnan(A.release_time(t, np.full_like(t, 0.018), 0.01))
    with pytest.raises(ValueError):
        A.release_time(t, b, 1.5)


def test_first_crossing_interpolates_linearly():
    t = np.array([0.0, 1.0, 2.0])
    y = np.array([1.0, 0.6, 0.2])
    assert A.first_crossing_below(t, y, 0.4) == pytest.approx(1.5)
    assert A.first_crossing_above(t, -y, -0.4) == pytest.approx(1.5)


def test_rise_time():
    t = np.linspace(0, 5, 5001)
    h = 1.0 + 0.1 * (1 - np.exp(-2.0 * t))
    # 90 % of (h_end - h0): 1 - exp(-2 t) = 0.9 (h_end is at t = 5, close to the asymptote)
    frac_end = 1 - math.exp(-10.0)
    assert A.rise_time(t, h, 0.9) == pytest.approx(-math.log(1 - 0.9 * frac_end) / 2.0, abs=1e-3)


def test_linear_fit_exact_and_noisy():
    x = np.array([1.0, 1.5, 2.0, 2.5, 3.0])
    fit = A.linear_fit(x, 3.0 * x - 1.0)
    assert fit["slope"] == pytest.approx(3.0)
    assert fit["intercept"] == pytest.approx(-1.0)
    assert fit["r2"] == pytest.approx(1.0)
    quad = A.linear_fit(x, x**4)
    assert quad["r2"] < 0.99


def test_monotone():
    assert A.is_monotone([3, 2, 1], increasing=False)
    assert not A.is_monotone([3, 3, 1], increasing=False)
    assert A.is_monotone([3, 3, 1], increasing=False, strict=False)
    assert not A.is_monotone([1, float("nan"), 3])


def test_gel_integral_and_body_forces():
    N = 50
    Z = (np.arange(N) + 0.5) / N
    assert A.gel_integral(Z, np.ones(N)) == pytest.approx(1.0)
    assert A.gel_integral(Z, Z) == pytest.approx(0.5)
    # f_el = int (1/2) d(J - 1/J)/dZ dZ = (1/2)[(J - 1/J)]_0^1 for J = 1 + 0.1 Z
    J = 1.0 + 0.1 * Z
    g = np.gradient(0.5 * (J - 1 / J), Z)
    exact = 0.5 * ((1.1 - 1 / 1.1) - 0.0)
    result = {"t": np.array([0.0, 1.0]),
              "profiles": {"Z": Z, "diffusiophoretic_force": np.vstack([np.ones(N), -np.ones(N)]),
                           "elastic_force": np.vstack([g, g])}}
    fo = A.body_forces(result)
    assert fo["f_dp"] == pytest.approx([1.0, -1.0])
    assert fo["f_el"] == pytest.approx([exact, exact], rel=1e-3)


def test_lab_heights_integrate_J():
    N = 10
    Z = (np.arange(N) + 0.5) / N
    J = np.full(N, 1.2)
    assert A.lab_heights(Z, J) == pytest.approx(1.2 * Z)
    assert A.lab_heights(Z, J)[-1] + 0.5 * 1.2 / N == pytest.approx(1.2)


def test_linearity_deviation():
    z = np.linspace(0, 21, 50)
    line = 0.018 * (1 - z / 21)
    assert A.linearity_deviation(z, line, 21, 0.018, 0.0) == pytest.approx(0.0, abs=1e-15)
    bumped = line + 0.0018 * np.sin(np.pi * z / 21)
    assert A.linearity_deviation(z, bumped, 21, 0.018, 0.0) == pytest.approx(0.1, rel=1e-2)


def test_relaxation_rate_of_exponential():
    t = np.linspace(0, 3, 3001)
    h = 0.9 + 0.05 * np.exp(-4.0 * t)
    h[-1] = 0.9  # the end value is the relaxed height
    assert A.relaxation_rate(t, h, 0.1) == pytest.approx(4.0, rel=1e-3)


def _fake_result(case, t, h, bound, params):
    N = 8
    Z = (np.arange(N) + 0.5) / N
    nt = len(t)
    return {"status": "ok", "case": case, "t": t, "h": h, "params": params,
            "series": {"bound_copper": bound, "parabolicity_margin": np.ones(nt)},
            "profiles": {"Z": Z, "J": np.ones((nt, N)), "free_copper": np.zeros((nt, N)),
                         "bound_copper": np.zeros((nt, N)), "strain_rate": np.zeros((nt, N)),
                         "diffusiophoretic_force": np.zeros((nt, N)), "elastic_force": np.zeros((nt, N))},
            "solver_stats": {}}


def test_case_metrics_model2_and_failed():
    t = np.linspace(0, 1, 101)
    h = 0.9 + 0.09 * np.exp(-((t - 0.3) ** 2) / 0.005)
    h[0] = 0.9
    b = 0.018 * np.exp(-20 * t)
    r = _fake_result("s1_1M", t, h, b, {"model": "II", "scenario": 1, "acid_fraction": 0.006})
    m = A.case_metrics(r, {"release_threshold": 0.1, "release_thresholds_extra": [0.5]})
    assert m["status"] == "ok"
    assert m["t_max"] == pytest.approx(0.3, abs=2e-3)
    assert m["tau_total"] == pytest.approx(math.log(10) / 20, abs=1e-3)
    assert m["tau_total@0.5"] == pytest.approx(math.log(2) / 20, abs=1e-3)
    failed = A.case_metrics({"status": "failed", "case": "x", "reason": "ill-posed"}, {"release_threshold": 0.1})
    assert failed == {"case": "x", "status": "failed", "reason": "ill-posed"}


def test_load_result_reads_failure_marker(tmp_path):
    from geldp.engine.io import CorruptResultError, save_marker
    from geldp.engine.solver import SimulationError

    path = tmp_path / "m.h5"
    params = {"nu_dp_mode": "constant", "n_gel": 32}  # every resolved option, in a real marker
    save_marker(path, "s2_R3.00", {"nu_dp_mode": "constant"}, SimulationError("loss of parabolicity", 0.13, "parabolicity"),
                params=params)
    r = load(path)
    assert r["status"] == "failed" and r["reason"] == "loss of parabolicity" and r["case"] == "s2_R3.00"
    assert r["category"] == "ill-posed" and r["overrides"] == {"nu_dp_mode": "constant"} and r["params"] == params
    assert not A.is_ok(r)
    # a marker made by hand (no content digest) is not trusted
    forged = tmp_path / "forged.h5"
    with h5py.File(forged, "w") as f:
        f.attrs["status"] = '"failed"'
        f.attrs["reason"] = '"x"'
        f.attrs["case"] = '"s2_R3.00"'
        f.attrs["category"] = '"ill-posed"'
    with pytest.raises(CorruptResultError, match="digest"):
        load(forged)


def test_numeric_verdicts():
    row = R.numeric_row("S1c", "s, 1 M", 0.44, 0.46, 0.10)
    assert row["verdict"] == R.REPRODUCED and row["rel_diff"] == pytest.approx(0.02 / 0.44)
    row = R.numeric_row("S1c", "s, 1 M", 0.44, 0.05, 0.10)
    assert row["verdict"] == R.DIFFERS
    row = R.numeric_row("S3c", "Pe", 1e-3, 3e-3, 0.5, "log10")
    assert row["verdict"] == R.REPRODUCED
    row = R.numeric_row("S3c", "Pe", 1e-3, 5e-2, 0.5, "log10")
    assert row["verdict"] == R.DIFFERS
    assert R.numeric_row("E1", "s", 0.4, None, 0.3)["verdict"] == R.NOT_COMPUTED


def test_parameter_rows_estimates():
    from geldp.engine.parameters import Parameters

    rows = {r["symbol"]: r for r in R.parameter_rows(Parameters().as_dict())}
    assert rows["gamma"]["ours"] == pytest.approx(6.08, rel=2e-3)
    assert rows["xi^(a)_Cu"]["ours"] == pytest.approx(100 / 770**2)


def _notes_ids():
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    for notes in (root.parent / "shared" / "paper" / "NOTES.md", root / "shared" / "paper" / "NOTES.md"):
        if notes.exists():
            return list(dict.fromkeys(re.findall(r"^\| ([A-Z]\d[a-d]?) \|", notes.read_text(), flags=re.M)))
    return None


def test_claims_registry_is_the_notes_table():
    """The registry has exactly the claims of ../shared/paper/NOTES.md, in its order, each with
    at least one headline row, and every row's claim is registered."""
    ids = _notes_ids()
    if ids is None:
        pytest.skip("../shared/paper/NOTES.md not found next to the repository")
    assert [c for c in C.CLAIMS if C.CLAIMS[c].in_notes] == ids  # NOTES' claims, in its order
    assert {e.claim for e in C.ROWS} == set(C.CLAIMS)  # every claim has a row, every row a claim
    assert sorted(C.PAPER_ORDER) == sorted(C.CLAIMS)  # the reproduction document's order has each once
    keys = [e.key for e in C.ROWS]
    assert len(keys) == len(set(keys))
