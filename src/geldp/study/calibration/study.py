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

Each kind of part is one :class:`PartKind` in :data:`PART_KINDS` (label, stage, maker, its
parts and what each needs); :func:`names`, :func:`needs`, :func:`stage` and :func:`run` read it.
"""

from __future__ import annotations

import os
import re
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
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
# --------------------------------------------------------------------------- the graph
def _fixed(cfg: Mapping[str, Any]) -> list[str]:
    return [rd for rd in cfg["readings"] if not is_flux(rd)]


def _starts(cfg: Mapping[str, Any]) -> tuple[dict[str, float], ...]:
    """The multi-start's starts: the first ``cfg["starts"]`` of :data:`~.fit.STARTS` (default all)."""
    return STARTS[: int(cfg.get("starts", len(STARTS)))]


def _ranks(cfg: Mapping[str, Any]) -> tuple[str, ...]:
    """The readings left one out: the best and the runner-up (one reading: the best only)."""
    return RANKS if len(cfg["readings"]) > 1 else RANKS[:1]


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
@dataclass
class Part:
    """A part being run: its name, the outputs of the parts it needs (``inputs``), the
    configuration and its targets; the forward models it makes are kept for its counters."""

    name: str
    inputs: Mapping[str, Mapping[str, Any]]
    cfg: Mapping[str, Any]
    T: Any
    forwards: list[tuple[str, Forward]] = field(default_factory=list)

    @property
    def kind(self) -> str:
        return kind(self.name)

    @property
    def arg(self) -> str:
        return self.name.partition("/")[2]

    def forward(self, handed=(), label: str | None = None, **kw) -> Forward:
        """A forward model (handed the runs of ``handed``), counted under ``label`` (default:
        this part's row of the timing table)."""
        fw = _forward(self.cfg, handed, **kw)
        self.forwards.append((label or PART_KINDS[self.kind].label, fw))
        return fw

    def needed(self) -> dict[str, Mapping[str, Any]]:
        return {n: self.inputs[n] for n in needs(self.name, self.cfg)}


def _fit_part(p: Part):
    rd, s = p.arg.rsplit("/", 1)
    f = fit(Problem(p.forward(), rd, p.T), STARTS[int(s)])
    return f.as_dict(), _fit_line(f"fit {rd} from start {s}", f)


def _flux_fit_part(p: Part):
    handed = p.needed()  # the twin's fits, and their runs
    twin = [_fit_of(o["result"]) for o in handed.values()]
    warm = min(twin, key=lambda f: f.cost).values if twin else STARTS[2]
    f = fit(Problem(p.forward(handed), p.arg, p.T), {n: v for n, v in warm.items() if n != THR}, max_nfev=15)
    return f.as_dict(), _fit_line(f"fit {p.arg} from its twin's optimum", f)


def _reading_part(p: Part):
    handed = p.needed()
    fits = sorted((_fit_of(o["result"]) for o in handed.values()), key=lambda f: f.cost)
    fw = p.forward(handed)
    result = {"fits": [f.as_dict() for f in fits], "uncertainty": uncertainty(fw, fits[0], p.T),
              "predictions": predict_all(fw, p.arg, fits[0].values, p.T)}
    return result, f"reading {p.arg}: best chi2 {2 * fits[0].cost:.3f}"


def _heldout_fit_part(p: Part):
    f = fit(Problem(p.forward(), S1_READING, p.T, p.T.s1_ids), STARTS[int(p.arg)])
    return f.as_dict(), _fit_line(f"Scenario 1 alone from start {p.arg}", f)


def _scenario1_fits(p: Part) -> list[FitResult]:
    return sorted((_fit_of(o["result"]) for o in p.needed().values()), key=lambda f: f.cost)


def _heldout_part(p: Part):
    s1 = _scenario1_fits(p)
    fw = p.forward()
    result = {"fits": [f.as_dict() for f in s1],
              "predictions": {rd: predict_all(fw, rd, s1[0].values, p.T) for rd in p.cfg["readings"]}}
    return result, f"held out: Scenario 1 alone, chi2 {2 * s1[0].cost:.3f}"


def _valley_part(p: Part):
    s1 = _scenario1_fits(p)
    fw = p.forward()
    mb = s1[0].values["mixing_prefactor"]
    ms = [m for m in VALLEY_M if m >= mb] if p.arg == "up" else [m for m in reversed(VALLEY_M) if m < mb]
    chain = s1_valley(fw, ms, p.T, start=s1[0].values)
    result = [{"fit": f.as_dict(), "predictions": {rd: predict_all(fw, rd, f.values, p.T, linearity=False)
                                                   for rd in p.cfg["readings"]}} for f in chain]
    return result, f"valley {p.arg}: {len(chain)} fits"


