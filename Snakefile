# Reproduction pipeline for "A hyperelastic theory for nonlinear hydrogel diffusiophoresis"
# (Katke & Kaplan). See docs/pipeline.md.
#
#   snakemake                      every reading's tables and figures, side by side; results/reproduction.html
#   snakemake fig_ch2_figure1      one figure of the default reading, only the simulations it needs
#   snakemake figures_calibrated   one reading's eight figures; `figures`: every reading's
#   snakemake --report results/report.html
#
# Every rule calls one function of the package the same way (geldp.pipeline.job):
#   run: jobs.<name>(Job(input, output, params, wildcards, log, threads, config))
from snakemake.utils import min_version

min_version("9.0")


configfile: "config/config.yaml"
# the calibrated reading (what `snakemake calibrate` writes, plus its grids; docs/readings.md)
configfile: "config/calibrated.yaml"


# the one configuration check: one clear line for a bad key or value, before anything is
# planned; it also fills in the schema's defaults (docs/reliability.md)
include: "workflow/rules/validate.smk"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/fidelity.smk"
include: "workflow/rules/calibration.smk"
include: "workflow/rules/benchmark.smk"
include: "workflow/rules/stress.smk"


onstart:
    # SIGINT, SIGTERM, SIGHUP: the engine's runs, here and in the pool's workers, stop inside
    # their current time step, then Snakemake's graceful exit (its SIGTERM handler) ends the
    # run, each interrupted job failed and cleaned up; a second Ctrl-C interrupts at once
    # (docs/reliability.md)
    _control.install_signal_handlers(chain=True, graceful_interrupt=True)
    # the worker processes of the simulation, figure and study jobs (geldp.pipeline.pool),
    # started here, in the main thread; they ignore the signals, which this process handles
    _pool.start()
    # the parsed workflow and the DAG live until the process exits: no more collector passes
    # over them (geldp.pipeline.pool.freeze_workflow_heap)
    _pool.freeze_workflow_heap()
    # temporary files that killed runs left behind (geldp.pipeline.integrity.remove_stale_parts);
    # a run's work, not its plan's: a dry run, --lint or --report writes nothing
    for _folder in STALE_PART_FOLDERS:
        for _tmp in _integrity.remove_stale_parts(_folder):
            print(f"integrity: removed stale temporary file {_tmp}", file=_sys.stderr)


# the run is over: the process exits without waiting for Snakemake's pending re-evaluation
# timers (geldp.pipeline.pool.cancel_pending_timers)
onsuccess:
    _pool.cancel_pending_timers()


onerror:
    _pool.cancel_pending_timers()


rule all:
    default_target: True
    input:
        with_set_aside(ALL_SIMS),
        # the counterfactual runs' records (the headline asks for the runs themselves)
        set_aside_of([sim(run, r) for r in READINGS for run in COUNTERFACTUAL_PLAN[r]]),
        ALL_CHECKS,
        EVERY_READINGS_FIGURES,
        every_reading([ESTIMATES]),
        every_reading(PARAMETER_TABLE.values()),
        every_reading(TIDY_TABLES.values()),
        every_reading(HEADLINE.values()),
        every_reading(PROVENANCE.values()),
        rules.readings_headline.output,
        rules.dashboard.output,
        rules.captions.output,
        rules.reproduction.output,
