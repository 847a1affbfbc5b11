"""Matplotlib figures of the paper, drawn from loaded results (:func:`geldp.engine.io.load`).

Each ``fig_<label>`` takes ``results`` (case -> result dict or failure marker), the
figure's config entry (``cases`` and extras) and the analysis config, and returns a
``matplotlib.figure.Figure``. A failed or missing case is never silently dropped:
it is listed in a red note on the figure with the engine's one-line reason.
"""

from __future__ import annotations

import contextvars
import functools
import inspect
import textwrap
import threading
from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib
import matplotlib.ticker
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .engine.cases import MOLAR_ACID_FRACTION as MOLAR
from .study import analysis as A

# laid out once, explicitly (tight_layout below): no automatic layout at every draw
matplotlib.rcParams.update({"font.size": 9, "axes.titlesize": 9, "legend.fontsize": 7, "figure.dpi": 100,
                            "figure.autolayout": False, "figure.constrained_layout.use": False})


# one figure drawn at a time per process: matplotlib's mathtext parser keeps state between
# calls and fails ("Expected end of text") when two threads parse labels at once
LOCK = threading.Lock()


# ------------------------------------------------------------------ mathtext parses
# matplotlib caches a mathtext parse per parser object (an lru_cache on the method, keyed on
# the parser itself), and each renderer has its own parsers: the PNG's, and two for the PDF
# (one measures the text, one draws it), new for every figure. Over the 8 figures that was
# 261 parses of 61 distinct labels ($t/\tau$, the legends), about a quarter of a PDF's time.
# The cache below calls matplotlib's own parse function, keyed on what matplotlib keys it on,
# with the parser's output type in place of the parser object (a parse depends on nothing
# else of it), and on the rcParams a parse reads (the math and font families): one parse per
# label, output and size in a process (docs/performance.md, "the figures' mathtext").
_MATH_RC_KEYS = ("font.family", "font.serif", "font.sans-serif", "font.cursive", "font.fantasy", "font.monospace")


@functools.cache
def _math_rc_keys() -> tuple[str, ...]:
    return (*sorted(k for k in matplotlib.rcParams if k.startswith("mathtext.")), *_MATH_RC_KEYS)


def _math_rc() -> tuple:
    rc = matplotlib.rcParams
    return tuple(tuple(v) if isinstance(v, list) else v for v in map(rc.__getitem__, _math_rc_keys()))


def shared_mathtext_parses(enable: bool = True) -> bool:
    """Share mathtext parses between renderers (``enable``; False restores matplotlib's own
    per-parser cache). Returns whether the shared cache is in effect: False where this
    matplotlib's private ``MathTextParser._parse_cached`` is not the function it wraps here
    (tests/test_plotting.py fails then, so an upgrade that loses it is noticed)."""
    from matplotlib import mathtext

    current = mathtext.MathTextParser._parse_cached
    stock = getattr(current, "geldp_stock", current)  # matplotlib's, kept on the replacement
    mathtext.MathTextParser._parse_cached = stock
    parse = getattr(stock, "__wrapped__", None)
    if not enable or parse is None or list(inspect.signature(parse).parameters) != [
            "self", "s", "dpi", "prop", "antialiased", "load_glyph_flags"]:
        return False
    parsers = {"vector": mathtext.MathTextParser("path"), "raster": mathtext.MathTextParser("agg")}

    @functools.lru_cache(maxsize=2048)
    def shared(output_type, s, dpi, prop, antialiased, load_glyph_flags, rc):
        return parse(parsers[output_type], s, dpi, prop, antialiased, load_glyph_flags)

    def _parse_cached(self, s, dpi, prop, antialiased, load_glyph_flags):
        return shared(self._output_type, s, dpi, prop, antialiased, load_glyph_flags, _math_rc())

    _parse_cached.geldp_stock = stock
    _parse_cached.cache_info = shared.cache_info
    mathtext.MathTextParser._parse_cached = _parse_cached
    return True


