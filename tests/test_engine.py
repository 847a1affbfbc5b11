"""Verification of the simulation engine (issue 2).  Every test can fail."""

from __future__ import annotations

import numpy as np
import pytest

from geldp.engine.cases import CASES, case_parameters
from geldp.engine.model import GelDiffusiophoresisPDE
from geldp.engine.parameters import OPTIONS, ParameterError, Parameters
from geldp.engine.simulation import simulate
from geldp.engine.solver import SimulationError


def poroelastic_series(t: np.ndarray, eps: float, nterms: int = 400) -> np.ndarray:
    """u(1, t) of u_t = u_ZZ, u(0) = 0, u_Z(1) = eps, u(Z, 0) = 0 (separation of variables)."""
    n = np.arange(nterms)[:, None]
    k = (2 * n + 1) * np.pi / 2
    return eps * (1 - np.sum(2 / k**2 * np.exp(-(k**2) * t[None, :]), axis=0))


# --- parameters (P1-P4) ---------------------------------------------------------------
def test_parameter_estimation_matches_printed_digits():
    p = Parameters()
    # gamma = 6.0855 prints as 6.08 when truncated to the paper's digits
    assert abs(p.gamma - 6.08) < 0.01 and int(p.gamma * 100) == 608
    assert abs(p.chi - 3.04) < 0.01 and int(p.chi * 100) == 304
    assert f"{p.perm_a:.3g}" == "1.67e-10"
    assert f"{p.perm_b:.2g}" == "2.5e+08"
    assert p.mixing_prefactor == 0.0 and p.mixing_prefactor_table_units == pytest.approx(4000.0)
    assert Parameters({"mixing_prefactor": "auto"}).mixing_prefactor == pytest.approx(4000.0)
    assert set(p.estimated) >= {"gamma", "chi", "perm_a", "perm_b"}


def test_permeability_limits():
    model = GelDiffusiophoresisPDE(Parameters())
    p = model.params
    assert model.permeability(np.array([p.polymer_fraction]))[0] == pytest.approx(1.0, rel=1e-9)
    # k_f -> H^2 / k_f0 = b as phi_s -> 0 (Stokes limit)
    assert model.permeability(np.array([1e-14]))[0] == pytest.approx(p.perm_b, rel=1e-3)


def test_estimation_follows_inputs():
    # the Table's k_f0 = 1e-19 changes b but not the product a*b (tanh ~ linear)
    p = Parameters({"bare_permeability_m2": 1e-19})
    assert p.perm_b == pytest.approx(1e9)
    assert p.perm_a * p.perm_b == pytest.approx(Parameters().perm_a * Parameters().perm_b, rel=1e-6)


@pytest.mark.parametrize(
    "overrides, fragment",
    [
        ({"nonsense": 1}, "unknown option 'nonsense'"),
        ({"rtol": 0.5}, "rtol=0.5 is outside its range"),
        ({"n_gel": "abc"}, "cannot read 'abc' as an integer"),
        ({"nu_dp_mode": "magic"}, "nu_dp_mode='magic' is not one of"),
        ({"alpha": -3}, "alpha=-3.0 is outside its range"),
        ({"polymer_fraction": 0.5, "initial_height": 0.5}, "solid fraction"),
        ({"profiles": "all,none"}, "profiles: 'all' stands alone, not in a list"),
        ({"profiles": "J,banana"}, "profiles: unknown profile 'banana'"),
    ],
)
def test_bad_parameters_are_named(overrides, fragment):
    with pytest.raises(ParameterError, match=fragment.replace("(", r"\(").replace("[", r"\[")):
        Parameters(overrides)


def test_every_option_documented():
    for opt in OPTIONS.values():
        assert len(opt.meaning) > 10, opt.key
        if opt.default is not None:
            assert opt.parse(opt.default) == opt.default


