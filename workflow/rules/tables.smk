# The tables: the paper's Table next to ours, tidy tables of every case, the headline (every
# claim of the registry geldp.study.claims, judged), the provenance of every result.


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
        jobs.parameter_table(Job(input, output, params, wildcards, log, threads, config))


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
        jobs.tables(Job(input, output, params, wildcards, log, threads, config))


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
        jobs.headline(Job(input, output, params, wildcards, log, threads, config))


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
        jobs.provenance(Job(input, output, params, wildcards, log, threads, config))
