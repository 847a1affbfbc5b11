# Reproduction pipeline for "A hyperelastic theory for nonlinear hydrogel
# diffusiophoresis" (Katke & Kaplan). See docs/pipeline.md.
#
#   snakemake                      everything (cores etc. from profiles/default)
#   snakemake fig_ch2_figure1      one figure, only the simulations it needs
#   snakemake --report results/report.html

from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


# one clear line for a bad key or value, before anything is planned (docs/reliability.md)
include: "workflow/rules/validate.smk"


validate(config, "workflow/schemas/config.schema.yaml")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/benchmark.smk"
include: "workflow/rules/stress.smk"
include: "workflow/rules/integrity.smk"
include: "workflow/rules/sensitivity.smk"


onstart:
    # SIGINT, SIGTERM, SIGHUP: the engine's runs in this process (simulate, stress jobs
    # run in-process) stop inside their current time step, then Snakemake's own handler
    # shuts the workflow down (docs/reliability.md, "Interruption")
    from geldp import control as _control

    _control.install_signal_handlers(chain=True)


rule all:
    input:
        ALL_FIGURES,
        ALL_SIMS,
        ALL_TABLES,
        ALL_CHECKS,
        ALL_PROVENANCE,
    default_target: True
