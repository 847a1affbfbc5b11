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
class Quote:
    """Words of the paper, verbatim (its LaTeX source; tests/test_claims.py finds each in the
    paper's text), and where they stand."""

    text: str
    where: str  # section (and figure)


@dataclass(frozen=True)
class Claim:
    """A claim of the paper: its id (NOTES.md's, or, for a claim of the Results with no NOTES
    row, one of the same scheme: ``in_notes=False``), a short statement, the figure (or
    "parameters" table) that shows it and the sentences it is judged on."""

    id: str
    text: str
    figure: str
    quotes: tuple[Quote, ...]
    in_notes: bool = True


@dataclass(frozen=True)
class Judgement:
    """What a check found: its outcome (``reproduced``, ``differs``, ``absent``: the phenomenon
    the sentence is about did not occur, or ``not computed``: the runs it needs are missing or
    cannot tell), what it judged, our value in words, its criterion and a note."""

    outcome: str
    quantity: str
    ours: str
    criterion: str
    note: str = ""


REPRODUCED, DIFFERS, ABSENT, NOT_COMPUTED = "reproduced", "differs", "absent", "not computed"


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
    config's ``headline.tolerance``: parameter, relative, approximate, order_log10).

    ``rationale``: why that comparison judges the sentence. ``absent(ev)``: why the quantity
    does not exist under this evidence (the phenomenon it measures did not occur: no copper is
    released, the gel does not swell), else None. ``option``: the engine option whose value the
    number is (P1-P3), so a reading that fitted that option has it *fitted*. ``derived``: the
    registry numbers it is a ratio of (fitted when each of them is). ``counterfactuals``: what
    the pipeline tries when a reading misses it (:data:`COUNTERFACTUALS`)."""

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
    rationale: str = ""
    absent: Callable[[Evidence], str | None] | None = None
    option: str | None = None
    derived: tuple[str, ...] = ()
    counterfactuals: tuple[str, ...] = ()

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

    def absent_why(self, ev: Evidence) -> str | None:
        """Why the phenomenon this number measures did not occur (the runs it needs ran), or None."""
        if self.absent is None or ev.why_missing(self.cases if self.choose is None else ()):
            return None
        return self.absent(ev)


@dataclass(frozen=True)
class Check:
    """A qualitative claim turned into a computed check: ``evaluate`` returns a
    :class:`Judgement` (None: the row does not apply). ``rationale``: why the criterion judges
    the claim's sentence, and what would make it fail."""

    key: str
    claim: str
    evaluate: Callable[[Evidence], Judgement | None]
    rationale: str = ""
    study: bool = True
    reported: bool = False  # a value the paper does not give: shown, not judged
    quantity: str = ""  # how its rows' quantity starts, where a claim has more than one check
    counterfactuals: tuple[str, ...] = ()
    figures: tuple[str, ...] = ()  # the figures whose cases it reads (default: its claim's)


@dataclass(frozen=True)
class Counterfactual:
    """A run that changes one open choice of a reading, to measure whether a row it misses
    moves into its band: the engine ``overrides`` on top of the reading's options, for the
    ``cases`` the rows that try it need. A reading whose options already have these values
    does not run it."""

    name: str
    label: str
    overrides: dict[str, Any]
    cases: tuple[str, ...]
    estimates: bool = False  # the parameter estimates (P1-P3) under the changed options, no run


