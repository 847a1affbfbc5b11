"""The report: the paper's simulated figures (one registry) and their captions.

:data:`FIGURES` declares every figure the pipeline draws, once (:class:`Figure`): by the
paper's label, the report category it appears in, its short target alias, what it shows, the
kind of case it draws, its configuration's keys and defaults and what it reads from a result.
The Snakemake rules, the per-figure targets, what the simulations store, the configuration's
schema and the captions all read it; ``geldp.plotting.paper.fig_<label>`` draws each.

:func:`caption` writes a figure's caption in reStructuredText: the description, then
every claim of the registry (:mod:`geldp.study.claims`) the figure shows, with its verdict
under each reading (``results/readings/<reading>/tables/headline.json``). The pipeline's
``captions`` job writes them after the headlines, so the captions never read ``results/``
while the workflow is parsed.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from .study.claims import CLAIMS


@dataclass(frozen=True)
class Setting:
    """A key a figure's configuration entry may hold (config ``figures.<label>.<key>``): what it
    means, and its JSON schema (a fragment of workflow/schemas/config.schema.yaml)."""

    description: str
    schema: Mapping[str, Any]


# the keys of a figure's configuration entry (each figure declares its own and their defaults)
SETTINGS: dict[str, Setting] = {
    "cases": Setting("the cases drawn", {"$ref": "#/definitions/case_list"}),
    "profile_case": Setting("the case whose profiles are drawn", {"$ref": "#/definitions/case_name"}),
    "profile_times": Setting("the times (tau) of the profiles", {"$ref": "#/definitions/times"}),
    "inset_t_max": Setting("right end (tau) of the semilog insets (b), (d)",
                           {"type": "number", "exclusiveMinimum": 0, "maximum": 1.0e6}),
}
_PROFILE_M2 = ("J", "free_copper", "z_supernatant", "supernatant_copper")


@dataclass(frozen=True)
class Figure:
    """One figure of the paper, declared once: its label (the paper's), report category and
    description, its target alias, the kind of case it draws (geldp.engine.cases.Case.kind),
    its configuration entry's keys with their defaults (``settings``: ``cases`` at least; config
    ``figures.<label>`` overrides them), the profiles it reads from each of its results
    (``reads``) and from its ``profile_case`` (``profile_reads``). It is drawn by
    ``geldp.plotting.paper.fig_<label>``; the rules, targets, what the simulations store
    (geldp.pipeline.runner.CONSUMERS), the schema's ``figures`` section, docs/config.md and the
    captions derive from it."""

    label: str
    category: str
    description: str
    kind: str
    settings: Mapping[str, Any]
    alias: str | None = None
    reads: tuple[str, ...] = ()
    profile_reads: tuple[str, ...] = ()

    @property
    def title(self) -> str:
        """What it is, e.g. "Model I (Fig. model1)": the description up to its figure label."""
        head, sep, _ = self.description.partition(f"(Fig. {self.label})")
        return f"{head}{sep}" if sep else self.description.split(". ")[0]


_MODEL1_CASES = ["model1_alpha10", "model1_alpha20", "model1_alpha80", "model1_alpha200", "model1_alpha770"]
_PROFILE_TIMES = [0.0, 0.05, 0.2, 0.5, 1.0, 2.0, 5.0]
_S1_CASES = ["s1_1M", "s1_2M", "s1_5M"]
_S2_CASES = [f"s2_R{1.0 + 0.25 * k:.2f}" for k in range(9)]
_FIGURES = [
    Figure("model1", "1 Model I",
           "Model I (Fig. model1). (a) Gel height h/H versus t/tau for each supernatant size alpha; (b) true agent "
           "fraction phi0 across gel and supernatant at several times for alpha = 20 (lab frame z; symlog axis).",
           "Model I", {"cases": _MODEL1_CASES, "profile_case": "model1_alpha20", "profile_times": _PROFILE_TIMES},
           profile_reads=_PROFILE_M2),
    Figure("ap_Phi_model1", "1 Model I",
           "Model I (Fig. ap_Phi_model1). Nominal agent fraction Phi0 = J phi0 across the gel (material coordinate Z), "
           "alpha = 20, at several times.",
           "Model I", {"cases": ["model1_alpha20"], "profile_case": "model1_alpha20", "profile_times": _PROFILE_TIMES},
           reads=("free_copper",)),
    Figure("ch2_figure1", "2 Model II, Scenario 1",
           "Scenario 1 (Fig. ch2_figure1). (a) h/H versus t/tau for 1, 2, 5 M acid added to the supernatant, with the "
           "average strain rate s and t_max in the legend; (b) total bound copper phi_b_total(t), dashed lines at "
           "tau_total (definition: config analysis.release_threshold).",
           "Model II, Scenario 1", {"cases": _S1_CASES}, alias="fig_scenario1"),
    Figure("app_figure2", "2 Model II, Scenario 1",
           "Appendix (Fig. app_figure2). (a)-(c) diffusiophoretic body force F_DP(Z) and (d)-(f) strain rate "
           "d eps/dt (Z) at t = 0.1, 0.15, 0.25 tau for 1, 2, 5 M acid.",
           "Model II, Scenario 1", {"cases": _S1_CASES}, reads=("strain_rate", "diffusiophoretic_force")),
    Figure("ch2_figure5", "3 Model II, Scenario 2",
           "Scenario 2 (Fig. ch2_figure5). (a) h/H versus t/tau for R_e/R in [1, 3] (1 M acid); (b) average strain "
           "rate s versus R_e/R with a least-squares line.",
           "Model II, Scenario 2", {"cases": _S2_CASES}, alias="fig_scenario2"),
    Figure("ap_phi_varying_R", "3 Model II, Scenario 2",
           "Scenario 2 (Fig. ap_phi_varying_R). Total bound copper phi_b_total(t) for R_e/R in [1, 3].",
           "Model II, Scenario 2", {"cases": _S2_CASES}),
    Figure("diffusive_force_vs_diffusiophoretic_force", "3 Model II, Scenario 2",
           "Scenario 2 (Fig. diffusive_force_vs_diffusiophoretic_force). Height-averaged diffusiophoretic force "
           "f_DP = int_0^1 F_DP dZ (blue) and elastic force f_el = int_0^1 (1/2) d(J - 1/J)/dZ dZ (black) versus "
           "t/tau for R_e = R, 2R, 3R.",
           "Model II, Scenario 2", {"cases": ["s2_R1.00", "s2_R2.00", "s2_R3.00"]}, alias="fig_forces",
           reads=("diffusiophoretic_force", "elastic_force")),
    Figure("ch2_figure3", "4 Model II, Scenario 3",
           "Scenario 3 (Fig. ch2_figure3). (a) h/H versus t/tau under flow (dp = 0.1) with 0, 1, 2, 5 M acid feed; "
           "(b) semilog early-time inset with t_max and s; (c) phi_b_total(t); (d) its semilog inset.",
           "Model II, Scenario 3", {"cases": ["s3_0M", "s3_1M", "s3_2M", "s3_5M"], "inset_t_max": 0.5},
           alias="fig_scenario3"),
]
FIGURES: dict[str, Figure] = {f.label: f for f in _FIGURES}
for _figure in _FIGURES:
    _unknown = sorted(set(_figure.settings) - set(SETTINGS))
    if not _figure.settings.get("cases") or _unknown or (_figure.profile_reads and "profile_case" not in _figure.settings):
        raise ValueError(f"figure {_figure.label}: its settings need 'cases' (and 'profile_case' for profile_reads), "
                         f"and only keys of SETTINGS ({', '.join(SETTINGS)}); unknown: {', '.join(_unknown) or 'none'}")

PARAMETERS_DESCRIPTION = (
    "Parameters: the paper's Table (and appendix) values next to the values our simulations use, including the "
    "estimates gamma, chi (P1, P2) and the permeability coefficients a, b (P3) computed by the engine "
    "(``geldp estimate``). See NOTES 1, 2 and 8 for the ambiguous entries.")

# captions written by the pipeline: every figure, and the parameter table
CAPTIONS = [*FIGURES, "parameters"]


def _rst(text: str) -> str:
    """Plain text safe in reStructuredText (no inline markup from '*', '`', '|' or '_')."""
    for ch in "\\*`|_":
        text = text.replace(ch, "\\" + ch)
    return text


def _jinja_literal(text: str) -> str:
    """RST text inside a ``{% raw %}`` block of the caption template (Snakemake renders every
    caption with Jinja2): nothing in it can end the block."""
    return "{% raw %}" + text.replace("{%", "{ %").replace("%}", "% }") + "{% endraw %}"


def _claims_section(label: str, verdicts: Mapping[str, str]) -> list[str]:
    shown = [c for c in CLAIMS.values() if c.figure == label]
    lines = []
    if shown:
        lines += ["Claims shown here and their verdicts (results/readings/<reading>/tables/headline.csv):", ""]
        for c in shown:
            lines += [f"- **{c.id}** -- {_rst(c.text)}.", f"  Verdict: {_rst(verdicts.get(c.id, 'not computed'))}", ""]
    return lines


def caption(label: str, verdicts: Mapping[str, Mapping[str, str]]) -> str:
    """The RST caption of a figure (or ``"parameters"``): description, claims, verdicts.

    ``verdicts``: reading -> claim id -> the headline's verdict text (``headline.json``
    ``by_claim``). The caption is a Jinja2 template (Snakemake renders captions with the job's
    wildcards): it shows the verdicts of the reading the figure or table belongs to.
    """
    description = PARAMETERS_DESCRIPTION if label == "parameters" else FIGURES[label].description
    lines = [_jinja_literal(description), ""]
    for k, (reading, by_claim) in enumerate(verdicts.items()):
        lines.append(("{% if" if k == 0 else "{% elif") + f" snakemake.wildcards.reading == {reading!r} %}}")
        lines += [f"Reading **{reading}**.", ""]
        lines += [_jinja_literal(line) if line else "" for line in _claims_section(label, by_claim)]
    if verdicts:
        lines.append("{% endif %}")
    if label != "parameters":
        lines.append("A simulation that failed (ill-posed model, engine exit status 3) is listed in red on the "
                     "figure with the engine's reason.")
    return "\n".join(lines) + "\n"
