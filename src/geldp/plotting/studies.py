"""The studies' figures: the fidelity scans, the calibration's profiles, work-precision, the
stability stress map, the cost scaling and a study's cost against its size and the local
cores. Each takes the study's rows and writes one PNG."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib.ticker
import numpy as np

from ..study import analysis as A
from .common import drawn_alone, subplots, tight_layout


# ------------------------------------------------------------------ fidelity scans
@drawn_alone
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
@drawn_alone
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


@drawn_alone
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


@drawn_alone
def plot_stress_map(df, cfg: Mapping[str, Any], counts: Mapping[str, int], when: str, path) -> None:
    """One panel per block of the stress map: columns = its first axis, rows = the others."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    from ..study.stress import CLASSES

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
@drawn_alone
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


@drawn_alone
def plot_study_cost(frame, when: str, path) -> None:
    """A study's wall time against its forward runs (one point per size), one line per number of
    local cores, with each size's speed-up from the fewest cores to the most."""
    fig, axes = subplots(1, 1, figsize=(5.6, 4.0), squeeze=False, dpi=130)
    ax = axes[0][0]
    for cores, grp in frame.groupby("cores", sort=True):
        grp = grp.sort_values("forward_runs")
        ax.plot(grp["forward_runs"], grp["wall_s"], marker="o", ms=5, lw=1, label=f"{cores} core{'s' * (cores > 1)}")
    lo, hi = frame["cores"].min(), frame["cores"].max()
    for size, grp in frame.groupby("size", sort=False):
        few, many = grp[grp["cores"] == lo], grp[grp["cores"] == hi]
        if len(few) and len(many) and hi > lo:
            x, y = float(many["forward_runs"].iloc[0]), float(many["wall_s"].iloc[0])
            ax.annotate(f"{size}: x{float(few['wall_s'].iloc[0]) / y:.2f} on {hi} cores", (x, y),
                        textcoords="offset points", xytext=(4, -12), fontsize=7)
    ax.set_xlabel("forward runs")
    ax.set_ylabel("wall time from empty [s]")
    ax.set_ylim(bottom=0)
    ax.set_xlim(left=0)
    ax.grid(True, lw=0.2)
    ax.legend(fontsize=8, frameon=False)
    ax.set_title(f"snakemake {frame['target'].iloc[0]}: cost against size and local cores\n{when}", fontsize=8)
    tight_layout(fig)
    fig.savefig(path, dpi=fig.dpi)  # the resolution it was laid out at
