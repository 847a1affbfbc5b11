# Reproduction pipeline for "A hyperelastic theory for nonlinear hydrogel
# diffusiophoresis" (Katke & Kaplan). See docs/pipeline.md.
#
#   snakemake                      everything (cores etc. from profiles/default)
#   snakemake fig_ch2_figure1      one figure, only the simulations it needs
#   snakemake --report results/report.html
from snakemake.utils import min_version

min_version("9.0")


configfile: "config/config.yaml"


# the one configuration check: one clear line for a bad key or value, before anything is
# planned; it also fills in the schema's defaults (docs/reliability.md)
include: "workflow/rules/validate.smk"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/integrity.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/fidelity.smk"
include: "workflow/rules/calibration.smk"
include: "workflow/rules/benchmark.smk"
include: "workflow/rules/stress.smk"
include: "workflow/rules/cluster.smk"


onstart:
    # a cluster run (profiles/slurm) that could not be tracked to its end stops here with
    # one line; its watchdog starts (workflow/rules/cluster.smk, docs/cluster.md)
    try:
        guard_cluster_run()
    except _cluster.ClusterError as _err:
        _sys.exit(f"geldp: ERROR: {_err}")
    # SIGINT, SIGTERM, SIGHUP: the engine's runs in this process (simulate, stress jobs
    # run in-process) stop inside their current time step, then Snakemake's own handler
    # shuts the workflow down (docs/reliability.md, "Interruption")
    from geldp.engine import control as _control

    _control.install_signal_handlers(chain=True)
    # the figure workers' imports overlap the simulations (geldp.pipeline.workers); without
    # the DAG's job list (another Snakemake) the first figure job starts them
    try:
        _figures_pending = any(j.rule.name.startswith("plot_") for j in workflow.dag.needrun_jobs())
    except AttributeError:
        _figures_pending = False
    if _figures_pending:
        _workers.prestart()
    # the parsed workflow and its DAG live to the end: the collections during the run skip
    # them (geldp.pipeline.shutdown)
    _shutdown.freeze_planned_heap()


# the scheduler has returned: its last rate-limit timer would keep this process alive for
# up to 1 s more, and the interpreter's final garbage collections 0.6-0.8 s
# (geldp.pipeline.shutdown)
onsuccess:
    stop_cluster_watchdog()
    _shutdown.at_workflow_end()


onerror:
    stop_cluster_watchdog()
    _shutdown.at_workflow_end()


rule all:
    default_target: True
    input:
        ALL_SIMS,
        ALL_CHECKS,
        ALL_FIGURES,
        rules.parameters.output,
        rules.parameter_table.output,
        rules.tables.output,
        rules.headline.output,
        rules.provenance.output,
        rules.captions.output,
