# Stability stress map: `snakemake stress` (not part of `all`). One job per run (a case with
# extreme options), executed in-process (run:, force-use-threads) with a wall-clock budget
# (engine option max_wall_time), classified as ok / ill-posed / step-size collapse /
# unphysical state / out of time with the detector's evidence. Settings: config `stress`.
from geldp import benchmarking as _bench

STRESS = config["stress"]
STRESS_RUNS = _bench.stress_runs(STRESS["blocks"])
STRESS_DIR = "results/stress"


wildcard_constraints:
    srun="|".join(re.escape(r) for r in STRESS_RUNS),


rule stress_run:
    """One run of the stress map -> its class and evidence (JSON)."""
    input:
        ENGINE_SOURCES,
    output:
        f"{STRESS_DIR}/runs/{{srun}}.json",
    params:
        case=lambda wc: STRESS_RUNS[wc.srun]["case"],
        sets=lambda wc: _bench.option_sets(
            {**STRESS_RUNS[wc.srun]["options"], "max_wall_time": STRESS["max_wall_time"]}
        ),
        meta=lambda wc: STRESS_RUNS[wc.srun],
    log:
        f"{STRESS_DIR}/logs/{{srun}}.log",
    conda:
        ENV
    run:
        SIMULATE.stress_job(wildcards.srun, params.case, list(params.sets), dict(params.meta), output[0], log[0])


rule stress:
    """The stress map: table (CSV, HTML) and figure (report category 5 Performance)."""
    input:
        runs=expand(f"{STRESS_DIR}/runs/{{srun}}.json", srun=list(STRESS_RUNS)),
        lib=[str(ROOT / "src" / "geldp" / "benchmarking.py")],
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
    params:
        cfg=STRESS,
    log:
        f"{STRESS_DIR}/logs/stress.log",
    conda:
        ENV
    script:
        "../scripts/stress_report.py"