# ------------------------------------------------------------------------------ claims
_Q = Quote
_RESULTS_I = "Sec. Results, Model I"
_RESULTS_II = "Sec. Results, Model II"
_APPENDIX = "App. Determination of simulation parameters"
_CLAIM_LIST = [
    Claim("P1", "gamma from the copper-laden equilibrium (h0 = 0.9057, Phi_b = 0.018)", "parameters", (
        _Q(r"Then Eq. \ref{eq:ap_initial_stress_balance_dl} implies $\gamma=\tilde{\gamma}/\bar{p}=6.08\,.$",
           _APPENDIX),)),
    Claim("P2", "chi from the acid-complexed equilibrium (Phi_b+ = 0.036)", "parameters", (
        _Q(r"Similarly, the gel returns to its initial height after transient swelling as $t \rightarrow \infty$ and "
           r"$\lim_{t\rightarrow\infty}\Phi^{(b)}_+(Z,t)=0.036\,,$ Hence, the stress balance would imply", _APPENDIX),
        _Q(r"and $\chi=3.04\,.$", _APPENDIX))),
    Claim("P3", "permeability coefficients a, b (k_f -> H^2 as phi_s -> 0, k_f = k_f0 at phi_p0)", "parameters", (
        _Q(r"When $\phi_f\rightarrow1\,,$ $k_f\rightarrow H^2=10^{-10}m^2$ and as $\phi_f\rightarrow 1-\phi_{p, 0}\,,$ "
           r"the permeability assumes its value in the reference state \cite{Katke_2024}, $k_f\rightarrow k_{f,0}=4\times10^{-19} m^2\,.$",
           _APPENDIX),
        _Q(r"In these limits, $a=1.67\times10^{-10}$ and $b=2.5\times10^8\,.$", _APPENDIX))),
    Claim("P4", "initial gel height h0", "parameters", (
        _Q(r"Eq.~\ref{eq:ch2_initial_cond} gives the initial unitless gel height as $h_0\equiv h(t=0)=1-U(Z=1)=0.9057\,.$",
           "Sec. Model II in 1D, Eq. ch2_initial_cond"),)),
    Claim("M1", "Model I: lower alpha gives larger strain and strain rate; the deformation is permanent, its limit "
          "reached where elastic and diffusiophoretic stress balance at late times", "model1", (
        _Q(r"The imposed agent gradient leads to permanent diffusiophoretic gel deformations where lower $\alpha$ results in "
           r"both a higher strain and strain rate because of a steeper gradient (Fig.~\ref{fig:model1}a).",
           _RESULTS_I + "; Fig. model1 (a)"),
        _Q(r"The maximum limiting strain is achieved when the elastic stress balances the diffusiophoretic stress in "
           r"Eq.~\ref{eq:gel_displacement_model1} at late times $t/\tau\gg 1\,.$", _RESULTS_I),
        _Q(r"In this limit, the relative flow speed in the gel $V_f$ vanishes, and Eq.~\ref{eq:agent_continuity_model1} "
           r"reduces to a diffusion equation in the lab frame.", _RESULTS_I))),
    Claim("M2", "Model I: phi0 starts linear, is only slightly disturbed (diluted near the gel-supernatant interface), "
          "returns to a linear profile across gel + supernatant (alpha = 20)", "model1", (
        _Q(r"That is, $\phi^{(0)}$ starts from a linear function (Eq.~\ref{eq:IC_model1}), becomes only slightly disturbed "
           r"due to the relative influx of the solution in the material frame with lower volume fraction from the supernatant "
           r"domain that dilutes the solute profile closer to the gel-supernatant interface, and eventually recovers a linear "
           r"profile because of purely diffusive dynamics (Fig.~\ref{fig:model1}b).", _RESULTS_I + "; Fig. model1 (b)"),)),
    Claim("M3", "Model I: the convexity of the nominal fraction Phi0 = J phi0 becomes pronounced as the gel swells",
          "ap_Phi_model1", (
        _Q(r"Driven by the dilution effect, the convexity for the nominal agent volume fraction $\Phi^{(0)}=J \phi^{(0)}$ "
           r"becomes pronounced due to the gel swelling that overall increases volumetric factor $J$ in the gel interior "
           r"(Fig.~\ref{fig:ap_Phi_model1}).", _RESULTS_I + "; Fig. ap_Phi_model1"),), in_notes=False),
    Claim("S1a", "Scenario 1 release time of bound copper tau_total/tau", "ch2_figure1", (
        _Q(r"Although the bare rate of rapid gel deformations is given by $\tau_{DP}^{-1}\equiv\tau^{-1}\nu_{DP}\gg \tau^{-1}$ "
           r"($\nu_{DP}\sim 10^3$ here; see Table~\ref{table:simulation_parameters}) per Eq.~\ref{eq:gel_displacement_model2}, "
           r"the effective swelling rate is limited by the overall release time of the total true volume fraction of the bound "
           r"agent $\Phi^{(b)}_{total}$ (Fig.~\ref{fig:ch2_figure1}b), which is $\tau_{total}/\tau\approx 0.27\,,0.18\,,0.12$ "
           r"for 1M, 2M, and 5M acid addition, respectively.", _RESULTS_II + "; Fig. ch2_figure1 (b)"),)),
    Claim("S1b", "Scenario 1 height spike ~0.1 H", "ch2_figure1", (
        _Q(r"Upon the diffusion of 1M, 2M, and 5M acid, which correspond to $\phi^{(a)}_{+, i}=0.006, 0.012, \text{ and } 0.03,$ "
           r"respectively, into the agent-laden gel from the supernatant domain, the gel height exhibits a temporal spike with a "
           r"magnitude $\sim0.1 H$ (Fig.~\ref{fig:ch2_figure1}a).", _RESULTS_II + "; Fig. ch2_figure1 (a)"),)),
    Claim("S1c", "Scenario 1 average strain rate s = (h_max - h0)/(h0 t_max)", "ch2_figure1", (
        _Q(r"The increase in $F_{DP}$ improves the average strain rate $s\equiv(h_{max}-h_0)/h_0 t_{max}$ ($h_0:$ initial gel "
           r"height, $h_{max}:$ height of maximum swelling, $t_{max}:$ time of maximum swelling) up to three times, from "
           r"$0.44\tau^{-1}$ for 1M acid addition to $2.02\tau^{-1}$ for 5M acid addition (Fig.~\ref{fig:ch2_figure1}).",
           _RESULTS_II + "; Fig. ch2_figure1"),)),
    Claim("S1d", "Scenario 1: t_max slightly later than tau_total", "ch2_figure1", (
        _Q(r"Note that the gel attains its maximum height at a slightly later time $t_{max}$ than the total agent release time "
           r"$\tau_{max}$ because of the lasting agent diffusion from the hydrogel to the supernatant domain.",
           _RESULTS_II + "; Fig. ch2_figure1"),
        _Q(r"As a result, the gel undergoes continual diffusiophoretic swelling until $t\gtrsim \tau_{total}$ when the height "
           r"reaches maximum (Fig.~\ref{fig:ch2_figure1}a).", _RESULTS_II))),
    Claim("S1e", "Scenarios 1 and 2: the gel relaxes back to h(infinity) ~ h(0)", "ch2_figure1", (
        _Q(r"\textbf{(d)} The copper gradient, $\mathbf{v}_{DO}\,, \mathbf{v}_{DP}$ eventually vanish due to Cu$^{2+}$ diffusion, "
           r"and the gel relaxes to the COOH-induced final height $h(\infty)\approx h(0)\,.$",
           "Fig. ch2_acid_throughflow_schematic (d), Model II, Scenarios 1 and 2"),
        _Q(r"Similarly, the gel returns to its initial height after transient swelling as $t \rightarrow \infty$", _APPENDIX)),
        in_notes=False),
    Claim("S2a", "Scenario 2: s grows with R_e/R in [1, 3], linear to leading order; 10.89/tau at R_e = 3R, ~25x R_e = R",
          "ch2_figure5", (
        _Q(r"Therefore, the unitless diffusiophoretic body force $F_{DP}$ and in turn the average strain rate "
           r"$s\sim \partial u_z/\partial Z$ per Eq.~\ref{eq:gel_displacement_model2} must both be linear in $R_e$ to leading "
           r"order, as verified in Fig.~\ref{fig:ch2_figure5}b.", _RESULTS_II + "; Fig. ch2_figure5 (b)"),
        _Q(r"This linear scaling enables average strain rates up to $10.89\tau^{-1}\,,$ which is $\sim 25$ times faster than in "
           r"the linear regime ($R_e/R=1$).", _RESULTS_II + "; Fig. ch2_figure5 (b)"))),
    Claim("S2d", "Scenario 2: a larger swelling strain with a larger R_e", "ch2_figure5", (
        _Q(r"Fig.~\ref{fig:ch2_figure5} demonstrates an increase both in hydrogel swelling strain and the strain rates with "
           r"bigger $R_e\,.$", _RESULTS_II + "; Fig. ch2_figure5 (a)"),), in_notes=False),
    Claim("S2b", "Scenario 2: decay of bound copper independent of R_e", "ap_phi_varying_R", (
        _Q(r"whereas the decay of the bound copper volume fraction profiles remains independent of $R_e$ "
           r"(Fig.~\ref{fig:ap_phi_varying_R}).", _RESULTS_II + "; Fig. ap_phi_varying_R"),)),
    Claim("S2c", "Scenario 2: f_DP > 0 damps the elastic relaxation driven by f_el", "diffusive_force_vs_diffusiophoretic_force", (
        _Q(r"Yet, this elastic restoration is slowed down by the ever damping $f_{DP}>0$, leading to subdiffusive dynamics.",
           _RESULTS_II + "; Fig. diffusive_force_vs_diffusiophoretic_force"),)),
    Claim("S2e", "Scenario 2: f_el is predominantly diffusive and drives the relaxation after t_max",
          "diffusive_force_vs_diffusiophoretic_force", (
        _Q(r"In Fig.~\ref{ch2:diffusive_force_vs_diffusiophoretic_force}, $f_{el}$ is predominantly diffusive to the leading "
           r"order and drives the gel relaxation beyond $t_{max}\,.$", _RESULTS_II + "; Fig. diffusive_force_vs_diffusiophoretic_force"),),
        in_notes=False),
    Claim("SD", "superdiffusive swelling followed by subdiffusive relaxation, at all molarities and radii (Scenarios 1-3)",
          "ch2_figure1", (
        _Q(r"At all molarities and exclusion radii in Figs.~\ref{fig:ch2_figure1} and~\ref{fig:ch2_figure5}, the decay from the "
           r"maximum height is governed by the competition between the elastic restoration and the residual diffusiophoretic "
           r"swelling that together lead to a subdiffusive gel relaxation.", _RESULTS_II + "; Figs. ch2_figure1, ch2_figure5"),
        _Q(r"This means that superdiffusive swelling is followed by subdiffusive relaxation, pointing to a tradeoff in the "
           r"swelling-deswelling cycle.", _RESULTS_II),
        _Q(r"When there is only one diffusiophoretic agent present, superdiffusive swelling in Figs.~\ref{fig:ch2_figure1},"
           r"~\ref{fig:ch2_figure5},~\ref{fig:ch2_figure3} is always followed by a subdiffusive contraction due to the "
           r"competition between the elastic and diffusiophoretic body forces", "Sec. Discussion and conclusions")),
        in_notes=False),
    Claim("S3a", "Scenario 3 (acid flow, dp = 0.1): s up to 19.30/tau (5 M), ~44x Scenario 1", "ch2_figure3", (
        _Q(r"The gel exhibits rapid transient swelling, and we record average strain rates up to $19.30 \tau^{-1}$ for 5M acid "
           r"flow (Fig.~\ref{fig:ch2_figure3}a,~b). This corresponds to about 44 times improvement over Scenario 1.",
           _RESULTS_II + "; Fig. ch2_figure3 (a, b)"),)),
    Claim("S3b", "Scenario 3: the four gels (0-5 M) end steady at one equilibrium height, the 0 M bound copper constant",
          "ch2_figure3", (
        _Q(r"For reference, we also simulate gel dynamics under flow without acid (i.e., 0M concentration), which reaches "
           r"equilibrium where the flow induced stress is balanced by the gel elasticity and contractile stress by the constant "
           r"bound agent profile (Fig.~\ref{fig:ch2_figure3}a,~c).", _RESULTS_II + "; Fig. ch2_figure3 (a, c)"),
        _Q(r"Because in our model the contractile stress prefactors $\chi$ and $\gamma$ in Eq.~\ref{eq:stress_tensor_model2} are "
           r"chosen to give an equal contracted gel height, which is motivated by the experiments in Ref.~\cite{Korevaar2020, "
           r"Katke_2024}, the diffusiophoretic swelling of the gel under 1--5M acid flow relaxes to the same equilibrium height, "
           r"this time imposed by the bound-acid induced contractile stresses (Fig.~\ref{fig:ch2_figure3}a).",
           _RESULTS_II + "; Fig. ch2_figure3 (a)"))),
    Claim("S3c", "Scenario 3: U ~ 0.1 (unitless), Peclet ~ 1e-3 in the gel", "ch2_figure3", (
        _Q(r"In our case, $\Delta p=0.1$ yields a flow speed $U\approx 0.1U^{(0)}\equiv0.1\mu \text{m/s}$ well below the "
           r"velocity scale of the gel $U^{(0)}\equiv k_{f,0}\bar{p}/\mu_fH\,,$ rendering our simulations physical.", _RESULTS_II),
        _Q(r"Nonetheless, the Pecl\'{e}t number inside the gel is $Pe\equiv U H/D^{(0)}\sim 10^{-3}\,,$ that is, upon arriving "
           r"in the gel, the dynamics of acid will always remain diffusive regardless of the flow rate.", _RESULTS_II))),
    Claim("S3d", "Scenario 3 dissolves the bound copper faster than Scenario 1", "ch2_figure3", (
        _Q(r"The advantage of Scenario 3 lies in continuous acid supply during gel deformation that dissolves the bound agent "
           r"from the gel backbone at elevated rates (Fig.\ref{fig:ch2_figure3}d), leading to a steeper free agent gradient in "
           r"the gel.", _RESULTS_II + "; Fig. ch2_figure3 (d)"),), in_notes=False),
    Claim("A1", "F_DP(Z) and d eps/dt(Z) at t = 0.1, 0.15, 0.25: higher acid molarity gives a larger diffusiophoretic force "
          "and strain rate", "app_figure2", (
        _Q(r"This leads to a steeper gradient of the released agent in the fluid phase with increasing acid molarity and in "
           r"turn to a higher unitless diffusiophoretic body force defined as $F_{DP}\equiv- \partial(\nu_{DP}\Phi^{(0)})/\partial Z$ "
           r"(see Eq.~\ref{eq:gel_displacement_model2} and Fig.~\ref{fig:app_figure2}).", _RESULTS_II + "; Fig. app_figure2"),
        _Q(r"The increase in $F_{DP}$ improves the average strain rate", _RESULTS_II))),
    Claim("E1", "measured 1 M strain rate (experiments) ~0.4/tau, compared to our Scenario 1, 1 M", "ch2_figure1", (
        _Q(r"For reference, the measured swelling strain rate upon addition of 1 molar (1M) HCl (corresponding to 1M H$^+$) in "
           r"Refs.~\cite{Korevaar2020, Katke_2024} corresponds to $\sim 0.4\tau^{-1}$ for the parameters used in this work "
           r"(Table~\ref{table:simulation_parameters}).", "Sec. Model II"),)),
]
CLAIMS: dict[str, Claim] = {c.id: c for c in _CLAIM_LIST}
# the order in which the paper makes its claims: the measured rate that motivates Model II and
# h0 (Sec. Model II), the Results of Model I, Scenarios 1, 2, 3 (the appendix figures where the
# text cites them), the conclusion's superdiffusive swelling with Scenario 2's relaxation, and
# the appendix's parameters last (the reproduction document follows it; NOTES.md orders by kind)
PAPER_ORDER = ("E1", "P4", "M1", "M2", "M3", "S1b", "S1a", "S1d", "A1", "S1c", "S1e", "S2d", "S2b", "S2a", "SD",
               "S2e", "S2c", "S3a", "S3b", "S3c", "S3d", "P1", "P2", "P3")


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


