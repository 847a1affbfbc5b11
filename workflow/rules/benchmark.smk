# Work-precision study and grid convergence (GCI) of the headline cases: `snakemake benchmark`
# (not part of `all`). One job per case and kind, and the sweep one per case and solver. The runs' jobs go to a worker process where the run has them
# (geldp.pipeline.pool: their timings share no interpreter lock, and the engine is imported
# once per worker, not once per job). The longest chain first: the references, then the sweeps (most of the
# study's time), then the GCI and explicit jobs fill the cores (priority:; without it the
# greedy scheduler started the explicit jobs first and the last sweep ran alone at the end).
# Settings: config `benchmark`. See docs/performance.md.
BENCH = config["benchmark"]
BENCH_DIR = "results/benchmark"
# the settings each kind of job reads (params: a change re-runs only the jobs that read it)
_BENCH_KEYS = {
    "reference": ["reference", "atol_ratio", "max_wall_time"],
    "sweep": [
        "n_gel",
        "rtol",
        "solvers",
        "dense_max_n_gel",
        "repeats",
        "atol_ratio",
        "max_wall_time",
        "skip_dominated",
    ],
    "explicit": ["explicit"],
    "gci": ["gci", "reference", "atol_ratio", "max_wall_time"],
}
BENCH_CFG = {mode: {k: BENCH[k] for k in keys} for mode, keys in _BENCH_KEYS.items()}
# one result file per case and kind of job
BENCH_RUN = {mode: f"{BENCH_DIR}/{mode}/{{bcase}}.json" for mode in _BENCH_KEYS}
BENCH_RUN["sweep"] = f"{BENCH_DIR}/sweep/{{bcase}}/{{bsolver}}.csv"


wildcard_constraints:
    bcase="|".join(re.escape(c) for c in BENCH["cases"]),
    bsolver="|".join(re.escape(s) for s in BENCH["solvers"]),


rule benchmark_reference:
    """Converged reference h_ref(t): finest grid, tightest tolerances."""
    input:
        ENGINE_SOURCES,
    output:
        BENCH_RUN["reference"],
    log:
        f"{BENCH_DIR}/logs/reference_{{bcase}}.log",
    priority: 3
    threads: THREADS
    params:
        cfg=BENCH_CFG["reference"],
        mode="reference",
    run:
        study_jobs.benchmark_case(Job(input, output, params, wildcards, log, threads, config))


rule benchmark_sweep:
    """One solver x every grid x tolerance: error against the reference and wall time."""
    input:
        ENGINE_SOURCES,
        reference=rules.benchmark_reference.output[0],
    output:
        BENCH_RUN["sweep"],
    log:
        f"{BENCH_DIR}/logs/sweep_{{bcase}}_{{bsolver}}.log",
    priority: 2
    threads: THREADS
    params:
        cfg=BENCH_CFG["sweep"],
        mode="sweep",
    run:
        study_jobs.benchmark_case(Job(input, output, params, wildcards, log, threads, config))


rule benchmark_explicit:
    """py-pde's explicit Euler: stable step on a short window, extrapolated to the case's window."""
    input:
        ENGINE_SOURCES,
    output:
        BENCH_RUN["explicit"],
    log:
        f"{BENCH_DIR}/logs/explicit_{{bcase}}.log",
    priority: 0
    threads: THREADS
    params:
        cfg=BENCH_CFG["explicit"],
        mode="explicit",
    run:
        study_jobs.benchmark_case(Job(input, output, params, wildcards, log, threads, config))


rule benchmark_gci:
    """Three grids refined by 2 at tight tolerances (the finest is the reference)."""
    input:
        ENGINE_SOURCES,
        reference=rules.benchmark_reference.output[0],
    output:
        BENCH_RUN["gci"],
    log:
        f"{BENCH_DIR}/logs/gci_{{bcase}}.log",
    priority: 1
    threads: THREADS
    params:
        cfg=BENCH_CFG["gci"],
        mode="gci",
    run:
        study_jobs.benchmark_case(Job(input, output, params, wildcards, log, threads, config))


