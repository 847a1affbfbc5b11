# The parameter estimation and one simulation job per case. Both run in this process
# (run:, with the default profile's force-use-threads), so the engine is imported once per
# workflow run; the simulate job's runner is geldp.pipeline.runner.
from geldp.pipeline import provenance as _provenance
from geldp.pipeline import runner as _runner


wildcard_constraints:
    case="|".join(re.escape(c) for c in CASES),


# what each simulation stores and how long it runs: the config's `consumers` table
CONSUMER_NEEDS = _runner.consumer_needs(config, {fig: figure_cases(fig) for fig in FIGURES}, ALL_CASES)


rule parameters:
    """Parameter estimation P1-P3 by the engine (the values `geldp estimate --json` prints)."""
    input:
        ENGINE_SOURCES,
    output:
        "results/parameters.json",
    log:
        "results/logs/parameters.log",
    params:
        sets=option_sets(),
    run:
        _jobs.estimates(_jobs.in_process(input, output, params, log, wildcards, config))


rule simulate:
    """One case, in-process. Failed/ill-posed run -> a failure marker; bad input -> rule fails."""
    input:
        ENGINE_SOURCES,
    output:
        sim("{case}"),
    log:
        "results/logs/simulate/{case}.log",
    params:
        sets=lambda wc: _runner.simulation_sets(wc.case, CONSUMER_NEEDS, option_sets(wc.case)),
    run:
        # provenance (config hash, code version) is read here, not a param: no re-run when it changes
        _runner.run_case(
            wildcards.case,
            output[0],
            list(params.sets),
            log[0],
            provenance=_provenance.record(config),
        )