# --- (a) pure poroelastic limit ------------------------------------------------------------
def test_poroelastic_step_matches_series_and_decay_rate():
    eps = 0.005
    r = simulate(case_parameters("verify_poroelastic", {"top_stress": eps, "n_gel": 64, "rtol": 1e-9, "atol": 1e-13}))
    assert np.max(np.abs((r.h - 1) - poroelastic_series(r.t, eps))) < 5e-3 * eps
    J_top = float(r.model.top_J(0.0))
    sel = (r.t > 0.8) & (r.t < 1.6)
    rate = -np.polyfit(r.t[sel], np.log((J_top - 1) - (r.h[sel] - 1)), 1)[0]
    assert rate == pytest.approx(np.pi**2 / 4, rel=0.02)


# --- (b) small-strain limit: error vs the linear equation shrinks like strain^2 -----------
def test_small_strain_error_scales_quadratically():
    errors = []
    for eps in (0.02, 0.01):
        r = simulate(case_parameters("verify_poroelastic", {"top_stress": eps, "n_gel": 64, "rtol": 1e-9, "atol": 1e-13}))
        errors.append(np.max(np.abs((r.h - 1) - poroelastic_series(r.t, eps))))
    order = np.log2(errors[0] / errors[1])
    assert 1.8 < order < 2.2, errors


# --- (c) conservation ----------------------------------------------------------------------
@pytest.mark.parametrize("case", ["s1_1M", "s1_5M", "s2_R2.00", "s3_2M"])
def test_total_copper_and_acid_conserved(case):
    r = simulate(case_parameters(case))
    for key in ("copper_total", "acid_total"):
        total = r.series[key]
        if key == "acid_total":
            total = total - r.series["acid_net_inflow"]  # Scenario 3 feeds acid through Z = 0
        scale = max(abs(r.series[key]).max(), 1e-12)
        assert np.max(np.abs(total - total[0])) / scale < 1e-6, key


def test_fixed_domain_reading_is_not_exactly_conservative():
    """NOTES 9: the paper's fixed supernatant [1, 2] leaks copper of order phi*du."""
    r = simulate(case_parameters("s1_5M", {"supernatant_domain": "fixed"}))
    drift = np.ptp(r.series["copper_total"]) / r.series["copper_total"][0]
    assert drift > 1e-6


# --- (d) initial and final heights ---------------------------------------------------------
def test_initial_height_and_return_to_h0():
    # the return is slow (algebraic, copper diffusing into the supernatant): 1.1e-2 at
    # t = 2, 9e-4 at 4, 6e-5 at 15
    r = simulate(case_parameters("s1_1M", {"t_end": 15.0, "n_output": 61}))
    assert r.h[0] == pytest.approx(0.9057, abs=1e-12)
    assert r.h.max() > r.h[0] + 1e-3  # there is a transient swelling
    assert abs(r.h[-1] - 0.9057) < 1e-4
    assert r.series["bound_copper"][-1] < 1e-6 * r.series["bound_copper"][0]


# --- (e) Model I relaxes to the steady linear profile --------------------------------------
def test_model1_relaxes_to_linear_profile():
    r = simulate(case_parameters("model1_alpha20", {"t_end": 60.0}))
    model, y = r.model, r.states[-1]
    p = model.params
    # true fraction against the line through (z = 0, phi_in) and (z = 1 + alpha, phi_out),
    # lab frame (gel cell centres at z = Z + u(Z))
    assert np.max(np.abs(lab_profile(model, y) - linear_at(model, y))) < 1e-4 * p.agent_inlet_fraction
    assert r.h[-1] > 1.01  # the deformation is stored while the gradient persists (M1)
    # M2: the linear profile is slightly disturbed on the way, then recovered
    deviations = [np.max(np.abs(lab_profile(model, y_k) - linear_at(model, y_k))) for y_k in r.states]
    assert max(deviations) > 10 * deviations[-1]
    assert max(deviations) < 0.01 * p.agent_inlet_fraction


def lab_profile(model, y):
    gel = model.split(y)[0]
    return np.concatenate([gel[:, 1] / gel[:, 0], model.supernatant_fractions(y)[:, 0]])


def linear_at(model, y):
    gel = model.split(y)[0]
    J = gel[:, 0]
    u_faces = np.concatenate([[0.0], np.cumsum(J) * model.dZ]) - np.arange(model.N + 1) * model.dZ
    z = np.concatenate([model.Z + 0.5 * (u_faces[1:] + u_faces[:-1]), model.cell_centres(y[model.i_height])])
    p = model.params
    return p.agent_inlet_fraction + (p.agent_outlet_fraction - p.agent_inlet_fraction) * z / (1.0 + p.alpha)


