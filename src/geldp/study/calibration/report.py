"""Tables and the verdict of a calibration study (:func:`geldp.study.calibration.study.study`).

Markdown for ``calibration.md`` (every part of the study) and row lists for the report's
tables (``*_rows``: the pipeline writes them as CSV/HTML); the verdict, the paragraph that
answers the question, is :mod:`.verdict`'s. The fitted numbers are the
study's own (``res["targets"]``): nothing here reads a module-level setting.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from . import targets as C
from .problem import within
from .targets import fitted_ids, fmt, study_targets, within_list
from .verdict import identifiability, verdict


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        lines.append("| " + " | ".join(fmt(c) if not isinstance(c, str) else c for c in r) + " |")
    return "\n".join(lines) + "\n"


def _interval(name: str, x: float, se: float) -> str:
    v = C.VAR[name]
    if not math.isfinite(se):
        return "unidentified"
    lo = v.from_x(max(x - se, v.x_lo))
    hi = v.from_x(min(x + se, v.x_hi))
    return f"[{fmt(lo)}, {fmt(hi)}]"


def constants_table(res: Mapping[str, Any]) -> str:
    rows = []
    for rd, fl in res["fits"].items():
        b = fl[0]
        u = res["uncertainty"][rd]
        vals = b["values"]
        se = dict(zip(u["names"], u["se_x"], strict=True))
        ses = dict(zip(u["names"], u["se_x_scaled"] or u["se_x"], strict=True))
        xs = dict(zip(u["names"], u["x"], strict=True))
        cells = [rd, b["cost"] * 2, u["reduced_chi2"]]
        for n in C.VAR:
            bound = " (at bound)" if u["at_bound"].get(n) else ""
            cells.append(f"{fmt(vals[n], 4)}{bound}; 1σ {_interval(n, xs[n], se[n])}; scaled {_interval(n, xs[n], ses[n])}")
        n_within = sum(res["predictions"][rd]["rows"][t.id]["within"] for t in study_targets(res))
        cells.append(f"{n_within}/{len(study_targets(res))}")
        rows.append(cells)
    return _table(["reading", "chi² = 2 cost", "chi²/dof", "mixing_prefactor", "perm_scale c", "nu_dp",
                   "release_threshold", "numbers within tol"], rows)


def numbers_table(preds: Mapping[str, Mapping[str, Any]], keys: Sequence[str] | None = None) -> str:
    keys = list(keys or fitted_ids(next(iter(preds.values()))["rows"]) + list(C.REPORTED))
    header = ["number", "paper"] + [f"{rd}" for rd in preds]
    rows = []
    for k in keys:
        paper = None
        cells = []
        for p in preds.values():
            row = p.get("rows", {}).get(k)
            if row is None:
                cells.append("")
                continue
            paper = row["paper"]
            mark = "ok" if row["within"] else "x"
            r = row.get("r")
            rtxt = f", r = {fmt(r, 2)}" if r is not None and isinstance(r, float) and math.isfinite(r) else ""
            cells.append(f"{fmt(row['ours'], 4)} {mark}{rtxt}")
        rows.append([k, fmt(paper, 4)] + cells)
    return _table(header, rows)


def multistart_table(fits: Sequence[Mapping[str, Any]]) -> str:
    rows = []
    for f in fits:
        s = f["start"]
        v = f["values"]
        rows.append([f"m {fmt(s.get('mixing_prefactor'))}, c {fmt(s.get('perm_scale'))}, nu {fmt(s.get('nu_dp'))}",
                     v["mixing_prefactor"], v["perm_scale"], v["nu_dp"], v["release_threshold"], 2 * f["cost"],
                     f["nfev"], f["njev"], f["wall_s"], f["message"][:40]])
    return _table(["start", "m", "c", "nu_dp", "thr", "chi²", "nfev", "njev", "wall s", "stop"], rows)


def corr_table(u: Mapping[str, Any]) -> str:
    names = u["names"]
    rows = [[n] + [u["corr"][i][j] for j in range(len(names))] for i, n in enumerate(names)]
    return _table(["corr"] + names, rows)


def profile_table(res: Mapping[str, Any]) -> str:
    out = []
    for name, rows in res["profiles"].items():
        iv = res["profile_intervals"][name]
        out.append(f"**{name}** (Δchi² <= 1: [{fmt(iv['lo'])}, {fmt(iv['hi'])}]"
                   f"{', lower end at bound' if iv['lo_at_bound'] else ''}{', upper end at bound' if iv['hi_at_bound'] else ''})\n")
        tab = []
        for r in rows:
            v = r["values"]
            worst = max(r["residuals"].items(), key=lambda kv: abs(kv[1]))
            tab.append([r["value"], r["delta_chi2"], v["mixing_prefactor"], v["perm_scale"], v["nu_dp"],
                        v["release_threshold"], f"{worst[0]} {fmt(worst[1], 2)}"])
        out.append(_table([name, "Δchi²", "m", "c", "nu_dp", "thr", "largest |r|"], tab))
    return "\n".join(out)


def loo_table(loo: Mapping[str, Any]) -> str:
    rows = []
    for tid, d in loo.items():
        lo = d["left_out"]
        f = d["fit"]
        v = f["values"]
        rows.append([tid, lo["paper"], lo["ours"], lo["ours"] / lo["paper"] - 1.0, lo["within"], 2 * f["cost"],
                     d["others_within"], v["mixing_prefactor"], v["perm_scale"], v["nu_dp"], v["release_threshold"]])
    return _table(["left out", "paper", "predicted", "rel. diff", "within tol", "chi² of the rest",
                   "rest all within", "m", "c", "nu_dp", "thr"], rows)


def valley_table(res: Mapping[str, Any]) -> str:
    rows = []
    rds = [rd for rd in res["s1_valley"][0]["predictions"] if not C.is_flux(rd)]
    flux = [rd for rd in res["s1_valley"][0]["predictions"] if C.is_flux(rd)]
    for item in res["s1_valley"]:
        f = item["fit"]
        v = f["values"]
        p = item["predictions"]
        rows.append([v["mixing_prefactor"], v["perm_scale"], v["nu_dp"], v["release_threshold"], 2 * f["cost"]]
                    + [p[rd]["rows"]["S2a 3R"]["ours"] for rd in rds]
                    + [p[rd]["rows"]["S3a 5M"]["ours"] for rd in rds[:1] + flux[:1]]
                    + [p[rd]["rows"]["S2a ratio"]["ours"] for rd in rds] + [p[rds[0]]["rows"]["S3a ratio"]["ours"]])
    return _table(["m (held)", "c", "nu_dp", "thr", "chi² (S1 only)"] + [f"S2a 3R {rd}" for rd in rds]
                  + [f"S3a 5M {rd}" for rd in rds[:1] + flux[:1]] + [f"S2a ratio {rd}" for rd in rds]
                  + ["S3a ratio"], rows)


def fits_numbers(items: Mapping[str, Mapping[str, Any]]) -> str:
    """A table of fitted constants + chi² for {label: {"fit": ..., "predictions": ...}}."""
    rows = []
    for lab, d in items.items():
        f = d["fit"]
        v = f["values"]
        p = d["predictions"]["rows"]
        fitted = fitted_ids(p)
        nw = sum(p[t]["within"] for t in fitted)
        worst = max(f["residuals"].items(), key=lambda kv: abs(kv[1]))
        rows.append([lab, v["mixing_prefactor"], v["perm_scale"], v["nu_dp"], v["release_threshold"], 2 * f["cost"],
                     f"{nw}/{len(fitted)}", f"{worst[0]} {fmt(worst[1], 2)}"])
    return _table(["fit", "m", "c", "nu_dp", "thr", "chi²", "within tol", "largest |r|"], rows)


def grid_table(res: Mapping[str, Any]) -> str:
    rows = []
    for rd, g in res["grid_check"].items():
        for k in [t.id for t in study_targets(res)]:
            e = g[k]
            rows.append([rd, k, e["coarse"], e["default_grid"], e["grid_rel_err"], e["grid_dr"], e["fine_grid"],
                         e["fine_rel_err"], e["dense_output"], e["sampling_rel_err"]])
        c = g["_cost"]
        rows.append([rd, "chi²", 2 * c["coarse"], 2 * c["default_grid"], "", "", 2 * c["fine_grid"], "", "", ""])
        j = g["_J_max"]
        rows.append([rd, "J_max (S2 3R)", j["coarse"], j["default_grid"], "", "", j["fine_grid"], "", "", ""])
    return _table(["reading", "number", "calibration grid", "default grid (32/96, t_end 2)", "rel. err", "Δr",
                   "fine grid (64/128)", "rel. err", "dense outputs (1001)", "sampling rel. err"], rows)


def failure_table(res: Mapping[str, Any]) -> str:
    f = res["failures"]
    head = (f"{f['n_failed_runs']} failed runs ({f['n_unique']} distinct): "
            + ", ".join(f"{k} {v}" for k, v in sorted(f["by_case_class"].items()))
            + f". Re-run on the default grid: {f['n_persist']} of {f['n_rerun']} fail there too.\n\n")
    rows = [[r["case"], r["sim"]["mixing_prefactor"], r["sim"]["perm_scale"], r["sim"]["nu_dp"],
             ", ".join(f"{k}={v}" for k, v in r["discrete"].items()), r["coarse"], r["coarse_t_fail"],
             r["default_grid"]] for r in f["sample"]]
    return head + _table(["case", "m", "c", "nu_dp", "discrete", "calibration grid", "t_fail", "default grid"], rows)


def timing_table(res: Mapping[str, Any]) -> str:
    rows = []
    for k, v in res["timing"].items():
        rows.append([k, v.get("jobs", ""), v.get("wall_s"), v.get("runs", ""), v.get("cache_hits", ""),
                     v.get("failed", ""), v.get("run_wall_s", ""), v.get("solver_wall_s", "")])
    cost = res["cost"]
    return (_table(["part", "jobs", "wall s (sum over its jobs; total: first start to last end)", "runs",
                    "cache hits", "failed runs", "sum of run walls s", "sum of integrator s"], rows)
            + f"\nPer run, the time outside the integrator is {fmt(cost['median_rest_over_integrator'])} of the "
              f"integrator's (median over {cost['runs']} runs); over the whole study (every job's wall time "
              f"against every run's integrator time) {fmt(cost['study_rest_over_integrator'])}.\n")


def markdown(res: Mapping[str, Any]) -> str:

    ids = [t.id for t in study_targets(res)]
    by_id = {t.id: t for t in study_targets(res)}
    best = res["best_reading"]
    parts = [
        "# Joint calibration of the unstated constants\n",
        f"Grid {res['grid']}, window {res['window']}, J cap {res['max_volume_change']}, max steps {res['max_steps']}, "
        f"{res['parts']} parts. Best reading: **{best}**; runner-up: **{res['runner_up_reading']}**.\n",
        "## Verdict\n", verdict(res) + "\n", identifiability(res) + "\n",
        "## Timing and forward runs\n", timing_table(res),
        "## Fitted constants per discrete reading (1σ: tolerance as σ; scaled: × sqrt(chi²/dof) if > 1)\n",
        constants_table(res),
        "## Every number at each reading's optimum\n", numbers_table(res["predictions"]),
    ]
    for rd, fl in res["fits"].items():
        parts += [f"### Multi-start, {rd}\n", multistart_table(fl), f"Correlations ({rd}):\n",
                  corr_table(res["uncertainty"][rd])]
    parts += ["## J_max (largest local volume change) of S2 at 3R at each optimum\n",
              _table(["reading", "J_max", "h_max", "t_max"],
                     [[rd, p["cases"]["s2_R3.00"].get("J_max"), p["cases"]["s2_R3.00"].get("h_max"),
                       p["cases"]["s2_R3.00"].get("t_max")] for rd, p in res["predictions"].items()]),
              f"## Profiles ({best}, others refitted)\n", profile_table(res),
              "## Held out: fit on Scenario 1 only, predict Scenarios 2 and 3\n",
              multistart_table(res["heldout_fits"]), numbers_table(res["heldout"]),
              "### Scenario 1 valley (mixing prefactor held; c, nu_dp, thr fitted to S1)\n", valley_table(res)]
    for rd, loo in res["loo"].items():
        parts += [f"## Leave one out ({rd})\n", loo_table(loo)]
    parts += [f"## Group fits ({best})\n",
              numbers_table({g: d["predictions"] for g, d in res["groups"].items()}, ids),
              "## The Table's physics: m = 4000, nu_dp = 0.899 m = 3596 (only c, thr fitted)\n",
              fits_numbers(res["table_physics"]),
              numbers_table({rd: d["predictions"] for rd, d in res["table_physics"].items()}),
              f"## Mixing prefactor bound relaxed to {fmt(res['relaxed_mixing']['m_max'])} ({best})\n",
              fits_numbers({best: res["relaxed_mixing"]}),
              "## Grid and output-sampling error at each optimum\n", grid_table(res),
              "## Failed runs (calibration grid) and their re-run on the default grid\n", failure_table(res),
              "## Engine's J cap 10 (from the engine default)\n",
              f"Infeasible already at the engine default (S2 at 3R passes J = 10): "
              f"{', '.join(res['cap10_infeasible_at_default']) or 'none'}. S2 at 3R with the cap at each reading's "
              "optimum: " + "; ".join(f"{rd}: {d.get('failed') or 'ok'}" for rd, d in res["cap10_at_optima"].items())
              + ".\n",
              multistart_table(list(res["cap10"].values())),
              numbers_table({rd: {"rows": {t: {"ours": f["ours"][t], "paper": by_id[t].paper,
                                                "within": within(f["ours"][t], by_id[t].paper, by_id[t].tol),
                                                "r": f["residuals"][t]}
                                            for t in f["ours"]}} for rd, f in res["cap10"].items()}, ids),
              "## Fixed supernatant [1, 2] at the best constants (does not conserve copper)\n",
              numbers_table({"fixed supernatant": res["fixed_supernatant"]}, ids)]
    return "\n".join(parts)


# ----------------------------------------------------------------- the report's tables
def readings_rows(res: Mapping[str, Any]) -> list[dict[str, Any]]:
    """One row per discrete reading: chi², numbers within tolerance, the constants, best or not."""
    rows = []
    best = res["best_reading"]
    for rd, fl in sorted(res["fits"].items(), key=lambda kv: kv[1][0]["cost"]):
        b = fl[0]
        v = b["values"]
        good, bad = within_list(res["predictions"][rd])
        starts = [2 * f["cost"] for f in fl]
        rows.append({"reading": rd + (" (best)" if rd == best else ""), "overrides": str(res["readings"][rd]),
                     "chi2": 2 * b["cost"], "chi2_per_dof": res["uncertainty"][rd]["reduced_chi2"],
                     "within_tol": f"{len(good)}/{len(good) + len(bad)}", "outside": "; ".join(bad) or "none",
                     "mixing_prefactor": v["mixing_prefactor"], "perm_scale": v["perm_scale"], "nu_dp": v["nu_dp"],
                     "release_threshold": v["release_threshold"], "starts": len(fl),
                     "chi2_range_over_starts": f"{min(starts):.4g}-{max(starts):.4g}"})
    return rows


def _bounds_of(name: str, x: float, se: float) -> tuple[float, float]:
    v = C.VAR[name]
    if not math.isfinite(se):
        return v.lo, v.hi
    return v.from_x(max(x - se, v.x_lo)), v.from_x(min(x + se, v.x_hi))


def constants_rows(res: Mapping[str, Any], reading: str | None = None) -> list[dict[str, Any]]:
    """The fitted constants of a reading (default: the best) with standard errors (from the
    Jacobian, in the fit coordinate x), the 1-sigma interval, the profile interval and the
    correlations."""
    rd = reading or res["best_reading"]
    b = res["fits"][rd][0]
    u = res["uncertainty"][rd]
    xs = dict(zip(u["names"], u["x"], strict=True))
    se = dict(zip(u["names"], u["se_x"], strict=True))
    rows = []
    for i, n in enumerate(u["names"]):
        lo, hi = _bounds_of(n, xs[n], se[n])
        iv = res.get("profile_intervals", {}).get(n) if rd == res["best_reading"] else None
        row = {"reading": rd, "constant": n, "value": b["values"][n], "se_x": se[n],
               "transform": C.VAR[n].kind + ("(1 + v/10)" if C.VAR[n].kind == "log1p" else ""),
               "one_sigma_lo": lo, "one_sigma_hi": hi, "at_bound": u["at_bound"].get(n, False),
               "profile_lo": iv["lo"] if iv else float("nan"), "profile_hi": iv["hi"] if iv else float("nan"),
               "box": f"[{fmt(C.VAR[n].lo)}, {fmt(C.VAR[n].hi)}]", "table_or_default": C.VAR[n].table}
        for j, m in enumerate(u["names"]):
            row[f"corr_{m}"] = u["corr"][i][j]
        rows.append(row)
    return rows


def residual_rows(res: Mapping[str, Any], reading: str | None = None) -> list[dict[str, Any]]:
    """Every published number at a reading's optimum (default: the best): fitted ones with their
    residual r = log(ours/paper)/log(1 + tol), then the registry's derived numbers and checks."""
    rd = reading or res["best_reading"]
    p = res["predictions"][rd]["rows"]
    out = []
    for key, row in p.items():
        ours = row["ours"]
        rel = ours / row["paper"] - 1.0 if isinstance(ours, float) and isinstance(row["paper"], float) else float("nan")
        out.append({"reading": rd, "number": key, "quantity": row.get("label", ""), "fitted": row.get("fitted", False),
                    "paper": row["paper"], "ours": ours, "rel_diff": rel, "r": row.get("r", float("nan")),
                    "tolerance": row["tol"], "within": row["within"]})
    return out