# ------------------------------------------------------------------- phenomenon guards
SPIKE_MIN = 1e-3  # H: below this the gel does not swell (a spike of 0.001 H is 1 % of the paper's)
RELEASE_MAX = 0.5  # phi_b_total(t_end)/phi_b_total(0) above this: the bound copper is not released


def _swelling(ev, case) -> str | None:
    """Why ``case`` shows no swelling (h_max - h0 below SPIKE_MIN), or None."""
    m = ev.metrics.get(case) or {}
    spike = (m.get("h_max") or 0.0) - (m.get("h0") or 0.0)
    return None if spike >= SPIKE_MIN else f"{case}: the gel does not swell (h_max - h0 = {spike:.2g} H)"


def _release(ev, case) -> str | None:
    """Why ``case`` releases no bound copper (it ends above RELEASE_MAX of its initial amount), or None."""
    r = ev.results.get(case)
    b = np.asarray(r["series"].get("bound_copper", [np.nan]), float) if A.is_ok(r) else np.array([np.nan])
    left = float(b[-1] / b[0]) if b[0] > 0 else float("nan")
    return None if A.finite(left) and left <= RELEASE_MAX else (
        f"{case}: no copper is released (phi_b_total ends at {left:.3g} of its initial value)")


def _absent_all(*guards):
    """An ``absent`` of a number: the first reason any guard gives."""
    def why(ev):
        for guard, case in guards:
            reason = guard(ev, case)
            if reason:
                return reason
        return None

    return why


def _judged(passed: bool, quantity, ours, criterion, note="") -> Judgement:
    return Judgement(REPRODUCED if passed else DIFFERS, quantity, ours, criterion, note)


def _missing(quantity, why) -> Judgement:
    return Judgement(NOT_COMPUTED, quantity, "", "", why)


def _gone(quantity, why, criterion="") -> Judgement:
    return Judgement(ABSENT, quantity, "", criterion, why)


def _steady(chk, t, h) -> tuple[bool, str]:
    """Whether a run ends steady (|dh/dt| over the last tenth of the window <= the configured share
    of its peak) and the measurement in words."""
    rate, peak_rate = A.end_rate(t, h)
    share = rate / peak_rate if peak_rate > 0 else 0.0
    return share <= chk["steady_rate"], f"|dh/dt| at t_end {rate:.2g} ({share:.2g} of its peak)"


# ------------------------------------------------------------------------------- checks
def _check_m1(ev):
    ok, bad = ev.select("model1")
    quantity = "strain and strain rate vs alpha"
    if len(ok) < 2:
        return _missing(quantity, "; ".join(bad) or "fewer than 2 alphas")
    by_alpha = _by_param(ok, "alpha")
    alphas = list(by_alpha)
    m = ev.metrics
    strain = [m[by_alpha[a]]["strain_end"] for a in alphas]
    rate = [m[by_alpha[a]]["s_rise"] for a in alphas]
    criterion = "strain_end and s_rise strictly decreasing in alpha"
    if not any(A.finite(x) and x >= SPIKE_MIN for x in strain):
        return _gone(quantity, f"the gel does not deform at any alpha (strain_end <= {max(strain):.2g})", criterion)
    passed = A.is_monotone(strain, increasing=False) and A.is_monotone(rate, increasing=False)
    ours = ("alpha " + ", ".join(f"{a:g}" for a in alphas) + ": strain_end " + ", ".join(format_value(x, 3) for x in strain)
            + "; s_rise " + ", ".join(format_value(x, 3) for x in rate))
    return _judged(passed, quantity, ours, criterion,
                   ("; ".join(bad) + "; " if bad else "") + "s_rise = strain_end / t_rise (t_rise: 90% of the rise)")


def _check_m1_limit(ev):
    """Permanent deformation, limited where the stresses balance at late times (V_f -> 0)."""
    chk = ev.headline["checks"]
    ok, bad = ev.select("model1")
    quantity = "late-time limit: steady, not relaxing"
    if not ok:
        return _missing(quantity, "; ".join(bad))
    parts, steady_all, kept_all = [], True, True
    for _a, c in _by_param(ok, "alpha").items():
        r = ok[c]
        if _swelling(ev, c):
            return _gone(quantity, _swelling(ev, c))
        steady, said = _steady(chk, r["t"], r["h"])
        m = ev.metrics[c]
        kept = (m["h_end"] - m["h0"]) >= chk["m1_kept"] * (m["h_max"] - m["h0"])
        steady_all &= steady
        kept_all &= kept
        parts.append(f"alpha {r['params']['alpha']:g}: {said}; h_end - h0 = {(m['h_end'] - m['h0']) / (m['h_max'] - m['h0']):.3g} "
                     "of h_max - h0")
    criterion = (f"at t_end every alpha ends steady (|dh/dt| <= {chk['steady_rate']:g} of its peak: the gel's flow V_f has "
                 f"vanished) and keeps >= {chk['m1_kept']:g} of its largest strain (permanent)")
    if not steady_all and kept_all:
        return _missing(quantity, "the window is too short to tell: " + "; ".join(parts))
    return _judged(steady_all and kept_all, quantity, "; ".join(parts), criterion, "; ".join(bad))


