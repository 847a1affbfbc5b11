# The tables: the paper's Table next to ours, tidy tables of every case, the headline
# (every claim of the registry geldp.study.claims, judged).


rule parameter_table:
    """The paper's Table values next to ours (resolved options + estimates P1-P3)."""
    input:
        estimates=rules.parameters.output[0],
        lib=LIB["headline"],
    output:
        csv="results/tables/parameters.csv",
        md="results/tables/parameters.md",
        html=report(
            "results/tables/parameters.html",
            caption=os.path.abspath("results/report/captions/parameters.rst"),
            category="0 Headline",
        ),
    log:
        "results/logs/parameter_table.log",
    group:
        "tables"
    resources:
        **RESOURCES["table"],
    params:
        sets=option_sets(),
    run:
        _jobs.parameter_table(_jobs.in_process(input, output, params, log, wildcards, config))


rule tables:
    """Tidy tables of every case: scalar metrics, time series, profiles; solver timings apart."""
    input:
        sims=ALL_SIMS,
        lib=LIB["tables"],
    output:
        metrics="results/tables/metrics.csv",
        timeseries="results/tables/timeseries.csv",
        profiles="results/tables/profiles.csv",
        timings="results/tables/timings.csv",
    log:
        "results/logs/tables.log",
    group:
        "tables"
    resources:
        **RESOURCES["table"],
    params:
        analysis=config["analysis"],
        plan=PLAN,
    run:
        _jobs.tables(_jobs.in_process(input, output, params, log, wildcards, config))


rule headline:
    """Every claim of NOTES.md (P1 ... E1): paper, ours, difference, verdict."""
    input:
        sims=ALL_SIMS,
        estimates=rules.parameters.output[0],
        lib=LIB["headline"],
    output:
        csv="results/tables/headline.csv",
        md="results/tables/headline.md",
        json="results/tables/headline.json",
        html=report(
            "results/tables/headline.html",
            caption="../report/headline.rst",
            category="0 Headline",
        ),
    log:
        "results/logs/headline.log",
    group:
        "tables"
    resources:
        **RESOURCES["table"],
    params:
        analysis=config["analysis"],
        headline=config["headline"],
        figures=config["figures"],
        run_label=config["run_label"],
        plan=PLAN,
    run:
        _jobs.headline(_jobs.in_process(input, output, params, log, wildcards, config))
