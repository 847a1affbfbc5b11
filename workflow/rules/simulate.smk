# The parameter estimation and one simulation job per case. Both run in this process
# (run:, with the default profile's force-use-threads), so the engine is imported once per
# workflow run; the simulate job's runner is geldp.pipeline.runner.


wildcard_constraints:
    case="|".join(re.escape(c) for c in CASES),


rule parameters:
    """Parameter estimation P1-P3 by the engine (the values `geldp estimate --json` prints)."""
    input:
        ENGINE_SOURCES,
    output:
        "results/parameters.json",
    log:
        "results/logs/parameters.log",
    group:
        "sims"
    resources:
        **RESOURCES["table"],
    params:
        sets=option_sets(),
    run:
        _jobs.estimates(_jobs.in_process(input, output, params, log, wildcards, config))


if not FAMILIES:

    rule simulate:
        """One case, in-process. Failed/ill-posed run -> a failure marker; bad input -> rule fails."""
        input:
            ENGINE_SOURCES,
            plan=lambda wc: plan_stamp(wc.case),
        output:
            sim("{case}"),
        log:
            simulation_log("{case}"),
        priority: lambda wc: SIMULATION_PRIORITY.get(wc.case, 0)
        group:
            "sims"
        resources:
            **RESOURCES["simulate"],
        params:
            sets=lambda wc: simulation_options(wc.case),
        run:
            run_simulations([wildcards.case], output, {wildcards.case: params.sets}, log)


for _family, _members in FAMILIES.items():

    rule:
        """The cases of one family in one job (a cluster job imports the engine once)."""
        name:
            f"simulate_{_family}"
        input:
            ENGINE_SOURCES,
            plans=[plan_stamp(c) for c in _members],
        output:
            [sim(c) for c in _members],
        log:
            [simulation_log(c) for c in _members],
        group:
            "sims"
        resources:
            runtime=RESOURCES["simulate"]["runtime"] * len(_members),
            mem_mb=RESOURCES["simulate"]["mem_mb"],
        params:
            cases=_members,
            sets={c: simulation_options(c) for c in _members},
        run:
            run_simulations(params.cases, output, params.sets, log)