def _m2_deviations(r):
    p = r["params"]
    z_end = 1.0 + float(p["alpha"])
    devs, signed = [], []
    for k in range(len(r["t"])):
        prof = A.agent_profile(r, float(r["t"][k]))
        line = p["agent_inlet_fraction"] + (p["agent_outlet_fraction"] - p["agent_inlet_fraction"]) * prof["z"] / z_end
        scale = abs(p["agent_inlet_fraction"] - p["agent_outlet_fraction"]) or 1.0
        d = (np.asarray(prof["phi"], float) - line) / scale
        devs.append(float(np.max(np.abs(d))))
        signed.append((prof, d))
    return np.array(devs), signed


def _check_m2(ev):
    chk = ev.headline["checks"]
    case = ev.figures["model1"]["profile_case"]
    r = ev.results.get(case)
    quantity = f"phi0: slightly disturbed, then linear again ({case})"
    if not A.is_ok(r):
        return _missing(quantity, f"{case}: " + ("not simulated" if r is None else f"failed ({r.get('reason')})"))
    devs, _ = _m2_deviations(r)
    peak_dev, end_dev = float(devs.max()), float(devs[-1])
    criterion = (f"max over t of max|phi0 - line|/phi_in between {chk['m2_disturbed_min']:g} (a disturbance) and "
                 f"{chk['m2_slight_max']:g} (slight); at t_end <= {chk['m2_linear_tol']:g} and below half its peak "
                 "(recovered); t = 0, the imposed profile, is not judged")
    ours = (f"max|phi0 - line|/phi_in: peak {peak_dev:.3g} at t = {r['t'][int(devs.argmax())]:.3g}; "
            f"t_end = {r['t'][-1]:.3g}: {end_dev:.3g}")
    if peak_dev < chk["m2_disturbed_min"]:
        return Judgement(ABSENT, quantity, ours, criterion, "phi0 is never disturbed from the line")
    passed = (peak_dev <= chk["m2_slight_max"] and end_dev <= chk["m2_linear_tol"] and end_dev <= 0.5 * peak_dev)
    return _judged(passed, quantity, ours, criterion)


def _check_m2_dilution(ev):
    chk = ev.headline["checks"]
    case = ev.figures["model1"]["profile_case"]
    r = ev.results.get(case)
    quantity = f"the disturbance dilutes phi0 near the interface ({case})"
    if not A.is_ok(r):
        return _missing(quantity, f"{case}: " + ("not simulated" if r is None else f"failed ({r.get('reason')})"))
    devs, signed = _m2_deviations(r)
    k = int(devs.argmax())
    prof, d = signed[k]
    criterion = ("at the time of the largest disturbance phi0 lies below the line where it departs most, and that place "
                 "lies in the upper half of the gel or within 1 H above the interface (0.5 h <= z <= h + 1)")
    if devs[k] < chk["m2_disturbed_min"]:
        return _gone(quantity, "phi0 is never disturbed from the line", criterion)
    j = int(np.argmax(np.abs(d)))
    z, h = float(prof["z"][j]), float(prof["h"])
    passed = d[j] < 0 and 0.5 * h <= z <= h + 1.0
    ours = (f"t = {r['t'][k]:.3g}: largest departure {d[j]:+.3g} phi_in at z = {z:.3g} H (gel top h = {h:.3g} H)")
    return _judged(bool(passed), quantity, ours, criterion)


def _check_m3(ev):
    """Phi0 = J phi0 in the gel: convex, and more so as the gel swells."""
    chk = ev.headline["checks"]
    case = ev.figures["ap_Phi_model1"]["profile_case"]
    r = ev.results.get(case)
    quantity = f"convexity of Phi0 = J phi0 in the gel ({case})"
    if not A.is_ok(r):
        return _missing(quantity, f"{case}: " + ("not simulated" if r is None else f"failed ({r.get('reason')})"))
    times = [x for x in ev.figures["ap_Phi_model1"]["profile_times"] if x > 0]
    if not times:
        return _missing(quantity, "no profile time after t = 0")
    if float(np.max(r["profiles"]["J"])) - 1.0 < SPIKE_MIN:
        return _gone(quantity, "the gel does not swell (J - 1 < 1e-3 everywhere)")
    rows = []
    for when in [0.0, *times]:
        t, Z, Phi = A.nominal_profile(r, when)
        below, share = A.convexity(Z, Phi)
        rows.append((t, below, share))
    growing = all(b2 >= b1 for (_, b1, _), (_, b2, _) in zip(rows, rows[1:], strict=False))
    t_last, below_last, share_last = rows[-1]
    passed = below_last >= chk["m3_convex_min"] and share_last >= 0.9 and growing
    ours = "; ".join(f"t = {t:.3g}: below its chord by {b:.3g} Phi0(0), convex at {s:.0%} of Z" for t, b, s in rows)
    return _judged(passed, quantity, ours,
                   f"at the last profile time Phi0 lies below its chord by >= {chk['m3_convex_min']:g} of Phi0(0) and is "
                   "convex (second difference >= 0) at >= 90 % of Z, and the depth below the chord grows from t = 0 on")


def _report_s1_2m(ev):
    """The 2 M strain rate: the paper gives none; reported only when it was simulated."""
    s = ev.metric("s1_2M", "s")
    if s is None or "s1_2M" not in ev.figure_cases("ch2_figure1"):
        return None
    return Judgement("reported", "s, 2 M", format_value(s), "reported only (the paper gives no 2 M value)")


def _check_s1d(ev):
    chk = ev.headline["checks"]
    ok, bad = ev.select("ch2_figure1")
    note_bad = "; ".join(bad)
    quantity = "t_max - tau_total"
    by_m = _by_param(ok, "acid_fraction", MOLAR)
    if len(by_m) == 0:
        return _missing(quantity, note_bad)
    thr = ev.analysis["release_threshold"]
    criterion = (f"0 < t_max - tau_total <= {chk['s1d_slightly']:g} tau_total for every molarity (threshold {thr:g}): "
                 "later, and slightly")
    for c in by_m.values():
        gone = _release(ev, c) or _swelling(ev, c)
        if gone:
            return _gone(quantity, gone, criterion)
    m = ev.metrics
    diffs = {mol: m[c]["t_max"] - m[c]["tau_total"] for mol, c in by_m.items()}
    passed = all(A.finite(d) and 0 < d <= chk["s1d_slightly"] * m[by_m[mol]]["tau_total"] for mol, d in diffs.items())
    ours = "; ".join(f"{mol:g} M: t_max {m[c]['t_max']:.3g}, tau_total {m[c]['tau_total']:.3g}" for mol, c in by_m.items())
    return _judged(passed, quantity, ours, criterion, note_bad)


def _check_s1e(ev):
    """Scenarios 1 and 2 return to h0 after the spike."""
    chk = ev.headline["checks"]
    quantity = "relaxes back to h(0)"
    cases = list(dict.fromkeys(ev.figure_cases("ch2_figure1") + ev.figure_cases("ch2_figure5")))
    ok = {c: ev.results[c] for c in cases if ev.ok(c)}
    bad = ev.why_missing(cases)
    if not ok:
        return _missing(quantity, "; ".join(bad))
    criterion = (f"at t_end every gel has come back to within {chk['s1e_back']:g} of its spike above h0, "
                 f"(h_end - h0) <= {chk['s1e_back']:g} (h_max - h0); a gel still relaxing at t_end (|dh/dt| > "
                 f"{chk['steady_rate']:g} of its peak) that has not come back cannot tell")
    parts, passed, undecided = [], True, []
    for c, r in ok.items():
        gone = _swelling(ev, c)
        if gone:
            return _gone(quantity, gone, criterion)
        m = ev.metrics[c]
        back = (m["h_end"] - m["h0"]) / (m["h_max"] - m["h0"])
        here = back <= chk["s1e_back"]
        steady, said = _steady(chk, r["t"], r["h"])
        if not here and not steady:
            undecided.append(f"{c} ({back:.3g} of its spike left; {said})")
        passed &= here
        parts.append(f"{c} {back:.3g}")
    if undecided and not passed:
        return _missing(quantity, "the window is too short to tell: " + "; ".join(undecided))
    return _judged(passed, quantity, "(h_end - h0)/(h_max - h0): " + ", ".join(parts), criterion, "; ".join(bad))


