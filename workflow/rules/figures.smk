# One rule per figure of the paper. `plot_<label>` draws it from the simulation files;
# `fig_<label>` is the target (`snakemake fig_model1`): the figure and the simulations
# it shows, so a deleted or quarantined result is re-made (and the figure with it) even
# when the figure itself still exists. A figure target runs only its own simulations,
# and a change to plotting code re-runs figures, never a simulation.
for _fig, _category in FIGURES.items():

    rule:
        name:
            f"plot_{_fig}"
        input:
            sims=sims_for(_fig),
            lib=PLOTTING_LIB,
        output:
            png=report(
                f"results/figures/{_fig}.png",
                caption=f"../report/{_fig}.rst",
                category=_category,
            ),
            pdf=f"results/figures/{_fig}.pdf",
        params:
            figure=_fig,
            spec=config["figures"][_fig],
            analysis=config["analysis"],
            dpi=config.get("plot", {}).get("dpi", 150),
        log:
            f"results/logs/figures/{_fig}.log",
        conda:
            ENV
        script:
            "../scripts/figure.py"

    rule:
        name:
            f"fig_{_fig}"
        input:
            figure_files(_fig),
            sims_for(_fig),
        localrule: True


for _alias, _fig in FIGURE_ALIASES.items():

    rule:
        name:
            _alias
        input:
            figure_files(_fig),
            sims_for(_fig),
        localrule: True
