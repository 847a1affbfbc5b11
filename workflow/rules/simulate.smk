# The parameter estimation, one simulation job per case (or per family of cases: cluster
# runs) and its read-back check, for every reading (results/readings/{reading}/). They run in
# this process (run:, with the default profile's force-use-threads), so the engine is
# imported once per workflow run.


wildcard_constraints:
    case="|".join(re.escape(c) for c in CASES),
    reading="|".join(READINGS),
    counterfactual="|".join(COUNTERFACTUALS),


rule parameters:
    """Parameter estimation P1-P3 by the engine (the values `geldp estimate --json` prints)."""
    input:
        ENGINE_SOURCES,
    output:
        ESTIMATES,
    log:
        in_reading("logs/parameters.log"),
    # first: the headlines need it, and it takes milliseconds
    priority: 100
    group:
        "sims"
    threads: THREADS
    resources:
        **RESOURCES["table"],
    params:
        sets=lambda wc: option_sets(wc.reading),
    run:
        jobs.estimates(Job(input, output, params, wildcards, log, threads, config))


wildcard_constraints:
    token="[0-9a-f]{16}",


rule set_aside:
    """A result or calibration part that cannot be used (found, read only, while the workflow
    was planned: corrupt, or not its plan's): moved, or a copy kept, in results/quarantine/; its
    record is an input of the job that re-makes the file."""
    output:
        local(SET_ASIDE_RECORD),
    log:
        "results/logs/set_aside/{file}.{token}.log",
    # a move or a copy: in the workflow's process, never a cluster job of its own
    localrule: True
    threads: THREADS
    params:
        # planned now, or (an earlier record, still an input of its simulation) the one its job
        # recorded; a parameter that reads `output` is not compared by Snakemake's params trigger
        item=lambda wc, output: SET_ASIDE.get(wc.token) or _integrity.set_aside_item(output[0]),
    run:
        jobs.set_aside(Job(input, output, params, wildcards, log, threads, config))


if not FAMILIES:

    rule simulate:
        """One case. Failed/ill-posed run -> a failure marker; bad input -> the job fails."""
        input:
            ENGINE_SOURCES,
            set_aside=lambda wc: set_aside_input(sim(wc.case, wc.reading)),
        output:
            sim("{case}"),
        log:
            simulation_log("{case}"),
        priority: lambda wc: SIMULATION_PRIORITY.get(wc.case, 0)
        group:
            "sims"
        # run in a worker process where the run has them (geldp.pipeline.pool)
        threads: THREADS
        resources:
            **RESOURCES["simulate"],
        params:
            cases=lambda wc: [wc.case],
            records=lambda wc: in_reading("plans", wc.reading),
            sets=lambda wc: {wc.case: simulation_options(wc.reading, wc.case)},
        run:
            jobs.simulate(Job(input, output, params, wildcards, log, threads, config))

    rule check_simulation:
        """Read one result back and apply the failure policy (config failed_runs): with
        failed_runs=fail a failed case fails this job, naming the case, time and cause."""
        input:
            sims=rules.simulate.output,
        output:
            check_file("{case}"),
        log:
            in_reading("logs/check/{case}.log"),
        group:
            "sims"
        threads: THREADS
        resources:
            **RESOURCES["check"],
        params:
            cases=lambda wc: [wc.case],
            policy=config["failed_runs"],
            plan=lambda wc: plan_for(wc.reading, [wc.case]),
        run:
            jobs.check(Job(input, output, params, wildcards, log, threads, config))


for _family, _members in FAMILIES.items():

    rule:
        """The cases of one family under one reading in one job (a cluster job imports the
        engine once)."""
        name:
            f"simulate_{_family}"
        input:
            ENGINE_SOURCES,
            set_aside=lambda wc, members=_members: [r for c in members for r in set_aside_input(sim(c, wc.reading))],
        output:
            [sim(c) for c in _members],
        log:
            [simulation_log(c) for c in _members],
        group:
            "sims"
        threads: THREADS
        resources:
            runtime=RESOURCES["simulate"]["runtime"] * len(_members),
            mem_mb=RESOURCES["simulate"]["mem_mb"],
        params:
            cases=_members,
            records=lambda wc: in_reading("plans", wc.reading),
            sets=lambda wc, members=_members: {c: simulation_options(wc.reading, c) for c in members},
        run:
            jobs.simulate(Job(input, output, params, wildcards, log, threads, config))

    rule:
        """The read-back checks of one family of cases under one reading (see check_simulation)."""
        name:
            f"check_{_family}"
        input:
            sims=getattr(rules, f"simulate_{_family}").output,
        output:
            [check_file(c) for c in _members],
        log:
            [in_reading(f"logs/check/{c}.log") for c in _members],
        group:
            "sims"
        threads: THREADS
        resources:
            **RESOURCES["check"],
        params:
            cases=_members,
            policy=config["failed_runs"],
            plan=lambda wc, members=_members: plan_for(wc.reading, members),
        run:
            jobs.check(Job(input, output, params, wildcards, log, threads, config))


if not FAMILIES:

    rule counterfactual:
        """One case under one reading with one open choice changed (geldp.study.claims
        COUNTERFACTUALS): what the headline tries for the rows the reading does not reproduce."""
        input:
            ENGINE_SOURCES,
            set_aside=lambda wc: set_aside_input(sim(f"{wc.case}@{wc.counterfactual}", wc.reading)),
        output:
            sim("{case}@{counterfactual}"),
        log:
            simulation_log("{case}@{counterfactual}"),
        group:
            "sims"
        threads: THREADS
        resources:
            **RESOURCES["simulate"],
        params:
            cases=lambda wc: [f"{wc.case}@{wc.counterfactual}"],
            records=lambda wc: in_reading("plans", wc.reading),
            sets=lambda wc: {
                f"{wc.case}@{wc.counterfactual}": COUNTERFACTUAL_SETS[wc.reading][f"{wc.case}@{wc.counterfactual}"]
            },
        run:
            jobs.simulate(Job(input, output, params, wildcards, log, threads, config))


# in family mode (cluster runs) one job per reading makes all its counterfactual runs
for _reading in [r for r in READINGS if FAMILIES and COUNTERFACTUAL_SETS[r]]:

    rule:
        """The counterfactual runs of one reading in one job (a cluster job imports the engine
        once; see counterfactual)."""
        name:
            f"counterfactuals_{_reading}"
        input:
            ENGINE_SOURCES,
            set_aside=[r for run in COUNTERFACTUAL_SETS[_reading] for r in set_aside_input(sim(run, _reading))],
        output:
            [sim(run, _reading) for run in COUNTERFACTUAL_SETS[_reading]],
        log:
            [simulation_log(run, _reading) for run in COUNTERFACTUAL_SETS[_reading]],
        group:
            "sims"
        threads: THREADS
        resources:
            runtime=RESOURCES["simulate"]["runtime"] * max(1, len(COUNTERFACTUAL_SETS[_reading])),
            mem_mb=RESOURCES["simulate"]["mem_mb"],
        params:
            cases=list(COUNTERFACTUAL_SETS[_reading]),
            records=in_reading("plans", _reading),
            sets=COUNTERFACTUAL_SETS[_reading],
        run:
            jobs.simulate(Job(input, output, params, wildcards, log, threads, config))