def _check_s2a_linear(ev):
    chk = ev.headline["checks"]
    ok, bad = ev.select("ch2_figure5")
    note_bad = "; ".join(bad)
    quantity = "linearity of s(R_e/R)"
    by_r = _by_param(ok, "exclusion_radius_ratio")
    s = {R: ev.metrics[c]["s"] for R, c in by_r.items()}
    criterion = (f"s strictly increasing, and linear to leading order: in a cubic fit about the middle of the range the "
                 f"quadratic and cubic terms are <= {chk['s2a_leading']:g} of the linear one at its ends")
    if len(s) < 5:
        return _missing(quantity, note_bad or "fewer than 5 radii")
    for c in by_r.values():
        gone = _swelling(ev, c)
        if gone:
            return _gone(quantity, gone, criterion)
    ratio = A.leading_order_ratio(list(s), list(s.values()))
    mono = A.is_monotone(list(s.values()), increasing=True)
    fit = A.linear_fit(list(s), list(s.values()))
    ours = (f"higher-order / linear = {ratio:.3g}; increasing: {mono}; for information: linear fit slope "
            f"{fit['slope']:.3g}/tau, intercept {fit['intercept']:.3g}, R^2 {fit['r2']:.4f}")
    return _judged(bool(mono and A.finite(ratio) and ratio <= chk["s2a_leading"]), quantity, ours, criterion, note_bad)


def _check_s2d(ev):
    ok, bad = ev.select("ch2_figure5")
    quantity = "swelling strain (h_max - h0)/h0 vs R_e/R"
    by_r = _by_param(ok, "exclusion_radius_ratio")
    if len(by_r) < 2:
        return _missing(quantity, "; ".join(bad) or "fewer than 2 radii")
    criterion = "the swelling strain (h_max - h0)/h0 strictly increasing in R_e/R"
    for c in by_r.values():
        gone = _swelling(ev, c)
        if gone:
            return _gone(quantity, gone, criterion)
    strain = [ev.metrics[c]["strain"] for c in by_r.values()]
    ours = ", ".join(f"{R:g}: {x:.3g}" for R, x in zip(by_r, strain, strict=True))
    return _judged(A.is_monotone(strain, increasing=True), quantity, ours, criterion, "; ".join(bad))


def _check_s2b(ev):
    chk = ev.headline["checks"]
    ok, bad = ev.select("ap_phi_varying_R")
    quantity = "spread of phi_b_total/phi_b_total(0) across R_e"
    if len(ok) < 2:
        return _missing(quantity, "; ".join(bad) or "fewer than 2 radii")
    criterion = f"the bound copper decays (ends below {RELEASE_MAX:g} of its start) and max over t of (max_R - min_R) <= {chk['s2b_max_spread']:g}"
    for c in ok:
        gone = _release(ev, c)
        if gone:
            return _gone(quantity, gone, criterion)
    t_ref = next(iter(ok.values()))["t"]
    curves = []
    for r in ok.values():
        b = r["series"]["bound_copper"]
        curves.append(np.interp(t_ref, r["t"], b / b[0]))
    curves = np.array(curves)
    spread = float(np.max(curves.max(0) - curves.min(0)))
    return _judged(spread <= chk["s2b_max_spread"], quantity, f"max_t spread = {spread:.3g} over {len(ok)} radii",
                   criterion, "; ".join(bad))


def _forces_after_peak(ev, quantity, criterion, figure="diffusive_force_vs_diffusiophoretic_force"):
    """Per case of ``figure`` (in R_e order): (case, result, forces, mask t > t_max), and the
    cases that failed; or the row's judgement in place of the rows when no case ran or a gel
    did not swell (there is no relaxation to judge)."""
    ok, bad = ev.select(figure)
    if not ok:
        return None, bad, _missing(quantity, "; ".join(bad))
    ordered = sorted(ok.items(), key=lambda kv: float(kv[1]["params"]["exclusion_radius_ratio"]))
    for c, _r in ordered:
        gone = _swelling(ev, c)
        if gone:
            return None, bad, _gone(quantity, gone, criterion)
    rows = []
    for c, r in ordered:
        fo = A.body_forces(r)
        rows.append((c, r, fo, fo["t"] > ev.metrics[c]["t_max"]))
    return rows, bad, None


def _check_s2c(ev):
    chk = ev.headline["checks"]
    quantity = "f_DP vs f_el after t_max"
    criterion = (f"for t > t_max, f_DP > -{chk['s2c_force_floor']:g} max|f_DP| (damping, > 0) and f_el < 0 where "
                 "significant (restoring): f_DP opposes the elastic restoring force")
    rows, bad, ended = _forces_after_peak(ev, quantity, criterion)
    if ended:
        return ended
    parts, passed = [], True
    for _c, r, fo, after in rows:
        scale = float(np.max(np.abs(fo["f_dp"])))
        fdp_pos = bool(np.all(fo["f_dp"][after] > -chk["s2c_force_floor"] * scale))
        sig = after & (np.abs(fo["f_el"]) > chk["s2c_force_floor"] * np.max(np.abs(fo["f_el"])))
        opposed = bool(np.all(fo["f_el"][sig] < 0)) if sig.any() else False
        passed &= fdp_pos and opposed
        low = float(np.min(fo["f_dp"][after])) / scale if after.any() and scale > 0 else float("nan")
        parts.append(f"R_e/R={r['params']['exclusion_radius_ratio']:g}: f_DP>0 after t_max {fdp_pos} "
                     f"(min {low:+.3g} max|f_DP|), f_el<0 {opposed}")
    return _judged(passed, quantity, "; ".join(parts), criterion, "; ".join(bad))


def _check_s2e(ev):
    chk = ev.headline["checks"]
    quantity = "f_el drives the relaxation after t_max"
    criterion = (f"for t > t_max, |f_el| > |f_DP| at >= {chk['s2e_share']:g} of the times where the forces are significant "
                 "(the elastic force predominates) and f_el < 0 there (it restores)")
    rows, bad, ended = _forces_after_peak(ev, quantity, criterion)
    if ended:
        return ended
    parts, passed = [], True
    for c, r, fo, after in rows:
        big = max(float(np.max(np.abs(fo["f_el"]))), float(np.max(np.abs(fo["f_dp"]))))
        sig = after & ((np.abs(fo["f_el"]) + np.abs(fo["f_dp"])) > chk["s2c_force_floor"] * big)
        if not sig.any():
            return _missing(quantity, f"{c}: no significant force after t_max in the window")
        share = float(np.mean(np.abs(fo["f_el"][sig]) > np.abs(fo["f_dp"][sig])))
        restoring = float(np.mean(fo["f_el"][sig] < 0))
        passed &= share >= chk["s2e_share"] and restoring >= chk["s2e_share"]
        parts.append(f"R_e/R={r['params']['exclusion_radius_ratio']:g}: |f_el| > |f_DP| at {share:.0%}, f_el < 0 at {restoring:.0%}")
    return _judged(passed, quantity, "; ".join(parts), criterion, "; ".join(bad))