MATHTEXT_SHARED = shared_mathtext_parses()


# the resolution figures are laid out at (make_figure's dpi: the PNG's). Text is sized in
# points, so the drawing is the same at any dpi; laid out at the PNG's, the layout pass
# (tight_layout) and the PNG share one Agg renderer and its text metrics and mathtext
# parses, instead of measuring every label again (docs/performance.md)
_DPI = contextvars.ContextVar("figure_dpi", default=100.0)


def tight_layout(fig, **kwargs) -> None:
    """``fig.tight_layout(**kwargs)``, done once: the figure then has no layout engine.

    matplotlib's ``Figure.tight_layout`` leaves a placeholder layout engine on the figure, and
    ``savefig`` draws a figure that has any engine once more before printing it (a pass with
    drawing disabled that still lays out every tick label, legend and text): a PNG and a PDF
    cost four passes instead of two (docs/performance.md). The layout is the same, and so are
    the files, byte for byte (tests/test_plotting.py)."""
    fig.tight_layout(**kwargs)
    fig.set_layout_engine(None)  # None, as the figure was made (figure.autolayout is off: see rcParams above)


def subplots(*args, figsize=None, dpi=None, **kwargs):
    """``plt.subplots`` without pyplot: a standalone :class:`~matplotlib.figure.Figure` (no global
    figure manager), so figures can be drawn in several threads of one process. Its Agg canvas
    keeps one renderer for the layout and the PNG (at ``dpi``: the PNG's, else the one
    ``make_figure`` was given)."""
    fig = Figure(figsize=figsize, dpi=dpi or _DPI.get())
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


def _empty(ax, text="no successful simulation"):
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", color="crimson")


# ----------------------------------------------------------------------------- Model I
def fig_model1(results, spec, analysis_cfg):
    fig, (ax1, ax2) = subplots(1, 2, figsize=(9, 3.6))
    ok, bad = split(results, list(spec["cases"]))
    for (_c, r), col in zip(ok, colors(len(ok)), strict=False):
        ax1.plot(r["t"], r["h"], color=col, label=label(r))
    ax1.set_xlabel(r"$t/\tau$")
    ax1.set_ylabel(r"$h/H$")
    ax1.legend()
    if not ok:
        _empty(ax1)
    panel_tag(ax1, "a")
    case = spec["profile_case"]
    okp, badp = split(results, [case])
    if okp:
        r = okp[0][1]
        times = list(spec["profile_times"])
        for when, col in zip(times, colors(len(times)), strict=False):
            prof = A.agent_profile(r, when)
            ax2.plot(prof["z"], prof["phi"], color=col, label=rf"$t/\tau$ = {prof['t']:.3g}")
        alpha = float(r["params"]["alpha"])
        ax2.axvline(1.0, color="0.6", lw=0.6, ls=":")
        ax2.set_xlim(0, 1 + alpha)
        ax2.set_title(f"{label(r)}: gel (z < h) and supernatant (h < z < 1 + α)")
        ax2.legend(loc="upper right")
        # inset: the gel and the first few H of the supernatant
        ins = ax2.inset_axes([0.08, 0.08, 0.38, 0.38])
        for when, col in zip(times, colors(len(times)), strict=False):
            prof = A.agent_profile(r, when)
            keep = prof["z"] <= 2.0
            ins.plot(prof["z"][keep], prof["phi"][keep], color=col, lw=0.8)
        ins.axvline(1.0, color="0.6", lw=0.6, ls=":")
        ins.set_title("gel, z < 2H", fontsize=6)
        ins.tick_params(labelsize=6)
    else:
        _empty(ax2)
    ax2.set_xlabel(r"$z/H$ (lab frame)")
    ax2.set_ylabel(r"$\phi^{(0)}$ (true fraction)")
    panel_tag(ax2, "b")
    tight_layout(fig)
    note_failures(fig, bad + [b for b in badp if b not in bad])
    return fig


