# The report's captions: each figure's description (geldp.report.FIGURES), the claims it
# shows (geldp.study.claims) and their verdicts under each reading (every reading's
# headline.json; the caption shows the section of the reading its figure belongs to),
# written after the headlines so that nothing reads results/ while the workflow is parsed.
from geldp import report as _report


rule captions:
    """RST captions of the figures and the parameter tables, from the registries and the headlines."""
    input:
        headlines=every_reading([HEADLINE["json"]]),
        lib=LIB["captions"],
    output:
        expand("results/report/captions/{label}.rst", label=_report.CAPTIONS),
    log:
        "results/logs/captions.log",
    threads: THREADS
    # no group: in the `tables` group it would run beside another member that needs the same
    # headline, and a SLURM group job runs its members' parallel layer in one srun step, whose
    # CPUs are then more than the job asked for (docs/cluster.md)
    resources:
        **RESOURCES["table"],
    params:
        readings=list(READINGS),
    run:
        jobs.captions(Job(input, output, params, wildcards, log, threads, config))
