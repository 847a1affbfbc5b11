# Reproduction pipeline for "A hyperelastic theory for nonlinear hydrogel
# diffusiophoresis" (Katke & Kaplan). See docs/pipeline.md.
#
#   snakemake                      everything (cores etc. from profiles/default)
#   snakemake fig_ch2_figure1      one figure, only the simulations it needs
#   snakemake --report results/report.html

from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


validate(config, "workflow/schemas/config.schema.yaml")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/figures.smk"


rule all:
    input:
        ALL_FIGURES,
        ALL_TABLES,
    default_target: True
