rule parameter_table:
    """The paper's Table values next to ours (resolved options + estimates P1-P3)."""
    input:
        estimates="results/parameters.json",
        lib=REPORT_LIB,
    output:
        csv="results/tables/parameters.csv",
        md="results/tables/parameters.md",
        html=report(
            "results/tables/parameters.html",
            caption="../report/parameters.rst",
            category="0 Headline",
        ),
    params:
        sets=option_sets(),
    log:
        "results/logs/parameter_table.log",
    conda:
        ENV
    script:
        "../scripts/parameter_table.py"


rule tables:
    """Tidy tables of every case: scalar metrics, time series, profiles."""
    input:
        sims=[sim(c) for c in ALL_CASES],
        lib=ANALYSIS_LIB,
    output:
        metrics="results/tables/metrics.csv",
        timeseries="results/tables/timeseries.csv",
        profiles="results/tables/profiles.csv",
        timings="results/tables/timings.csv",
    params:
        analysis=config["analysis"],
    log:
        "results/logs/tables.log",
    conda:
        ENV
    script:
        "../scripts/tables.py"


rule headline:
    """Every claim of NOTES.md (P1 ... E1): paper, ours, difference, verdict."""
    input:
        sims=[sim(c) for c in ALL_CASES],
        estimates="results/parameters.json",
        lib=REPORT_LIB,
    output:
        csv="results/tables/headline.csv",
        md="results/tables/headline.md",
        json="results/tables/headline.json",
        html=report(
            "results/tables/headline.html",
            caption="../report/headline.rst",
            category="0 Headline",
        ),
    params:
        analysis=config["analysis"],
        headline=config["headline"],
        figures=config["figures"],
    log:
        "results/logs/headline.log",
    conda:
        ENV
    script:
        "../scripts/headline.py"
