"""Aggregate the work-precision study: rows CSV, summary at equal error, GCI table, plot."""

import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from geldp import benchmarking as B  # noqa: E402

smk = snakemake  # noqa: F821
cfg = dict(smk.params.cfg)
tol = float(cfg["target_error"])
LABEL = {"cvode": "CVODE BDF, banded Newton (default)", "scipy_bdf": "scipy BDF, banded sparsity",
         "scipy_bdf_dense": "scipy BDF, dense FD Jacobian", "explicit": "py-pde explicit Euler (extrapolated)"}
COLOR = {"cvode": "C0", "scipy_bdf": "C1", "scipy_bdf_dense": "C2", "explicit": "C3"}


def html_page(title, body):
    return f"<html><head><meta charset='utf-8'><title>{title}</title></head><body>\n{body}\n</body></html>\n"


with open(smk.log[0], "w") as log:
    sys.stderr = log
    rows = pd.concat([pd.read_csv(p) for p in smk.input.sweeps], ignore_index=True)
    rows.to_csv(smk.output.rows, index=False)
    explicit = {}
    for p in smk.input.explicit:
        with open(p) as f:
            e = json.load(f)
        explicit[e["case"]] = e
    gcis = []
    for p in smk.input.gci:
        with open(p) as f:
            gcis.append(json.load(f))
    stamp = next(iter(explicit.values()))
    when = f"{stamp['machine']}; {stamp['date']}"

    # --- summary at equal error -------------------------------------------------------------
    summary = []
    for case, grp in rows.groupby("case", sort=False):
        recs = grp.to_dict("records")
        best = {key: B.fastest_within(recs, tol, time_key=key) for key in ("integrator_s", "total_s")}
        row = {"case": case, "target_error": tol}
        for solver in cfg["solvers"]:
            b = best["integrator_s"].get(solver)
            row[f"{solver}_integrator_s"] = b["integrator_s"] if b else np.nan
            row[f"{solver}_setting"] = f"n_gel={b['n_gel']}, rtol={b['rtol']:g}, err={b['error']:.2e}" if b else "never <= target"
            bt = best["total_s"].get(solver)
            row[f"{solver}_total_s"] = bt["total_s"] if bt else np.nan
        for solver in cfg["solvers"][1:]:
            row[f"speedup_vs_{solver}_integrator"] = row[f"{solver}_integrator_s"] / row["cvode_integrator_s"]
            row[f"speedup_vs_{solver}_total"] = row[f"{solver}_total_s"] / row["cvode_total_s"]
        e = explicit.get(case, {})
        row["explicit_stable_dt"] = e.get("stable_dt", np.nan)
        row["explicit_extrapolated_s"] = e.get("extrapolated_wall_s", np.nan)
        row["speedup_vs_explicit_integrator"] = row["explicit_extrapolated_s"] / row["cvode_integrator_s"]
        row["speedup_vs_explicit_total"] = row["explicit_extrapolated_s"] / row["cvode_total_s"]
        summary.append(row)
    # the same comparison grid by grid ("same equations and grid")
    same = []
    for (case, n), grp in rows.groupby(["case", "n_gel"], sort=False):
        recs = grp.to_dict("records")
        row = {"case": case, "n_gel": n}
        for key in ("integrator_s", "total_s"):
            b = B.fastest_within(recs, tol, time_key=key)
            for solver in cfg["solvers"]:
                row[f"{solver}_{key}"] = b[solver][key] if solver in b else np.nan
                if key == "integrator_s":
                    row[f"{solver}_rtol"] = b[solver]["rtol"] if solver in b else np.nan
            for solver in cfg["solvers"][1:]:
                row[f"ratio_{solver}_{key}"] = row[f"{solver}_{key}"] / row[f"cvode_{key}"]
        same.append(row)
    same_df = pd.DataFrame(same)
    same_df.to_csv(smk.output.same_grid, index=False)
    summ = pd.DataFrame(summary)
    summ.to_csv(smk.output.summary, index=False)
    cols = ["case", "cvode_integrator_s", "cvode_total_s", "cvode_setting", "scipy_bdf_integrator_s", "scipy_bdf_total_s",
            "scipy_bdf_setting", "speedup_vs_scipy_bdf_integrator", "speedup_vs_scipy_bdf_total",
            "scipy_bdf_dense_integrator_s", "speedup_vs_scipy_bdf_dense_integrator", "explicit_stable_dt",
            "explicit_extrapolated_s", "speedup_vs_explicit_integrator", "speedup_vs_explicit_total"]
    cols = [c for c in cols if c in summ]
    head = (f"Fastest run of each solver with max_t |h - h_ref| <= {tol:g} (integrator = result.stats wall_time_s; "
            f"total = the whole simulate() call). Explicit Euler: a short window at its largest stable step, "
            f"extrapolated (labelled). Machine: {when}.")
    with open(smk.output.summary_md, "w") as f:
        f.write("# Work-precision summary\n\n" + head + "\n\n")
        f.write(summ[cols].to_markdown(index=False, floatfmt=".3g") + "\n")
        f.write("\n## Grid by grid (same equations and grid)\n\n")
        f.write(same_df.to_markdown(index=False, floatfmt=".3g") + "\n")
    with open(smk.output.summary_html, "w") as f:
        f.write(html_page("Work-precision summary", f"<p>{head}</p>\n" + summ[cols].to_html(index=False, float_format=lambda x: f"{x:.3g}")
                          + "<h3>Grid by grid (same equations and grid)</h3>\n"
                          + same_df.to_html(index=False, float_format=lambda x: f"{x:.3g}")))

    # --- GCI ----------------------------------------------------------------------------------
    grows = []
    for g in gcis:
        runs = sorted(g["runs"], key=lambda r: -r["n_gel"])  # finest first
        if len(runs) < 3:
            continue
        ratio = runs[0]["n_gel"] / runs[1]["n_gel"]
        model = runs[-1].get("model") or runs[0].get("model") or ("I" if g["case"].startswith("model1") else "II")
        q = [B.case_quantities(r["t"], r["h"], model) for r in runs[:3]]
        for key in ("h_max", "t_max", "s"):
            res = B.gci(q[0][key], q[1][key], q[2][key], ratio)
            grows.append({"case": g["case"], "quantity": key if model != "I" or key == "h_max" else {"t_max": "t_rise", "s": "s_rise"}[key],
                          "n_fine": runs[0]["n_gel"], "n_medium": runs[1]["n_gel"], "n_coarse": runs[2]["n_gel"],
                          "f_fine": q[0][key], "f_medium": q[1][key], "f_coarse": q[2][key], **res})
    gdf = pd.DataFrame(grows)
    gdf.to_csv(smk.output.gci, index=False)
    ghead = ("Roache grid convergence index (safety factor 1.25), three grids refined by 2 at rtol "
             f"{cfg['gci']['rtol']:g}; gci_fine is the relative error band of the finest value; asymptotic_ratio ~ 1 "
             "in the asymptotic range. Model I has no interior maximum: t_rise (90 % of the rise) and s_rise replace "
             f"t_max and s. Output times are the engine's (t_max refined by a parabola). Machine: {when}.")
    with open(smk.output.gci_html, "w") as f:
        f.write(html_page("Grid convergence index", f"<p>{ghead}</p>\n" + gdf.to_html(index=False, float_format=lambda x: f"{x:.4g}")))
    print(gdf.to_string(), file=log)

    # --- work-precision plot -------------------------------------------------------------------
    cases = list(dict.fromkeys(rows["case"]))
    fig, axes = plt.subplots(1, len(cases), figsize=(4.0 * len(cases), 4.2), sharey=True, squeeze=False)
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
            ax.text(e["extrapolated_wall_s"], 2e-2, f"explicit Euler\n(extrapolated)\ndt={e['stable_dt']:.2g}",
                    color=COLOR["explicit"], fontsize=7, ha="right", va="top")
        ax.axhline(tol, color="k", ls=":", lw=0.8)
        ax.set_title(case)
        ax.set_xlabel("integrator wall time [s]")
        ax.grid(True, which="both", lw=0.2)
    axes[0][0].set_ylabel(r"max$_t$ |h - h$_{ref}$|")
    fig.legend(loc="lower center", ncol=4, fontsize=7, frameon=False)
    fig.suptitle(f"Work-precision (grid x tolerance sweep, reference N={cfg['reference']['n_gel']}, rtol={cfg['reference']['rtol']:g}); {when}",
                 fontsize=9)
    fig.tight_layout(rect=(0, 0.16, 1, 0.95))
    fig.savefig(smk.output.png, dpi=int(config_dpi) if (config_dpi := cfg.get("dpi")) else 130)
    print(summ.to_string(), file=log)
