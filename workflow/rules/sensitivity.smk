# Reproduction fidelity (docs/fidelity.md): which reading of the paper reproduces its
# numbers. One job per reading runs every headline case in one Python process (the
# engine's API in a loop: a fresh `geldp` process costs ~0.9 s of imports, a solve
# 0.05-0.3 s); one job per one-parameter scan. Readings live in the registry
# src/geldp/sensitivity.py (READINGS); config `sensitivity` picks them and the scans.
#
#   snakemake --cores 2 sensitivity     the study: results/tables/sensitivity.*,
#                                       results/tables/differences.*, the scan figure

SENS = config.get("sensitivity", {}) or {}
SENS_READINGS = list(SENS.get("readings", []))
SENS_SCANS = dict(SENS.get("scans", {}) or {})
SENS_LIB = [str(ROOT / "src" / "geldp" / "sensitivity.py"), *REPORT_LIB]
# the headline cases (every case a figure shows, incl. the Model I profile case), or the
# subset in config sensitivity.cases (each figure's list is cut to it)
_SENS_ALL = list(dict.fromkeys(
    [c for fig in FIGURES for c in figure_cases(fig)]
    + [config["figures"][f]["profile_case"] for f in FIGURES if "profile_case" in config["figures"][f]]
))
SENS_CASES = [c for c in _SENS_ALL if c in SENS.get("cases", _SENS_ALL)]
SENS_FIGURES = {
    fig: {**spec, "cases": [c for c in spec["cases"] if c in SENS_CASES] or list(spec["cases"])}
    for fig, spec in config["figures"].items()
}
SENSITIVITY_OUTPUTS = [
    "results/tables/sensitivity.csv",
    "results/tables/sensitivity.md",
    "results/tables/sensitivity.html",
    "results/tables/sensitivity.json",
    "results/tables/scan_account.csv",
    "results/tables/differences.md",
    "results/tables/differences.html",
    "results/figures/sensitivity_scans.png",
]


wildcard_constraints:
    reading="[A-Za-z0-9_.+-]+",
    scan="[A-Za-z0-9_.+-]+",


rule sensitivity_reading:
    """Every headline case under one reading (engine API, one process): headline rows, drift, failures."""
    input:
        ENGINE_SOURCES,
        lib=SENS_LIB,
    output:
        "results/sensitivity/readings/{reading}.json",
    params:
        cases=SENS_CASES,
        limits=SENS.get("limits", {}),
        figures=SENS_FIGURES,
        analysis=config["analysis"],
        headline=config["headline"],
    log:
        "results/logs/sensitivity/{reading}.log",
    conda:
        ENV
    script:
        "../scripts/sensitivity_reading.py"


rule sensitivity_scan:
    """One-parameter scan (config sensitivity.scans.<scan>) of the headline numbers it targets."""
    input:
        ENGINE_SOURCES,
        lib=SENS_LIB,
    output:
        "results/sensitivity/scans/{scan}.csv",
    params:
        spec=lambda wc: SENS_SCANS[wc.scan],
        limits=SENS.get("limits", {}),
        analysis=config["analysis"],
    log:
        "results/logs/sensitivity/scan_{scan}.log",
    conda:
        ENV
    script:
        "../scripts/sensitivity_scan.py"


rule sensitivity_table:
    """The study's table (one row per reading), the scan accounts, 'Where we differ from the paper'."""
    input:
        readings=expand("results/sensitivity/readings/{reading}.json", reading=SENS_READINGS),
        scans=expand("results/sensitivity/scans/{scan}.csv", scan=list(SENS_SCANS)),
        headline="results/tables/headline.csv",
        lib=SENS_LIB,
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
    params:
        overrides=config.get("overrides", {}) or {},
        scans=SENS_SCANS,
        tolerance=config["headline"]["tolerance"],
        conservation_tol=SENS.get("conservation_tol", 1e-6),
    log:
        "results/logs/sensitivity/table.log",
    conda:
        ENV
    script:
        "../scripts/sensitivity_table.py"


rule sensitivity:
    """Target: the whole fidelity study."""
    input:
        SENSITIVITY_OUTPUTS,
