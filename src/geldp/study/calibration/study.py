"""The joint calibration as a graph of parts (docs/calibration.md): each part is a function of
the parts it needs, runs its fits one after the other in one process, and is one job of the
workflow (``results/calibration/parts/<stage>/<part>.json``); :func:`assemble` makes the study
the report reads from them, and :func:`study` runs every part here, in order (tests, the API).

A part hands its runs on (:meth:`~.forward.Forward.export`) where later parts start from its
optimum: a fit's runs go to its reading's part and to its flux twin's fit, a reading's runs
(the optimum, its Jacobian, the S2a radii) to the parts that start there. A run is a function of its full option set, so
a part's numbers do not depend on which runs it was handed.

Parts (``{...}``: one part each), by stage (the stages are the groups of a cluster run):

1. ``fit/{reading}/{start}`` (the multi-start fits, fixed-fraction readings),
   ``heldout_fit/{start}`` (Scenario 1 alone), ``cap10/{reading}`` (the engine's J cap 10);
2. ``flux_fit/{reading}`` (from its twin's optimum), ``reading/{reading}`` (its best fit,
   standard errors, every number), ``heldout`` (the Scenario 1 fit's predictions),
   ``valley/{up,down}`` (the Scenario 1 valley);
3. ``profile/{constant}``, ``loo/{best,runner_up}/{target}``, ``constrained/{reading}``,
   ``relaxed``, ``grid_check/{reading}``, ``fixed_supernatant``;
4. ``group/{k}`` (two of them are leave-one-out problems: they start from those fits' runs);
5. ``audit`` (the failed runs of stages 1-4, re-run on the default grid).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from .fit import STARTS, FitResult, failure_audit, fit, predict_all, profile, profile_interval, s1_valley, uncertainty
from .forward import GRIDS, MAX_STEPS, MAX_VOLUME_CHANGE, WINDOWS, Forward
from .problem import Problem
from .targets import S1_READING, THR, VARIABLES, flux_twin, is_flux, make_targets, reading_options

ETA_DP_TABLE = 0.899  # R_e^2/(2 k_f0) with R_e = 4.24e-10 m, k_f0 = 1e-19 m^2 (the Table)
TABLE_PHYSICS = {"mixing_prefactor": 4000.0, "nu_dp": ETA_DP_TABLE * 4000.0}  # m = kB T/(v_c pbar)
HELDOUT_STARTS = 3  # the Scenario 1 fits start from the first three starts (at most)
VALLEY_M = (0.0, 30.0, 100.0, 300.0, 1000.0, 2000.0, 4000.0)
RANKS = ("best", "runner_up")
# the subsets of the numbers fitted alone (best reading): which are consistent
GROUPS = ("S1+S2", "S1+S3", "s only (no tau)")
# the timing table's parts: kind of part -> label
LABELS = {
    "fit": "1 joint fits (all readings, multi-start)", "flux_fit": "1 joint fits (all readings, multi-start)",
    "reading": "2 uncertainty + predictions", "profile": "3 profiles (best reading)",
    "heldout_fit": "4 held-out (S1-only fits, valley, predictions)",
    "heldout": "4 held-out (S1-only fits, valley, predictions)",
    "valley": "4 held-out (S1-only fits, valley, predictions)", "loo": "5 leave-one-out",
    "group": "6 group fits (best reading)",
    "constrained": "7 constrained fits (Table physics) and relaxed mixing bound",
    "relaxed": "7 constrained fits (Table physics) and relaxed mixing bound",
    "audit": "8a failure audit (failed runs re-run on the default grid)",
    "grid_check": "8b grid check (default, fine grid; dense outputs)",
    "cap10": "9 fits with the engine's J cap 10", "fixed_supernatant": "10 fixed supernatant (best reading)",
}
# the stages: no part needs another of its stage, except a reading's part its flux fit (a chain:
# a cluster's group job runs a stage's components, and one whose parallel members share a
# successor would start them as one srun step, asking for more CPUs than the job has)
STAGES = {"fit": 1, "heldout_fit": 1, "cap10": 1, "flux_fit": 2, "reading": 2, "heldout": 2, "valley": 2,
          "profile": 3, "loo": 3, "constrained": 3, "relaxed": 3, "grid_check": 3,
          "fixed_supernatant": 3, "group": 4, "audit": 5}
# parts whose runs later parts are handed (a fit's to its reading and to its flux twin, which
# starts from its optimum; a reading's optimum to the parts that start there; the leave-one-out
# fits' to the group fits): the rest export none
EXPORTS = {"fit", "flux_fit", "reading", "loo"}
COARSE = {"fit", "flux_fit", "reading", "heldout_fit", "heldout", "valley", "profile", "loo", "group", "constrained",
          "relaxed"}  # the parts on the calibration grid, whose failed runs the audit re-runs


# --------------------------------------------------------------------------- the graph
def _fixed(cfg: Mapping[str, Any]) -> list[str]:
    return [rd for rd in cfg["readings"] if not is_flux(rd)]


def _starts(cfg: Mapping[str, Any]) -> tuple[dict[str, float], ...]:
    """The multi-start's starts: the first ``cfg["starts"]`` of :data:`~.fit.STARTS` (default all)."""
    return STARTS[: int(cfg.get("starts", len(STARTS)))]