def _cap10_part(p: Part):
    f10 = p.forward(max_volume_change=10.0)
    # fitted where the cap leaves a feasible start (the unscaled reading); under the scaled
    # readings Scenario 2 at 3R passes J = 10 already at the engine default
    feasible = predict_all(f10, p.arg, {**STARTS[0], THR: 0.01}, p.T,
                           linearity=False)["cases"]["s2_R3.00"].get("failed") is None
    result = {"feasible": feasible,
              "fit": fit(Problem(f10, p.arg, p.T), STARTS[0], max_nfev=15).as_dict() if feasible else None}
    return result, f"J cap 10, {p.arg}: " + ("fitted" if feasible else "infeasible at the engine default")


def _grid_check_part(p: Part):
    own = p.inputs[f"reading/{p.arg}"]
    values = own["result"]["fits"][0]["values"]
    checks = [predict_all(p.forward(grid=g, window=w), p.arg, values, p.T, linearity=False)
              for g, w in (("default", "default"), ("fine", "default"),
                           (p.cfg["grid"], {"t_end": 1.0, "n_output": 1001}))]
    result = {"grid_check": _grid_check(own["result"]["predictions"], checks, p.T)}
    if not is_flux(p.arg):
        f10 = p.forward(label=PART_KINDS["cap10"].label, max_volume_change=10.0)
        result["cap10_at_optimum"] = predict_all(f10, p.arg, values, p.T, linearity=False)["cases"]["s2_R3.00"]
    return result, f"grid check {p.arg}"


def _constrained_part(p: Part):
    own = _best_fit(p.inputs, p.arg)
    fw = p.forward({f"reading/{p.arg}": p.inputs[f"reading/{p.arg}"]})
    f = fit(Problem(fw, p.arg, p.T, fixed=TABLE_PHYSICS), {**own.values, **TABLE_PHYSICS})
    return {"fit": f.as_dict(), "predictions": predict_all(fw, p.arg, f.values, p.T, linearity=False)}, \
        _fit_line(f"the Table's physics ({p.arg})", f)


def _audit_part(p: Part):
    result = failure_audit([f for o in p.needed().values() for f in o.get("failures", [])])
    return result, f"failure audit: {result['n_unique']} unique failed runs, {result['n_rerun']} re-run"


def _at_best(p: Part, handed_forward: bool = True) -> tuple[str, FitResult, Forward | None]:
    """The parts at the best reading (the runner-up's leave-one-out at the runner-up): the
    reading, its best fit, and a forward model handed its runs (and the leave-one-out fits')."""
    best_rd, runner_up = _ranked(p.inputs, p.cfg)
    rd = runner_up if p.name.startswith("loo/runner_up/") else best_rd
    handed = [p.inputs[n] for n in needs(p.name, p.cfg) if n == f"reading/{rd}" or n.startswith("loo/")]
    return rd, _best_fit(p.inputs, rd), p.forward(handed) if handed_forward else None


def _profile_part(p: Part):
    rd, best, fw = _at_best(p)
    u = p.inputs[f"reading/{rd}"]["result"]["uncertainty"]
    se = dict(zip(u["names"], u["se_x"], strict=True)).get(p.arg, float("inf"))
    result = profile(fw, best, p.T, p.arg, n_points=int(p.cfg["n_profile"]), se_x=se)
    return result, f"profile {p.arg} ({rd}): {len(result)} points"


def _loo_part(p: Part):
    rd, best, fw = _at_best(p)
    t = p.T.all[int(p.arg.rsplit("/", 1)[1])]
    keep = [i.id for i in p.T if i.id != t.id]
    f = fit(Problem(fw, rd, p.T, keep), best.values, max_nfev=30)
    pred = predict_all(fw, rd, f.values, p.T, linearity=False)
    result = {"reading": rd, "target": t.id, "fit": f.as_dict(), "left_out": pred["rows"][t.id],
              "others_within": all(pred["rows"][i]["within"] for i in keep)}
    return result, _fit_line(f"leave out {t.id} ({rd})", f)


def _group_part(p: Part):
    rd, best, fw = _at_best(p)
    ids = _group_ids(p.T)[GROUPS[int(p.arg)]]
    f = fit(Problem(fw, rd, p.T, ids), best.values, max_nfev=30)
    return {"fit": f.as_dict(), "predictions": predict_all(fw, rd, f.values, p.T, linearity=False)}, \
        _fit_line(f"group {GROUPS[int(p.arg)]} ({rd})", f)


