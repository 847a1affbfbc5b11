import importlib.util

from geldp import provenance as _provenance


wildcard_constraints:
    case="|".join(re.escape(c) for c in CASES),


# --- in-process execution -----------------------------------------------------------------------
# `run:` jobs normally spawn a fresh `snakemake` process each; with `force-use-threads`
# (profiles/default) they run in this process, as remote/cluster jobs already do, so the
# engine is imported once per workflow run. Measured in docs/performance.md.
_spec = importlib.util.spec_from_file_location("geldp_pipeline_simulate", ROOT / "workflow" / "scripts" / "simulate.py")
SIMULATE = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(SIMULATE)

# what each simulation stores and how long it runs: the config's `consumers` table
CONSUMER_NEEDS = SIMULATE.consumer_needs(
    config, {fig: [Path(s).stem for s in sims_for(fig)] for fig in FIGURES}, ALL_CASES
)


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
    """One case, in-process. Failed/ill-posed run -> a failure marker; bad input -> rule fails."""
    input:
        ENGINE_SOURCES,
    output:
        "results/sims/{case}.h5",
    params:
        sets=lambda wc: SIMULATE.simulation_sets(wc.case, CONSUMER_NEEDS, option_sets(wc.case)),
    log:
        "results/logs/simulate/{case}.log",
    conda:
        ENV
    run:
        # provenance (config hash, code version) is read here, not a param: no re-run when it changes
        SIMULATE.run_case(
            wildcards.case,
            output[0],
            list(params.sets),
            log[0],
            provenance=_provenance.record(config),
        )
