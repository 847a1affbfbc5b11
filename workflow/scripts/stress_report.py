"""The stability stress map: one row per run (CSV, HTML) and a map per block (PNG)."""

import json
import os
import platform
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from geldp.benchmarking import CLASSES  # noqa: E402

smk = snakemake  # noqa: F821
COLORS = {"ok": "#4caf50", "ill-posed": "#e53935", "step-size collapse": "#fb8c00", "unphysical state": "#8e24aa",
          "out of time": "#546e7a"}
SHORT = {"acid_fraction": "acid", "exclusion_radius_ratio": "R_e/R", "pressure_drop": "dp", "n_gel": "N", "rtol": "rtol",
         "alpha": "alpha", "nu_dp_mode": "nu_dp", "solver": "solver"}

with open(smk.log[0], "w") as log:
    sys.stderr = log
    rows = []
    for p in smk.input.runs:
        with open(p) as f:
            r = json.load(f)
        flat = {"id": r["id"], "block": r["block"], "case": r["case"], "class": r["class"], "cause": r["cause"],
                "t_fail": r["t_fail"], "wall_s": r["wall_s"], "integrator_s": r["integrator_s"], "steps": r["steps"],
                "h_max": r["h_max"], "evidence": r["evidence"], "options": " ".join(r["sets"])}
        for k, v in r["axes"].items():
            flat[k] = v
        rows.append(flat)
    df = pd.DataFrame(rows)
    df.to_csv(smk.output.csv, index=False)
    when = (f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
            f"{time.strftime('%Y-%m-%d %H:%M %Z')}")
    counts = df["class"].value_counts().to_dict()
    head = (f"{len(df)} runs, wall-clock budget {smk.params.cfg['max_wall_time']:g} s each; "
            + ", ".join(f"{k}: {v}" for k, v in counts.items()) + f". Machine: {when}.")
    cols = ["block", "case", "class", "cause", "t_fail", "evidence", "wall_s", "steps", "h_max", "options"]
    with open(smk.output.html, "w") as f:
        f.write("<html><head><meta charset='utf-8'><title>Stress map</title></head><body>\n")
        f.write(f"<p>{head}</p>\n" + df[cols].to_html(index=False, na_rep="", float_format=lambda x: f"{x:.3g}") + "\n</body></html>\n")
    print(head, file=log)

    # --- one panel per block: columns = first axis, rows = the other axes' combinations ----------
    blocks = list(dict.fromkeys(df["block"]))
    index = {c: i for i, c in enumerate(CLASSES)}
    cmap = ListedColormap([COLORS[c] for c in CLASSES])
    heights = []
    panels = []
    for b in blocks:
        sub = df[df["block"] == b]
        axes_b = list(smk.params.cfg["blocks"][b]["axes"])
        first, rest = axes_b[0], axes_b[1:]
        xs = list(dict.fromkeys(sub[first]))
        ys = list(dict.fromkeys(tuple(row[k] for k in rest) for _, row in sub.iterrows())) if rest else [()]
        panels.append((b, sub, first, rest, xs, ys))
        heights.append(max(len(ys), 2))
    fig, axs = plt.subplots(len(panels), 1, figsize=(9, 0.28 * sum(heights) + 1.2 * len(panels) + 1.0),
                            gridspec_kw={"height_ratios": heights}, squeeze=False)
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
        fixed = smk.params.cfg["blocks"][b].get("set") or {}
        ax.set_title(f"{b}: base {case}" + (f", {fixed}" if fixed else "") + f"; columns: {SHORT.get(first, first)}", fontsize=8)
    fig.legend(handles=[Patch(color=COLORS[c], label=f"{c} ({counts.get(c, 0)})") for c in CLASSES], loc="lower center",
               ncol=5, fontsize=8, frameon=False)
    fig.suptitle(f"Stability stress map: {len(df)} runs, budget {smk.params.cfg['max_wall_time']:g} s/run; {when}", fontsize=9)
    fig.tight_layout(rect=(0, 0.03, 1, 0.98))
    fig.savefig(smk.output.png, dpi=130)
