# The parameter estimation, one simulation job per case (or per family of cases: cluster
# runs) and its read-back check. They run in this process (run:, with the default profile's
# force-use-threads), so the engine is imported once per workflow run.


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
        jobs.estimates(Job(input, output, params, wildcards, log, threads, config))


if not FAMILIES:

    rule simulate:
        """One case. Failed/ill-posed run -> a failure marker; bad input -> the job fails."""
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
            cases=lambda wc: [wc.case],
            sets=lambda wc: {wc.case: simulation_options(wc.case)},
        run:
            jobs.simulate(Job(input, output, params, wildcards, log, threads, config))

    rule check_simulation:
        """Read one result back and apply the failure policy (config failed_runs): with
        failed_runs=fail a failed case fails this job, naming the case, time and cause."""
        input:
            sims=rules.simulate.output,
        output:
            CHECK,
        log:
            "results/logs/check/{case}.log",
        group:
            "sims"
        resources:
            **RESOURCES["check"],
        params:
            cases=lambda wc: [wc.case],
            policy=config["failed_runs"],
            plan=lambda wc: plan_for([wc.case]),
        run:
            jobs.check(Job(input, output, params, wildcards, log, threads, config))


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
            jobs.simulate(Job(input, output, params, wildcards, log, threads, config))

    rule:
        """The read-back checks of one family of cases (see check_simulation)."""
        name:
            f"check_{_family}"
        input:
            sims=getattr(rules, f"simulate_{_family}").output,
        output:
            [CHECK.format(case=c) for c in _members],
        log:
            [f"results/logs/check/{c}.log" for c in _members],
        group:
            "sims"
        resources:
            **RESOURCES["check"],
        params:
            cases=_members,
            policy=config["failed_runs"],
            plan=plan_for(_members),
        run:
            jobs.check(Job(input, output, params, wildcards, log, threads, config))