def fig_ap_Phi_model1(results, spec, analysis_cfg):
    fig, ax = subplots(figsize=(4.8, 3.6))
    okp, badp = split(results, [spec["profile_case"]])
    if okp:
        r = okp[0][1]
        times = list(spec["profile_times"])
        for when, col in zip(times, colors(len(times)), strict=False):
            t, Z, Phi = A.nominal_profile(r, when)
            ax.plot(Z, Phi, color=col, label=rf"$t/\tau$ = {t:.3g}")
        ax.set_title(f"Model I, {label(r)}")
        ax.legend()
    else:
        _empty(ax)
    ax.set_xlabel("Z (material coordinate)")
    ax.set_ylabel(r"$\Phi^{(0)} = J\phi^{(0)}$ (nominal)")
    return finish(fig, badp)


# ----------------------------------------------------------------------------- Scenario 1
def fig_ch2_figure1(results, spec, analysis_cfg):
    fig, (ax1, ax2) = subplots(1, 2, figsize=(9, 3.6))
    ok, bad = split(results, list(spec["cases"]))
    thr = float(analysis_cfg["release_threshold"])
    for (_c, r), col in zip(ok, colors(len(ok)), strict=False):
        m = A.strain_rate(r["t"], r["h"])
        tau = A.release_time(r["t"], r["series"]["bound_copper"], thr)
        ax1.plot(r["t"], r["h"], color=col, label=f"{label(r)}: s = {m['s']:.3g}/τ, $t_{{max}}$ = {m['t_max']:.3g}")
        ax1.plot([m["t_max"]], [m["h_max"]], "o", color=col, ms=3)
        ax2.plot(r["t"], r["series"]["bound_copper"], color=col, label=rf"{label(r)}: $\tau_{{total}}$ = {tau:.3g}")
        if A.finite(tau):
            ax2.axvline(tau, color=col, lw=0.6, ls="--")
    for ax in (ax1, ax2):
        ax.set_xlabel(r"$t/\tau$")
        ax.legend()
        if not ok:
            _empty(ax)
    ax1.set_ylabel(r"$h/H$")
    ax2.set_ylabel(r"$\phi^{(b)}_{total} = \int_0^1 \Phi^{(b)} dZ$")
    ax2.set_title(rf"dashed: $\tau_{{total}}$ ($\phi^{{(b)}}_{{total}}$ = {thr:g} of its initial value)")
    panel_tag(ax1, "a")
    panel_tag(ax2, "b")
    return finish(fig, bad)


def fig_app_figure2(results, spec, analysis_cfg):
    ok, bad = split(results, list(spec["cases"]))
    n = max(len(ok), 1)
    fig, axes = subplots(2, n, figsize=(3.2 * n, 5.6), squeeze=False)
    times = list(analysis_cfg["profile_times"])
    tags = "abcdefghijkl"
    for j, (_c, r) in enumerate(ok):
        for when, col in zip(times, colors(len(times)), strict=False):
            t, F = A.profile_at(r["t"], r["profiles"]["diffusiophoretic_force"], when)
            _, S = A.profile_at(r["t"], r["profiles"]["strain_rate"], when)
            Z = r["profiles"]["Z"]
            axes[0, j].plot(Z, F, color=col, label=rf"$t/\tau$ = {t:.3g}")
            axes[1, j].plot(Z, S, color=col, label=rf"$t/\tau$ = {t:.3g}")
        axes[0, j].set_title(label(r))
        axes[0, j].set_ylabel(r"$F_{DP} = -\partial(\nu_{DP}\Phi^{(0)})/\partial Z$")
        axes[1, j].set_ylabel(r"$d\varepsilon/dt$")
        axes[1, j].set_xlabel("Z")
        axes[0, j].legend()
        panel_tag(axes[0, j], tags[j])
        panel_tag(axes[1, j], tags[n + j])
    if not ok:
        _empty(axes[0, 0])
    return finish(fig, bad)


