# Stability stress map: `snakemake stress` (not part of `all`). One job per run (a case with
# extreme options), in this process, with a wall-clock budget (engine option max_wall_time),
# classified as ok / ill-posed / step-size collapse / unphysical state / out of time with the
# detector's evidence (geldp.study.stress). Settings: config `stress`.
from geldp.study import stress as _stress

STRESS = config["stress"]
STRESS_RUNS = _stress.stress_runs(STRESS["blocks"])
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
    group:
        "stress"
    threads: THREADS
    params:
        spec=lambda wc: STRESS_RUNS[wc.srun],
        max_wall_time=STRESS["max_wall_time"],
    run:
        study_jobs.stress_run(Job(input, output, params, wildcards, log, threads, config))


rule stress_report:
    """The stress map: table (CSV, HTML) and figure (report category 5 Performance)."""
    input:
        runs=expand(STRESS_RUN, srun=list(STRESS_RUNS)),
        lib=LIB["study_reports"],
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
    threads: THREADS
    params:
        cfg=STRESS,
    run:
        study_jobs.stress_report(Job(input, output, params, wildcards, log, threads, config))


rule stress:
    """Target: the stress map and the runs it is made from."""
    input:
        rules.stress_report.output,
        rules.stress_report.input.runs,
    localrule: True
