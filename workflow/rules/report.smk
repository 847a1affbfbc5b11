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


rule reproduction:
    """results/reproduction.html: the readings, the paper against itself, each reading's choices,
    then every claim in the paper's order with its sentences, criteria, outcomes, causes and its
    figure under every reading (geldp.pipeline.document; self-contained)."""
    input:
        headline="results/tables/headline.json",
        headlines=every_reading([HEADLINE["json"]]),
        dashboard=rules.dashboard.output.png,
        figures=[in_reading(f"figures/{fig}.png", r) for r in READINGS for fig in FIGURES],
        lib=sources("pipeline/document.py", "pipeline/tables.py", "study/claims.py", "report.py"),
    output:
        html=report(
            "results/reproduction.html",
            caption="../report/reproduction.rst",
            category="0 Headline",
        ),
    log:
        "results/logs/reproduction.log",
    threads: THREADS
    resources:
        **RESOURCES["table"],
    params:
        readings=list(READINGS),
    run:
        jobs.reproduction(Job(input, output, params, wildcards, log, threads, config))
