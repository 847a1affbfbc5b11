# Joint calibration of the paper's unstated constants (docs/calibration.md): mixing
# prefactor, a permeability factor c on k_f, nu_DP and the release threshold that defines
# tau_total, fitted by least squares to the claims registry's published numbers (fit=True)
# under each discrete reading of config calibration.readings; standard errors, profiles,
# held-out predictions, leave one out, the verdict. The study is a graph of parts
# (geldp.study.calibration.study: the multi-start fits, each reading's optimum, the
# profiles, the leave-one-out and group fits, ...), one job each, serial inside; a part
# reads the parts it needs, and `calibrate` assembles them into the report. On a cluster
# the parts of one stage share a group (profiles/slurm: group-components).
#
#   snakemake --cores 2 calibrate      results/calibration/* (category "Calibration")
from geldp.study.calibration import study as _calibration

CALIBRATION = {
    **config["calibration"],
    "tolerance": config["headline"]["tolerance"],
    "checks": config["headline"]["checks"],
}
CALIBRATION_PARTS = _calibration.names(CALIBRATION)
CALIBRATION_PART = "results/calibration/parts/{calibration_part}.json"
# read only, while the workflow plans: a broken part (truncated, edited) gets a set_aside job
# (moved to results/quarantine/calibration/) and is re-made
if workflow.is_main_process:
    for _item in _integrity.broken_parts(
        "results/calibration/parts", CALIBRATION_PARTS, "results/quarantine/calibration"
    ):
        print(_item["line"], file=_sys.stderr)
        SET_ASIDE[_item["token"]] = _item


wildcard_constraints:
    calibration_part="|".join(re.escape(p) for p in CALIBRATION_PARTS),


rule calibration_part:
    """One part of the joint calibration, from the parts it needs."""
    input:
        ENGINE_SOURCES,
        lib=LIB["study_runs"],
        parts=lambda wc: expand(
            CALIBRATION_PART,
            calibration_part=_calibration.needs(wc.calibration_part, CALIBRATION),
        ),
        set_aside=lambda wc: set_aside_input(CALIBRATION_PART.format(calibration_part=wc.calibration_part)),
    output:
        CALIBRATION_PART,
    log:
        "results/logs/calibration/{calibration_part}.log",
    group:
        lambda wc: f"calibration{_calibration.stage(wc.calibration_part)}"
    threads: THREADS
    params:
        needs=lambda wc: _calibration.needs(wc.calibration_part, CALIBRATION),
        cfg=config["calibration"],
        tolerance=config["headline"]["tolerance"],
        checks=config["headline"]["checks"],
    run:
        study_jobs.calibration_part(Job(input, output, params, wildcards, log, threads, config))


rule calibrate:
    """The joint calibration's report, assembled from its parts (every reading, multi-start, errors,
    profiles, held-out, leave-one-out, verdict)."""
    input:
        parts=expand(CALIBRATION_PART, calibration_part=CALIBRATION_PARTS),
        lib=LIB["study_reports"],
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
    threads: THREADS
    params:
        parts=CALIBRATION_PARTS,
        cfg=config["calibration"],
        tolerance=config["headline"]["tolerance"],
        checks=config["headline"]["checks"],
    run:
        study_jobs.calibrate(Job(input, output, params, wildcards, log, threads, config))