def _ranks(cfg: Mapping[str, Any]) -> tuple[str, ...]:
    """The readings left one out: the best and the runner-up (one reading: the best only)."""
    return RANKS if len(cfg["readings"]) > 1 else RANKS[:1]


def names(cfg: Mapping[str, Any]) -> list[str]:
    """Every part of the study under config ``calibration`` (``cfg``), each after the parts it needs."""
    fixed = _fixed(cfg)
    n_targets = len(make_targets(cfg.get("tolerance"), cfg.get("checks")))
    starts = _starts(cfg)
    out = [f"fit/{rd}/{k}" for rd in fixed for k in range(len(starts))]
    out += [f"heldout_fit/{k}" for k in range(min(HELDOUT_STARTS, len(starts)))] + [f"cap10/{rd}" for rd in fixed]
    out += [f"flux_fit/{rd}" for rd in cfg["readings"] if is_flux(rd)]
    out += [f"reading/{rd}" for rd in cfg["readings"]] + ["heldout", "valley/up", "valley/down"]
    out += [f"profile/{v.name}" for v in VARIABLES]
    out += [f"loo/{rank}/{k}" for rank in _ranks(cfg) for k in range(n_targets)]
    out += [f"group/{k}" for k in range(len(GROUPS))] + [f"constrained/{rd}" for rd in fixed] + ["relaxed"]
    out += [f"grid_check/{rd}" for rd in cfg["readings"]] + ["fixed_supernatant", "audit"]
    return out


def kind(name: str) -> str:
    return name.split("/", 1)[0]


def stage(name: str) -> int:
    return STAGES[kind(name)]


def needs(name: str, cfg: Mapping[str, Any]) -> list[str]:
    """The parts whose outputs the part ``name`` reads."""
    k, _, arg = name.partition("/")
    fixed = _fixed(cfg)
    every_reading = [f"reading/{rd}" for rd in cfg["readings"]]
    if k in ("fit", "heldout_fit", "cap10"):
        return []
    if k == "flux_fit":
        twin = flux_twin(arg, fixed)
        return [f"fit/{twin}/{s}" for s in range(len(_starts(cfg)))] if twin else []
    if k == "reading":
        return [f"flux_fit/{arg}"] if is_flux(arg) else [f"fit/{arg}/{s}" for s in range(len(_starts(cfg)))]
    if k in ("heldout", "valley"):
        return [f"heldout_fit/{s}" for s in range(min(HELDOUT_STARTS, len(_starts(cfg))))]
    if k in ("constrained", "grid_check"):
        return [f"reading/{arg}"]
    if k == "audit":
        return [n for n in names(cfg) if kind(n) in COARSE]
    if k == "group":  # two of the groups are leave-one-out fits (all but S3, all but S2): their runs
        return every_reading + [n for n in names(cfg) if n.startswith("loo/best/")]
    return every_reading  # the parts at the best reading (or its runner-up)


# ------------------------------------------------------------------------------ helpers
def _targets(cfg: Mapping[str, Any]):
    return make_targets(cfg.get("tolerance"), cfg.get("checks"))


def _fit_of(d: Mapping[str, Any]) -> FitResult:
    return FitResult(**d)