# --- (f) grid convergence ------------------------------------------------------------------
def test_grid_convergence_order():
    heights = []
    for n in (12, 24, 48, 96):
        r = simulate(case_parameters("s1_2M", {"n_gel": n, "n_supernatant": 2 * n,
                                               "supernatant_first_cell": 4.0 / n, "rtol": 1e-8, "atol": 1e-12}))
        heights.append(r.h)
    e = [np.max(np.abs(h - heights[-1])) for h in heights[:-1]]
    order = np.log2(e[1] / e[2])
    assert order > 1.5, e


# --- well-posedness monitor --------------------------------------------------------------
def test_ill_posed_reading_is_detected_with_time_and_cause():
    with pytest.raises(SimulationError) as info:
        simulate(case_parameters("s2_R3.00", {"nu_dp_mode": "constant"}))
    err = info.value
    assert err.cause == "parabolicity"
    assert 0 < err.t < 2.0
    assert "loss of parabolicity at t =" in str(err)


def test_runaway_caught_by_grid_scale_check_without_parabolicity_check():
    """With the parabolicity check off, the ill-posed constant-nu_DP reading (here with the
    mixing stress, which slows the runaway) grows a one-cell spike that the grid-scale
    detector names: cause 'oscillation', nothing else."""
    with pytest.raises(SimulationError) as info:
        simulate(case_parameters("s2_R2.75", {"nu_dp_mode": "constant", "check_parabolicity": False, "n_gel": 24,
                                              "mixing_prefactor": 4000.0, "max_volume_change": 1e6}))
    assert info.value.cause == "oscillation" and info.value.category == "ill-posed"
    assert "grid-scale structure in J persisting at t =" in str(info.value)


def test_swelling_runaway_is_an_unphysical_state():
    """Stokes-Einstein scaling of xi_Cu at R_e = 3R (NOTES 5) swells one cell without bound:
    the J bound max_volume_change stops it as an unphysical state, nothing else."""
    with pytest.raises(SimulationError) as info:
        simulate(case_parameters("s2_R3.00", {"scale_copper_diffusivity": True, "n_gel": 16}))
    assert info.value.cause == "J>max" and info.value.category == "unphysical state"
    assert "J = " in str(info.value) and "> max_volume_change = 10" in str(info.value)


def test_wall_clock_budget_stops_cleanly():
    with pytest.raises(SimulationError) as info:
        simulate(case_parameters("s1_1M", {"max_wall_time": 0.01, "rtol": 1e-10, "atol": 1e-14}))
    assert info.value.cause == "out-of-time" and "wall-clock budget" in str(info.value)


def test_parabolicity_margin_positive_for_defaults():
    r = simulate(case_parameters("s1_1M"))
    assert np.nanmin(r.series["parabolicity_margin"]) > 0


def test_oscillation_indicator_flags_sawtooth():
    model = GelDiffusiophoresisPDE(Parameters())
    y = model.initial_vector()
    assert model.oscillation(y) == 0.0
    gel = model.split(y)[0]
    gel[:, 0] += 1e-3 * (-1.0) ** np.arange(model.N)
    assert model.oscillation(y) == pytest.approx(2.0)
    gel[:, 0] = model.params.initial_height
    gel[10, 0] += 1e-2  # one-cell spike
    assert model.oscillation(y) == pytest.approx(2.0)
    gel[:, 0] = 1.0 + 0.05 * np.sin(np.pi * model.Z)  # resolved profile
    assert model.oscillation(y) < 0.2


# --- solvers agree ----------------------------------------------------------------------------
def test_cvode_and_scipy_bdf_agree():
    a = simulate(case_parameters("s1_5M", {"t_end": 0.5}))
    b = simulate(case_parameters("s1_5M", {"t_end": 0.5, "solver": "scipy_bdf"}))
    assert np.max(np.abs(a.h - b.h)) < 2e-4


