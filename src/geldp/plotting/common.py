"""Shared pieces of the figures: standalone matplotlib figures laid out once, the labels and
the red note that lists a figure's missing cases (no pyplot: figures can be drawn in several
threads of one process, one at a time, :data:`LOCK`)."""

from __future__ import annotations

import contextvars
import functools
import textwrap
import threading
from collections.abc import Mapping
from typing import Any

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..engine.cases import MOLAR_ACID_FRACTION as MOLAR
from ..study import analysis as A

# laid out once, explicitly (tight_layout below): no automatic layout at every draw
matplotlib.rcParams.update({"font.size": 9, "axes.titlesize": 9, "legend.fontsize": 7, "figure.dpi": 100,
                            "figure.autolayout": False, "figure.constrained_layout.use": False})

# one figure drawn at a time per process: matplotlib's mathtext parser keeps state between
# calls and fails ("Expected end of text") when two threads parse labels at once
LOCK = threading.Lock()


def drawn_alone(draw):
    """``draw`` (a function that makes and saves a figure) under :data:`LOCK`."""

    @functools.wraps(draw)
    def wrapper(*args, **kwargs):
        with LOCK:
            return draw(*args, **kwargs)

    return wrapper


# the resolution figures are laid out at (make_figure's dpi: the PNG's). Text is sized in
# points, so the drawing is the same at any dpi; laid out at the PNG's, the layout pass
# (tight_layout) and the PNG share one Agg renderer and its text metrics and mathtext
# parses, instead of measuring every label again
FIGURE_DPI = contextvars.ContextVar("figure_dpi", default=100.0)


def tight_layout(fig, **kwargs) -> None:
    """``fig.tight_layout(**kwargs)``, done once: the figure then has no layout engine.

    matplotlib's ``Figure.tight_layout`` leaves a placeholder layout engine on the figure, and
    ``savefig`` draws a figure that has any engine once more before printing it (a pass with
    drawing disabled that still lays out every tick label, legend and text): a PNG and a PDF
    cost four passes instead of two (tests/test_plotting.py counts them). The layout is the same, and so are
    the files, byte for byte (tests/test_plotting.py)."""
    fig.tight_layout(**kwargs)
    fig.set_layout_engine(None)  # None, as the figure was made (figure.autolayout is off: see rcParams above)


def subplots(*args, figsize=None, dpi=None, **kwargs):
    """``plt.subplots`` without pyplot: a standalone :class:`~matplotlib.figure.Figure` (no global
    figure manager), so figures can be drawn in several threads of one process. Its Agg canvas
    keeps one renderer for the layout and the PNG (at ``dpi``: the PNG's, else the one
    ``make_figure`` was given)."""
    fig = Figure(figsize=figsize, dpi=dpi or FIGURE_DPI.get())
    FigureCanvasAgg(fig)
    return fig, fig.subplots(*args, **kwargs)


# ----------------------------------------------------------------------------- helpers
def label(result: Mapping[str, Any]) -> str:
    p = result["params"]
    if p.get("model") == "I":
        return rf"$\alpha$ = {float(p['alpha']):g}"
    sc = int(p.get("scenario", 1))
    if sc == 2:
        return rf"$R_e/R$ = {float(p['exclusion_radius_ratio']):g}"
    return f"{float(p['acid_fraction']) / MOLAR:g} M"


def split(results: Mapping[str, Mapping[str, Any]], cases: list[str]):
    """(ok list of (case, result) in the given order, list of 'case: reason')."""
    ok, bad = [], []
    for c in cases:
        r = results.get(c)
        if r is None:
            bad.append(f"{c}: not simulated")
        elif not A.is_ok(r):
            bad.append(f"{c}: FAILED - {r.get('reason', '')}")
        else:
            ok.append((c, r))
    return ok, bad


def note_failures(fig, bad: list[str]) -> None:
    if not bad:
        return
    text = "\n".join(textwrap.shorten(b, 150) for b in bad)
    fig.text(0.01, 0.005, "Missing from this figure:\n" + text, color="crimson", fontsize=7, va="bottom", ha="left",
             parse_math=False)  # failure reasons are text, not mathtext
    fig.subplots_adjust(bottom=0.12 + 0.035 * len(bad))


def finish(fig, bad: list[str]):
    """Lay the figure out, list the missing cases on it, return it."""
    tight_layout(fig)
    note_failures(fig, bad)
    return fig


def colors(n: int):
    cmap = matplotlib.colormaps["viridis"]
    return [cmap(x) for x in np.linspace(0.0, 0.9, max(n, 1))]


def panel_tag(ax, tag: str) -> None:
    ax.text(-0.14, 1.04, f"({tag})", transform=ax.transAxes, fontweight="bold", va="bottom")


def empty(ax, text="no successful simulation"):
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", color="crimson")