# ----------------------------------------------------------------------------- Scenario 2
def fig_ch2_figure5(results, spec, analysis_cfg):
    fig, (ax1, ax2) = subplots(1, 2, figsize=(9, 3.6))
    ok, bad = split(results, list(spec["cases"]))
    R, s = [], []
    for (_c, r), col in zip(ok, colors(len(ok)), strict=False):
        ax1.plot(r["t"], r["h"], color=col, label=label(r))
        R.append(float(r["params"]["exclusion_radius_ratio"]))
        s.append(A.strain_rate(r["t"], r["h"])["s"])
    ax1.set_xlabel(r"$t/\tau$")
    ax1.set_ylabel(r"$h/H$")
    ax1.legend(ncol=2)
    ax2.plot(R, s, "o", color="k", label="simulations")
    fit = A.linear_fit(R, s)
    if A.finite(fit["slope"]):
        x = np.linspace(min(R), max(R), 50)
        ax2.plot(x, fit["slope"] * x + fit["intercept"], "--", color="tab:red",
                 label=f"linear fit: s = {fit['slope']:.3g} R_e/R {fit['intercept']:+.3g}, $R^2$ = {fit['r2']:.3f}")
    if bad:  # the gap: which points are missing (reasons in the note below)
        ax2.text(0.02, 0.97, "no point for: " + ", ".join(b.split(":")[0] for b in bad), transform=ax2.transAxes,
                 color="crimson", fontsize=7, va="top")
    ax2.set_xlabel(r"$R_e/R$")
    ax2.set_ylabel(r"$s = (h_{max}-h_0)/(h_0 t_{max})$  [$\tau^{-1}$]")
    ax2.legend()
    if not ok:
        _empty(ax1)
        _empty(ax2)
    panel_tag(ax1, "a")
    panel_tag(ax2, "b")
    return finish(fig, bad)


def fig_ap_phi_varying_R(results, spec, analysis_cfg):
    fig, ax = subplots(figsize=(4.8, 3.6))
    ok, bad = split(results, list(spec["cases"]))
    for (_c, r), col in zip(ok, colors(len(ok)), strict=False):
        ax.plot(r["t"], r["series"]["bound_copper"], color=col, label=label(r))
    if not ok:
        _empty(ax)
    ax.set_xlabel(r"$t/\tau$")
    ax.set_ylabel(r"$\phi^{(b)}_{total}$")
    ax.legend(ncol=2)
    return finish(fig, bad)


def fig_diffusive_force_vs_diffusiophoretic_force(results, spec, analysis_cfg):
    fig, ax = subplots(figsize=(5.4, 3.8))
    ok, bad = split(results, list(spec["cases"]))
    styles = ["-", "--", ":", "-."]
    for (_c, r), ls in zip(ok, styles * 4, strict=False):
        fo = A.body_forces(r)
        ax.plot(fo["t"], fo["f_dp"], color="tab:blue", ls=ls, label=rf"$f_{{DP}}/f_0$, {label(r)}")
        ax.plot(fo["t"], fo["f_el"], color="k", ls=ls, label=rf"$f_{{el}}/f_0$, {label(r)}")
    if not ok:
        _empty(ax)
    ax.axhline(0, color="0.7", lw=0.5)
    ax.set_xlabel(r"$t/\tau$")
    ax.set_ylabel("height-averaged body force / f_0")
    ax.set_xscale("symlog", linthresh=0.1)
    ax.legend(ncol=2)
    return finish(fig, bad)


