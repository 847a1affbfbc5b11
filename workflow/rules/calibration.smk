# Joint calibration of the paper's unstated constants (docs/calibration.md): mixing
# prefactor, a permeability factor c on k_f, nu_DP and the release threshold that defines
# tau_total, fitted by least squares to the claims registry's published numbers (fit=True)
# under each discrete reading of config calibration.readings; standard errors, profiles,
# held-out predictions, leave one out, the verdict. One job on 2 threads: the engine runs
# in-process on a pool of 2 forked workers with a shared cache of runs.
#
#   snakemake --cores 2 calibrate      results/calibration/* (category "Calibration")
CAL = "results/calibration/"


rule calibrate:
    """Joint calibration (every reading, multi-start, errors, profiles, held-out, leave-one-out, verdict)."""
    input:
        ENGINE_SOURCES,
        lib=LIB["study"],
    output:
        json=CAL + "calibration.json",
        md=CAL + "calibration.md",
        readings=report(
            CAL + "readings.html",
            caption="../report/calibration_readings.rst",
            category="Calibration",
        ),
        readings_csv=CAL + "readings.csv",
        constants=report(
            CAL + "constants.html",
            caption="../report/calibration_constants.rst",
            category="Calibration",
        ),
        constants_csv=CAL + "constants.csv",
        residuals=report(
            CAL + "residuals.html",
            caption="../report/calibration_residuals.rst",
            category="Calibration",
        ),
        residuals_csv=CAL + "residuals.csv",
        profiles=report(
            CAL + "profiles.png",
            caption="../report/calibration_profiles.rst",
            category="Calibration",
        ),
        heldout=report(
            CAL + "heldout.html",
            caption="../report/calibration_heldout.rst",
            category="Calibration",
        ),
        heldout_csv=CAL + "heldout.csv",
        loo=report(
            CAL + "loo.html",
            caption="../report/calibration_loo.rst",
            category="Calibration",
        ),
        loo_csv=CAL + "loo.csv",
        timing=report(
            CAL + "timing.html",
            caption="../report/calibration_timing.rst",
            category="Calibration",
        ),
        timing_csv=CAL + "timing.csv",
        verdict=report(
            CAL + "verdict.html",
            caption=os.path.abspath(CAL + "verdict.rst"),
            category="Calibration",
        ),
        verdict_md=CAL + "verdict.md",
        verdict_rst=CAL + "verdict.rst",
        overrides=CAL + "calibrated_overrides.yaml",
    log:
        "results/logs/calibration.log",
    group:
        "calibration"
    conda:
        ENV
    threads: 2
    resources:
        **RESOURCES["table"],
    params:
        cfg=config["calibration"],
        tolerance=config["headline"]["tolerance"],
        checks=config["headline"]["checks"],
    script:
        "../scripts/calibrate.py"
