"""The joint calibration as one study: every part the report needs, timed, with its forward
runs counted (docs/calibration.md)."""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from typing import Any

from .fit import STARTS, FitResult, failure_audit, fit, predict_all, profile_interval, profiles, s1_valley, uncertainty
from .forward import GRIDS, MAX_STEPS, MAX_VOLUME_CHANGE, WINDOWS, Forward, parallel
from .problem import Problem
from .targets import (
    DEFAULT_READINGS,
    S1_READING,
    THR,
    VAR,
    VARIABLES,
    flux_twin,
    is_flux,
    make_targets,
    reading_options,
)


class _Timer:
    def __init__(self, forward: Forward, log: dict, name: str):
        self.forward, self.log, self.name = forward, log, name

    def __enter__(self):
        self.t0 = time.perf_counter()
        self.c0 = self.forward.counters()
        return self

    def __exit__(self, *exc):
        c1 = self.forward.counters()
        self.log[self.name] = {"wall_s": round(time.perf_counter() - self.t0, 2),
                               **{k: round(c1[k] - self.c0[k], 2) for k in c1}}



ETA_DP_TABLE = 0.899  # R_e^2/(2 k_f0) with R_e = 4.24e-10 m, k_f0 = 1e-19 m^2 (the Table)


def study(workers: int = 2, grid: str = "coarse", n_profile: int = 3, starts: Sequence[Mapping[str, float]] = STARTS,
          readings: Sequence[str] = DEFAULT_READINGS, m_max_relaxed: float = 64000.0, progress=None,
          tolerance: Mapping[str, float] | None = None, checks: Mapping[str, float] | None = None) -> dict[str, Any]:
    """Everything the calibration report needs (the pipeline job :func:`geldp.pipeline.study_jobs.calibrate`);
    ``tolerance`` and ``checks``: the config's ``headline`` sections, which judge every number.

    Parts (timed; forward runs counted): 1 joint multi-start fits under every reading;
    2 standard errors, correlations and every number at each optimum; 3 profiles (best
    reading); 4 held out (Scenario 1 only, its valley, predictions of Scenarios 2, 3);
    5 leave one out (best reading and the runner-up); 6 group fits; 7 constrained
    fits (the Table's physics: m = 4000, nu_dp = 0.899 m) and the mixing bound relaxed;
    8 failure audit, grid and sampling check; 9 the engine's J cap 10; fixed supernatant.
    """
    say = progress or (lambda *a: None)
    targets = make_targets(tolerance, checks)
    threads = workers + 1
    t_start = time.perf_counter()
    timing: dict[str, Any] = {}
    out: dict[str, Any] = {"grid": {str(k): v for k, v in GRIDS[grid].items()},
                           "window": {str(k): v for k, v in WINDOWS["short"].items()},
                           "max_volume_change": MAX_VOLUME_CHANGE, "max_steps": MAX_STEPS,
                           "variables": [v.__dict__ for v in VARIABLES], "targets": [t.__dict__ for t in targets],
                           "starts": [dict(s) for s in starts], "workers": workers, "threads": threads,
                           "readings": {rd: reading_options(rd) for rd in readings},
                           "flux_readings": [rd for rd in readings if is_flux(rd)]}
    fixed_rds = [rd for rd in readings if not is_flux(rd)]
    with Forward(grid=grid, workers=workers) as fw:
        # 1. joint fit under every discrete reading, multi-start (parallel fits). The flux
        # readings (stage 2) differ from their fixed-fraction twins only in Scenario 3; they
        # start from the twin's optimum only (in every earlier run, 2-5 starts per flux
        # reading, all of them engine default included, ended in the same corner, c at its
        # upper bound, within chi^2 3713-3716 / 3788-3906; they cost ~300 runs each, so they are
        # capped at 15 evaluations: chi^2 ~ 3700 whatever the last digits)
        fits: dict[str, list[FitResult]] = {}
        with _Timer(fw, timing, "1 joint fits (all readings, multi-start)"):
            stage1 = [(rd, s) for rd in fixed_rds for s in starts]
            def one_start(job):
                f = fit(Problem(fw, job[0], targets), job[1])
                say(f"fit {job[0]} from m {job[1]['mixing_prefactor']:g}, c {job[1]['perm_scale']:g}, "
                    f"nu {job[1]['nu_dp']:g}: chi2 {2 * f.cost:.3f} ({f.nfev} evaluations, {f.wall_s:.1f} s; "
                    f"{fw.n_runs} runs so far)")
                return f

            res = parallel(one_start, stage1, threads)
            for (rd, _), f in zip(stage1, res, strict=True):
                fits.setdefault(rd, []).append(f)
            stage2 = []
            for rd in readings:
                if is_flux(rd):
                    twin = flux_twin(rd, fixed_rds)
                    warm = (min(fits[twin], key=lambda f: f.cost).values if twin in fits else STARTS[2])
                    stage2 += [(rd, {k: v for k, v in warm.items() if k != THR})]
            def one_flux(job):
                f = fit(Problem(fw, job[0], targets), job[1], max_nfev=15)
                say(f"fit {job[0]} from its twin's optimum: chi2 {2 * f.cost:.1f} ({f.nfev} evaluations, "
                    f"{f.wall_s:.1f} s; {fw.n_runs} runs so far)")
                return f

            res = parallel(one_flux, stage2, threads)
            for (rd, _), f in zip(stage2, res, strict=True):
                fits.setdefault(rd, []).append(f)
            for rd in fits:
                fits[rd].sort(key=lambda f: f.cost)
        fits = {rd: fits[rd] for rd in readings}
        say("fits (chi2 per reading)", {rd: round(2 * fl[0].cost, 3) for rd, fl in fits.items()}, timing)
        best_rd = min(fits, key=lambda k: fits[k][0].cost)
        runner_up = sorted((rd for rd in fits if not is_flux(rd)), key=lambda k: fits[k][0].cost)[:2][-1]
        best = fits[best_rd][0]
        out["best_reading"] = best_rd
        out["runner_up_reading"] = runner_up
        out["fits"] = {rd: [f.as_dict() for f in fl] for rd, fl in fits.items()}
        # 2. uncertainty and every number at each reading's optimum
        with _Timer(fw, timing, "2 uncertainty + predictions"):
            unc = parallel(lambda rd: uncertainty(fw, fits[rd][0], targets), list(fits), threads)
            out["uncertainty"] = dict(zip(fits, unc, strict=True))
            prd = parallel(lambda rd: predict_all(fw, rd, fits[rd][0].values, targets), list(fits), threads)
            out["predictions"] = dict(zip(fits, prd, strict=True))
        # 3. profiles (best reading)
        with _Timer(fw, timing, "3 profiles (best reading)"):
            u = out["uncertainty"][best_rd]
            out["profiles"] = profiles(fw, best, targets, list(VAR), n_points=n_profile, threads=threads,
                                       se_x=dict(zip(u["names"], u["se_x"], strict=True)))
            out["profile_intervals"] = {n: profile_interval(r, n) for n, r in out["profiles"].items()}
        say("profiles", timing["3 profiles (best reading)"])
        # 4. held out: Scenario 1 only, then predict Scenarios 2 and 3 (every reading)
        with _Timer(fw, timing, "4 held-out (S1-only fits, valley, predictions)"):
            s1 = parallel(lambda st: fit(Problem(fw, S1_READING, targets, targets.s1_ids), st), list(starts[:3]),
                          threads)
            s1.sort(key=lambda f: f.cost)
            out["heldout_fits"] = [f.as_dict() for f in s1]
            out["heldout"] = dict(zip(readings, parallel(lambda rd: predict_all(fw, rd, s1[0].values, targets), list(readings),
                                                         threads), strict=True))
            m_vals = [0.0, 30.0, 100.0, 300.0, 1000.0, 2000.0, 4000.0]
            mb = s1[0].values["mixing_prefactor"]
            up = [m for m in m_vals if m >= mb]
            down = [m for m in reversed(m_vals) if m < mb]
            chains = parallel(lambda ms: s1_valley(fw, ms, targets, start=s1[0].values), [up, down], threads)
            valley = sorted(chains[0] + chains[1], key=lambda f: f.values["mixing_prefactor"])
            preds = parallel(lambda f: {rd: predict_all(fw, rd, f.values, targets, linearity=False) for rd in readings},
                             valley, threads)
            out["s1_valley"] = [{"fit": f.as_dict(), "predictions": p} for f, p in zip(valley, preds, strict=True)]
        say("held-out", timing["4 held-out (S1-only fits, valley, predictions)"])
        # 5. leave one out, warm start at the full optimum (best reading, best engine reading)
        with _Timer(fw, timing, "5 leave-one-out"):
            loo_rds = list(dict.fromkeys([best_rd, runner_up]))

            def loo_one(job):
                rd, t = job
                keep = [i.id for i in targets if i.id != t.id]
                f = fit(Problem(fw, rd, targets, keep), fits[rd][0].values, max_nfev=30)
                pred = predict_all(fw, rd, f.values, targets, linearity=False)
                return {"fit": f.as_dict(), "left_out": pred["rows"][t.id],
                        "others_within": all(pred["rows"][i]["within"] for i in keep)}
            jobs = [(rd, t) for rd in loo_rds for t in targets]
            done = parallel(loo_one, jobs, threads)
            out["loo"] = {rd: {} for rd in loo_rds}
            for (rd, t), d in zip(jobs, done, strict=True):
                out["loo"][rd][t.id] = d
        # 6. group fits: which subsets are consistent (best reading)
        with _Timer(fw, timing, "6 group fits (best reading)"):
            groups = {"S1+S2": list(targets.s1_ids) + [t.id for t in targets if t.group == "S2"],
                      "S1+S3": list(targets.s1_ids) + [t.id for t in targets if t.group == "S3"],
                      "s only (no tau)": [t.id for t in targets if t.metric == "s"]}

            def group_one(ids):
                f = fit(Problem(fw, best_rd, targets, ids), best.values, max_nfev=30)
                return {"fit": f.as_dict(), "predictions": predict_all(fw, best_rd, f.values, targets, linearity=False)}
            out["groups"] = dict(zip(groups, parallel(group_one, list(groups.values()), threads), strict=True))
        say("loo+groups", timing["5 leave-one-out"], timing["6 group fits (best reading)"])
        # 7. the Table's physics (m = kB T/(v_c pbar) = 4000, nu_dp = m R_e^2/(2 k_f0) = 0.899 m):
        # only c and the threshold free; and the mixing bound relaxed (best reading)
        with _Timer(fw, timing, "7 constrained fits (Table physics) and relaxed mixing bound"):
            table = {"mixing_prefactor": 4000.0, "nu_dp": ETA_DP_TABLE * 4000.0}

            def constrained(rd):
                f = fit(Problem(fw, rd, targets, fixed=table), {**fits[rd][0].values, **table})
                return {"fit": f.as_dict(), "predictions": predict_all(fw, rd, f.values, targets, linearity=False)}
            out["table_physics"] = dict(zip(fixed_rds, parallel(constrained, fixed_rds, threads), strict=True))
            rel = fit(Problem(fw, best_rd, targets, bounds={"mixing_prefactor": (0.0, m_max_relaxed)}), best.values)
            out["relaxed_mixing"] = {"m_max": m_max_relaxed, "fit": rel.as_dict(),
                                     "predictions": predict_all(fw, best_rd, rel.values, targets, linearity=False)}
        say("constrained", timing["7 constrained fits (Table physics) and relaxed mixing bound"])
        timing["coarse-grid parts"] = {"wall_s": round(time.perf_counter() - t_start, 2), **fw.counters()}
        failures = list(fw.failures)
    # 8a. failures of the calibration grid, re-run on the default grid
    out["failures"] = failure_audit(failures, workers=workers, threads=threads)
    timing["8a failure audit (failed runs re-run on the default grid)"] = {"wall_s": out["failures"]["wall_s"],
                                                                          "runs": out["failures"]["n_rerun"]}
    # 8b. grid and output-sampling error at each optimum
    t0 = time.perf_counter()
    with Forward(grid="default", window="default", workers=workers) as fd, \
            Forward(grid="fine", window="default", workers=workers) as ff, \
            Forward(grid=grid, window={"t_end": 1.0, "n_output": 1001}, workers=workers) as fs:
        jobs = [(f, rd) for rd in fits for f in (fd, ff, fs)]
        checks = parallel(lambda job: predict_all(job[0], job[1], fits[job[1]][0].values, targets, linearity=False), jobs,
                          threads)
        out["grid_check"] = {}
        for k, rd in enumerate(fits):
            coarse = out["predictions"][rd]["rows"]
            d, fn, ds = (checks[3 * k + i]["rows"] for i in range(3))
            out["grid_check"][rd] = {
                t.id: {"coarse": coarse[t.id]["ours"], "default_grid": d[t.id]["ours"], "fine_grid": fn[t.id]["ours"],
                       "dense_output": ds[t.id]["ours"],
                       "grid_rel_err": coarse[t.id]["ours"] / d[t.id]["ours"] - 1.0,
                       "fine_rel_err": coarse[t.id]["ours"] / fn[t.id]["ours"] - 1.0,
                       "sampling_rel_err": coarse[t.id]["ours"] / ds[t.id]["ours"] - 1.0,
                       "grid_dr": coarse[t.id]["r"] - d[t.id]["r"]} for t in targets}
            out["grid_check"][rd]["_cost"] = {"coarse": out["predictions"][rd]["cost"],
                                              "default_grid": checks[3 * k]["cost"],
                                              "fine_grid": checks[3 * k + 1]["cost"]}
            out["grid_check"][rd]["_J_max"] = {"coarse": out["predictions"][rd]["cases"]["s2_R3.00"].get("J_max"),
                                               "default_grid": checks[3 * k]["cases"]["s2_R3.00"].get("J_max"),
                                               "fine_grid": checks[3 * k + 1]["cases"]["s2_R3.00"].get("J_max")}
        timing["8b grid check (default, fine grid; dense outputs)"] = {
            "wall_s": round(time.perf_counter() - t0, 2), "runs": fd.n_runs + ff.n_runs + fs.n_runs}
    # 9. the engine's own J cap (10) for comparison, and the non-conserving fixed supernatant
    t0 = time.perf_counter()
    with Forward(grid=grid, workers=workers, max_volume_change=10.0) as f10:
        # fitted where the cap leaves a feasible start (the unscaled reading); under the
        # scaled readings Scenario 2 at 3R passes J = 10 already at the engine default
        cap_rds = [rd for rd in fixed_rds if predict_all(f10, rd, {**starts[0], THR: 0.01}, targets,
                                                         linearity=False)["cases"]["s2_R3.00"].get("failed") is None]
        cap = parallel(lambda rd: fit(Problem(f10, rd, targets), starts[0], max_nfev=15), cap_rds, threads)
        out["cap10"] = {rd: f.as_dict() for rd, f in zip(cap_rds, cap, strict=True)}
        out["cap10_infeasible_at_default"] = [rd for rd in fixed_rds if rd not in cap_rds]
        out["cap10_at_optima"] = {rd: predict_all(f10, rd, fits[rd][0].values, targets, linearity=False)["cases"]["s2_R3.00"]
                                  for rd in fixed_rds}
        timing["9 fits with the engine's J cap 10"] = {"wall_s": round(time.perf_counter() - t0, 2),
                                                       **f10.counters()}
    with Forward(grid=grid, workers=1) as ffix:
        fixed_supernatant = {**reading_options(best_rd), "supernatant_domain": "fixed"}
        out["fixed_supernatant"] = predict_all(ffix, fixed_supernatant, best.values, targets, linearity=False,
                                               name="_fixed_supernatant")
    say("grid+cap", timing)
    timing["total"] = {"wall_s": round(time.perf_counter() - t_start, 2)}
    out["timing"] = timing
    return out