def _check_sd(figure: str, what: str):
    """Superdiffusive swelling followed by subdiffusive relaxation, every case of ``figure``."""
    def check(ev):
        ok, bad = ev.select(figure)
        quantity = f"superdiffusive swelling, subdiffusive relaxation ({what})"
        criterion = ("every case: the rise h - h0 ~ t^p with p > 1/2 (faster than diffusive swelling, p = 1/2), and the "
                     "relaxation after t_max decays exponentially at a rate below pi^2/4 = 2.47 (slower than the slowest "
                     "linear poroelastic mode at k_f = k_f0)")
        acid = {c: r for c, r in ok.items() if float(r["params"].get("acid_fraction", 0.0)) > 0}
        if not acid:
            return _missing(quantity, "; ".join(bad) or "no case")
        parts, passed = [], True
        for c, r in acid.items():
            m = ev.metrics[c]
            gone = _swelling(ev, c) or (None if m["h_max"] - m["h_end"] >= SPIKE_MIN else
                                        f"{c}: no relaxation after the peak (h_max - h_end = {m['h_max'] - m['h_end']:.2g} H)")
            if gone:
                return _gone(quantity, gone, criterion)
            p = A.rise_exponent(r["t"], r["h"])
            lam = A.relaxation_rate(r["t"], r["h"], ev.metrics[c]["t_max"])
            if not (A.finite(p) and A.finite(lam)):
                return _missing(quantity, f"{c}: too few stored times in the rise or the relaxation "
                                          f"(exponent {p:.3g}, rate {lam:.3g})")
            here = p > 0.5 and lam < math.pi**2 / 4
            passed &= here
            parts.append(f"{c}: p = {p:.2f}, rate {lam:.3g}")
        return _judged(passed, quantity, "; ".join(parts), criterion, "; ".join(bad))

    return check


def _s3b_check(ev):
    """The four Scenario 3 gels end steady at one height; the 0 M bound copper stays constant."""
    chk = ev.headline["checks"]
    ok, bad = ev.select("ch2_figure3")
    quantity = "the four gels' end heights, each steady"
    by_m = _by_param(ok, "acid_fraction", MOLAR)
    if not (0.0 in by_m and any(m > 0 for m in by_m)):
        return _missing(quantity, "; ".join(bad) or "needs 0 M and at least one acid case")
    criterion = (f"every gel ends steady (|dh/dt| over the last tenth of the window <= {chk['steady_rate']:g} of its peak), "
                 f"the spread of the end heights of 0 M and 1-5 M <= {chk['s3b_equal_tol']:g} H, the 0 M bound copper constant "
                 f"within {chk['s3b_bound_tol']:g}, and the 1-5 M gels swell transiently (h_max - h_end >= {SPIKE_MIN:g} H) "
                 "before they relax")
    for mol, c in by_m.items():
        m = ev.metrics[c]
        if mol > 0 and m["h_max"] - m["h_end"] < SPIKE_MIN:
            return _gone(quantity, f"{c}: no transient swelling to relax from (h_max - h_end = {m['h_max'] - m['h_end']:.2g} H)",
                         criterion)
    steadies, parts = [], []
    for mol, c in by_m.items():
        r = ev.results[c]
        steady, said = _steady(chk, r["t"], r["h"])
        steadies.append(steady)
        parts.append(f"{mol:g} M: h_end {ev.metrics[c]['h_end']:.4f}, {said}")
    zero = ev.results[by_m[0.0]]
    bound = np.asarray(zero["series"].get("bound_copper", [np.nan]), float)
    drift = float(np.max(np.abs(bound - bound[0])) / bound[0]) if bound[0] > 0 else float("nan")
    ends = np.array([ev.metrics[c]["h_end"] for c in by_m.values()])
    spread = float(ends.max() - ends.min())
    window = float(ev.metrics[by_m[0.0]]["t_end"])
    ours = f"spread {spread:.3g} H; 0 M bound copper drift {drift:.2g}; " + "; ".join(parts)
    if not all(steadies):
        return _missing(quantity, f"the window (t_end = {window:g}) is too short to tell: " + "; ".join(
            p for p, st in zip(parts, steadies, strict=True) if not st))
    passed = spread <= chk["s3b_equal_tol"] and A.finite(drift) and drift <= chk["s3b_bound_tol"]
    return _judged(passed, quantity, ours, criterion, "; ".join(bad))


def _check_s3d(ev):
    ok3, bad3 = ev.select("ch2_figure3")
    ok1, bad1 = ev.select("ch2_figure1")
    quantity = "release time, Scenario 3 against Scenario 1"
    s3 = {mol: c for mol, c in _by_param(ok3, "acid_fraction", MOLAR).items() if mol > 0}
    s1 = _by_param(ok1, "acid_fraction", MOLAR)
    both = [mol for mol in s3 if mol in s1]
    criterion = "tau_total(Scenario 3) < tau_total(Scenario 1) at every molarity both show"
    if not both:
        return _missing(quantity, "; ".join(bad3 + bad1) or "no molarity in both scenarios")
    for mol in both:
        gone = _release(ev, s3[mol])
        if gone:
            return _gone(quantity, gone, criterion)
    m = ev.metrics
    pairs = {mol: (m[s3[mol]]["tau_total"], m[s1[mol]]["tau_total"]) for mol in both}
    passed = all(A.finite(a) and (not A.finite(b) or a < b) for a, b in pairs.values())
    ours = "; ".join(f"{mol:g} M: {a:.3g} (S3) vs {b:.3g} (S1)" for mol, (a, b) in pairs.items())
    return _judged(passed, quantity, ours, criterion, "; ".join(bad3 + bad1))


def _check_a1(ev):
    """At each time the paper names (0.1, 0.15, 0.25; config analysis.profile_times), max_Z F_DP
    and the gel average of d eps/dt increase with molarity. A time outside a run's window is
    not judged on another one: the row is not computed, naming the time and the window."""
    ok, bad = ev.select("app_figure2")
    by_m = _by_param(ok, "acid_fraction", MOLAR)
    times = list(ev.analysis["profile_times"])
    label = "profiles at t = " + ", ".join(f"{x:g}" for x in times)
    if len(by_m) < 2:
        return _missing(label, "; ".join(bad) or "fewer than 2 molarities")
    criterion = ("at every t of " + ", ".join(f"{x:g}" for x in times) + ": max_Z F_DP and the gel average of d eps/dt "
                 "(= dh/dt) increase with molarity")
    # first the window: a run that ends before a named time shows neither a release nor its absence
    for when in times:
        for mol, c in by_m.items():
            if A.stored_index(ok[c]["t"], when) is None:
                t = np.asarray(ok[c]["t"], float)
                return _missing(label, f"{mol:g} M: t = {when:g} lies outside the simulated window [{t[0]:g}, {t[-1]:g}]; "
                                       "not judged at another time")
    for c in by_m.values():
        gone = _release(ev, c)
        if gone:
            return _gone(label, gone, criterion)
    parts, passed = [], True
    for when in times:
        fmax, rmax, used = [], [], set()
        for c in by_m.values():
            r = ok[c]
            k = A.stored_index(r["t"], when)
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
    return _judged(passed, label, "; ".join(parts), criterion, "; ".join(bad))


