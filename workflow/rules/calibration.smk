# Joint calibration of the paper's unstated constants (docs/calibration.md): mixing
# prefactor, a permeability factor c on k_f, nu_DP and the release threshold that defines
# tau_total, fitted by least squares to the claims registry's published numbers (fit=True)
# under each discrete reading of config calibration.readings; standard errors, profiles,
# held-out predictions, leave one out, the verdict. One job on 2 threads: the engine runs
# in this process and on a pool of 2 forked workers with a shared cache of runs (the
# calibration's own, geldp.study.calibration.forward).
#
#   snakemake --cores 2 calibrate      results/calibration/* (category "Calibration")


rule calibrate:
    """Joint calibration (every reading, multi-start, errors, profiles, held-out, leave-one-out, verdict)."""
    input:
        ENGINE_SOURCES,
        lib=LIB["study"],
    output:
        json="results/calibration/calibration.json",
        md="results/calibration/calibration.md",
        readings=report(
            "results/calibration/readings.html",
            caption="../report/calibration_readings.rst",
            category="Calibration",
        ),
        readings_csv="results/calibration/readings.csv",
        constants=report(
            "results/calibration/constants.html",
            caption="../report/calibration_constants.rst",
            category="Calibration",
        ),
        constants_csv="results/calibration/constants.csv",
        residuals=report(
            "results/calibration/residuals.html",
            caption="../report/calibration_residuals.rst",
            category="Calibration",
        ),
        residuals_csv="results/calibration/residuals.csv",
        profiles=report(
            "results/calibration/profiles.png",
            caption="../report/calibration_profiles.rst",
            category="Calibration",
        ),
        heldout=report(
            "results/calibration/heldout.html",
            caption="../report/calibration_heldout.rst",
            category="Calibration",
        ),
        heldout_csv="results/calibration/heldout.csv",
        loo=report(
            "results/calibration/loo.html",
            caption="../report/calibration_loo.rst",
            category="Calibration",
        ),
        loo_csv="results/calibration/loo.csv",
        timing=report(
            "results/calibration/timing.html",
            caption="../report/calibration_timing.rst",
            category="Calibration",
        ),
        timing_csv="results/calibration/timing.csv",
        verdict=report(
            "results/calibration/verdict.html",
            caption=os.path.abspath("results/calibration/verdict.rst"),
            category="Calibration",
        ),
        verdict_md="results/calibration/verdict.md",
        verdict_rst="results/calibration/verdict.rst",
        reading="results/calibration/calibrated_reading.yaml",
    log:
        "results/logs/calibration.log",
    group:
        "calibration"
    threads: 2
    resources:
        **RESOURCES["table"],
    params:
        cfg=config["calibration"],
        tolerance=config["headline"]["tolerance"],
        checks=config["headline"]["checks"],
    run:
        study_jobs.calibrate(Job(input, output, params, wildcards, log, threads, config))
