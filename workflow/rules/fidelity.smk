# Reproduction fidelity (docs/fidelity.md): which reading of the paper reproduces its
# numbers. One job per reading runs every headline case through the engine's API in a loop;
# one job per one-parameter scan; both in a worker process where the run has them
# (geldp.pipeline.pool), which imports the engine once, not once per job. Readings:
# geldp.study.fidelity.READINGS; the numbers and checks: the claims registry
# geldp.study.claims; config `sensitivity` picks the readings, cases, run limits and scans.
#
#   snakemake --cores 2 fidelity        the study (alias: sensitivity): results/tables/
#                                       sensitivity.*, differences.*, scan_account.csv, the scan figure
SENS = config["sensitivity"]
SENS_READINGS = list(SENS["readings"])
SENS_SCANS = dict(SENS.get("scans") or {})
# the headline cases (every case a figure shows), or the subset in config sensitivity.cases
# (each figure's list is cut to it)
SENS_CASES = [c for c in ALL_CASES if c in SENS.get("cases", ALL_CASES)]
SENS_FIGURES = {
    fig: {**spec, "cases": [c for c in spec["cases"] if c in SENS_CASES] or list(spec["cases"])}
    for fig, spec in config["figures"].items()
}


wildcard_constraints:
    fidelity_reading="|".join(re.escape(r) for r in SENS_READINGS),
    scan="|".join(re.escape(s) for s in SENS_SCANS) or "no-scan",


READING = "results/sensitivity/readings/{fidelity_reading}.json"
SCAN = "results/sensitivity/scans/{scan}.csv"


rule fidelity_reading:
    """Every headline case under one reading (engine API, one process): headline rows, drift, failures."""
    input:
        ENGINE_SOURCES,
        lib=LIB["study_runs"],
    output:
        READING,
    log:
        "results/logs/sensitivity/{fidelity_reading}.log",
    group:
        "fidelity"
    threads: THREADS
    params:
        cases=SENS_CASES,
        limits=SENS.get("limits", {}),
        figures=SENS_FIGURES,
        analysis=config["analysis"],
        headline=config["headline"],
    run:
        study_jobs.fidelity_reading(Job(input, output, params, wildcards, log, threads, config))


rule fidelity_scan:
    """One-parameter scan (config sensitivity.scans.<scan>) of the registry numbers it targets."""
    input:
        ENGINE_SOURCES,
        lib=LIB["study_runs"],
    output:
        SCAN,
    log:
        "results/logs/sensitivity/scan_{scan}.log",
    group:
        "fidelity"
    threads: THREADS
    params:
        spec=lambda wc: SENS_SCANS[wc.scan],
        limits=SENS.get("limits", {}),
        analysis=config["analysis"],
    run:
        study_jobs.fidelity_scan(Job(input, output, params, wildcards, log, threads, config))


rule fidelity_table:
    """The study's table (one row per reading), the scan accounts, 'Where we differ from the paper'."""
    input:
        readings=expand(READING, fidelity_reading=SENS_READINGS),
        scans=expand(SCAN, scan=list(SENS_SCANS)),
        headline=HEADLINE["csv"].format(reading=DEFAULT_READING),
        lib=LIB["study_reports"],
    output:
        csv="results/tables/sensitivity.csv",
        md="results/tables/sensitivity.md",
        json="results/tables/sensitivity.json",
        html=report(
            "results/tables/sensitivity.html",
            caption="../report/sensitivity.rst",
            category="5 Fidelity",
        ),
        account="results/tables/scan_account.csv",
        diff_md="results/tables/differences.md",
        diff_html=report(
            "results/tables/differences.html",
            caption="../report/differences.rst",
            category="5 Fidelity",
        ),
        figure=report(
            "results/figures/sensitivity_scans.png",
            caption="../report/sensitivity_scans.rst",
            category="5 Fidelity",
        ),
    log:
        "results/logs/sensitivity/table.log",
    threads: THREADS
    params:
        # the default reading's options: the study marks the registry reading it corresponds to
        overrides=READINGS[DEFAULT_READING].options(None, config),
        scans=SENS_SCANS,
        tolerance=config["headline"]["tolerance"],
        conservation_tol=SENS["conservation_tol"],
    run:
        study_jobs.fidelity_table(Job(input, output, params, wildcards, log, threads, config))


rule fidelity:
    """Target: the whole fidelity study and the intermediate results it is made from."""
    input:
        rules.fidelity_table.output,
        rules.fidelity_table.input.readings,
        rules.fidelity_table.input.scans,
    localrule: True


rule sensitivity:
    """Alias of `fidelity` (the study's tables are named sensitivity.*)."""
    input:
        rules.fidelity.input,
    localrule: True
