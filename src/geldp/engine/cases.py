"""The named cases: every simulation the paper shows, plus verification cases.

A case is a set of option overrides on top of the defaults (``geldp options``).
Time windows and the Model I alpha values other than 20 and 770 are not given in
the paper (NOTES 10); the choices here are documented in each description. A window is
long enough when the claims about a case's end state can be told from it: Model I and
Scenario 3 end steady (|dh/dt| over the last tenth of the window at most 1 % of its peak,
the headline's ``steady_rate``) under every reading that runs them: t_end = 20 and 10
(at t_end = 5, Model I at alpha = 10 still rises at 3 % of its peak rate; at t_end = 2,
Scenario 3 still relaxes). Scenarios 1 and 2 keep t_end = 2, where their output spacing
(0.01) resolves t_max; the headline says when a run has not come back by then, and its
``long_window`` counterfactual runs (the two largest exclusion radii at t_end = 10,
geldp.study.claims.COUNTERFACTUALS) tell whether they do.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from .parameters import ParameterError, Parameters

MOLAR_ACID_FRACTION = 0.006  # 1 M HCl as a volume fraction (Sec. Results, Model II)


@dataclass(frozen=True)
class Case:
    name: str
    description: str
    overrides: dict[str, Any] = field(default_factory=dict)
    group: str = "paper"

    @property
    def kind(self) -> str:
        """Its model and scenario: what a figure of that kind draws (geldp.report.Figure.kind)."""
        if self.overrides.get("model") == "I":
            return "Model I"
        return f"Model II, Scenario {int(self.overrides.get('scenario', 1))}"


def _build() -> dict[str, Case]:
    cases: list[Case] = []
    # Model I: alpha over about two decades (paper: incl. 20 and 770; the others are ours)
    for alpha in (10, 20, 80, 200, 770):
        cases.append(Case(
            f"model1_alpha{alpha}",
            f"Model I, external agent gradient phi_in = 0.018 -> phi_out = 0, alpha = {alpha} (Fig. model1, ap_Phi_model1)",
            {"model": "I", "alpha": float(alpha), "t_end": 20.0, "bdf_max_order": 3},
        ))
    # Model II, Scenario 1: 1, 2, 5 M acid added to the supernatant
    for molar in (1, 2, 5):
        cases.append(Case(
            f"s1_{molar}M",
            f"Model II Scenario 1, {molar} M acid in the supernatant (phi_+,i = {molar * MOLAR_ACID_FRACTION:g}) (Fig. ch2_figure1, app_figure2)",
            {"scenario": 1, "acid_fraction": molar * MOLAR_ACID_FRACTION, "t_end": 2.0},
        ))
    # Scenario 2: exclusion radius R_e/R in [1, 3], 1 M acid
    for k in range(9):
        ratio = 1.0 + 0.25 * k
        cases.append(Case(
            f"s2_R{ratio:.2f}",
            f"Model II Scenario 2, R_e/R = {ratio:.2f}, 1 M acid (Fig. ch2_figure5, diffusive_force_vs_diffusiophoretic_force, ap_phi_varying_R)",
            {"scenario": 2, "exclusion_radius_ratio": ratio, "acid_fraction": MOLAR_ACID_FRACTION, "t_end": 2.0},
        ))
    # Scenario 3: acid flow through the gel, dp = 0.1, 0 (solvent only), 1, 2, 5 M feed
    for molar in (0, 1, 2, 5):
        cases.append(Case(
            f"s3_{molar}M",
            f"Model II Scenario 3, flow with dp = 0.1 and {molar} M acid feed (phi_f = {molar * MOLAR_ACID_FRACTION:g}) (Fig. ch2_figure3)",
            {"scenario": 3, "acid_fraction": molar * MOLAR_ACID_FRACTION, "t_end": 10.0},
        ))
    # verification
    cases.append(Case(
        "verify_poroelastic",
        "Verification: pure poroelastic gel (no species, k_f = k_f0, no mixing term), top stress step 0.01; series solution decays as exp(-pi^2 t/4)",
        {"model": "I", "agent_inlet_fraction": 0.0, "agent_outlet_fraction": 0.0, "top_stress": 0.01,
         "permeability_model": "constant", "mixing_prefactor": 0.0, "t_end": 2.0},
        group="verification",
    ))
    return {c.name: c for c in cases}


CASES: dict[str, Case] = _build()


def get_case(name: str) -> Case:
    try:
        return CASES[name]
    except KeyError:
        raise ParameterError(f"unknown case {name!r} (see 'geldp cases' for the list)") from None


def case_parameters(name: str, overrides: dict[str, Any] | None = None) -> Parameters:
    """Parameters of a named case with extra overrides on top.

    Args:
        name: a case of :data:`CASES` (``geldp cases --all``).
        overrides: option -> value (values may be text, as ``--set KEY=VALUE`` gives them).

    Raises:
        ParameterError: an unknown case or option, a value outside its range, or a
            combination the engine refuses (one line naming it).
    """
    case = get_case(name)
    merged = dict(case.overrides)
    merged.update(overrides or {})
    return Parameters(merged)