def _relaxed_part(p: Part):
    rd, best, fw = _at_best(p)
    m_max = float(p.cfg["m_max_relaxed"])
    f = fit(Problem(fw, rd, p.T, bounds={"mixing_prefactor": (0.0, m_max)}), best.values)
    result = {"m_max": m_max, "fit": f.as_dict(), "predictions": predict_all(fw, rd, f.values, p.T, linearity=False)}
    return result, _fit_line(f"mixing bound {m_max:g} ({rd})", f)


def _fixed_supernatant_part(p: Part):
    rd, best, _ = _at_best(p, handed_forward=False)
    result = predict_all(p.forward(), {**reading_options(rd), "supernatant_domain": "fixed"}, best.values, p.T,
                         linearity=False, name="_fixed_supernatant")
    return result, f"fixed supernatant ({rd})"


def _heldout_starts(cfg: Mapping[str, Any]) -> range:
    return range(min(HELDOUT_STARTS, len(_starts(cfg))))


def _every_reading(arg: str, cfg: Mapping[str, Any]) -> list[str]:
    return [f"reading/{rd}" for rd in cfg["readings"]]


@dataclass(frozen=True)
class PartKind:
    """One kind of part: its row of the timing table, its stage (a cluster's group job runs a
    stage's components), how it is made from the parts it needs (``make``: the result and a
    line), its parts under a configuration (``instances``) and what each needs; whether its runs
    are handed to later parts (``exports``) and whether it runs on the calibration grid, whose
    failed runs the audit re-runs (``coarse``)."""

    label: str
    stage: int
    make: Callable[[Part], tuple[Any, str]]
    instances: Callable[[Mapping[str, Any]], list[str]]
    needs: Callable[[str, Mapping[str, Any]], list[str]] = lambda arg, cfg: []
    exports: bool = False
    coarse: bool = False


# Every kind of part, in the order of the study (each after the kinds it needs). The stages:
# no part needs another of its stage, except a reading's part its flux fit (a chain: a
# cluster's group job runs a stage's components, and one whose parallel members share a
# successor would start them as one srun step, asking for more CPUs than the job has).
PART_KINDS: dict[str, PartKind] = {
    "fit": PartKind("1 joint fits (all readings, multi-start)", 1, _fit_part,
                    lambda cfg: [f"fit/{rd}/{k}" for rd in _fixed(cfg) for k in range(len(_starts(cfg)))],
                    exports=True, coarse=True),
    "heldout_fit": PartKind("4 held-out (S1-only fits, valley, predictions)", 1, _heldout_fit_part,
                            lambda cfg: [f"heldout_fit/{k}" for k in _heldout_starts(cfg)], coarse=True),
    "cap10": PartKind("9 fits with the engine's J cap 10", 1, _cap10_part,
                      lambda cfg: [f"cap10/{rd}" for rd in _fixed(cfg)]),
    "flux_fit": PartKind("1 joint fits (all readings, multi-start)", 2, _flux_fit_part,
                         lambda cfg: [f"flux_fit/{rd}" for rd in cfg["readings"] if is_flux(rd)],
                         lambda arg, cfg: [f"fit/{twin}/{s}" for twin in [flux_twin(arg, _fixed(cfg))] if twin
                                           for s in range(len(_starts(cfg)))],
                         exports=True, coarse=True),
    "reading": PartKind("2 uncertainty + predictions", 2, _reading_part,
                        lambda cfg: [f"reading/{rd}" for rd in cfg["readings"]],
                        lambda arg, cfg: [f"flux_fit/{arg}"] if is_flux(arg)
                        else [f"fit/{arg}/{s}" for s in range(len(_starts(cfg)))],
                        exports=True, coarse=True),
    "heldout": PartKind("4 held-out (S1-only fits, valley, predictions)", 2, _heldout_part, lambda cfg: ["heldout"],
                        lambda arg, cfg: [f"heldout_fit/{s}" for s in _heldout_starts(cfg)], coarse=True),
    "valley": PartKind("4 held-out (S1-only fits, valley, predictions)", 2, _valley_part,
                       lambda cfg: ["valley/up", "valley/down"],
                       lambda arg, cfg: [f"heldout_fit/{s}" for s in _heldout_starts(cfg)], coarse=True),
    "profile": PartKind("3 profiles (best reading)", 3, _profile_part,
                        lambda cfg: [f"profile/{v.name}" for v in VARIABLES], _every_reading, coarse=True),
    "loo": PartKind("5 leave-one-out", 3, _loo_part,
                    lambda cfg: [f"loo/{rank}/{k}" for rank in _ranks(cfg) for k in range(len(_targets(cfg)))],
                    _every_reading, exports=True, coarse=True),
    # two of the groups are leave-one-out fits (all but S3, all but S2): they start from those fits' runs
    "group": PartKind("6 group fits (best reading)", 4, _group_part,
                      lambda cfg: [f"group/{k}" for k in range(len(GROUPS))],
                      lambda arg, cfg: _every_reading(arg, cfg) + [n for n in names(cfg) if n.startswith("loo/best/")],
                      coarse=True),
    "constrained": PartKind("7 constrained fits (Table physics) and relaxed mixing bound", 3, _constrained_part,
                            lambda cfg: [f"constrained/{rd}" for rd in _fixed(cfg)],
                            lambda arg, cfg: [f"reading/{arg}"], coarse=True),
    "relaxed": PartKind("7 constrained fits (Table physics) and relaxed mixing bound", 3, _relaxed_part,
                        lambda cfg: ["relaxed"], _every_reading, coarse=True),
    "grid_check": PartKind("8b grid check (default, fine grid; dense outputs)", 3, _grid_check_part,
                           lambda cfg: [f"grid_check/{rd}" for rd in cfg["readings"]],
                           lambda arg, cfg: [f"reading/{arg}"]),
    "fixed_supernatant": PartKind("10 fixed supernatant (best reading)", 3, _fixed_supernatant_part,
                                  lambda cfg: ["fixed_supernatant"], _every_reading),
    "audit": PartKind("8a failure audit (failed runs re-run on the default grid)", 5, _audit_part,
                      lambda cfg: ["audit"],
                      lambda arg, cfg: [n for n in names(cfg) if PART_KINDS[kind(n)].coarse]),
}
# derived: the timing table's label, the stage of each kind; the kinds that hand on their runs,
# and those on the calibration grid
LABELS = {k: v.label for k, v in PART_KINDS.items()}
STAGES = {k: v.stage for k, v in PART_KINDS.items()}
EXPORTS = {k for k, v in PART_KINDS.items() if v.exports}
COARSE = {k for k, v in PART_KINDS.items() if v.coarse}


