"""What the calibration fits: the published numbers (targets), the free constants
(variables) and the discrete readings of the paper.

Residuals: the claims registry's numbers with ``fit=True`` (:func:`geldp.study.claims.numbers`:
S1a x3, S1c 1 M and 5 M, E1, S2a 3R, S3a 5M), each computed from the run results by the
registry's own value function (:func:`geldp.study.scans.target_value`, as the headline does),
``r_i = log(ours_i/paper_i) / log(1 + tol_i)`` with tol_i the config's ``headline.tolerance``
of the number's kind (:func:`make_targets` takes it; nothing here is a module-level setting).
The ratios (S1c 4.59, S2a ~25, S3a ~44), the S2a linearity and the other registry entries
are quotients of the same published numbers or qualitative checks: they are reported
(:data:`REPORTED`, judged by the registry), not fitted.

Free constants (:data:`VARIABLES`; fitted in transformed coordinates ``x``):

* ``mixing_prefactor`` m in [0, 4000] (NOTES 2; the Table's units give 4000),
  ``x = log(1 + m/10)``: logarithmic above ~10, linear (and flat) below;
* ``perm_scale`` c in [1/8, 8] (NOTES 1), ``x = log c``, applied as ``perm_b -> c * perm_b``
  with ``perm_a`` fixed: k_f/k_f0 = b tanh(a (1 - phi_s)/phi_s) is linear in b, so this is
  exactly k_f -> c k_f. The alternative, a time-unit factor, is exactly the engine at
  (c, c nu_dp): a re-parametrisation of nu_dp (:func:`time_unit_equivalent`);
* ``nu_dp`` in [90, 9000] (Table: 900), ``x = log nu``;
* ``release_threshold`` in [1e-3, 0.5] (defines tau_total, claim S1a; the paper gives none;
  config default 0.01), ``x = log thr``. Analysis only: it never re-runs a simulation.

Discrete readings: names of :data:`geldp.study.fidelity.CHOICES`, composed with ``+``
(``inlet_flux+scale_copper``); the list is config ``calibration.readings``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from .. import claims as C
from ..fidelity import composed_overrides

# the tolerances and checks of config headline (the schema's defaults; make_targets takes the config's)
DEFAULT_TOLERANCE = {"parameter": 0.01, "relative": 0.10, "approximate": 0.30, "order_log10": 0.5}
DEFAULT_CHECKS = {"s2a_min_r2": 0.95, "s2b_max_spread": 0.05, "m2_linear_tol": 0.02, "s2c_force_floor": 0.01,
                  "s3b_equal_tol": 0.005, "s3b_differ_min": 0.005, "s3b_steady_rate": 0.01, "s3b_bound_tol": 1.0e-6}
# the claims whose numbers the release threshold acts on (tau_total is defined by it)
THRESHOLD_CLAIMS = ("S1a",)
# the analysis section the numbers are evaluated under (the threshold is set per evaluation)
BASE_ANALYSIS = {"release_threshold": 0.01, "release_thresholds_extra": [], "profile_times": [0.1, 0.15, 0.25],
                 "model1_rise_fraction": 0.9}


@dataclass(frozen=True)
class Target:
    id: str  # the registry key, e.g. "S1c 1M"
    case: str  # the case it is computed from (the registry's ``cases``; one for every fitted number)
    metric: str  # "tau" (acted on by the release threshold) or "s" (a strain rate)
    paper: float
    tol: float  # the headline tolerance (relative) of the number's kind
    group: str  # "S1", "S2", "S3": the scenario of its case
    label: str

    @property
    def sigma(self) -> float:
        """Width of the residual in log units: |r| <= 1 <=> ours/paper in [1/(1+tol), 1+tol]."""
        return math.log1p(self.tol)


def _scenario(case: str) -> int:
    from ...engine.cases import get_case

    return int(get_case(case).overrides.get("scenario", 1))


@dataclass(frozen=True)
class Targets:
    """The fitted numbers under one configuration: the targets, and the tolerances and checks
    of config ``headline`` that judge them (every fit, prediction and report takes one)."""

    all: tuple[Target, ...]
    tolerance: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_TOLERANCE))
    checks: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_CHECKS))

    @property
    def by_id(self) -> dict[str, Target]:
        return {t.id: t for t in self.all}

    @property
    def ids(self) -> list[str]:
        return [t.id for t in self.all]

    @property
    def s1_ids(self) -> tuple[str, ...]:
        return tuple(t.id for t in self.all if t.group == "S1")

    def __iter__(self):
        return iter(self.all)

    def __len__(self) -> int:
        return len(self.all)


def make_targets(tolerance: Mapping[str, float] | None = None, checks: Mapping[str, float] | None = None) -> Targets:
    """The calibration's residuals: the claims registry's numbers with ``fit=True``, judged with
    the config's ``headline.tolerance`` and ``headline.checks`` (defaults: the schema's)."""
    tol = {**DEFAULT_TOLERANCE, **dict(tolerance or {})}
    out = []
    for n in C.numbers(fit=True):
        if len(n.cases) != 1 or n.choose is not None:
            raise ValueError(f"claims entry {n.key!r}: a fitted number must be computed from one named case")
        out.append(Target(n.key, n.cases[0], "tau" if n.claim in THRESHOLD_CLAIMS else "s", float(n.paper),
                          float(tol[n.tolerance]), f"S{_scenario(n.cases[0])}", n.label()))
    return Targets(tuple(out), tol, {**DEFAULT_CHECKS, **dict(checks or {})})


# the registry entries reported (not fitted) at every optimum: every number and check the
# calibration's cases can show (ratios, S1b, S3c, S1d, the S2a linearity)
S2_LINEARITY_CASES = tuple(f"s2_R{1.0 + 0.25 * k:.2f}" for k in range(9))
REPORTED_FIGURES = {"ch2_figure1": {"cases": ["s1_1M", "s1_2M", "s1_5M"]},
                    "ch2_figure5": {"cases": list(S2_LINEARITY_CASES)},
                    "ch2_figure3": {"cases": ["s3_5M"]}}
REPORTED = ("S1c ratio", "S2a ratio", "S3a ratio", "S2a lin", "S1b 1M", "S1b 2M", "S1b 5M", "S1d", "S3c U", "S3c Pe")
HELD_OUT = ("S2a 3R", "S2a ratio", "S2a lin", "S3a 5M", "S3a ratio")  # predicted from Scenario 1 alone


# ---------------------------------------------------------------------------- variables


@dataclass(frozen=True)
class Variable:
    name: str
    lo: float
    hi: float
    table: float  # the Table value / engine default
    kind: str  # "log" or "log1p"
    scale: float = 1.0  # log1p: x = log(1 + v/scale)
    unit: str = ""

    def to_x(self, v: float) -> float:
        if self.kind == "log1p":
            return math.log1p(max(float(v), 0.0) / self.scale)
        return math.log(float(v))

    def from_x(self, x: float) -> float:
        if self.kind == "log1p":
            return self.scale * math.expm1(float(x))
        return math.exp(float(x))

    @property
    def x_lo(self) -> float:
        return self.to_x(self.lo)

    @property
    def x_hi(self) -> float:
        return self.to_x(self.hi)


VARIABLES: tuple[Variable, ...] = (
    Variable("mixing_prefactor", 0.0, 4000.0, 0.0, "log1p", 10.0),
    Variable("perm_scale", 1.0 / 8.0, 8.0, 1.0, "log"),
    Variable("nu_dp", 90.0, 9000.0, 900.0, "log"),
    Variable("release_threshold", 1e-3, 0.5, 0.01, "log"),
)
VAR = {v.name: v for v in VARIABLES}
SIM_VARS = ("mixing_prefactor", "perm_scale", "nu_dp")
THR = "release_threshold"

# ----------------------------------------------------------------------------- readings
# The discrete readings: names of the fidelity registry (geldp.study.fidelity.CHOICES),
# composed with "+" (overrides merged left to right); config calibration.readings lists
# them (these are the schema's default: the readings that conserve mass; the fixed
# supernatant leaks copper, docs/fidelity.md, and is only evaluated at the best constants).
# inlet_condition acts on Scenario 3 only, the copper scaling on Scenario 2 only (R_e/R = 1
# elsewhere): only the options that act on a case enter its run, so the Scenario 1 runs are
# shared by every reading through the cache.
DEFAULT_READINGS = ("default", "scale_copper", "inlet_flux", "inlet_flux+scale_copper", "scale_copper_gel")
S1_READING = "default"  # the Scenario 1 runs are the same under every reading of the list
ACTS_ON = {"inlet_condition": "scenario3", "outlet_condition": "scenario3",
           "scale_copper_diffusivity": "radius", "scaled_copper_diffusivities": "radius"}

def reading_options(name: str | Mapping[str, Any]) -> dict[str, Any]:
    """Engine options of a reading: a fidelity registry name, names joined by "+", or the
    options themselves."""
    if isinstance(name, Mapping):
        return dict(name)
    return composed_overrides(name)


def is_flux(name: str) -> bool:
    """A reading with the text's flux inlet in Scenario 3."""
    return reading_options(name).get("inlet_condition") == "flux"


