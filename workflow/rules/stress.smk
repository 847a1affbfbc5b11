# Stability stress map: `snakemake stress` (not part of `all`). One job per run (a case with
# extreme options), executed in-process (run:, force-use-threads) with a wall-clock budget
# (engine option max_wall_time), classified as ok / ill-posed / step-size collapse /
# unphysical state / out of time with the detector's evidence. Settings: config `stress`.
from geldp.study import benchmarking as _bench

STRESS = config["stress"]
STRESS_RUNS = _bench.stress_runs(STRESS["blocks"])
STRESS_DIR = "results/stress"
STRESS_RUN = f"{STRESS_DIR}/runs/{{srun}}.json"


wildcard_constraints:
    srun="|".join(re.escape(r) for r in STRESS_RUNS),


rule stress_run:
    """One run of the stress map -> its class and evidence (JSON)."""
    input:
        ENGINE_SOURCES,
    output:
        STRESS_RUN,
    log:
        f"{STRESS_DIR}/logs/{{srun}}.log",
    params:
        case=lambda wc: STRESS_RUNS[wc.srun]["case"],
        sets=lambda wc: _bench.option_sets(
            {**STRESS_RUNS[wc.srun]["options"], "max_wall_time": STRESS["max_wall_time"]}
        ),
        meta=lambda wc: STRESS_RUNS[wc.srun],
    run:
        _runner.stress_job(wildcards.srun, params.case, list(params.sets), dict(params.meta), output[0], log[0])


rule stress_report:
    """The stress map: table (CSV, HTML) and figure (report category 5 Performance)."""
    input:
        runs=expand(STRESS_RUN, srun=list(STRESS_RUNS)),
        lib=LIB["study"],
    output:
        csv=f"{STRESS_DIR}/stress_map.csv",
        html=report(
            f"{STRESS_DIR}/stress_map.html",
            caption="../report/stress_table.rst",
            category="5 Performance",
        ),
        png=report(
            f"{STRESS_DIR}/stress_map.png",
            caption="../report/stress_map.rst",
            category="5 Performance",
        ),
    log:
        f"{STRESS_DIR}/logs/stress.log",
    conda:
        ENV
    params:
        cfg=STRESS,
    script:
        "../scripts/stress_report.py"


rule stress:
    """Target: the stress map and the runs it is made from."""
    input:
        rules.stress_report.output,
        rules.stress_report.input.runs,
    localrule: True
