"""The paper's simulated figures, drawn from loaded results (:func:`geldp.engine.io.load`).

Each ``fig_<label>`` takes ``results`` (case -> result dict or failure marker), the
figure's config entry (``cases`` and extras) and the analysis config, and returns a
``matplotlib.figure.Figure``. A failed or missing case is never silently dropped:
it is listed in a red note on the figure with the engine's one-line reason.
:func:`make_figure` draws one by its label (the registry :data:`geldp.report.FIGURES`).
"""

from __future__ import annotations

import numpy as np

from ..study import analysis as A
from .common import (
    FIGURE_DPI,
    colors,
    drawn_alone,
    empty,
    finish,
    label,
    note_failures,
    panel_tag,
    split,
    subplots,
    tight_layout,
)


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
        empty(ax1)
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
        empty(ax2)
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
        empty(ax)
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
            empty(ax)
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
        empty(axes[0, 0])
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
        empty(ax1)
        empty(ax2)
    panel_tag(ax1, "a")
    panel_tag(ax2, "b")
    return finish(fig, bad)


def fig_ap_phi_varying_R(results, spec, analysis_cfg):
    fig, ax = subplots(figsize=(4.8, 3.6))
    ok, bad = split(results, list(spec["cases"]))
    for (_c, r), col in zip(ok, colors(len(ok)), strict=False):
        ax.plot(r["t"], r["series"]["bound_copper"], color=col, label=label(r))
    if not ok:
        empty(ax)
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
        on = fo["t"] > 0  # a log axis: t = 0 is off it
        ax.plot(fo["t"][on], fo["f_dp"][on], color="tab:blue", ls=ls, label=rf"$f_{{DP}}/f_0$, {label(r)}")
        ax.plot(fo["t"][on], fo["f_el"][on], color="k", ls=ls, label=rf"$f_{{el}}/f_0$, {label(r)}")
    if not ok:
        empty(ax)
    ax.axhline(0, color="0.7", lw=0.5)
    ax.set_xlabel(r"$t/\tau$ (log)")
    ax.set_ylabel("height-averaged body force / f_0")
    ax.set_xscale("log")  # smooth at every time (a symlog axis put a kink in each curve at its linear threshold)
    ax.set_xlim(left=1e-3)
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
            empty(ax)
    axes[0, 0].set_ylabel(r"$h/H$")
    axes[0, 1].set_ylabel(r"$h/H$ (early times)")
    axes[1, 0].set_ylabel(r"$\phi^{(b)}_{total}$")
    axes[1, 1].set_ylabel(r"$\phi^{(b)}_{total}$ (early times)")
    for ax, tag in zip(axes.flat, "abcd", strict=False):
        panel_tag(ax, tag)
    return finish(fig, bad)


def make_figure(name: str, results, spec, analysis_cfg, dpi: float = 100.0):
    """Figure ``name``, laid out at ``dpi`` (pass the PNG's, so the PNG reuses the layout's text)."""
    func = globals().get(f"fig_{name}")  # each figure of geldp.report.FIGURES is drawn by fig_<label>
    if not callable(func):
        known = sorted(k[len("fig_"):] for k, v in globals().items() if k.startswith("fig_") and callable(v))
        raise ValueError(f"unknown figure {name!r}: no function fig_{name} draws it; known: {', '.join(known)}")
    token = FIGURE_DPI.set(float(dpi))
    try:
        return func(results, spec, analysis_cfg)
    finally:
        FIGURE_DPI.reset(token)


@drawn_alone
def draw(name: str, results, spec, analysis_cfg, dpi: float, png: str, pdf: str, png_meta=None, pdf_meta=None,
         label: str = "") -> None:
    """Figure ``name`` written to ``png`` (at ``dpi``) and ``pdf`` (None: none), with the provenance metadata
    and, for a run that is not the physical reading, its ``label`` in the corner (as text)."""
    fig = make_figure(name, results, spec, analysis_cfg, dpi=dpi)
    if label:
        fig.text(0.995, 0.995, label, ha="right", va="top", fontsize=7, color="darkred", parse_math=False)
    fig.savefig(png, dpi=dpi, metadata=png_meta)
    if pdf:
        fig.savefig(pdf, metadata=pdf_meta)