def heldout_rows(res: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Fit on Scenario 1 only, then predict Scenarios 2 and 3 without refitting, per reading."""
    out = []
    for rd, pred in res["heldout"].items():
        for key in C.HELD_OUT:
            row = pred["rows"].get(key)
            if row is None:
                continue
            ours, paper = row["ours"], row["paper"]
            rel = ours / paper - 1.0 if isinstance(ours, float) and isinstance(paper, float) else float("nan")
            out.append({"reading": rd, "number": key, "quantity": row.get("label", ""), "predicted": ours,
                        "paper": paper, "rel_diff": rel,
                        "verdict": row.get("verdict") or ("reproduced" if row["within"] else "differs")})
    return out


def loo_rows(res: Mapping[str, Any]) -> list[dict[str, Any]]:
    out = []
    for rd, loo in res["loo"].items():
        for tid, d in loo.items():
            lo, f = d["left_out"], d["fit"]
            v = f["values"]
            out.append({"reading": rd, "left_out": tid, "paper": lo["paper"], "predicted": lo["ours"],
                        "rel_diff": lo["ours"] / lo["paper"] - 1.0, "within": lo["within"], "chi2_rest": 2 * f["cost"],
                        "rest_all_within": d["others_within"], "mixing_prefactor": v["mixing_prefactor"],
                        "perm_scale": v["perm_scale"], "nu_dp": v["nu_dp"], "release_threshold": v["release_threshold"]})
    return out


def timing_rows(res: Mapping[str, Any]) -> list[dict[str, Any]]:
    return [{"part": k, "jobs": v.get("jobs", ""), "wall_s": v.get("wall_s"), "runs": v.get("runs", ""),
             "cache_hits": v.get("cache_hits", ""), "failed": v.get("failed", ""),
             "sum_run_wall_s": v.get("run_wall_s", ""), "sum_integrator_s": v.get("solver_wall_s", "")}
            for k, v in res["timing"].items()]


def forward_runs(res: Mapping[str, Any]) -> int:
    """Simulations executed by the whole study (every part's runs)."""
    return int(res["timing"]["total"]["runs"])


# ------------------------------------------------------------------------- the verdict