# ------------------------------------------------------------------- what the pipeline tries
_S1 = ("s1_1M", "s1_2M", "s1_5M")
_S2 = ("s2_R1.00", "s2_R2.00", "s2_R3.00")  # three radii: S2a's numbers, S2b-S2e (its linearity needs five: not tried)
_S3_ACID = ("s3_0M", "s3_1M", "s3_5M")  # S3a's, and S3b's gels with and without acid
_M1 = ("model1_alpha20", "model1_alpha770")  # the profile case and the experiment's alpha: enough for M1's order
# the two largest exclusion radii: the largest spikes (S2d), the last gels to relax back (S1e)
_S2_SLOWEST = ("s2_R2.75", "s2_R3.00")
COUNTERFACTUALS: dict[str, Counterfactual] = {c.name: c for c in [
    Counterfactual("mixing_stress", "the mixing-entropy stress on, prefactor 4000 (the Table's units, NOTES 2)",
                   {"mixing_prefactor": 4000.0}, _M1 + _S1 + _S2),
    Counterfactual("no_mixing_stress", "no mixing-entropy stress (prefactor 0, NOTES 2)", {"mixing_prefactor": 0.0},
                   _M1 + _S1 + _S2),
    Counterfactual("interface_physical", "the interface flux with its factor alpha (mass conserved, NOTES 3)",
                   {"interface_flux_scaling": "physical"}, _S1 + _S2),
    Counterfactual("inlet_fixed", "Scenario 3 inlet: a fixed acid fraction at Z = 0 (NOTES 4)",
                   {"inlet_condition": "fixed_fraction"}, _S3_ACID),
    Counterfactual("inlet_flux", "Scenario 3 inlet: the text's acid flux Q+ = phi_f U (NOTES 4)",
                   {"inlet_condition": "flux"}, _S3_ACID),
    Counterfactual("no_copper_scaling", "no Stokes-Einstein scaling of xi_Cu (NOTES 5)",
                   {"scale_copper_diffusivity": False}, _S2),
    Counterfactual("long_window", "a window of t_end = 10 instead of 2 (NOTES 10: the paper gives none)",
                   {"t_end": 10.0}, _S2_SLOWEST),
    Counterfactual("kf0_appendix", "k_f0 = 4e-19 m^2 in the estimation of a and b (the appendix, NOTES 1)",
                   {"bare_permeability_m2": 4e-19}, (), estimates=True),
    Counterfactual("kf0_table", "k_f0 = 1e-19 m^2 in the estimation of a and b (the Table, NOTES 1)",
                   {"bare_permeability_m2": 1e-19}, (), estimates=True),
]}
_CF_S1 = ("mixing_stress", "no_mixing_stress", "interface_physical")
_CF_M1 = ("mixing_stress", "no_mixing_stress")
_CF_S2 = ("mixing_stress", "no_mixing_stress", "no_copper_scaling", "interface_physical")
_CF_S3 = ("inlet_fixed", "inlet_flux")


# ------------------------------------------------------------------- the paper against itself
def paper_consistency() -> list[dict[str, Any]]:
    """Where the paper's own numbers cannot hold together (a finding about the paper, not a
    verdict on a reading): with s = (h_max - h0)/(h0 t_max) and t_max >~ tau_total (S1d), S1a and
    S1c give h_max - h0 >= s h0 tau_total, against S1b's '~0.1 H' at every molarity."""
    h0 = ENTRIES["P4"].paper
    out = []
    for m in (1, 5):
        s, tau = ENTRIES[f"S1c {m}M"].paper, ENTRIES[f"S1a {m}M"].paper
        low = s * h0 * tau
        out.append({"claims": "S1b against S1a + S1c", "molarity": f"{m} M",
                    "implied": f"h_max - h0 >= s h0 tau_total = {s:g} x {h0:g} x {tau:g} = {low:.3g} H",
                    "paper": "~0.1 H (S1b)", "lower_bound": low})
    return out


def _s1b_note(ev) -> str:
    low = {r["molarity"]: r["lower_bound"] for r in paper_consistency()}
    return ("the paper's own S1a and S1c imply h_max - h0 >= " + ", ".join(f"{v:.3g} H at {k}" for k, v in low.items())
            + ": '~0.1 H' cannot hold at 5 M (a finding about the paper)")



# --------------------------------------------------------------------------------- rows
def _s1(molar: int) -> str:
    return f"s1_{molar}M"


