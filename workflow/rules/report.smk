# The report's captions: each figure's description (geldp.report.FIGURES), the claims it
# shows (geldp.study.claims) and their verdicts (results/tables/headline.json), written
# after the headline so that nothing reads results/ while the workflow is parsed.
from geldp import report as _report


rule captions:
    """RST captions of the figures and the parameter table, from the registries and the headline."""
    input:
        headline=rules.headline.output.json,
        lib=LIB["captions"],
    output:
        expand("results/report/captions/{label}.rst", label=_report.CAPTIONS),
    log:
        "results/logs/captions.log",
    group:
        "tables"
    resources:
        **RESOURCES["table"],
    run:
        jobs.captions(Job(input, output, params, wildcards, log, threads, config))
