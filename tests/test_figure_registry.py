"""One declaration per figure (geldp.report.FIGURES): adding a figure is its declaration plus
its drawing function (geldp.plotting.paper.fig_<label>); its rules and target, what its
simulations store, its configuration entry (schema, defaults, docs/config.md) and its caption
follow. A figure's cases are checked against the kind it draws before any job."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import pytest
import wfutil

from geldp.pipeline import runner
from geldp.report import FIGURES

pytestmark = pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp CLI not installed")

NEW = "s1_heights"
DECLARATION = f'''    Figure("{NEW}", "2 Model II, Scenario 1",
           "Scenario 1 heights (Fig. {NEW}). h/H versus t/tau, and the strain rate profile at t = 0.1.",
           "Model II, Scenario 1", {{"cases": ["s1_1M"]}}, reads=("strain_rate",)),
]
FIGURES: dict[str, Figure]'''
DRAWING = f'''

def fig_{NEW}(results, spec, analysis_cfg):
    ok, bad = split(results, spec["cases"])
    fig, ax = subplots(figsize=(4, 3))
    for case, r in ok:
        ax.plot(r["t"], r["h"], label=label(r))
    ax.set_xlabel("t/tau")
    ax.set_ylabel("h/H")
    return finish(fig, bad)
'''


def test_every_figure_is_declared_once_and_drawn():
    from geldp.plotting import paper

    for label, figure in FIGURES.items():
        assert callable(getattr(paper, f"fig_{label}")), label
        assert runner.CONSUMERS[label].profiles == figure.reads
        assert figure.settings["cases"] and figure.kind
    assert not hasattr(paper, "FIGURE_FUNCTIONS")


def test_adding_a_figure_is_its_declaration_and_its_drawing(tmp_path):
    """In a copy: one Figure appended to geldp/report.py and one function to
    geldp/plotting/paper.py, nothing else; its target then draws it from its own simulation,
    which stores the profile it reads, and the configuration's table lists its entry."""
    d = wfutil.copy_workflow(tmp_path / "wf", wfutil.small_config())
    report, paper = d / "src/geldp/report.py", d / "src/geldp/plotting/paper.py"
    before = {p: p.read_bytes() for p in (d / "src/geldp").rglob("*.py")}
    text = report.read_text()
    assert text.count("]\nFIGURES: dict[str, Figure]") == 1
    report.write_text(text.replace("]\nFIGURES: dict[str, Figure]", DECLARATION))
    paper.write_text(paper.read_text() + DRAWING)
    changed = sorted(p.relative_to(d).as_posix() for p in (d / "src/geldp").rglob("*.py") if p.read_bytes() != before[p])
    assert changed == ["src/geldp/plotting/paper.py", "src/geldp/report.py"]

    env = {**wfutil.env(), "PYTHONPATH": str(d / "src")}  # the copy's package, not the installed one
    # with the engine's compiled kernels (numba's cache beside the copied, unchanged kernel.py)
    cache = wfutil.ROOT / "src/geldp/engine/__pycache__"
    (d / "src/geldp/engine/__pycache__").mkdir(exist_ok=True)
    for f in [*cache.glob("kernel.*.nbi"), *cache.glob("kernel.*.nbc")]:
        shutil.copy2(f, d / "src/geldp/engine/__pycache__" / f.name)
    run = subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", "-s", str(d / "Snakefile"),
                          "--directory", str(d), f"fig_{NEW}"], capture_output=True, text=True, env=env, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    png = d / "results/readings/physical/figures" / f"{NEW}.png"
    assert png.stat().st_size > 5000 and (png.with_suffix(".pdf")).exists()
    check = subprocess.run([sys.executable, "-c", "from geldp.engine.io import attributes; import sys; "
                            "print(attributes(sys.argv[1])['params']['profiles'])",
                            str(d / "results/readings/physical/sims/s1_1M.h5")], capture_output=True, text=True, env=env)
    assert "strain_rate" in check.stdout, check  # what the new figure reads is stored
    table = subprocess.run([sys.executable, "-m", "geldp.pipeline.config_schema", "--markdown"], capture_output=True,
                           text=True, env=env, cwd=d)
    assert f"`figures.{NEW}.cases`" in table.stdout and '["s1_1M"]' in table.stdout
    planned = wfutil.dry_run_jobs(subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", "-n", "-F", "-s",
                                                  str(d / "Snakefile"), "--directory", str(d)],
                                                 capture_output=True, text=True, env=env, timeout=300).stdout)
    assert planned.get(f"plot_{NEW}") == 1 and planned.get(f"plot_{NEW}_png", 0) == 0, planned
    assert os.path.exists(d / "config" / "config.yaml") and NEW not in (d / "config" / "config.yaml").read_text()