# ----------------------------------------------------------------------------- Scenario 3
def fig_ch2_figure3(results, spec, analysis_cfg):
    fig, axes = subplots(2, 2, figsize=(9, 6.6))
    ok, bad = split(results, list(spec["cases"]))
    t_in = float(spec.get("inset_t_max", 0.5))
    for (_c, r), col in zip(ok, colors(len(ok)), strict=False):
        t, h = r["t"], r["h"]
        b = r["series"]["bound_copper"]
        m = A.strain_rate(t, h)
        acid = float(r["params"]["acid_fraction"]) > 0
        lab = label(r) + (f": $t_{{max}}$ = {m['t_max']:.3g}, s = {m['s']:.3g}/τ" if acid else " (solvent only)")
        axes[0, 0].plot(t, h, color=col, label=label(r))
        early = (t > 0) & (t <= t_in)
        axes[0, 1].plot(t[early], h[early], color=col, label=lab)
        if acid and A.finite(m["s"]):
            axes[0, 1].plot([m["t_max"]], [m["h_max"]], "o", color=col, ms=3)
        axes[1, 0].plot(t, b, color=col, label=label(r))
        axes[1, 1].plot(t[early], b[early], color=col, label=label(r))
    for ax in axes[:, 1]:
        ax.set_xscale("log")
    for ax in axes.flat:
        ax.set_xlabel(r"$t/\tau$")
        ax.legend(fontsize=6)
        if not ok:
            _empty(ax)
    axes[0, 0].set_ylabel(r"$h/H$")
    axes[0, 1].set_ylabel(r"$h/H$ (early times)")
    axes[1, 0].set_ylabel(r"$\phi^{(b)}_{total}$")
    axes[1, 1].set_ylabel(r"$\phi^{(b)}_{total}$ (early times)")
    for ax, tag in zip(axes.flat, "abcd", strict=False):
        panel_tag(ax, tag)
    return finish(fig, bad)


FIGURE_FUNCTIONS = {
    "model1": fig_model1,
    "ap_Phi_model1": fig_ap_Phi_model1,
    "ch2_figure1": fig_ch2_figure1,
    "app_figure2": fig_app_figure2,
    "ch2_figure5": fig_ch2_figure5,
    "ap_phi_varying_R": fig_ap_phi_varying_R,
    "diffusive_force_vs_diffusiophoretic_force": fig_diffusive_force_vs_diffusiophoretic_force,
    "ch2_figure3": fig_ch2_figure3,
}


def make_figure(name: str, results, spec, analysis_cfg, dpi: float = 100.0):
    """Figure ``name``, laid out at ``dpi`` (pass the PNG's, so the PNG reuses the layout's text)."""
    try:
        func = FIGURE_FUNCTIONS[name]
    except KeyError:
        raise ValueError(f"unknown figure {name!r}; known: {', '.join(FIGURE_FUNCTIONS)}") from None
    token = _DPI.set(float(dpi))
    try:
        return func(results, spec, analysis_cfg)
    finally:
        _DPI.reset(token)


# ------------------------------------------------------------------ fidelity scans
def plot_scans(scan_rows: Sequence[Mapping[str, Any]], path) -> None:
    """One panel per scanned option: metric / paper value against the option (1 = the paper)."""
    options = list(dict.fromkeys(r["option"] for r in scan_rows))
    n = max(len(options), 1)
    fig, axes = subplots(1, n, figsize=(4.2 * n, 3.6), squeeze=False, dpi=120)
    for ax, option in zip(axes[0], options, strict=False):
        rows = [r for r in scan_rows if r["option"] == option]
        base = rows[0].get("base_value")
        for target in dict.fromkeys(r["target"] for r in rows):
            pts = sorted(((float(r["value"]), float(r["metric"]) / float(r["paper"])) for r in rows
                          if r["target"] == target), key=lambda p: p[0])
            x = [p[0] for p in pts]
            y = [p[1] for p in pts]
            ax.plot(x, y, "o-", ms=3, label=target)
            bad = [p[0] for p, r in zip(pts, sorted((r for r in rows if r["target"] == target), key=lambda r: float(r["value"])), strict=False)
                   if r["status"] != "ok"]
            for xb in bad:
                ax.axvline(xb, color="red", lw=0.8, ls=":")
        ax.axhline(1.0, color="k", lw=0.8)
        if A.finite(base):
            ax.axvline(float(base), color="gray", lw=0.8, ls="--")
        xs = [float(r["value"]) for r in rows]
        if min(xs) > 0 and max(xs) / min(xs) > 20:
            ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(option + " (dashed: base)")
        ax.set_ylabel("ours / paper")
        ax.legend(fontsize=7)
    tight_layout(fig)
    fig.savefig(path, dpi=fig.dpi)  # the resolution it was laid out at