ROWS: list[Number | Check] = [
    # P1-P4: parameter estimation (appendix "Determination of simulation parameters")
    Number("P1", "P1", "gamma", 6.08, "parameter", _estimate("gamma"), study=False, option="gamma",
           rationale="the engine solves the appendix's stress balance for gamma; the printed value to 1 %"),
    Number("P2", "P2", "chi", 3.04, "parameter", _estimate("chi"), study=False, option="chi",
           rationale="the same balance with Phi_b+ = 0.036 gives chi; the printed value to 1 %"),
    Number("P3 a", "P3", "a", 1.67e-10, "parameter", _estimate("perm_a"), counterfactuals=("kf0_appendix", "kf0_table"),
           note="with k_f0 = 4e-19 m^2 (appendix; NOTES 1)", study=False, option="perm_a",
           rationale="the appendix's two limits of k_f solved for a; the printed value to 1 %"),
    Number("P3 b", "P3", "b", 2.5e8, "parameter", _estimate("perm_b"), counterfactuals=("kf0_appendix", "kf0_table"), study=False, option="perm_b",
           rationale="the same two limits solved for b; the printed value to 1 %"),
    Number("P4", "P4", "h(0) of the Model II simulations", 0.9057, "parameter", _initial_height, study=False,
           rationale="the initial state the engine builds from Eq. ch2_initial_cond must have the printed height"),
    # Model I
    Check("M1", "M1", _check_m1, quantity="strain and strain rate", counterfactuals=_CF_M1,
          rationale="'lower alpha results in both a higher strain and strain rate': both must fall as alpha grows; "
                    "one alpha out of order fails it, and a gel that does not deform at all is absent"),
    Check("M1 limit", "M1", _check_m1_limit, quantity="late-time limit", counterfactuals=_CF_M1,
          rationale="'permanent deformations', 'the maximum limiting strain ... at late times' with V_f -> 0: every gel "
                    "must end steady (no flow left) and keep its strain; a gel that relaxes back fails it, one still "
                    "moving at t_end cannot tell"),
    Check("M2", "M2", _check_m2, figures=("model1:profile",), quantity="phi0: slightly disturbed", counterfactuals=_CF_M1,
          rationale="'starts from a linear function' is imposed (not judged); 'becomes only slightly disturbed' needs a "
                    "disturbance that is small, 'eventually recovers a linear profile' a late profile on the line again: "
                    "no disturbance is absent, a large one or one that stays fails it"),
    Check("M2 dilution", "M2", _check_m2_dilution, figures=("model1:profile",), quantity="the disturbance dilutes", counterfactuals=_CF_M1,
          rationale="'dilutes the solute profile closer to the gel-supernatant interface': phi0 must fall below the line, "
                    "most near the interface; an excess, or a dip deep in the gel, fails it"),
    Check("M3", "M3", _check_m3, figures=("ap_Phi_model1:profile",), study=False, counterfactuals=_CF_M1,
          rationale="'the convexity ... becomes pronounced due to the gel swelling': Phi0 = J phi0 must be convex and grow "
                    "more so in time; a straight or concave profile, or one that flattens, fails it"),
    # Scenario 1
    *[Number(f"S1a {m}M", "S1a", f"tau_total, {m:g} M", paper, "relative", _metric(_s1(m), "tau_total"), (_s1(m),),
             note=_release_note(_s1(m)), fit=True, absent=_absent_all((_release, _s1(m))), counterfactuals=_CF_S1,
             rationale="the printed release times to 10 % (the paper defines no threshold: config release_threshold, "
                       "whose range is tried as an analysis choice); no release at all is absent")
      for m, paper in ((1, 0.27), (2, 0.18), (5, 0.12))],
    *[Number(f"S1b {m}M", "S1b", f"h_max - h0, {m:g} M", 0.1, "approximate", _spike(_s1(m)), (_s1(m),),
             absent=_absent_all((_swelling, _s1(m))), counterfactuals=_CF_S1, note=_s1b_note,
             rationale="'a temporal spike with a magnitude ~0.1 H' at every molarity: each spike within 30 % of 0.1 H; no "
                       "spike is absent")
      for m in (1, 2, 5)],
    Number("S1c 1M", "S1c", "s, 1 M", 0.44, "relative", _metric("s1_1M", "s"), ("s1_1M",), fit=True,
           absent=_absent_all((_swelling, "s1_1M")), counterfactuals=_CF_S1,
           rationale="s = (h_max - h0)/(h0 t_max) as the paper defines it, to 10 % of the printed 0.44"),
    Check("S1c 2M", "S1c", _report_s1_2m, study=False, reported=True),
    Number("S1c 5M", "S1c", "s, 5 M", 2.02, "relative", _metric("s1_5M", "s"), ("s1_5M",), fit=True,
           absent=_absent_all((_swelling, "s1_5M")), counterfactuals=_CF_S1,
           rationale="the same definition, to 10 % of the printed 2.02"),
    Number("S1c ratio", "S1c", "s(5 M)/s(1 M)", 2.02 / 0.44, "relative", _ratio("s1_5M", "s1_1M"), ("s1_5M", "s1_1M"),
           note="the text says 'up to three times', the abstract 'up to four times' (NOTES 7)", derived=("S1c 1M", "S1c 5M"),
           absent=_absent_all((_swelling, "s1_1M"), (_swelling, "s1_5M")), counterfactuals=_CF_S1,
           rationale="the ratio of the two printed rates (4.6), to 10 %"),
    Check("S1d", "S1d", _check_s1d, counterfactuals=_CF_S1,
          rationale="'at a slightly later time t_max than the total agent release time': t_max after tau_total, by less than "
                    "half of tau_total; a peak before the release, or long after it, fails it"),
    Check("S1e", "S1e", _check_s1e, figures=("ch2_figure1", "ch2_figure5"), study=False,
          counterfactuals=(*_CF_S1, "long_window"),
          rationale="'relaxes to the COOH-induced final height h(infinity) ~ h(0)': each gel of Scenarios 1 and 2 must come "
                    "back to within a tenth of its spike; one that stays swollen fails it"),
    Number("E1", "E1", "s, 1 M (vs experiment)", 0.4, "approximate", _metric("s1_1M", "s"), ("s1_1M",),
           note="experimental value converted to tau units by the paper", fit=True,
           absent=_absent_all((_swelling, "s1_1M")), counterfactuals=_CF_S1,
           rationale="our 1 M strain rate within 30 % of the measured ~0.4/tau"),
    # Scenario 2
    Number("S2a 3R", "S2a", "s at R_e = 3R", 10.89, "relative", _metric("s2_R3.00", "s"), ("s2_R3.00",), fit=True,
           absent=_absent_all((_swelling, "s2_R3.00")), counterfactuals=_CF_S2,
           rationale="the printed 10.89/tau at R_e = 3R, to 10 %"),
    Number("S2a ratio", "S2a", "s(3R)/s(R)", 25.0, "approximate", _ratio("s2_R3.00", "s2_R1.00"), ("s2_R3.00", "s2_R1.00"),
           note="paper: '~25 times'; 10.89/0.44 = 24.8", derived=("S2a 3R",),
           absent=_absent_all((_swelling, "s2_R3.00"), (_swelling, "s2_R1.00")),
           counterfactuals=_CF_S2,
           rationale="'~25 times faster than in the linear regime': s(3R)/s(R) within 30 % of 25"),
    Check("S2a lin", "S2a", _check_s2a_linear, counterfactuals=_CF_S2,
          rationale="'must both be linear in R_e to leading order': a line with any intercept passes, s ~ R_e^2 (higher "
                    "terms 0.25 of the linear one) and an S-shaped curve fail; no swelling is absent"),
    Check("S2d", "S2d", _check_s2d, figures=("ch2_figure5",), counterfactuals=_CF_S2, study=False,
          rationale="'an increase ... in hydrogel swelling strain ... with bigger R_e': the peak strain must grow with R_e"),
    Check("S2b", "S2b", _check_s2b, counterfactuals=_CF_S2,
          rationale="'the decay of the bound copper ... remains independent of R_e': the normalised decay curves must "
                    "coincide within 0.05; a decay that depends on R_e fails it, no decay at all is absent"),
    Check("S2c", "S2c", _check_s2c, counterfactuals=_CF_S2,
          rationale="'the ever damping f_DP > 0' slowing 'this elastic restoration': after t_max f_DP must stay positive "
                    "and f_el negative; f_DP turning negative fails it"),
    Check("S2e", "S2e", _check_s2e, study=False, counterfactuals=_CF_S2,
          rationale="'f_el is predominantly diffusive ... and drives the gel relaxation beyond t_max': the elastic force "
                    "must outweigh f_DP and restore for most of the relaxation"),
    Check("SD S1", "SD", _check_sd("ch2_figure1", "Scenario 1"), figures=("ch2_figure1",), counterfactuals=_CF_S1,
          study=False, quantity="superdiffusive swelling, subdiffusive relaxation (Scenario 1)",
          rationale="superdiffusive: faster than the t^(1/2) of diffusive swelling; subdiffusive: slower than diffusive "
                    "relaxation (the slowest linear poroelastic mode, pi^2/4); a diffusive rise or a fast decay fails it"),
    Check("SD S2", "SD", _check_sd("ch2_figure5", "Scenario 2"), figures=("ch2_figure5",), counterfactuals=_CF_S2,
          study=False, quantity="superdiffusive swelling, subdiffusive relaxation (Scenario 2)",
          rationale="the same, at every radius"),
    Check("SD S3", "SD", _check_sd("ch2_figure3", "Scenario 3"), figures=("ch2_figure3",), counterfactuals=_CF_S3,
          study=False, quantity="superdiffusive swelling, subdiffusive relaxation (Scenario 3)",
          rationale="the same, for the acid flows of Scenario 3 (the conclusion names Fig. ch2_figure3 too)"),
    # Scenario 3
    Number("S3a 5M", "S3a", "s, 5 M flow", 19.30, "relative", _metric("s3_5M", "s"), ("s3_5M",), note=_s3_rates_note, fit=True,
           absent=_absent_all((_swelling, "s3_5M")), counterfactuals=_CF_S3,
           rationale="the printed 19.30/tau, to 10 %"),
    Number("S3a ratio", "S3a", "s(S3, 5 M)/s(S1, 1 M)", 19.30 / 0.44, "approximate", _ratio("s3_5M", "s1_1M"),
           ("s3_5M", "s1_1M"), note="paper: 'about 44 times'", derived=("S3a 5M", "S1c 1M"),
           absent=_absent_all((_swelling, "s3_5M"), (_swelling, "s1_1M")), counterfactuals=_CF_S3,
           rationale="'about 44 times improvement over Scenario 1': within 30 % of 19.30/0.44"),
    Check("S3b", "S3b", _s3b_check, counterfactuals=_CF_S3,
          rationale="the 0 M gel 'reaches equilibrium' with 'the constant bound agent profile', and 1-5 M 'relaxes to the "
                    "same equilibrium height' (chi and gamma give one contracted height): all four must end steady at one "
                    "height; one apart fails it, a window too short to see them steady cannot tell, no transient is absent"),
    Number("S3c U", "S3c", "U (median over t, {case})", 0.1, "order_log10", _flow_speed, ("s3_1M",),
           note=_flow_note, choose=_flow_case,
           rationale="'U ~ 0.1': the flow speed within half a decade; a property of the flow at dp = 0.1, which occurs "
                     "whether or not acid reacts"),
    Number("S3c Pe", "S3c", "Pe = U/xi_Cu ({case})", 1e-3, "order_log10", _peclet, ("s3_1M",),
           note="Pe = U H / D^(0) with D^(0) = D_Cu in the gel", choose=_flow_case,
           rationale="'Pe ~ 1e-3': within half a decade; set by U and the gel's diffusivity"),
    Check("S3d", "S3d", _check_s3d, figures=("ch2_figure3", "ch2_figure1"), study=False, counterfactuals=_CF_S3,
          rationale="'dissolves the bound agent ... at elevated rates': Scenario 3 must release its copper sooner than "
                    "Scenario 1 at each molarity; slower fails it, no release is absent"),
    # appendix profiles
    Check("A1", "A1", _check_a1, counterfactuals=_CF_S1,
          rationale="'a higher unitless diffusiophoretic body force' and strain rate with molarity, shown at t = 0.1, 0.15, "
                    "0.25: the order must hold at each time; one time out of order fails it"),
]


ENTRIES: dict[str, Number | Check] = {e.key: e for e in ROWS}


def row_cases(entry: Number | Check, ev: Evidence) -> list[str]:
    """The simulations a row reads (what the reproduction document names as its source)."""
    if isinstance(entry, Number):
        if entry.choose is not None:
            case = entry.choose(ev)
            return [case] if case else []
        return list(entry.cases)
    out: list[str] = []
    for fig in entry.figures or (CLAIMS[entry.claim].figure,):
        name, _, what = fig.partition(":")
        spec = ev.figures.get(name) or {}
        out += [spec["profile_case"]] if what == "profile" and spec.get("profile_case") else list(spec.get("cases") or ())
    return list(dict.fromkeys(out))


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