def _ranked(inputs: Mapping[str, Mapping[str, Any]], cfg: Mapping[str, Any]) -> tuple[str, str]:
    """The best reading (lowest chi^2) and the runner-up (the best fixed-fraction reading
    that is not the best), from the reading parts."""
    cost = {rd: inputs[f"reading/{rd}"]["result"]["fits"][0]["cost"] for rd in cfg["readings"]}
    best = min(cost, key=cost.get)
    runner_up = sorted(_fixed(cfg), key=cost.get)[:2][-1]
    return best, runner_up


def _best_fit(inputs: Mapping[str, Mapping[str, Any]], rd: str) -> FitResult:
    return _fit_of(inputs[f"reading/{rd}"]["result"]["fits"][0])


def _forward(cfg: Mapping[str, Any], handed: Mapping[str, Mapping[str, Any]] = (), **kw) -> Forward:
    fw = Forward(**{"grid": cfg["grid"], **kw})
    for out in (handed.values() if isinstance(handed, Mapping) else handed):
        fw.load(out.get("runs", []))
    return fw


def _fit_line(label: str, f: FitResult) -> str:
    return f"{label}: chi2 {2 * f.cost:.3f} ({f.nfev} evaluations, {f.wall_s:.1f} s)"


# -------------------------------------------------------------------------------- parts
def run(name: str, inputs: Mapping[str, Mapping[str, Any]], cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The part ``name`` from the outputs of the parts it needs (``inputs``: name -> output):
    ``{"part", "result", "line", "counters" (label -> the runs' counts), "rest_ratios",
    "failures", "runs", "wall_s", "started", "load"}``."""
    t0, started, load = time.perf_counter(), time.time(), os.getloadavg()[0]
    k, _, arg = name.partition("/")
    T = _targets(cfg)
    forwards: list[tuple[str, Forward]] = []  # (the timing table's label, a forward model of this part)

    def forward(handed=(), label: str | None = None, **kw) -> Forward:
        fw = _forward(cfg, handed, **kw)
        forwards.append((label or LABELS[k], fw))
        return fw

    if k == "fit":
        rd, s = arg.rsplit("/", 1)
        f = fit(Problem(forward(), rd, T), STARTS[int(s)])
        result, line = f.as_dict(), _fit_line(f"fit {rd} from start {s}", f)
    elif k == "flux_fit":
        handed = {n: inputs[n] for n in needs(name, cfg)}  # the twin's fits, and their runs
        twin = [_fit_of(o["result"]) for o in handed.values()]
        warm = min(twin, key=lambda f: f.cost).values if twin else STARTS[2]
        f = fit(Problem(forward(handed), arg, T), {n: v for n, v in warm.items() if n != THR}, max_nfev=15)
        result, line = f.as_dict(), _fit_line(f"fit {arg} from its twin's optimum", f)
    elif k == "reading":
        handed = {n: inputs[n] for n in needs(name, cfg)}
        fits = sorted((_fit_of(o["result"]) for o in handed.values()), key=lambda f: f.cost)
        fw = forward(handed)
        result = {"fits": [f.as_dict() for f in fits], "uncertainty": uncertainty(fw, fits[0], T),
                  "predictions": predict_all(fw, arg, fits[0].values, T)}
        line = f"reading {arg}: best chi2 {2 * fits[0].cost:.3f}"
    elif k == "heldout_fit":
        f = fit(Problem(forward(), S1_READING, T, T.s1_ids), STARTS[int(arg)])
        result, line = f.as_dict(), _fit_line(f"Scenario 1 alone from start {arg}", f)
    elif k in ("heldout", "valley"):
        s1 = sorted((_fit_of(inputs[n]["result"]) for n in needs(name, cfg)), key=lambda f: f.cost)
        fw = forward()
        if k == "heldout":
            result = {"fits": [f.as_dict() for f in s1],
                      "predictions": {rd: predict_all(fw, rd, s1[0].values, T) for rd in cfg["readings"]}}
            line = f"held out: Scenario 1 alone, chi2 {2 * s1[0].cost:.3f}"
        else:
            mb = s1[0].values["mixing_prefactor"]
            ms = [m for m in VALLEY_M if m >= mb] if arg == "up" else [m for m in reversed(VALLEY_M) if m < mb]
            chain = s1_valley(fw, ms, T, start=s1[0].values)
            result = [{"fit": f.as_dict(), "predictions": {rd: predict_all(fw, rd, f.values, T, linearity=False)
                                                           for rd in cfg["readings"]}} for f in chain]
            line = f"valley {arg}: {len(chain)} fits"
    elif k == "cap10":
        f10 = forward(max_volume_change=10.0)
        # fitted where the cap leaves a feasible start (the unscaled reading); under the
        # scaled readings Scenario 2 at 3R passes J = 10 already at the engine default
        feasible = predict_all(f10, arg, {**STARTS[0], THR: 0.01}, T,
                               linearity=False)["cases"]["s2_R3.00"].get("failed") is None
        result = {"feasible": feasible,
                  "fit": fit(Problem(f10, arg, T), STARTS[0], max_nfev=15).as_dict() if feasible else None}
        line = f"J cap 10, {arg}: " + ("fitted" if feasible else "infeasible at the engine default")
    elif k == "grid_check":
        own = inputs[f"reading/{arg}"]
        values = own["result"]["fits"][0]["values"]
        checks = [predict_all(forward(grid=g, window=w), arg, values, T, linearity=False)
                  for g, w in (("default", "default"), ("fine", "default"),
                               (cfg["grid"], {"t_end": 1.0, "n_output": 1001}))]
        result = {"grid_check": _grid_check(own["result"]["predictions"], checks, T)}
        if not is_flux(arg):
            f10 = forward(label=LABELS["cap10"], max_volume_change=10.0)
            result["cap10_at_optimum"] = predict_all(f10, arg, values, T, linearity=False)["cases"]["s2_R3.00"]
        line = f"grid check {arg}"
    elif k == "constrained":
        own = _best_fit(inputs, arg)
        fw = forward({f"reading/{arg}": inputs[f"reading/{arg}"]})
        f = fit(Problem(fw, arg, T, fixed=TABLE_PHYSICS), {**own.values, **TABLE_PHYSICS})
        result = {"fit": f.as_dict(), "predictions": predict_all(fw, arg, f.values, T, linearity=False)}
        line = _fit_line(f"the Table's physics ({arg})", f)
    elif k == "audit":
        failures = [f for n in needs(name, cfg) for f in inputs[n].get("failures", [])]
        result = failure_audit(failures)
        line = f"failure audit: {result['n_unique']} unique failed runs, {result['n_rerun']} re-run"
    else:  # the parts at the best reading (or its runner-up)
        best_rd, runner_up = _ranked(inputs, cfg)
        rd = runner_up if name.startswith("loo/runner_up/") else best_rd
        best = _best_fit(inputs, rd)
        handed = [inputs[n] for n in needs(name, cfg) if n == f"reading/{rd}" or n.startswith("loo/")]
        fw = forward(handed) if k != "fixed_supernatant" else None
        if k == "profile":
            u = inputs[f"reading/{rd}"]["result"]["uncertainty"]
            se = dict(zip(u["names"], u["se_x"], strict=True)).get(arg, float("inf"))
            result = profile(fw, best, T, arg, n_points=int(cfg["n_profile"]), se_x=se)
            line = f"profile {arg} ({rd}): {len(result)} points"
        elif k == "loo":
            t = T.all[int(arg.rsplit("/", 1)[1])]
            keep = [i.id for i in T if i.id != t.id]
            f = fit(Problem(fw, rd, T, keep), best.values, max_nfev=30)
            pred = predict_all(fw, rd, f.values, T, linearity=False)
            result = {"reading": rd, "target": t.id, "fit": f.as_dict(), "left_out": pred["rows"][t.id],
                      "others_within": all(pred["rows"][i]["within"] for i in keep)}
            line = _fit_line(f"leave out {t.id} ({rd})", f)
        elif k == "group":
            ids = _group_ids(T)[GROUPS[int(arg)]]
            f = fit(Problem(fw, rd, T, ids), best.values, max_nfev=30)
            result = {"fit": f.as_dict(), "predictions": predict_all(fw, rd, f.values, T, linearity=False)}
            line = _fit_line(f"group {GROUPS[int(arg)]} ({rd})", f)
        elif k == "relaxed":
            m_max = float(cfg["m_max_relaxed"])
            f = fit(Problem(fw, rd, T, bounds={"mixing_prefactor": (0.0, m_max)}), best.values)
            result = {"m_max": m_max, "fit": f.as_dict(),
                      "predictions": predict_all(fw, rd, f.values, T, linearity=False)}
            line = _fit_line(f"mixing bound {m_max:g} ({rd})", f)
        elif k == "fixed_supernatant":
            ffix = forward()
            result = predict_all(ffix, {**reading_options(rd), "supernatant_domain": "fixed"}, best.values, T,
                                 linearity=False, name="_fixed_supernatant")
            line = f"fixed supernatant ({rd})"
        else:
            raise ValueError(f"unknown part {name!r}")
    counters: dict[str, dict[str, float]] = {}
    for label, fw in forwards:
        c = counters.setdefault(label, {})
        for key, v in fw.counters().items():
            c[key] = round(c.get(key, 0) + v, 3)
    return {"part": name, "result": result, "line": line, "counters": counters,
            "rest_ratios": [round(r, 4) for _, fw in forwards for r in fw.rest_ratios],
            "failures": [f for _, fw in forwards for f in fw.failures] if k in COARSE else [],
            "runs": [e for _, fw in forwards for e in fw.export()] if k in EXPORTS else [],
            "wall_s": round(time.perf_counter() - t0, 3), "started": started, "load": load}


def _group_ids(T) -> dict[str, list[str]]:
    return {"S1+S2": list(T.s1_ids) + [t.id for t in T if t.group == "S2"],
            "S1+S3": list(T.s1_ids) + [t.id for t in T if t.group == "S3"],
            "s only (no tau)": [t.id for t in T if t.metric == "s"]}


def _grid_check(coarse_pred: Mapping[str, Any], checks: list[Mapping[str, Any]], T) -> dict[str, Any]:
    """Each number at the optimum on the calibration grid against the default grid, the fine
    grid and dense outputs (``checks``, in that order)."""
    coarse = coarse_pred["rows"]
    d, fn, ds = (c["rows"] for c in checks)
    out: dict[str, Any] = {
        t.id: {"coarse": coarse[t.id]["ours"], "default_grid": d[t.id]["ours"], "fine_grid": fn[t.id]["ours"],
               "dense_output": ds[t.id]["ours"],
               "grid_rel_err": coarse[t.id]["ours"] / d[t.id]["ours"] - 1.0,
               "fine_rel_err": coarse[t.id]["ours"] / fn[t.id]["ours"] - 1.0,
               "sampling_rel_err": coarse[t.id]["ours"] / ds[t.id]["ours"] - 1.0,
               "grid_dr": coarse[t.id]["r"] - d[t.id]["r"]} for t in T}
    out["_cost"] = {"coarse": coarse_pred["cost"], "default_grid": checks[0]["cost"], "fine_grid": checks[1]["cost"]}
    out["_J_max"] = {"coarse": coarse_pred["cases"]["s2_R3.00"].get("J_max"),
                     "default_grid": checks[0]["cases"]["s2_R3.00"].get("J_max"),
                     "fine_grid": checks[1]["cases"]["s2_R3.00"].get("J_max")}
    return out


# ------------------------------------------------------------------------------ the study
def assemble(outputs: Mapping[str, Mapping[str, Any]], cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The study the report reads (every key of :mod:`.report` and :mod:`.verdict`), from the
    outputs of every part (:func:`names`)."""
    T = _targets(cfg)
    readings = list(cfg["readings"])
    fixed = _fixed(cfg)
    res = lambda name: outputs[name]["result"]  # noqa: E731
    best_rd, runner_up = _ranked(outputs, cfg)
    out: dict[str, Any] = {
        "grid": {str(k): v for k, v in GRIDS[cfg["grid"]].items()},
        "window": {str(k): v for k, v in WINDOWS["short"].items()},
        "max_volume_change": MAX_VOLUME_CHANGE, "max_steps": MAX_STEPS, "parts": len(outputs),
        "variables": [v.__dict__ for v in VARIABLES], "targets": [t.__dict__ for t in T],
        "starts": [dict(s) for s in _starts(cfg)], "readings": {rd: reading_options(rd) for rd in readings},
        "flux_readings": [rd for rd in readings if is_flux(rd)],
        "best_reading": best_rd, "runner_up_reading": runner_up,
        "fits": {rd: res(f"reading/{rd}")["fits"] for rd in readings},
        "uncertainty": {rd: res(f"reading/{rd}")["uncertainty"] for rd in readings},
        "predictions": {rd: res(f"reading/{rd}")["predictions"] for rd in readings},
        "profiles": {v.name: res(f"profile/{v.name}") for v in VARIABLES},
    }
    out["profile_intervals"] = {n: profile_interval(r, n) for n, r in out["profiles"].items()}
    out["heldout_fits"] = res("heldout")["fits"]
    out["heldout"] = res("heldout")["predictions"]
    out["s1_valley"] = sorted(res("valley/up") + res("valley/down"), key=lambda v: v["fit"]["values"]["mixing_prefactor"])
    out["loo"] = {}
    for rank in _ranks(cfg):
        rd = best_rd if rank == "best" else runner_up
        if rd in out["loo"]:
            continue
        out["loo"][rd] = {r["target"]: {k: r[k] for k in ("fit", "left_out", "others_within")}
                          for r in (res(f"loo/{rank}/{k}") for k in range(len(T)))}
    out["groups"] = {g: res(f"group/{k}") for k, g in enumerate(GROUPS)}
    out["table_physics"] = {rd: res(f"constrained/{rd}") for rd in fixed}
    out["relaxed_mixing"] = res("relaxed")
    out["failures"] = res("audit")
    out["grid_check"] = {rd: res(f"grid_check/{rd}")["grid_check"] for rd in readings}
    cap = {rd: res(f"cap10/{rd}") for rd in fixed}
    out["cap10"] = {rd: c["fit"] for rd, c in cap.items() if c["feasible"]}
    out["cap10_infeasible_at_default"] = [rd for rd, c in cap.items() if not c["feasible"]]
    out["cap10_at_optima"] = {rd: res(f"grid_check/{rd}")["cap10_at_optimum"] for rd in fixed}
    out["fixed_supernatant"] = res("fixed_supernatant")
    out["timing"], out["cost"] = timing(outputs)
    out["load_average"] = {"start": [min(outputs.values(), key=lambda o: o["started"])["load"]],
                           "end": list(os.getloadavg())}
    return out


def timing(outputs: Mapping[str, Mapping[str, Any]]) -> tuple[dict[str, Any], dict[str, Any]]:
    """Per part of the study (:data:`LABELS`): jobs, the sum of their wall times and their runs'
    counts; ``total``: from the first part's start to the last one's end. And where a run's
    time goes: the integrator against the rest (per run, median; and over the whole study)."""
    keys = ("runs", "cache_hits", "failed", "extended", "fallback", "run_wall_s", "solver_wall_s")
    table = {label: {"jobs": 0, "wall_s": 0.0, **dict.fromkeys(keys, 0)} for label in dict.fromkeys(LABELS.values())}
    for name, o in outputs.items():
        table[LABELS[kind(name)]]["jobs"] += 1
        table[LABELS[kind(name)]]["wall_s"] = round(table[LABELS[kind(name)]]["wall_s"] + o["wall_s"], 2)
        for label, c in o["counters"].items():
            for key in keys:
                table[label][key] = round(table[label][key] + c.get(key, 0), 2)
    table = {label: row for label, row in table.items() if row["jobs"] or row["runs"]}
    start = min(o["started"] for o in outputs.values())
    end = max(o["started"] + o["wall_s"] for o in outputs.values())
    total = {k: round(sum(r[k] for r in table.values()), 2) for k in keys}
    table["total"] = {"jobs": len(outputs), "wall_s": round(end - start, 2),
                      "sum_of_job_walls_s": round(sum(o["wall_s"] for o in outputs.values()), 2), **total}
    ratios = [r for o in outputs.values() for r in o["rest_ratios"]]
    tot = table["total"]
    cost = {"runs": tot["runs"], "median_rest_over_integrator": float(np.median(ratios)) if ratios else float("nan"),
            "integrator_s": tot["solver_wall_s"], "runs_wall_s": tot["run_wall_s"],
            "jobs_wall_s": tot["sum_of_job_walls_s"],
            "study_rest_over_integrator": ((tot["sum_of_job_walls_s"] - tot["solver_wall_s"]) / tot["solver_wall_s"]
                                           if tot["solver_wall_s"] else float("nan"))}
    return table, cost


def study(cfg: Mapping[str, Any], progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Every part here, one after the other (:func:`names`' order), and :func:`assemble`."""
    outputs: dict[str, dict[str, Any]] = {}
    for name in names(cfg):
        outputs[name] = run(name, {n: outputs[n] for n in needs(name, cfg)}, cfg)
        if progress:
            progress(outputs[name]["line"])
    return assemble(outputs, cfg)