# --------------------------------------------------------------------- calibration
def plot_calibration_profiles(profiles: Mapping[str, Sequence[Mapping[str, Any]]],
                              bounds: Mapping[str, tuple[float, float]], best: Mapping[str, float],
                              title: str, path) -> None:
    """One panel per fitted constant: the profile Delta chi^2 (the other constants refitted at
    each point) against the constant, the optimum, Delta chi^2 = 1 and the box of the fit."""
    names = list(profiles)
    n = max(len(names), 1)
    fig, axes = subplots(1, n, figsize=(3.3 * n, 3.2), squeeze=False, dpi=120)
    for ax, name in zip(axes[0], names, strict=False):
        rows = sorted(profiles[name], key=lambda r: float(r["value"]))
        x = np.array([float(r["value"]) for r in rows])
        d = np.array([max(float(r["delta_chi2"]), 0.0) for r in rows])
        ax.plot(x, d, "o-", ms=3, color="C0")
        ax.axhline(1.0, color="k", lw=0.8, ls="--")
        ax.axvline(float(best[name]), color="C3", lw=1.0)
        lo, hi = bounds[name]
        if lo > 0:
            ax.set_xscale("log")
            ax.set_xlim(lo / 1.1, hi * 1.1)
        else:  # the mixing prefactor: linear below 10, logarithmic above (its fit coordinate log(1 + m/10))
            ax.set_xscale("symlog", linthresh=10.0)
            ax.set_xlim(0.0, hi * 1.1)
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        for edge in (lo, hi):
            ax.axvline(edge, color="0.6", lw=0.8, ls=":")
        ax.set_yscale("symlog", linthresh=1.0)  # linear up to Delta chi^2 = 1, logarithmic above
        ax.set_ylim(0.0, None)
        ax.set_xlabel(name + " (red: best fit; dotted: box)")
        ax.set_ylabel(r"$\Delta\chi^2$ (others refitted)")
    fig.suptitle(title, fontsize=9)
    tight_layout(fig)
    fig.savefig(path, dpi=fig.dpi)  # the resolution it was laid out at


# -------------------------------------------------------------- work-precision (benchmark)
SOLVER_LABEL = {"cvode": "CVODE BDF, banded Newton (default)", "scipy_bdf": "scipy BDF, banded sparsity",
                "scipy_bdf_dense": "scipy BDF, dense FD Jacobian", "explicit": "py-pde explicit Euler (extrapolated)"}
SOLVER_COLOR = {"cvode": "C0", "scipy_bdf": "C1", "scipy_bdf_dense": "C2", "explicit": "C3"}