def flux_twin(name: str, readings: Sequence[str]) -> str | None:
    """The reading of ``readings`` that differs from the flux reading ``name`` only in its inlet."""
    own = {k: v for k, v in reading_options(name).items() if k != "inlet_condition"}
    for rd in readings:
        if not is_flux(rd) and {k: v for k, v in reading_options(rd).items() if k != "inlet_condition"} == own:
            return rd
    return None


def base_perm_b() -> float:
    """perm_b of the appendix estimate (k_f0 = 4e-19 m^2): 2.5e8."""
    from ...engine.parameters import Parameters

    return float(Parameters().perm_b)


def engine_overrides(sim: Mapping[str, float]) -> dict[str, float]:
    """Engine options for simulation constants {mixing_prefactor, perm_scale, nu_dp}."""
    return {"mixing_prefactor": float(sim["mixing_prefactor"]),
            "perm_b": float(sim["perm_scale"]) * base_perm_b(),
            "nu_dp": float(sim["nu_dp"])}


def time_unit_equivalent(perm_scale: float, nu_dp_time_unit: float) -> dict[str, float]:
    """The time-unit reading (rates xi, r, D^(a) divided by c, times in the paper's tau)
    at (c, nu) is the k_f-scale reading at (c, c nu): returns the latter's constants."""
    return {"perm_scale": perm_scale, "nu_dp": perm_scale * nu_dp_time_unit}