def names(cfg: Mapping[str, Any]) -> list[str]:
    """Every part of the study under config ``calibration`` (``cfg``), each after the parts it needs."""
    return [n for k in PART_KINDS.values() for n in k.instances(cfg)]


def kind(name: str) -> str:
    return name.split("/", 1)[0]


def stage(name: str) -> int:
    return STAGES[kind(name)]


def needs(name: str, cfg: Mapping[str, Any]) -> list[str]:
    """The parts whose outputs the part ``name`` reads."""
    return PART_KINDS[kind(name)].needs(name.partition("/")[2], cfg)


def run(name: str, inputs: Mapping[str, Mapping[str, Any]], cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The part ``name`` from the outputs of the parts it needs (``inputs``: name -> output):
    ``{"part", "result", "line", "counters" (label -> the runs' counts), "rest_ratios",
    "failures", "runs", "wall_s", "started", "load"}``."""
    t0, started, load = time.perf_counter(), time.time(), os.getloadavg()[0]
    if kind(name) not in PART_KINDS:
        raise ValueError(f"unknown part {name!r}")
    part = Part(name, inputs, cfg, _targets(cfg))
    spec = PART_KINDS[part.kind]
    result, line = spec.make(part)
    counters: dict[str, dict[str, float]] = {}
    for label, fw in part.forwards:
        c = counters.setdefault(label, {})
        for key, v in fw.counters().items():
            c[key] = round(c.get(key, 0) + v, 3)
    return {"part": name, "result": result, "line": line, "counters": counters,
            "rest_ratios": [round(r, 4) for _, fw in part.forwards for r in fw.rest_ratios],
            "failures": [f for _, fw in part.forwards for f in fw.failures] if spec.coarse else [],
            "runs": [e for _, fw in part.forwards for e in fw.export()] if spec.exports else [],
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
    rows = sorted(set(LABELS.values()), key=lambda label: (int(re.match(r"\d+", label).group()), label))  # "1 ...", "8a ..."
    table = {label: {"jobs": 0, "wall_s": 0.0, **dict.fromkeys(keys, 0)} for label in rows}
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
