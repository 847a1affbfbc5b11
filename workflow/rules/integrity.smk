# Reliability: the integrity pass over existing results, the per-case read-back check
# with the failure policy (config `failed_runs`), and the provenance table of the report.
# See docs/reliability.md.
from geldp import integrity as _integrity

# Before planning (main process only; cluster jobs re-parse this file): corrupt or
# truncated result files go to results/quarantine/ and are re-made, never plotted.
if workflow.is_main_process:
    _integrity.startup_pass("results/sims", "results/quarantine")

ALL_CHECKS = [f"results/checks/{c}.json" for c in ALL_CASES]
ALL_PROVENANCE = ["results/tables/provenance.csv", "results/tables/provenance.html"]


rule check_simulation:
    """Read one result back (geldp.integrity.check_case: verify_result) and apply the failure
    policy: with failed_runs=fail a failed case fails this job, naming the case, time, cause."""
    input:
        sim("{case}"),
    output:
        "results/checks/{case}.json",
    params:
        policy=config.get("failed_runs", "marker"),
    log:
        "results/logs/check/{case}.log",
    run:
        _integrity.check_case(wildcards.case, input[0], params.policy, output[0], log[0], config)


rule provenance:
    """Per case: status (ok / not computed and why), code version, options hash; with the
    workflow's code version, config hash and package versions (report category 0)."""
    input:
        sims=[sim(c) for c in ALL_CASES],
    output:
        csv="results/tables/provenance.csv",
        html=report(
            "results/tables/provenance.html",
            caption="../report/provenance.rst",
            category="0 Headline",
        ),
    log:
        "results/logs/provenance.log",
    conda:
        ENV
    script:
        "../scripts/provenance_table.py"
