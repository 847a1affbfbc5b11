# Shared definitions: case lists, option overrides, paths. No rules here.
import json
import re
import shlex
from pathlib import Path

from geldp.cases import CASES

ROOT = Path(workflow.basedir)
ENV = "../../envs/geldp.yaml"

# engine sources: a change re-runs the simulations; library sources: only what reads them
# (config track_engine_sources: false turns this off, e.g. for tests while the engine is edited)
# local(): source files are never in remote storage (profiles/kubernetes: fs/s3 storage)
ENGINE_SOURCES = [
    local(str(ROOT / "src" / "geldp" / f"{name}.py"))
    for name in ("kernel", "model", "solver", "simulation", "parameters", "cases", "io", "control", "cli")
    if config.get("track_engine_sources", True)
]
ANALYSIS_LIB = [local(str(ROOT / "src" / "geldp" / "analysis.py"))]
PLOTTING_LIB = [local(str(ROOT / "src" / "geldp" / "plotting.py")), *ANALYSIS_LIB]
REPORT_LIB = [local(str(ROOT / "src" / "geldp" / "report.py")), *ANALYSIS_LIB]

# figure id (the paper's label) -> report category, target aliases
FIGURES = {
    "model1": "1 Model I",
    "ap_Phi_model1": "1 Model I",
    "ch2_figure1": "2 Model II, Scenario 1",
    "app_figure2": "2 Model II, Scenario 1",
    "ch2_figure5": "3 Model II, Scenario 2",
    "ap_phi_varying_R": "3 Model II, Scenario 2",
    "diffusive_force_vs_diffusiophoretic_force": "3 Model II, Scenario 2",
    "ch2_figure3": "4 Model II, Scenario 3",
}
FIGURE_ALIASES = {
    "fig_scenario1": "ch2_figure1",
    "fig_scenario2": "ch2_figure5",
    "fig_scenario3": "ch2_figure3",
    "fig_forces": "diffusive_force_vs_diffusiophoretic_force",
}


def figure_cases(fig):
    return list(config["figures"][fig]["cases"])


def _check_cases():
    for fig in FIGURES:
        names = figure_cases(fig)
        if "profile_case" in config["figures"][fig]:
            names.append(config["figures"][fig]["profile_case"])
        for name in names:
            if name not in CASES:
                raise ValueError(
                    f"config figures.{fig}: unknown case {name!r} (see 'geldp cases --all')"
                )
    for name in config.get("case_overrides", {}):
        if name not in CASES:
            raise ValueError(f"config case_overrides: unknown case {name!r}")


_check_cases()

# every case a figure shows, in the engine's order
ALL_CASES = [c for c in CASES if any(c in figure_cases(f) for f in FIGURES)]


def _value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


def option_sets(case=None):
    """Sorted KEY=VALUE overrides for a case: global `overrides`, then `case_overrides`."""
    merged = dict(config.get("overrides", {}) or {})
    if case is not None:
        merged.update(config.get("case_overrides", {}).get(case, {}) or {})
    return [f"{k}={_value(v)}" for k, v in sorted(merged.items())]


def sim(case):
    return f"results/sims/{case}.h5"


def sims_for(fig):
    cases = figure_cases(fig)
    extra = config["figures"][fig].get("profile_case")
    if extra and extra not in cases:
        cases.append(extra)
    return [sim(c) for c in cases]


def figure_files(fig):
    return [f"results/figures/{fig}.png", f"results/figures/{fig}.pdf"]


ALL_FIGURES = [f for fig in FIGURES for f in figure_files(fig)]
# the simulations are targets too: a deleted or quarantined result is re-made (and then,
# by modification time, everything that reads it); Snakemake does not re-make a missing
# file that only intermediate jobs need while their outputs exist
ALL_SIMS = [sim(c) for c in ALL_CASES]
ALL_TABLES = [
    "results/parameters.json",
    "results/tables/parameters.csv",
    "results/tables/metrics.csv",
    "results/tables/timeseries.csv",
    "results/tables/profiles.csv",
    "results/tables/timings.csv",
    "results/tables/headline.csv",
    "results/tables/headline.md",
    "results/tables/headline.html",
]


def _load_verdicts():
    """Headline verdicts for the report captions (present once the workflow has run)."""
    path = Path("results/tables/headline.json")
    if not path.exists():
        return {}
    try:
        return json.loads(path.read_text())["by_claim"]
    except (ValueError, KeyError):
        return {}


# Captions (workflow/report/*.rst) read config["_verdicts"]; set after validation, so
# it is not a user key. It feeds no params, so it never triggers a re-run.
config["_verdicts"] = _load_verdicts()
