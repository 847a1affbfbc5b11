"""Parameters of the hyperelastic gel-diffusiophoresis model (Katke & Kaplan).

Every quantity the equations use is an *option*: a key with a default, a meaning,
and an allowed range.  The paper's Table ("Simulation parameters") gives the
defaults; the points where the paper is ambiguous (``../shared/paper/NOTES.md``,
section 2) are options too, each with the note number in its description.

Units: lengths in the gel height H, time in tau = mu_f H^2/(k_f0 pbar), stresses in
pbar = 2 mu, diffusivities in D = H^2/tau.  A few options are in SI units (suffix
``_m``, ``_m2``, ``_J``, ``_m3``, ``_Pa``); they are only used to *estimate* the
unitless coefficients from the appendix "Determination of simulation parameters".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np


class ParameterError(ValueError):
    """A bad option: unknown key, wrong type, or value outside its range."""


@dataclass(frozen=True)
class Option:
    key: str
    default: Any
    kind: type
    meaning: str
    low: float | None = None  # inclusive lower bound (numbers)
    high: float | None = None  # inclusive upper bound (numbers)
    choices: tuple | None = None
    low_open: bool = False  # True: value must be > low
    group: str = "model"
    auto: bool = False  # the string 'auto' asks for the estimated value
    kernel: bool = False  # a field of the compiled right-hand side's parameter record (geldp.engine.model)

    def parse(self, value: Any) -> Any:
        """Convert ``value`` (possibly a string from the command line) and check it."""
        if value is None:
            if self.default is None:
                return None
            raise ParameterError(f"{self.key}: a value is required")
        if (self.default is None or self.auto) and isinstance(value, str) and value.strip().lower() == "auto":
            return None  # estimated ('auto') options
        kind = self.kind
        try:
            if kind is bool:
                if isinstance(value, str):
                    low = value.strip().lower()
                    if low in ("1", "true", "yes", "on"):
                        value = True
                    elif low in ("0", "false", "no", "off"):
                        value = False
                    else:
                        raise ValueError(value)
                else:
                    value = bool(value)
            elif kind is int:
                value = _integer(value)
            elif kind is float:
                if isinstance(value, bool):
                    raise ValueError(value)
                value = float(value)
                if not math.isfinite(value):
                    raise ValueError(value)
            else:
                value = str(value)
        except (TypeError, ValueError, OverflowError):
            raise ParameterError(
                f"{self.key}: cannot read {value!r} as {'a finite number' if kind is float else 'an integer' if kind is int else kind.__name__}"
                f" (allowed: {self.describe_range()})"
            ) from None
        if self.choices is not None and value not in self.choices:
            raise ParameterError(
                f"{self.key}={value!r} is not one of {', '.join(map(str, self.choices))}"
            )
        if kind in (int, float):
            if (self.low is not None and (value < self.low or (self.low_open and value == self.low))) or (
                    self.high is not None and value > self.high):
                raise ParameterError(f"{self.key}={value} is outside its range (allowed: {self.describe_range()})")
        return value

    def describe_range(self) -> str:
        if self.choices is not None:
            return "one of " + ", ".join(map(str, self.choices))
        if self.kind is bool:
            return "true/false"
        if self.low is None and self.high is None:
            return "any"
        lo = "" if self.low is None else (f"> {self.low}" if self.low_open else f">= {self.low}")
        hi = "" if self.high is None else f"<= {self.high}"
        return " and ".join(x for x in (lo, hi) if x)


def _opt(*args, **kwargs) -> Option:
    return Option(*args, **kwargs)


def _integer(value: Any) -> int:
    """An integer from an int, an integral finite float or such a string ('32', '32.0', '1e3');
    '32.9', 'inf' or '1e400' raise ValueError (never truncated)."""
    if isinstance(value, bool):
        raise ValueError(value)
    if isinstance(value, int):
        return value
    if isinstance(value, str):
        text = value.strip()
        try:
            return int(text)
        except ValueError:
            value = float(text)
    value = float(value)
    if not math.isfinite(value) or not value.is_integer():
        raise ValueError(value)
    return int(value)


_OPTION_LIST = [
    # --- which model -----------------------------------------------------------------
    _opt("model", "II", str, "Model I (external agent gradient) or Model II (acid-triggered copper release)", choices=("I", "II"), group="case"),
    _opt("scenario", 1, int, "Model II scenario: 1 acid from the supernatant, 2 same with varied exclusion radius, 3 acid flow through the gel", choices=(1, 2, 3), group="case"),
    # --- real-unit inputs to the parameter estimation (appendix) ----------------------
    _opt("gel_height_m", 1e-5, float, "gel height H [m] (Table); sets b = H^2/k_f0", low=0.0, low_open=True, high=1.0, group="estimation"),
    _opt("bare_permeability_m2", 4e-19, float, "k_f0 [m^2] used to estimate a, b. NOTES 1: the Table says 1e-19, the appendix uses 4e-19 (which gives the printed a, b)", low=0.0, low_open=True, high=1e-6, group="estimation"),
    _opt("thermal_energy_J", 4e-21, float, "k_B T [J] (Table)", low=0.0, low_open=True, high=1e-15, group="estimation"),
    _opt("molecular_volume_m3", 1e-29, float, "v_c [m^3] (Table)", low=1e-40, high=1e-15, group="estimation"),
    _opt("pressure_scale_Pa", 1e5, float, "pbar = 2 mu [Pa] (Table)", low=1e-3, high=1e12, group="estimation"),
    _opt("mixing_prefactor", 0.0, float, "unitless k_B T/(v_c pbar) in front of the mixing-entropy stress. NOTES 2: no unitless value is given. Default 0: the reading the fidelity study supports best (docs/fidelity.md: s(1 M) = 0.444 vs the paper's 0.44); 'auto' computes it from the Table's real units (= 4000, strains ~10x smaller than the paper's)", low=0.0, group="estimation", auto=True, kernel=True),
    # --- gel ------------------------------------------------------------------------
    _opt("polymer_fraction", 0.04, float, "nominal polymer volume fraction Phi_p0 (Table)", low=0.0, high=0.5, low_open=True, kernel=True),
    _opt("carboxylate_fraction", 0.036, float, "nominal COO- fraction Phi* (Table)", low=0.0, high=0.5, kernel=True),
    _opt("initial_height", 0.9057, float, "measured copper-laden height h0 = J(t=0) (Eq. ch2_initial_cond)", low=0.1, high=1.0, low_open=False),
    _opt("initial_bound_copper", 0.018, float, "initial bound copper Phi_b(0) = Phi*/2, uniform (Eq. ch2_initial_cond)", low=0.0, high=0.5),
    _opt("final_bound_acid", 0.036, float, "bound acid of the fully acid-complexed gel, used to estimate chi (appendix)", low=0.0, high=0.5, low_open=True, group="estimation"),
    _opt("gamma", None, float, "copper stress modulus gamma; 'auto' estimates it from h0 and Phi_b(0) (appendix, P1)", low=0.0, kernel=True),
    _opt("chi", None, float, "acid stress modulus chi; 'auto' estimates it from h0 and the final bound acid (appendix, P2)", low=0.0, kernel=True),
    _opt("permeability_model", "tanh", str, "k_f(phi_s): 'tanh' is Eq. ch2_permeability; 'constant' keeps k_f = k_f0 (verification only)", choices=("tanh", "constant")),
    _opt("perm_a", None, float, "permeability coefficient a; 'auto' estimates it (appendix, P3)", low=0.0, low_open=True, kernel=True),
    _opt("perm_b", None, float, "permeability coefficient b; 'auto' estimates it (appendix, P3)", low=0.0, low_open=True, kernel=True),
    _opt("nu_dp", 900.0, float, "diffusiophoretic mobility nu_DP at R_e = R and k_f = k_f0 (Table)", low=0.0),
    _opt("nu_dp_mode", "local_permeability", str, "NOTES 6: 'local_permeability' (default, the text after Eq. ch_2_eta_DP) uses eta_DP = R_e^2/(2 k_f(phi_s)), i.e. nu_DP k_f0/k_f(phi_s); 'constant' holds nu_DP fixed, which is ill-posed for Model I and Scenario 2 at R_e >= 2.5 R", choices=("constant", "local_permeability")),
    _opt("exclusion_radius_ratio", 1.0, float, "R_e/R (Scenario 2); nu_DP scales as (R_e/R)^2", low=0.0, low_open=True, high=100.0),
    _opt("scale_copper_diffusivity", False, bool, "NOTES 5: divide the copper diffusivities by R_e/R (Stokes-Einstein, as the text argues for Scenario 2). Default off: the Table gives one xi_Cu, and with scaling the sweep is ill-posed from R_e = 2.5 R"),
    _opt("scaled_copper_diffusivities", "both", str, "NOTES 5: which copper diffusivities scale_copper_diffusivity divides by R_e/R: 'both' (the gel's xi_Cu and the supernatant's D^(a)_Cu) or 'gel' (xi_Cu only; the text argues about the gel gradient, and it is the reading the joint calibration fits best, docs/calibration.md)", choices=("both", "gel")),
    _opt("reaction_rate", 5e4, float, "unitless reaction rate r = r~ tau (Table)", low=0.0, kernel=True),
    _opt("xi_copper", 60.0, float, "Cu2+ diffusivity in the gel, D_Cu/D (Table)", low=0.0, low_open=True),
    _opt("xi_acid", 3000.0, float, "H+ diffusivity in the gel, D_+/D (Table)", low=0.0, low_open=True),
    _opt("supernatant_copper_diffusivity", 100.0, float, "D^(a)_Cu/D = xi^(a)_Cu alpha^2 (Table: 1e-9 m^2/s; gives xi^(a)_Cu = 1.69e-4 at alpha = 770)", low=0.0, low_open=True),
    _opt("supernatant_acid_diffusivity", 3000.0, float, "D^(a)_+/D = xi^(a)_+ alpha^2. NOTES 8: 3e-8 m^2/s gives 3000 (xi^(a)_+ = 5.06e-3); the Table's 5.2e-3 is 3083", low=0.0, low_open=True),
    _opt("alpha", 770.0, float, "supernatant height ratio alpha = H^(a)/H (Table)", low=1.0, high=1e5, kernel=True),
    _opt("acid_fraction", 0.006, float, "acid volume fraction: phi^(a)_{+,i} in the supernatant (Scenarios 1, 2) or the feed phi^(f)_+ (Scenario 3); 1 M = 0.006", low=0.0, high=0.2, kernel=True),
    _opt("acid_front_steepness", 125.0, float, "Gamma of the initial tanh acid profile (Table)", low=0.0, low_open=True),
    _opt("acid_front_position", 1.05, float, "z_0 of the initial tanh acid profile, in the paper's z in [1, 2] (Table)", low=1.0, high=2.0),
    _opt("pressure_drop", 0.1, float, "Scenario 3 pressure drop |Delta p| (unitless); U = k_f,min |Delta p| (Eq. flow)", low=0.0, kernel=True),
    _opt("inlet_condition", "fixed_fraction", str, "NOTES 4: Scenario 3 acid inlet at Z = 0: 'fixed_fraction' phi_+ = phi_f (default: the only one giving the reported rapid transient swelling) or 'flux' Q_+ = phi_f U (the text; with U ~ 0.05 it delivers acid too slowly for any spike)", choices=("flux", "fixed_fraction")),
    _opt("outlet_condition", "no_flux", str, "NOTES 4: Scenario 3 top of the supernatant: 'no_flux' (the text: zero solute flux) or 'outflow' (solute leaves with the solvent)", choices=("no_flux", "outflow")),
    _opt("top_stress", 0.0, float, "applied nominal stress step at Z = 1 (0 in the paper; used for the poroelastic verification)", low=-0.45, high=10.0, kernel=True),
    # --- Model I -------------------------------------------------------------------
    _opt("agent_inlet_fraction", 0.018, float, "Model I: phi_in at Z = 0 (Fig. model1)", low=0.0, high=0.5, kernel=True),
    _opt("agent_outlet_fraction", 0.0, float, "Model I: phi_out at z = 1 + alpha (Fig. model1)", low=0.0, high=0.5, kernel=True),
    _opt("xi_agent", 100.0, float, "Model I: agent diffusivity in the gel D_Cu/D (Table caption: D_Cu = D^(a)_Cu = 1e-9 m^2/s)", low=0.0, low_open=True),
    _opt("supernatant_agent_diffusivity", 100.0, float, "Model I: D^(a)/D in the supernatant (xi^(a) = this/alpha^2, NOTES 8)", low=0.0, low_open=True),
    # --- interface ------------------------------------------------------------------
    _opt("interface_flux_scaling", "physical", str, "NOTES 3: 'physical' conserves mass across Z = 1 (factor alpha on the supernatant flux and advection); 'literal' uses Eq. ch2_dless_bc as printed", choices=("physical", "literal")),
    _opt("supernatant_domain", "moving", str, "NOTES 9: 'moving' follows the true supernatant [h(t), 1 + alpha] (exact conservation); 'fixed' uses the paper's approximation [1, 2]", choices=("moving", "fixed")),
    # --- numerics -------------------------------------------------------------------
    _opt("n_gel", 32, int, "finite-volume cells in the gel", low=4, high=4096, group="numerics"),
    _opt("n_supernatant", 96, int, "finite-volume cells in the supernatant (geometrically graded)", low=4, high=8192, group="numerics"),
    _opt("supernatant_first_cell", 0.125, float, "width of the supernatant cell at the interface, in units of H", low=1e-6, high=1e5, group="numerics"),
    _opt("rtol", 1e-5, float, "relative tolerance of the time integrator", low=1e-13, high=1e-2, group="numerics"),
    _opt("atol", 1e-9, float, "absolute tolerance of the time integrator", low=1e-16, high=1e-3, group="numerics"),
    _opt("t_end", 2.0, float, "end time t/tau", low=1e-6, high=1e6, group="numerics"),
    _opt("n_output", 201, int, "number of stored output times", low=2, high=100000, group="numerics"),
    _opt("output_spacing", "mixed", str, "output times: 'linear', or 'mixed' (linear plus logarithmic at early times, for semilog insets)", choices=("linear", "mixed"), group="numerics"),
    _opt("profiles", "all", str, "profiles written to the result file: 'all', 'none', or a comma-separated list of names (J, free_copper, free_acid, bound_copper, bound_acid, supernatant_copper, supernatant_acid, z_supernatant, strain_rate, mobility, diffusiophoretic_force, elastic_force)", group="output"),
    _opt("store_trajectory", True, bool, "also write the raw py-pde trajectory (datasets times/data, read with pde.FileStorage)", group="output"),
    _opt("solver", "cvode", str, "time integrator: 'cvode' (SUNDIALS BDF, banded Newton), 'scipy_bdf' (scipy BDF, sparse Jacobian), 'scipy_bdf_dense' (plain scipy BDF), 'explicit' (py-pde Euler)", choices=("cvode", "scipy_bdf", "scipy_bdf_dense", "explicit"), group="numerics"),
    _opt("bdf_max_order", 5, int, "highest BDF order of the CVODE integrator (Model I cases use 3: orders 4-5 are not A-stable and hit a stability limit there, 10596 vs 379 steps at rtol 1e-7)", low=1, high=5, group="numerics"),
    _opt("max_volume_change", 10.0, float, "stop with 'unphysical state' when J = 1 + du/dZ exceeds this anywhere (a local swelling runaway; the paper's strains stay below 1.3)", low=1.0, low_open=True, group="numerics"),
    _opt("check_parabolicity", True, bool, "stop with an error when the (J, Phi^(0)) system loses parabolicity (dp/dJ at fixed true copper fraction <= 0); off leaves only the J > 0, Phi_f > 0, grid-scale and step-size checks", group="numerics"),
    _opt("max_wall_time", 600.0, float, "wall-clock budget of one run in seconds, checked inside every time step (every right-hand-side evaluation); the run fails cleanly (cause 'out-of-time') when it is used up", low=0.0, low_open=True, high=1e7, group="numerics"),
    _opt("max_steps", 200000, int, "maximum number of integrator steps in total", low=10, high=1_000_000_000, group="numerics"),
    _opt("explicit_dt", 1e-8, float, "time step of the 'explicit' solver (at most the shortest interval between output times)", low=0.0, low_open=True, high=1.0, group="numerics"),
    _opt("max_memory_gb", 8.0, float, "refuse, before it starts, a run whose estimated peak memory exceeds this many GiB (the CVODE band solver keeps a dense n x n Jacobian array; n = state size)", low=0.0, low_open=True, high=1e6, group="numerics"),
]

OPTIONS: dict[str, Option] = {o.key: o for o in _OPTION_LIST}
# the options the compiled right-hand side reads, by name (its parameter record, geldp.engine.model)
KERNEL_OPTIONS: tuple[str, ...] = tuple(o.key for o in _OPTION_LIST if o.kernel)

PROFILE_NAMES = (
    "J", "free_copper", "free_acid", "bound_copper", "bound_acid", "supernatant_copper",
    "supernatant_acid", "z_supernatant", "strain_rate", "mobility", "diffusiophoretic_force",
    "elastic_force",
)


def estimate_gamma(initial_height: float, bound_copper: float) -> float:
    """Eq. ap_initial_stress_balance_dl: (J - 1/J)/2 = -gamma Phi_b J at J = h0."""
    J = initial_height
    return -0.5 * (J - 1.0 / J) / (bound_copper * J)


def estimate_chi(initial_height: float, bound_acid: float) -> float:
    """Same stress balance for the fully acid-complexed gel (h(inf) = h0)."""
    J = initial_height
    return -0.5 * (J - 1.0 / J) / (bound_acid * J)


def estimate_permeability_coefficients(
    gel_height_m: float, bare_permeability_m2: float, polymer_fraction: float
) -> tuple[float, float]:
    """a, b of Eq. ch2_permeability.

    k_f -> H^2 as phi_s -> 0 gives b = H^2/k_f0; k_f = k_f0 at phi_s = Phi_p0 gives
    b tanh(a (1 - Phi_p0)/Phi_p0) = 1.
    """
    b = (gel_height_m / bare_permeability_m2) * gel_height_m
    if not b > 1.0:
        raise ParameterError(f"gel_height_m={gel_height_m:g}, bare_permeability_m2={bare_permeability_m2:g}: "
                             f"b = H^2/k_f0 = {b:.3g} must exceed 1 (allowed: k_f0 < H^2)")
    a = math.atanh(1.0 / b) * polymer_fraction / (1.0 - polymer_fraction)
    return a, b


def output_times(params) -> np.ndarray:
    """The stored output times of a run: ``n_output`` linear ones, plus (``mixed``) 41
    logarithmic ones between 1e-4 and 0.05 t_end for the semilog insets."""
    t_end, n = params.t_end, params.n_output
    times = np.linspace(0.0, t_end, n)
    if params.output_spacing == "mixed":
        times = np.union1d(times, np.geomspace(t_end * 1e-4, t_end * 0.05, 41))
    return times


class Parameters:
    """A resolved, validated parameter set (every option has a value).

    Attribute access (``params.nu_dp``) and ``params["nu_dp"]`` both work.  Options
    with default ``None`` ('auto') are estimated; ``estimated`` lists those.
    """

    def __init__(self, overrides: dict[str, Any] | None = None):
        overrides = dict(overrides or {})
        unknown = [k for k in overrides if k not in OPTIONS]
        if unknown:
            raise ParameterError(
                f"unknown option {unknown[0]!r} (see 'geldp options' for the list)"
            )
        values: dict[str, Any] = {}
        for key, opt in OPTIONS.items():
            values[key] = opt.parse(overrides[key]) if key in overrides else opt.default
        self.estimated: list[str] = []
        if values["gamma"] is None:
            if values["initial_bound_copper"] <= 0:
                raise ParameterError("initial_bound_copper=0: gamma cannot be estimated from zero bound copper "
                                     "(allowed: initial_bound_copper > 0, or give gamma)")
            values["gamma"] = estimate_gamma(values["initial_height"], values["initial_bound_copper"])
            self.estimated.append("gamma")
        if values["chi"] is None:
            values["chi"] = estimate_chi(values["initial_height"], values["final_bound_acid"])
            self.estimated.append("chi")
        if values["perm_a"] is None or values["perm_b"] is None:
            a, b = estimate_permeability_coefficients(
                values["gel_height_m"], values["bare_permeability_m2"], values["polymer_fraction"]
            )
            if values["perm_a"] is None:
                values["perm_a"] = a
                self.estimated.append("perm_a")
            if values["perm_b"] is None:
                values["perm_b"] = b
                self.estimated.append("perm_b")
        if values["mixing_prefactor"] is None:  # 'auto'
            values["mixing_prefactor"] = values["thermal_energy_J"] / (
                values["molecular_volume_m3"] * values["pressure_scale_Pa"]
            )
            self.estimated.append("mixing_prefactor")
        for key in ("gamma", "chi", "perm_a", "perm_b", "mixing_prefactor"):
            if not math.isfinite(values[key]) or (key in ("perm_a", "perm_b") and values[key] <= 0):
                inputs = {"perm_a": "gel_height_m, bare_permeability_m2, polymer_fraction",
                          "perm_b": "gel_height_m, bare_permeability_m2",
                          "mixing_prefactor": "thermal_energy_J, molecular_volume_m3, pressure_scale_Pa"}.get(
                    key, "initial_height and the bound fractions")
                raise ParameterError(f"{key} = {values[key]:g} is not a usable value (estimated from {inputs}; "
                                     f"allowed: a finite number{' > 0' if key.startswith('perm') else ''})")
        self._values = values
        self._check_consistency()

    def estimates(self) -> dict[str, float]:
        """P1-P3 and the mixing prefactor as used (``geldp estimate``, results/readings/<reading>/parameters.json)."""
        return {"gamma": self.gamma, "chi": self.chi, "perm_a": self.perm_a, "perm_b": self.perm_b,
                "mixing_prefactor": self.mixing_prefactor,
                "mixing_prefactor_table_units": self.mixing_prefactor_table_units,
                "initial_height": self.initial_height}

    @property
    def mixing_prefactor_table_units(self) -> float:
        """k_B T/(v_c pbar) from the Table's real units (4000), whatever is used."""
        v = self._values
        return v["thermal_energy_J"] / (v["molecular_volume_m3"] * v["pressure_scale_Pa"])

    def _check_consistency(self) -> None:
        v = self._values
        if v["polymer_fraction"] + v["initial_bound_copper"] >= v["initial_height"]:
            raise ParameterError(
                "initial_height: the solid fraction (polymer + bound copper) must stay below J = h0"
            )
        if v["perm_b"] <= 1.0:
            raise ParameterError("perm_b must exceed 1 so that k_f(Phi_p0) = k_f0 has a solution")
        names = [n.strip() for n in v["profiles"].split(",") if n.strip()]
        if v["profiles"] not in ("all", "none"):
            alone = [n for n in names if n in ("all", "none")]
            if alone:
                raise ParameterError(
                    f"profiles: {alone[0]!r} stands alone, not in a list (allowed: all, none, or a comma-separated "
                    f"list of {', '.join(PROFILE_NAMES)})"
                )
            bad = [n for n in names if n not in PROFILE_NAMES]
            if bad or not names:
                raise ParameterError(
                    f"profiles: unknown profile {bad[0] if bad else v['profiles']!r} "
                    f"(allowed: all, none, or a comma-separated list of {', '.join(PROFILE_NAMES)})"
                )
        if v["model"] == "I" and v["scenario"] != 1:
            raise ParameterError("scenario applies to Model II only (leave it at 1 for Model I)")
        if v["solver"] == "explicit":
            gap = float(np.min(np.diff(output_times(self))))
            if v["explicit_dt"] > gap:
                raise ParameterError(f"explicit_dt={v['explicit_dt']:g} is longer than the shortest interval between "
                                     f"output times ({gap:.3g}; allowed: explicit_dt <= {gap:.3g})")
        need = self.estimated_memory_gb()
        if need > v["max_memory_gb"]:
            raise ParameterError(
                f"n_gel={v['n_gel']}, n_supernatant={v['n_supernatant']}, n_output={v['n_output']}: the run needs about "
                f"{need:.3g} GiB ({self.state_size()} unknowns), above max_memory_gb = {v['max_memory_gb']:g} "
                "(allowed: fewer cells or output times, or a larger max_memory_gb)")

    def state_size(self) -> int:
        """Length of the compact state vector (geldp.engine.model: gel cells x fields, h, supernatant, flow states)."""
        v = self._values
        model2 = v["model"] == "II"
        extra = (1 + int(v["outlet_condition"] == "outflow")) if (model2 and v["scenario"] == 3) else 0
        return v["n_gel"] * (5 if model2 else 2) + 1 + v["n_supernatant"] * (2 if model2 else 1) + extra

    def estimated_memory_gb(self) -> float:
        """Peak memory of one run, estimated: the integrator's Jacobian storage (CVODE: scikit-sundae
        keeps a dense n x n array for the band Jacobian; scipy dense BDF: a few n x n arrays; scipy
        sparse BDF: the band) plus the stored states and profiles."""
        v = self._values
        n = self.state_size()
        jac = {"cvode": 1.0 * n * n, "scipy_bdf_dense": 4.0 * n * n}.get(v["solver"], 40.0 * n)
        n_out = v["n_output"] + (41 if v["output_spacing"] == "mixed" else 0)
        stored = n_out * (n + 16 * (v["n_gel"] + v["n_supernatant"])) * 3.0
        return 8.0 * (jac + stored) / 2**30

    # mapping interface ---------------------------------------------------------------
    def __getattr__(self, key: str) -> Any:
        try:
            return self.__dict__["_values"][key]
        except KeyError:
            raise AttributeError(key) from None

    def __getitem__(self, key: str) -> Any:
        return self._values[key]

    def as_dict(self) -> dict[str, Any]:
        return dict(self._values)

    @property
    def profile_names(self) -> tuple[str, ...]:
        """Names of the profiles to store (``profiles`` option)."""
        spec = self._values["profiles"]
        if spec == "all":
            return PROFILE_NAMES
        if spec == "none":
            return ()
        return tuple(n.strip() for n in spec.split(",") if n.strip())

    def replace(self, **changes: Any) -> Parameters:
        """A new parameter set with ``changes`` applied on top of the given overrides."""
        base = {k: v for k, v in self._values.items() if k not in self.estimated}
        base.update(changes)
        return Parameters(base)

    # derived, model-ready quantities ---------------------------------------------------
    @property
    def radius(self) -> float:
        return self._values["exclusion_radius_ratio"]

    @property
    def mobility(self) -> float:
        """nu_DP at the reference permeability, scaled by (R_e/R)^2 (Eq. ch_2_eta_DP)."""
        return self._values["nu_dp"] * self.radius**2

    def _agent_diffusivity(self, model1_key: str, model2_key: str) -> float:
        """Model I's agent diffusivity, or Model II's copper one (divided by R_e/R with
        scale_copper_diffusivity, Stokes-Einstein, NOTES 5: in the gel, and in the
        supernatant unless scaled_copper_diffusivities is 'gel')."""
        v = self._values
        if v["model"] == "I":
            return v[model1_key]
        scaled = v["scale_copper_diffusivity"] and (model2_key == "xi_copper" or v["scaled_copper_diffusivities"] == "both")
        return v[model2_key] / (self.radius if scaled else 1.0)

    @property
    def copper_diffusivity_gel(self) -> float:
        return self._agent_diffusivity("xi_agent", "xi_copper")

    @property
    def copper_diffusivity_supernatant(self) -> float:
        return self._agent_diffusivity("supernatant_agent_diffusivity", "supernatant_copper_diffusivity")

    def __repr__(self) -> str:
        return f"Parameters(model={self.model!r}, scenario={self.scenario!r}, ...)"


def parse_assignments(items: list[str] | None) -> dict[str, str]:
    """Parse ``KEY=VALUE`` strings (the CLI's ``--set``)."""
    out: dict[str, str] = {}
    for item in items or []:
        if "=" not in item:
            raise ParameterError(f"--set expects KEY=VALUE, got {item!r}")
        key, value = item.split("=", 1)
        key = key.strip()
        if key not in OPTIONS:
            raise ParameterError(f"unknown option {key!r} (see 'geldp options' for the list)")
        out[key] = value.strip()
    return out
