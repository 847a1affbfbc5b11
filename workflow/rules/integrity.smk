# Reliability: the integrity pass over existing results, the per-case read-back check with
# the failure policy (config `failed_runs`), and the provenance table of the report.
# See docs/reliability.md.

# Before planning (main process only; cluster jobs re-parse this file): corrupt, truncated or
# altered result files go to results/quarantine/ and are re-made, never plotted; every planned
# case gets its plan stamp (an input of its simulation), and a result that is not its plan's
# (another case, other options: PLAN) has it renewed, so it is re-made with all that reads it.
if workflow.is_main_process:
    try:
        _integrity.check_writable("results")  # one line now, not a job's traceback later
        _integrity.startup_pass("results/sims", "results/quarantine", plan=PLAN)
    except _integrity.NotWritable as _err:
        _sys.exit(f"geldp: ERROR: {_err}")


CHECK = "results/checks/{case}.json"


if not FAMILIES:

    rule check_simulation:
        """Read one result back (geldp.pipeline.integrity.check_case) and apply the failure
        policy: with failed_runs=fail a failed case fails this job, naming the case, time, cause."""
        input:
            rules.simulate.output,
        output:
            CHECK,
        log:
            "results/logs/check/{case}.log",
        group:
            "sims"
        resources:
            **RESOURCES["check"],
        params:
            policy=config["failed_runs"],
            plan=lambda wc: plan_for([wc.case]),
        run:
            check_simulations([wildcards.case], input, params.policy, output, log, params.plan)


for _family, _members in FAMILIES.items():

    rule:
        """The read-back checks of one family of cases (see check_simulation)."""
        name:
            f"check_{_family}"
        input:
            getattr(rules, f"simulate_{_family}").output,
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
            check_simulations(params.cases, input, params.policy, output, log, params.plan)


rule provenance:
    """Per case: status (ok / not computed and why), code version, options hash; with the
    workflow's code version, config hash and package versions (report category 0)."""
    input:
        sims=ALL_SIMS,
    output:
        csv="results/tables/provenance.csv",
        html=report(
            "results/tables/provenance.html",
            caption="../report/provenance.rst",
            category="0 Headline",
        ),
    log:
        "results/logs/provenance.log",
    group:
        "tables"
    resources:
        **RESOURCES["table"],
    params:
        plan=PLAN,
    run:
        _jobs.provenance_table(_jobs.in_process(input, output, params, log, wildcards, config))


ALL_CHECKS = expand(CHECK, case=ALL_CASES)