rule benchmark_report:
    """Work-precision plot and tables, GCI table (report category 5 Performance)."""
    input:
        sweeps=expand(BENCH_RUN["sweep"], bcase=BENCH["cases"], bsolver=BENCH["solvers"]),
        explicit=expand(BENCH_RUN["explicit"], bcase=BENCH["cases"]),
        gci=expand(BENCH_RUN["gci"], bcase=BENCH["cases"]),
        lib=LIB["study_reports"],
    output:
        rows=f"{BENCH_DIR}/work_precision.csv",
        summary=f"{BENCH_DIR}/summary.csv",
        summary_md=f"{BENCH_DIR}/summary.md",
        same_grid=f"{BENCH_DIR}/same_grid.csv",
        summary_html=report(
            f"{BENCH_DIR}/summary.html",
            caption="../report/benchmark_summary.rst",
            category="5 Performance",
        ),
        gci=f"{BENCH_DIR}/gci.csv",
        gci_html=report(
            f"{BENCH_DIR}/gci.html",
            caption="../report/benchmark_gci.rst",
            category="5 Performance",
        ),
        png=report(
            f"{BENCH_DIR}/work_precision.png",
            caption="../report/benchmark_work_precision.rst",
            category="5 Performance",
        ),
    log:
        f"{BENCH_DIR}/logs/benchmark.log",
    threads: THREADS
    params:
        cfg=BENCH,
    run:
        study_jobs.benchmark_report(Job(input, output, params, wildcards, log, threads, config))


rule benchmark:
    """Target: the work-precision study, the GCI and the runs they are made from."""
    input:
        rules.benchmark_report.output,
        rules.benchmark_report.input.sweeps,
        rules.benchmark_report.input.explicit,
        rules.benchmark_report.input.gci,
    localrule: True


rule benchmark_scaling:
    """Cost against grid N and time window, per solver (config benchmark.scaling)."""
    input:
        ENGINE_SOURCES,
        lib=LIB["study_reports"],
    output:
        rows=f"{BENCH_DIR}/scaling/rows.csv",
        summary=f"{BENCH_DIR}/scaling/summary.csv",
        summary_md=f"{BENCH_DIR}/scaling/summary.md",
        summary_html=report(
            f"{BENCH_DIR}/scaling/summary.html",
            caption="../report/benchmark_scaling.rst",
            category="5 Performance",
        ),
        png=report(
            f"{BENCH_DIR}/scaling/scaling.png",
            caption="../report/benchmark_scaling.rst",
            category="5 Performance",
        ),
    log:
        f"{BENCH_DIR}/logs/scaling.log",
    threads: THREADS
    params:
        cfg=BENCH["scaling"],
        atol_ratio=BENCH["atol_ratio"],
    run:
        study_jobs.benchmark_scaling(Job(input, output, params, wildcards, log, threads, config))


rule scaling:
    """Target: how the cost grows with grid size and time window."""
    input:
        rules.benchmark_scaling.output,
    localrule: True


# The accuracy of every reading's grid (`snakemake accuracy`): each case under each reading
# against a grid benchmark.accuracy.factor times finer (geldp.study.accuracy). One job per
# reading and case; config/calibrated.yaml's grids are chosen to meet it.
ACCURACY = "results/readings/{reading}/accuracy/{case}.json"


rule accuracy_case:
    """One case of one reading against the finer grid."""
    input:
        ENGINE_SOURCES,
        lib=LIB["study_runs"],
    output:
        ACCURACY,
    log:
        in_reading("logs/accuracy/{case}.log"),
    threads: THREADS
    params:
        sets=lambda wc: simulation_options(wc.reading, wc.case),
        cfg=BENCH["accuracy"],
    run:
        study_jobs.accuracy_case(Job(input, output, params, wildcards, log, threads, config))


rule accuracy_table:
    """Every reading's cases against the finer grid; the worst relative error per reading."""
    input:
        rows=expand(ACCURACY, reading=list(READINGS), case=ALL_CASES),
        lib=LIB["study_reports"],
    output:
        csv="results/tables/accuracy.csv",
        md="results/tables/accuracy.md",
        html=report(
            "results/tables/accuracy.html",
            caption="../report/accuracy.rst",
            category="5 Performance",
        ),
    log:
        "results/logs/accuracy.log",
    threads: THREADS
    params:
        cfg=BENCH["accuracy"],
    run:
        study_jobs.accuracy_table(Job(input, output, params, wildcards, log, threads, config))


rule accuracy:
    """Target: the accuracy of every reading's grid."""
    input:
        rules.accuracy_table.output,
    localrule: True


# What a study costs against its size and the local cores (`snakemake study_cost`, a benchmark,
# not part of `all`): config benchmark.studies' target from empty in a fresh copy of this
# workflow, at each size (config overrides) and number of cores, one after the other.
rule study_cost:
    """A study's wall time from empty against its forward runs and the local cores."""
    input:
        ENGINE_SOURCES,
        lib=LIB["study_reports"],
    output:
        csv=f"{BENCH_DIR}/studies/cost.csv",
        png=report(
            f"{BENCH_DIR}/studies/cost.png",
            caption="../report/study_cost.rst",
            category="5 Performance",
        ),
    log:
        f"{BENCH_DIR}/logs/study_cost.log",
    threads: workflow.cores
    params:
        cfg=BENCH["studies"],
    run:
        study_jobs.study_cost(Job(input, output, params, wildcards, log, threads, config))