def test_strain_rate_profiles_are_smooth():
    """d eps/dt(Z) from the stored states has no cell-to-cell noise (Fig. app_figure2)."""
    r = simulate(case_parameters("s1_5M", {"t_end": 0.3}))
    for tau in (0.1, 0.15, 0.25):
        rate = r.rates["strain_rate"][np.argmin(abs(r.t - tau))]
        d2 = np.abs(np.diff(rate, 2)).max()
        assert d2 < 0.05 * np.abs(rate).max(), tau


def test_evolution_rate_matches_compact_rhs():
    """The py-pde interface (evolution_rate on a FieldCollection) is the same model."""
    model = GelDiffusiophoresisPDE(case_parameters("s1_1M"))
    state = model.get_initial_state()
    state.data[2, model.N - 3 :] = 1e-3  # some acid in the gel
    rate = model.evolution_rate(state)
    y = model.pack(state.data)
    dy = model.rhs(0.0, y)
    gel_rate = model.split(dy)[0]
    np.testing.assert_allclose(rate.data[:, : model.N], gel_rate.T, rtol=1e-12, atol=1e-12)


def test_explicit_solver_steps_as_py_pde_numpy_backend():
    """The 'explicit' solver (CompactEulerSolver, the right-hand side on the field data)
    gives bit for bit the states of py-pde's own EulerSolver on the PDE's evolution_rate."""
    from pde.solvers import EulerSolver

    from geldp.engine.solver import CompactEulerSolver

    model = GelDiffusiophoresisPDE(case_parameters("s1_1M"))
    finals = []
    for solver in (CompactEulerSolver(model), EulerSolver(model, adaptive=False, backend="numpy")):
        state = model.get_initial_state()
        solver.make_stepper(state, dt=1e-7)(state, 0.0, 2e-5)  # 200 steps
        finals.append(state.data.copy())
    assert np.isfinite(finals[0]).all() and not np.array_equal(finals[0], model.get_initial_state().data)
    np.testing.assert_array_equal(finals[0], finals[1])


def test_all_paper_cases_resolve():
    for name, case in CASES.items():
        case_parameters(name)  # validates
        assert case.description


def test_each_kernel_is_compiled_once():
    """Every call of a compiled kernel, from Python (CVODE's read-only state, scipy's
    writable one, the post-processing) and from inside the Jacobian kernel, has the same
    argument types: one compilation per kernel (each costs seconds with a cold numba
    cache). Run in a fresh process, so that nothing else in this session has compiled.
    The parameter and flag records come as one-element arrays: numba types a record scalar
    passed from Python in Python (about 4.5 us a record and call, more than the right-hand
    side's own work), an array in C (0.5 us)."""
    import subprocess
    import sys

    code = """
from geldp.engine import kernel
from geldp.engine.cases import case_parameters
from geldp.engine.simulation import simulate
for case, sets in [("model1_alpha80", {}), ("s3_5M", {}), ("s1_1M", {"solver": "scipy_bdf"})]:
    simulate(case_parameters(case, {"t_end": 0.05, **sets}))
for name in ("rhs_kernel", "banded_jacobian_kernel", "margin_kernel", "monitor_kernel"):
    signatures = getattr(kernel, name).signatures
    records = {type(t).__name__ for sig in signatures for t in sig[1:3]}
    print(name, len(signatures), ",".join(sorted(records)))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    counts = {name: rest for name, *rest in map(str.split, out.stdout.splitlines())}
    assert counts == {k: ["1", "Array"] for k in ("rhs_kernel", "banded_jacobian_kernel", "margin_kernel",
                                                   "monitor_kernel")}, out.stdout


def test_every_solver_choice_is_a_registered_solver():
    """The option's choices are the registry's names (geldp.engine.solver.SOLVERS), each making a
    py-pde solver: adding a solver is one entry there."""
    from pde.solvers.base import SolverBase

    from geldp.engine.model import GelDiffusiophoresisPDE
    from geldp.engine.solver import SOLVERS

    assert tuple(OPTIONS["solver"].choices) == tuple(SOLVERS)
    params = case_parameters("s1_1M", {"n_gel": 8, "n_supernatant": 8})
    for name, make in SOLVERS.items():
        assert isinstance(make(GelDiffusiophoresisPDE(params), params), SolverBase), name
