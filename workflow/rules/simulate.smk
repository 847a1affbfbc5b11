wildcard_constraints:
    case="|".join(re.escape(c) for c in CASES),


rule parameters:
    """Parameter estimation P1-P3 by the engine (geldp estimate)."""
    input:
        ENGINE_SOURCES,
    output:
        "results/parameters.json",
    params:
        set_args=" ".join(f"--set {shlex.quote(s)}" for s in option_sets()),
    log:
        "results/logs/parameters.log",
    conda:
        ENV
    shell:
        "geldp estimate --json {params.set_args} > {output} 2> {log}"


rule simulate:
    """One case. Exit 3 (ill-posed/failed run) -> a failure marker; exit 2 -> rule fails."""
    input:
        ENGINE_SOURCES,
    output:
        "results/sims/{case}.h5",
    params:
        sets=lambda wc: option_sets(wc.case),
    log:
        "results/logs/simulate/{case}.log",
    conda:
        ENV
    script:
        "../scripts/simulate.py"