def plot_work_precision(rows, explicit: Mapping[str, Any], cfg: Mapping[str, Any], when: str, path) -> None:
    """Error of h(t) against integrator time, one panel per case (the benchmark's figure)."""
    tol = float(cfg["target_error"])
    LABEL, COLOR = SOLVER_LABEL, SOLVER_COLOR
    cases = list(dict.fromkeys(rows["case"]))
    fig, axes = subplots(1, len(cases), figsize=(4.0 * len(cases), 4.2), sharey=True, squeeze=False, dpi=130)
    markers = {n: m for n, m in zip(sorted(rows["n_gel"].unique()), "osD^v", strict=False)}
    for ax, case in zip(axes[0], cases, strict=True):
        grp = rows[(rows["case"] == case) & (rows["status"] == "ok")]
        for solver in cfg["solvers"]:
            for n, sub in grp[grp["solver"] == solver].groupby("n_gel"):
                sub = sub.sort_values("rtol")
                ax.loglog(sub["integrator_s"], np.maximum(sub["error"], 1e-12), marker=markers.get(n, "o"), ls="-",
                          color=COLOR[solver], ms=4, lw=0.8, label=f"{LABEL[solver]}, N={n}" if case == cases[0] else None)
        e = explicit.get(case, {})
        if np.isfinite(e.get("extrapolated_wall_s", np.nan)):
            ax.axvline(e["extrapolated_wall_s"], color=COLOR["explicit"], ls="--", lw=1)
            # inside the panel, at the top (x in data, y in axes coordinates)
            ax.text(e["extrapolated_wall_s"], 0.97, f"explicit Euler\n(extrapolated)\ndt={e['stable_dt']:.2g} ",
                    color=COLOR["explicit"], fontsize=7, ha="right", va="top", transform=ax.get_xaxis_transform())
        ax.axhline(tol, color="k", ls=":", lw=0.8)
        ax.set_title(case)
        ax.set_xlabel("integrator wall time [s]")
        ax.grid(True, which="both", lw=0.2)
    axes[0][0].set_ylabel(r"max$_t$ |h - h$_{ref}$|")
    fig.legend(loc="lower center", ncol=4, fontsize=7, frameon=False)
    fig.suptitle(f"Work-precision (grid x tolerance sweep, reference N={cfg['reference']['n_gel']}, rtol={cfg['reference']['rtol']:g}); {when}",
                 fontsize=9)
    tight_layout(fig, rect=(0, 0.16, 1, 0.95))
    fig.savefig(path, dpi=fig.dpi)  # the resolution it was laid out at


# ----------------------------------------------------------------------------- stress map
STRESS_COLORS = {"ok": "#4caf50", "ill-posed": "#e53935", "step-size collapse": "#fb8c00", "unphysical state": "#8e24aa",
                 "out of time": "#546e7a"}
STRESS_SHORT = {"acid_fraction": "acid", "exclusion_radius_ratio": "R_e/R", "pressure_drop": "dp", "n_gel": "N",
                "rtol": "rtol", "alpha": "alpha", "nu_dp_mode": "nu_dp", "solver": "solver"}


