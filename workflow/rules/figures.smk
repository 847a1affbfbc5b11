# One rule per figure of the paper (the registry geldp.report.FIGURES) and reading kind.
# `plot_<label>` draws the default reading's from its simulation files (PNG and PDF),
# `plot_<label>_png` every other reading's (PNG); `fig_<label>` is the target
# of the default reading's figure (`snakemake fig_model1`): the figure and the simulations it
# shows, so a deleted or quarantined result is re-made (and the figure with it) even when the
# figure itself still exists; `figures_<reading>` draws one reading's eight, `figures` every
# reading's (`all` draws the default reading's; docs/readings.md). A figure target
# runs only its own simulations, and a change to plotting code re-runs figures, never a
# simulation. Captions are written by the `captions` rule (workflow/rules/report.smk).
for _fig, _spec in FIGURES.items():
    # the default reading's figure as PNG and PDF, every other reading's as PNG (the
    # reproduction document shows them side by side; their PDFs would double their cost)
    for _name, _which, _formats in (
        (f"plot_{_fig}", [DEFAULT_READING], {"pdf": in_reading(f"figures/{_fig}.pdf")}),
        (f"plot_{_fig}_png", [r for r in READINGS if r != DEFAULT_READING], {}),
    ):
        if not _which:
            continue

        rule:
            name:
                _name
            input:
                sims=sims_for(_fig),
                lib=LIB["figures"],
            output:
                **_formats,
                png=report(
                    in_reading(f"figures/{_fig}.png"),
                    caption=os.path.abspath(f"results/report/captions/{_fig}.rst"),
                    category="Reading {reading}",
                    subcategory=_spec.category,
                ),
            log:
                in_reading(f"logs/figures/{_fig}.log"),
            wildcard_constraints:
                reading="|".join(_which),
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
                dpi=lambda wc: (
                    config["plot"]["dpi"] if wc.reading == DEFAULT_READING else config["plot"]["dpi_other_readings"]
                ),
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
                with_set_aside(sims_for(_fig, DEFAULT_READING)),
            localrule: True


for _reading in READINGS:

    rule:
        """The eight figures of one reading and the simulations they show."""
        name:
            f"figures_{_reading}"
        input:
            [f for fig in FIGURES for f in figure_files(fig, _reading)],
            with_set_aside(reading_sims(_reading)),
        localrule: True


rule figures:
    """Every reading's eight figures and the simulations they show."""
    input:
        EVERY_READINGS_FIGURES,
        with_set_aside(ALL_SIMS),
    localrule: True
