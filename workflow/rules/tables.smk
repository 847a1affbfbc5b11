# The tables of each reading (results/readings/{reading}/tables/): the paper's Table next to
# ours, tidy tables of every case, the headline (every claim of the registry
# geldp.study.claims, judged), the provenance of every result. Then the readings side by
# side (results/tables/): the headline with a column group per reading, which claims each
# reading reproduces, and the claims dashboard.


rule parameter_table:
    """The paper's Table values next to ours (resolved options + estimates P1-P3)."""
    input:
        estimates=rules.parameters.output[0],
        lib=LIB["headline"],
    output:
        csv=PARAMETER_TABLE["csv"],
        md=PARAMETER_TABLE["md"],
        html=report(
            PARAMETER_TABLE["html"],
            caption=os.path.abspath("results/report/captions/parameters.rst"),
            category="Reading {reading}",
            subcategory="0 Tables",
        ),
    log:
        in_reading("logs/parameter_table.log"),
    group:
        "tables"
    threads: THREADS
    resources:
        **RESOURCES["table"],
    params:
        sets=lambda wc: option_sets(wc.reading),
    run:
        jobs.parameter_table(Job(input, output, params, wildcards, log, threads, config))


rule tables:
    """Tidy tables of every case: scalar metrics, time series, profiles; solver timings apart."""
    input:
        sims=lambda wc: reading_sims(wc.reading),
        lib=LIB["tables"],
    output:
        **TIDY_TABLES,
    log:
        in_reading("logs/tables.log"),
    group:
        "tables"
    threads: THREADS
    resources:
        **RESOURCES["table"],
    params:
        analysis=lambda wc: reading_analysis(wc.reading),
        plan=lambda wc: PLAN[wc.reading],
    run:
        jobs.tables(Job(input, output, params, wildcards, log, threads, config))


rule headline:
    """Every claim of NOTES.md (P1 ... E1) under one reading: paper, ours, difference, verdict."""
    input:
        ENGINE_SOURCES,
        sims=lambda wc: reading_sims(wc.reading),
        counterfactuals=lambda wc: [sim(run, wc.reading) for run in COUNTERFACTUAL_PLAN[wc.reading]],
        estimates=rules.parameters.output[0],
        lib=LIB["headline"],
    output:
        csv=HEADLINE["csv"],
        md=HEADLINE["md"],
        json=HEADLINE["json"],
        html=report(
            HEADLINE["html"],
            caption="../report/headline_reading.rst",
            category="Reading {reading}",
            subcategory="0 Tables",
        ),
    log:
        in_reading("logs/headline.log"),
    # before the figures: the dashboard, which needs every headline, is then not the run's tail
    priority: 60
    group:
        "tables"
    threads: THREADS
    resources:
        **RESOURCES["table"],
    params:
        analysis=lambda wc: reading_analysis(wc.reading),
        headline=config["headline"],
        figures=config["figures"],
        reading=lambda wc: wc.reading,
        label=lambda wc: READINGS[wc.reading].label,
        plan=lambda wc: PLAN[wc.reading],
        counterfactual_plan=lambda wc: COUNTERFACTUAL_PLAN[wc.reading],
        estimate_sets=lambda wc: option_sets(wc.reading),
        fitted=lambda wc: {
            "numbers": READINGS[wc.reading].fitted_numbers,
            "options": list(READINGS[wc.reading].fitted_options),
        },
    run:
        jobs.headline(Job(input, output, params, wildcards, log, threads, config))


rule provenance:
    """Per case: status (ok / not computed and why), code version, options hash; with the
    workflow's code version, config hash and package versions."""
    input:
        sims=lambda wc: reading_sims(wc.reading),
    output:
        csv=PROVENANCE["csv"],
        html=report(
            PROVENANCE["html"],
            caption="../report/provenance.rst",
            category="Reading {reading}",
            subcategory="0 Tables",
        ),
    log:
        in_reading("logs/provenance.log"),
    group:
        "tables"
    threads: THREADS
    resources:
        **RESOURCES["table"],
    params:
        plan=lambda wc: PLAN[wc.reading],
    run:
        jobs.provenance(Job(input, output, params, wildcards, log, threads, config))


rule readings_headline:
    """The readings side by side: the headline with a column group per reading (the paper's
    value once), which claims each reading reproduces (and on which grid it ran)."""
    input:
        headlines=every_reading([HEADLINE["json"]]),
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
        claims_csv="results/tables/readings.csv",
        claims_md="results/tables/readings.md",
        claims_html=report(
            "results/tables/readings.html",
            caption="../report/readings.rst",
            category="0 Headline",
        ),
        choices_csv="results/tables/choices.csv",
        choices_md="results/tables/choices.md",
        choices_html=report(
            "results/tables/choices.html",
            caption="../report/choices.rst",
            category="0 Headline",
        ),
    log:
        "results/logs/readings_headline.log",
    # no group (see the captions rule)
    priority: 60
    threads: THREADS
    resources:
        **RESOURCES["table"],
    params:
        readings={r: {"label": x.label, "description": x.description} for r, x in READINGS.items()},
        grids={r: _readings.grid_summary(PLAN[r]) for r in READINGS},
        choices={
            r: {
                "resolved": _readings.choice_values(x, config),
                "base": x.base,
                "own": list(x.overrides),
                "fitted": list(x.fitted_options),
                "description": x.description,
            }
            for r, x in READINGS.items()
        },
        defaults=_readings.default_values(config),
    run:
        jobs.readings_headline(Job(input, output, params, wildcards, log, threads, config))


rule dashboard:
    """The claims dashboard: every numeric claim as ours/paper per reading (log axis, tolerance
    band) and every check as pass/fail per reading."""
    input:
        headlines=every_reading([HEADLINE["json"]]),
        lib=LIB["figures"],
    output:
        png=report(
            "results/figures/dashboard.png",
            caption="../report/dashboard.rst",
            category="0 Headline",
        ),
    log:
        "results/logs/dashboard.log",
    priority: 60
    group:
        "figures"
    threads: THREADS
    resources:
        **RESOURCES["figure"],
    params:
        dpi=config["plot"]["dpi"],
    run:
        jobs.dashboard(Job(input, output, params, wildcards, log, threads, config))
