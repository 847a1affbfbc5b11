# One rule per figure of the paper (the registry geldp.report.FIGURES), for every reading.
# `plot_<label>` draws it from one reading's simulation files; `fig_<label>` is the target
# of the default reading's figure (`snakemake fig_model1`): the figure and the simulations it
# shows, so a deleted or quarantined result is re-made (and the figure with it) even when the
# figure itself still exists; `figures_<reading>` draws one reading's eight, `figures` every
# reading's (`all` draws the default reading's; docs/readings.md). A figure target
# runs only its own simulations, and a change to plotting code re-runs figures, never a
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
                in_reading(f"figures/{_fig}.png"),
                caption=os.path.abspath(f"results/report/captions/{_fig}.rst"),
                category="Reading {reading}",
                subcategory=_spec.category,
            ),
            pdf=in_reading(f"figures/{_fig}.pdf"),
        log:
            in_reading(f"logs/figures/{_fig}.log"),
        group:
            "figures"
        # drawn in a worker process where the run has them (geldp.pipeline.pool): the job's
        # own thread only waits
        threads: THREADS
        resources:
            **RESOURCES["figure"],
        params:
            figure=_fig,
            spec=config["figures"][_fig],
            analysis=lambda wc: reading_analysis(wc.reading),
            dpi=config["plot"]["dpi"],
            # a change of the label re-draws the figure (it is printed on it)
            label=lambda wc: f"{wc.reading}: {READINGS[wc.reading].label}",
            plan=lambda wc, cases=figure_cases(_fig): plan_for(wc.reading, cases),
        run:
            jobs.figure(Job(input, output, params, wildcards, log, threads, config))

    for _target in [f"fig_{_fig}"] + ([_spec.alias] if _spec.alias else []):

        rule:
            name:
                _target
            input:
                figure_files(_fig, DEFAULT_READING),
                sims_for(_fig, DEFAULT_READING),
            localrule: True


for _reading in READINGS:

    rule:
        """The eight figures of one reading and the simulations they show."""
        name:
            f"figures_{_reading}"
        input:
            [f for fig in FIGURES for f in figure_files(fig, _reading)],
            reading_sims(_reading),
        localrule: True


rule figures:
    """Every reading's eight figures and the simulations they show."""
    input:
        EVERY_READINGS_FIGURES,
        ALL_SIMS,
    localrule: True
