"""The claims dashboard: which reading reproduces the paper, at a glance.

Left: every numeric claim of the headline as ours/paper on a log axis, one marker per
reading, over the claim's tolerance band (green); a value outside the axis is drawn at its
edge as a triangle; a number the reading was fitted to is drawn grey (no prediction). Right:
every check as a cell per reading, coloured by its outcome.
Reads each reading's ``headline.json`` rows (:func:`geldp.pipeline.render.headline`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from ..study import headline as H
from .common import drawn_alone, subplots, tight_layout

MARKERS = "osD^vP*X"
CHECK_COLOURS = {H.REPRODUCED: "#4caf50", H.DIFFERS: "#e53935", H.ABSENT: "#ff9800", H.NOT_COMPUTED: "#bdbdbd",
                 H.REPORTED: "#90caf9", H.FITTED: "#9e9e9e"}
RATIO_LIMITS = (1e-2, 1e2)


def _rows(heads: Mapping[str, Mapping[str, Any]]):
    """(numeric row keys with their labels, check row keys with their labels), in the first
    reading's order, then any row only another reading has."""
    numeric, checks = {}, {}
    for head in heads.values():
        for row in head["rows"]:
            target = numeric if row.get("kind") == "number" else checks
            target.setdefault(row["key"], f"{row['id']}: {row['quantity']}")
    return numeric, checks


def _short(text: str, n: int = 48) -> str:
    return text if len(text) <= n else text[: n - 1] + "…"


def make_figure(heads: Mapping[str, Mapping[str, Any]], dpi: float = 100.0):
    numeric, checks = _rows(heads)
    readings = list(heads)
    n_rows = max(len(numeric), len(checks), 1)
    fig, (ax, axc) = subplots(1, 2, figsize=(11.5, 1.2 + 0.19 * n_rows), dpi=dpi,
                              gridspec_kw={"width_ratios": [3.0, 1.0 + 0.35 * len(readings)]})
    by_reading = {r: {row["key"]: row for row in heads[r]["rows"]} for r in readings}
    lo, hi = RATIO_LIMITS
    for i, key in enumerate(numeric):
        y = len(numeric) - 1 - i
        band = next((by_reading[r][key]["band"] for r in readings if by_reading[r].get(key, {}).get("band")), None)
        if band:
            ax.fill_betweenx([y - 0.4, y + 0.4], band[0], band[1], color="#c8e6c9", lw=0)
        for k, r in enumerate(readings):
            row = by_reading[r].get(key)
            ratio = None if row is None else row.get("ratio")
            if ratio is None or not math.isfinite(ratio):
                ax.text(hi, y + (k - (len(readings) - 1) / 2) * 0.22, f"{r}: n/c ", ha="right", va="center",
                        fontsize=5, color=f"C{k}")
                continue
            off = (k - (len(readings) - 1) / 2) * 0.22
            clipped = min(max(ratio, lo), hi)
            marker = MARKERS[k % len(MARKERS)] if clipped == ratio else (">" if ratio > hi else "<")
            good = row["verdict"] == H.REPRODUCED
            colour = "0.6" if row["verdict"] == H.FITTED else f"C{k}"
            ax.plot([clipped], [y + off], marker=marker, ls="none", ms=5, color=colour,
                    markerfacecolor=colour if good else "white", markeredgewidth=1.2)
    ax.axvline(1.0, color="0.4", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlim(lo, hi)
    ax.set_ylim(-0.7, len(numeric) - 0.3)
    ax.set_yticks(range(len(numeric)), [_short(numeric[k]) for k in reversed(list(numeric))], fontsize=6)
    ax.set_xlabel("ours / paper (band: the claim's tolerance; filled: reproduced, open: differs; grey: fitted)")
    ax.set_title("Numeric claims")
    for k, r in enumerate(readings):
        ax.plot([], [], marker=MARKERS[k % len(MARKERS)], ls="none", color=f"C{k}", label=r)
    ax.legend(loc="upper right", fontsize=7, framealpha=0.9)

    for i, key in enumerate(checks):
        y = len(checks) - 1 - i
        for k, r in enumerate(readings):
            row = by_reading[r].get(key)
            verdict = H.NOT_COMPUTED if row is None else row["verdict"]
            axc.add_patch(_cell(k, y, CHECK_COLOURS.get(verdict, "#bdbdbd")))
            axc.text(k, y, _mark(verdict), ha="center", va="center", fontsize=6)
    axc.set_xlim(-0.5, len(readings) - 0.5)
    axc.set_ylim(-0.7, max(len(checks), 1) - 0.3)
    axc.set_xticks(range(len(readings)), readings, fontsize=7, rotation=20)
    axc.set_yticks(range(len(checks)), [_short(checks[k], 40) for k in reversed(list(checks))], fontsize=6)
    axc.yaxis.tick_right()
    axc.set_title("Checks")
    for s in axc.spines.values():
        s.set_visible(False)
    fig.suptitle("Claims dashboard: the paper's claims under each reading", fontsize=10)
    tight_layout(fig)
    return fig


def _cell(x, y, colour):
    from matplotlib.patches import Rectangle

    return Rectangle((x - 0.45, y - 0.4), 0.9, 0.8, color=colour, lw=0)


def _mark(verdict: str) -> str:
    return {H.REPRODUCED: "yes", H.DIFFERS: "no", H.ABSENT: "absent", H.NOT_COMPUTED: "n/c", H.REPORTED: "info",
            H.FITTED: "fit"}.get(verdict, verdict)


@drawn_alone
def draw(heads, png: str, dpi: float, png_meta=None) -> None:
    fig = make_figure(heads, dpi=dpi)
    fig.savefig(png, dpi=dpi, metadata=png_meta)