# ------------------------------------------------------------- the rows of a prediction
def study_targets(res: Mapping[str, Any]) -> list[Target]:
    """The study's fitted numbers, in their order."""
    return [Target(**t) for t in res["targets"]]


def fitted_ids(rows: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """The fitted numbers of a prediction's rows (they come first, in the targets' order)."""
    return [k for k, r in rows.items() if r.get("fitted")]


def fmt(x: Any, d: int = 3) -> str:
    if x is None:
        return ""
    if isinstance(x, bool):
        return "yes" if x else "**no**"
    if isinstance(x, str):
        return x
    try:
        x = float(x)
    except (TypeError, ValueError):
        return str(x)
    if not math.isfinite(x):
        return "inf" if x == math.inf else ("-inf" if x == -math.inf else "nan")
    return f"{x:.{d}g}"


def within_list(pred: Mapping[str, Any]) -> tuple[list[str], list[str]]:
    """(fitted numbers within tolerance, those outside, with their relative difference)."""
    good, bad = [], []
    for tid in fitted_ids(pred["rows"]):
        row = pred["rows"][tid]
        if row["within"]:
            good.append(tid)
        else:
            rel = row["ours"] / row["paper"] - 1.0 if math.isfinite(row["ours"]) else float("nan")
            bad.append(f"{tid} {fmt(row['ours'])} vs {fmt(row['paper'])} ({rel:+.1%})")
    return good, bad
