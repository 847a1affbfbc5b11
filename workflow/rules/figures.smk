# One rule per figure of the paper (the registry geldp.report.FIGURES). `plot_<label>`
# draws it from the simulation files; `fig_<label>` is the target (`snakemake fig_model1`):
# the figure and the simulations it shows, so a deleted or quarantined result is re-made
# (and the figure with it) even when the figure itself still exists. A figure target runs
# only its own simulations, and a change to plotting code re-runs figures, never a
# simulation. Captions are written by the `captions` rule (workflow/rules/report.smk).
for _fig, _spec in FIGURES.items():

    rule:
        name:
            f"plot_{_fig}"
        input:
            sims=sims_for(_fig),
            lib=LIB["figures"],
        output:
            png=report(
                f"results/figures/{_fig}.png",
                caption=os.path.abspath(f"results/report/captions/{_fig}.rst"),
                category=_spec.category,
            ),
            pdf=f"results/figures/{_fig}.pdf",
        log:
            f"results/logs/figures/{_fig}.log",
        group:
            "figures"
        # drawn in a worker process where the run has them (geldp.pipeline.pool): the job's
        # own thread only waits
        threads: 0 if _pool.enabled() else 1
        resources:
            **RESOURCES["figure"],
        params:
            figure=_fig,
            spec=config["figures"][_fig],
            analysis=config["analysis"],
            dpi=config["plot"]["dpi"],
            # a change of the label re-draws the figure (it is printed on it)
            run_label=config["run_label"],
            plan=plan_for(figure_cases(_fig)),
        run:
            jobs.figure(Job(input, output, params, wildcards, log, threads, config))

    for _target in [f"fig_{_fig}"] + ([_spec.alias] if _spec.alias else []):

        rule:
            name:
                _target
            input:
                figure_files(_fig),
                sims_for(_fig),
            localrule: True