def plot_stress_map(df, cfg: Mapping[str, Any], counts: Mapping[str, int], when: str, path) -> None:
    """One panel per block of the stress map: columns = its first axis, rows = the others."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    from .study.benchmarking import CLASSES

    COLORS, SHORT = STRESS_COLORS, STRESS_SHORT
    blocks = list(dict.fromkeys(df["block"]))
    index = {c: i for i, c in enumerate(CLASSES)}
    cmap = ListedColormap([COLORS[c] for c in CLASSES])
    heights = []
    panels = []
    for b in blocks:
        sub = df[df["block"] == b]
        axes_b = list(cfg["blocks"][b]["axes"])
        first, rest = axes_b[0], axes_b[1:]
        xs = list(dict.fromkeys(sub[first]))
        ys = list(dict.fromkeys(tuple(row[k] for k in rest) for _, row in sub.iterrows())) if rest else [()]
        panels.append((b, sub, first, rest, xs, ys))
        heights.append(max(len(ys), 2))
    fig, axs = subplots(len(panels), 1, figsize=(9, 0.28 * sum(heights) + 1.2 * len(panels) + 1.0),
                            gridspec_kw={"height_ratios": heights}, squeeze=False, dpi=130)
    for ax, (b, sub, first, rest, xs, ys) in zip(axs[:, 0], panels, strict=True):
        grid = np.full((len(ys), len(xs)), np.nan)
        for _, row in sub.iterrows():
            i = ys.index(tuple(row[k] for k in rest)) if rest else 0
            j = xs.index(row[first])
            grid[i, j] = index.get(row["class"], np.nan)
            label = "" if row["class"] == "ok" else f"t={row['t_fail']:.2g}" if np.isfinite(row["t_fail"]) else "?"
            ax.text(j, i, label, ha="center", va="center", fontsize=5.5, color="white")
        ax.imshow(grid, cmap=cmap, vmin=-0.5, vmax=len(CLASSES) - 0.5, aspect="auto", interpolation="nearest")
        ax.set_xticks(range(len(xs)), [f"{x:g}" if isinstance(x, float) else str(x) for x in xs], fontsize=7)
        ax.set_yticks(range(len(ys)), [", ".join(f"{SHORT.get(k, k)}={v:g}" if isinstance(v, float) else f"{SHORT.get(k, k)}={v}"
                                                 for k, v in zip(rest, y, strict=True)) for y in ys], fontsize=6)
        case = sub["case"].iloc[0]
        fixed = cfg["blocks"][b].get("set") or {}
        ax.set_title(f"{b}: base {case}" + (f", {fixed}" if fixed else "") + f"; columns: {SHORT.get(first, first)}", fontsize=8,
                     parse_math=False)
    fig.legend(handles=[Patch(color=COLORS[c], label=f"{c} ({counts.get(c, 0)})") for c in CLASSES], loc="lower center",
               ncol=5, fontsize=8, frameon=False)
    fig.suptitle(f"Stability stress map: {len(df)} runs, budget {cfg['max_wall_time']:g} s/run; {when}", fontsize=9)
    tight_layout(fig, rect=(0, 0.03, 1, 0.98))
    fig.savefig(path, dpi=fig.dpi)  # the resolution it was laid out at


# ----------------------------------------------------------------------------- cost scaling
def plot_scaling(frame, cfg: Mapping[str, Any], when: str, path) -> None:
    """Integrator wall time against grid N and against the time window, per solver (log-log),
    with slope-1 guides (the benchmark's scaling figure)."""
    fig, axes = subplots(1, 2, figsize=(9.0, 4.0), squeeze=False, dpi=130)
    titles = {"n_gel": f"grid: N gel cells (rtol {cfg['rtol']:g})", "window": "time window: fraction of t_end (default grid)"}
    for ax, axis in zip(axes[0], ("n_gel", "window"), strict=True):
        sub = frame[(frame["axis"] == axis) & (frame["status"] == "ok")]
        for solver, grp in sub.groupby("solver", sort=False):
            grp = grp.sort_values("value")
            x, y = grp["value"].to_numpy(float), grp["integrator_s"].to_numpy(float)
            ax.loglog(x, y, marker="o", ms=4, lw=1, color=SOLVER_COLOR[solver], label=SOLVER_LABEL[solver])
            ax.loglog(x, y[0] * x / x[0], ls=":", lw=0.8, color=SOLVER_COLOR[solver])
        failed = frame[(frame["axis"] == axis) & (frame["status"] != "ok")]
        for _, r in failed.iterrows():
            ax.axvline(float(r["value"]), color=SOLVER_COLOR[r["solver"]], ls="--", lw=0.6)
        ax.set_xlabel("N" if axis == "n_gel" else "window / t_end")
        ax.set_title(titles[axis], fontsize=9)
        ax.grid(True, which="both", lw=0.2)
    axes[0][0].set_ylabel("integrator wall time [s]")
    axes[0][0].legend(fontsize=8, frameon=False, title="dotted: slope 1", title_fontsize=7)
    fig.suptitle(f"Cost growth, {cfg['case']} (dashed: a run that failed or ran out of time); {when}", fontsize=9)
    tight_layout(fig, rect=(0, 0, 1, 0.93))
    fig.savefig(path, dpi=fig.dpi)  # the resolution it was laid out at
