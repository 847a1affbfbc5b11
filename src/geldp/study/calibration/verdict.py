"""The calibration's answer in words: the verdict and what the profiles say about each
constant, generated from a study's numbers (:func:`geldp.study.calibration.study.study`)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from . import targets as C
from .targets import fmt, study_targets, within_list


def _n(x: float) -> str:
    """A constant for prose: whole numbers from 100 up, else 3 significant digits."""
    return f"{x:.0f}" if math.isfinite(x) and abs(x) >= 100 else fmt(x)


def _consts(v: Mapping[str, float]) -> str:
    return (f"mixing_prefactor {_n(v['mixing_prefactor'])}, c {_n(v['perm_scale'])}, "
            f"nu_DP {_n(v['nu_dp'])}, release threshold {_n(v['release_threshold'])}")


def identifiability(res: Mapping[str, Any]) -> str:
    """Which constants the published numbers pin down (best reading): from the profiles
    (Delta chi² <= 1, others refitted) and the correlations at the optimum."""
    rd = res["best_reading"]
    u = res["uncertainty"][rd]
    names = u["names"]
    corr = np.array(u["corr"], float)
    out = []
    for i, n in enumerate(names):
        iv = res["profile_intervals"][n]
        v = C.VAR[n]
        best = res["fits"][rd][0]["values"][n]
        partners = [names[j] for j in range(len(names)) if j != i and abs(corr[i, j]) > 0.9]
        ends = f"[{_n(iv['lo'])}, {_n(iv['hi'])}]"
        if iv["lo_at_bound"] and iv["hi_at_bound"]:
            what = f"not pinned: Delta chi² <= 1 over its whole box {ends}"
        elif iv["lo_at_bound"] or iv["hi_at_bound"]:
            side = "upper" if iv["hi_at_bound"] else "lower"
            what = f"pinned on one side only: {ends}, open at the {side} bound of the box"
        else:
            what = f"pinned: {ends} (Delta chi² <= 1)"
        if abs(math.log(max(best, 1e-300) / v.hi)) < 1e-3 or abs(math.log(max(best, 1e-300) / max(v.lo, 1e-300))) < 1e-3:
            what += ", the optimum at a bound"
        if partners:
            what += (", and only jointly with " + ", ".join(partners)
                     + " (correlation " + ", ".join(f"{corr[i, names.index(p)]:+.2f}" for p in partners) + ")")
        out.append(f"{n} {_n(best)}: {what}")
    return f"Identifiability (`{rd}`, profiles with the others refitted): " + "; ".join(out) + "."


def verdict(res: Mapping[str, Any]) -> str:
    """The answer, one paragraph, generated from the study's numbers."""
    n = len(study_targets(res))
    best = res["best_reading"]
    fb = res["fits"][best][0]
    full = [rd for rd in res["fits"] if len(within_list(res["predictions"][rd])[0]) == n]
    parts = []
    if full:
        rd = min(full, key=lambda r: res["fits"][r][0]["cost"])
        f = res["fits"][rd][0]
        worst = max(f["residuals"].items(), key=lambda kv: abs(kv[1]))
        extra = [k for k, row in res["predictions"][rd]["rows"].items() if not row.get("fitted") and not row["within"]]
        parts.append(f"**Yes, under one discrete reading.** Under `{rd}` the constants {_consts(f['values'])} "
                     f"reproduce all {n} published numbers within their tolerances (chi² {2 * f['cost']:.3g} for "
                     f"{n} numbers and 4 constants; largest |r| {abs(worst[1]):.2f}, {worst[0]}).")
        if extra:
            parts.append("Outside the fit, these registry entries still differ or fail at that optimum: "
                         + ", ".join(extra) + ".")
    else:
        parts.append(f"**No.** No combination of the constants reproduces every published number under any of the "
                     f"{len(res['fits'])} readings; the closest is `{best}` (chi² {2 * fb['cost']:.3g}, "
                     f"{_consts(fb['values'])}).")
    others = []
    for rd in sorted(res["fits"], key=lambda r: res["fits"][r][0]["cost"]):
        if rd in full:
            continue
        good, bad = within_list(res["predictions"][rd])
        others.append(f"`{rd}` (chi² {2 * res['fits'][rd][0]['cost']:.3g}, {len(good)}/{n}: {'; '.join(bad)})")
    if others:  # "other" only beside a reading that fits everything
        lead = "Every other reading" if full else ("Every reading" if len(others) > 1 else "It")
        parts.append(f"{lead} misses at least one number: " + ", ".join(others) + ".")
    # mutually inconsistent numbers: leave-one-out under the readings that do not fit everything
    for rd, loo in res["loo"].items():
        if rd in full:
            continue
        rescuers = [tid for tid, d in loo.items() if d["others_within"] and 2 * d["fit"]["cost"] < 2 * res["fits"][rd][0]["cost"]]
        if rescuers:
            parts.append(f"Under `{rd}` the numbers " + " and ".join(rescuers) + " are mutually inconsistent: dropping "
                         "any one of them lets the other " + f"{n - 1} fit within tolerance ("
                         + "; ".join(f"without {t}: chi² {2 * loo[t]['fit']['cost']:.3g}, {t} then predicted "
                                     f"{loo[t]['left_out']['ours'] / loo[t]['left_out']['paper'] - 1:+.0%}"
                                     for t in rescuers) + ").")
    flux = [rd for rd in res["fits"] if C.is_flux(rd)]
    for rd in flux:
        row = res["predictions"][rd]["rows"].get("S3a 5M")
        if row and math.isfinite(row["ours"]) and row["ours"] > 0 and not row["within"]:
            parts.append(f"Under `{rd}` (the text's flux inlet) S3a is {row['paper'] / row['ours']:.3g}x short "
                         f"({fmt(row['ours'])} against {fmt(row['paper'])}) at its best fit.")
    # held out
    ho = res["heldout"]
    s1 = res["heldout_fits"][0]
    pr = []
    for rd, pred in ho.items():
        if C.is_flux(rd):
            continue
        cells = []
        for key in ("S2a 3R", "S3a 5M"):
            row = pred["rows"][key]
            cells.append(f"{key} {row['ours'] / row['paper'] - 1:+.0%}{'' if row['within'] else ' (out)'}")
        pr.append(f"`{rd}`: " + ", ".join(cells))
    parts.append(f"Fitted to the Scenario 1 numbers alone (chi² {2 * s1['cost']:.3g} for {sum(t.group == 'S1' for t in study_targets(res))} numbers), "
                 "the constants predict " + "; ".join(pr) + ".")
    v = fb["values"]
    causes = [f"the printed nu_DP = 900 is {v['nu_dp'] / 900:.2g}x below the fitted {_n(v['nu_dp'])} "
              f"(NOTES 1: 900 follows from k_f0 = 4e-19 m², while the fitted c = {fmt(v['perm_scale'])} puts "
              f"k_f0 at ≈ {v['perm_scale'] * 1e-19:.2g} m², the Table's 1e-19 (c = 1) rather than the appendix's "
              "4e-19 (c = 4))"]
    if abs(math.log(v["release_threshold"] / 0.01)) > math.log(2):
        causes.append(f"tau_total is defined by a release threshold of ≈ {fmt(v['release_threshold'], 2)}, "
                      "not the default 0.01")
    if v["mixing_prefactor"] > 1000:
        causes.append(f"the mixing stress acts with a prefactor near the Table's units ({_n(v['mixing_prefactor'])})")
    from ..fidelity import CHOICES

    desc = "; ".join(CHOICES[p].description for p in best.split("+") if p in CHOICES and p != "default")
    if desc:
        causes.append(f"the best reading, `{best}`: {desc}")
    parts.append("Most likely causes, from the fit: " + "; ".join(causes) + ".")
    return " ".join(parts)
