"""The report: the paper's simulated figures (one registry) and their captions.

:data:`FIGURES` lists every figure the pipeline draws, by the paper's label: the report
category it appears in, its short target alias and what it shows. The Snakemake rules,
the per-figure targets and the captions all read it (:func:`geldp.plotting.paper.make_figure`
draws each).

:func:`caption` writes a figure's caption in reStructuredText: the description, then
every claim of the registry (:mod:`geldp.study.claims`) the figure shows, with its verdict
under each reading (``results/readings/<reading>/tables/headline.json``). The pipeline's
``captions`` job writes them after the headlines, so the captions never read ``results/``
while the workflow is parsed.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from .study.claims import CLAIMS


@dataclass(frozen=True)
class Figure:
    label: str
    category: str
    description: str
    alias: str | None = None


_FIGURES = [
    Figure("model1", "1 Model I",
           "Model I (Fig. model1). (a) Gel height h/H versus t/tau for each supernatant size alpha; (b) true agent "
           "fraction phi0 across gel and supernatant at several times for alpha = 20 (lab frame z; symlog axis)."),
    Figure("ap_Phi_model1", "1 Model I",
           "Model I (Fig. ap_Phi_model1). Nominal agent fraction Phi0 = J phi0 across the gel (material coordinate Z), "
           "alpha = 20, at several times."),
    Figure("ch2_figure1", "2 Model II, Scenario 1",
           "Scenario 1 (Fig. ch2_figure1). (a) h/H versus t/tau for 1, 2, 5 M acid added to the supernatant, with the "
           "average strain rate s and t_max in the legend; (b) total bound copper phi_b_total(t), dashed lines at "
           "tau_total (definition: config analysis.release_threshold).", alias="fig_scenario1"),
    Figure("app_figure2", "2 Model II, Scenario 1",
           "Appendix (Fig. app_figure2). (a)-(c) diffusiophoretic body force F_DP(Z) and (d)-(f) strain rate "
           "d eps/dt (Z) at t = 0.1, 0.15, 0.25 tau for 1, 2, 5 M acid."),
    Figure("ch2_figure5", "3 Model II, Scenario 2",
           "Scenario 2 (Fig. ch2_figure5). (a) h/H versus t/tau for R_e/R in [1, 3] (1 M acid); (b) average strain "
           "rate s versus R_e/R with a least-squares line.", alias="fig_scenario2"),
    Figure("ap_phi_varying_R", "3 Model II, Scenario 2",
           "Scenario 2 (Fig. ap_phi_varying_R). Total bound copper phi_b_total(t) for R_e/R in [1, 3]."),
    Figure("diffusive_force_vs_diffusiophoretic_force", "3 Model II, Scenario 2",
           "Scenario 2 (Fig. diffusive_force_vs_diffusiophoretic_force). Height-averaged diffusiophoretic force "
           "f_DP = int_0^1 F_DP dZ (blue) and elastic force f_el = int_0^1 (1/2) d(J - 1/J)/dZ dZ (black) versus "
           "t/tau for R_e = R, 2R, 3R.", alias="fig_forces"),
    Figure("ch2_figure3", "4 Model II, Scenario 3",
           "Scenario 3 (Fig. ch2_figure3). (a) h/H versus t/tau under flow (dp = 0.1) with 0, 1, 2, 5 M acid feed; "
           "(b) semilog early-time inset with t_max and s; (c) phi_b_total(t); (d) its semilog inset.",
           alias="fig_scenario3"),
]
FIGURES: dict[str, Figure] = {f.label: f for f in _FIGURES}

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
