"""Post-processing of simulation results: pure functions on arrays and result dicts.

Used by the reproduction pipeline (the jobs of ``workflow/rules``) and unit-tested on synthetic
data (``tests/test_analysis.py``). Nothing here knows about Snakemake, and nothing
here adds physics: every quantity is a definition from the paper applied to the
engine's output (``geldp.engine.io``).

Definitions (units: lengths in H, time in tau):

* average strain rate ``s = (h_max - h0) / (h0 t_max)`` (Fig. ch2_figure1 caption),
  with ``t_max`` the time of the maximum height, refined by a parabola through the
  three stored points around the discrete maximum;
* release time ``tau_total``: first time the total bound copper
  ``phi_b_total(t) = int_0^1 Phi_b dZ`` falls to ``threshold * phi_b_total(0)``
  (linear interpolation; the paper gives no definition, the threshold is a config key);
* Model I rise time: first time ``h - h0`` reaches ``fraction * (h_end - h0)``;
  Model I strain rate ``(h_end - h0) / (h0 t_rise)``;
* height-averaged forces ``f_DP(t) = int_0^1 F_DP dZ`` and
  ``f_el(t) = int_0^1 (1/2) d(J - 1/J)/dZ dZ`` (midpoint rule on the gel cells).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from ..engine.io import STATUS_FAILED, STATUS_OK  # noqa: F401  (re-exported for the study)


def is_ok(result: Mapping[str, Any] | None) -> bool:
    return result is not None and result.get("status", STATUS_OK) == STATUS_OK


# ----------------------------------------------------------------------------- scalars
def peak(t: np.ndarray, y: np.ndarray, refine: bool = True) -> tuple[float, float]:
    """Time and value of the maximum of ``y(t)``.

    With ``refine``, a parabola through the discrete maximum and its two neighbours
    (non-uniform spacing allowed) gives the refined location; the refinement is only
    used when the vertex lies between the neighbours.
    """
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    i = int(np.nanargmax(y))
    if not refine or i == 0 or i == len(y) - 1:
        return float(t[i]), float(y[i])
    x = t[i - 1 : i + 2]
    v = y[i - 1 : i + 2]
    c2, c1, c0 = np.polyfit(x - x[1], v, 2)
    if c2 >= 0:
        return float(t[i]), float(y[i])
    dx = -c1 / (2 * c2)
    if not (x[0] - x[1] <= dx <= x[2] - x[1]):
        return float(t[i]), float(y[i])
    return float(x[1] + dx), float(c0 - c1**2 / (4 * c2))


def strain_rate(t: np.ndarray, h: np.ndarray, refine: bool = True) -> dict[str, float]:
    """``s = (h_max - h0) / (h0 t_max)`` with ``h0 = h(t[0])``.

    Returns ``h0, h_max, t_max, strain = (h_max - h0)/h0, s``; ``s`` is NaN when the
    maximum is at t = t[0] (no swelling). Remembered for the last few thousand series (the
    calibration evaluates the numbers of one run for many release thresholds).
    """
    h = np.ascontiguousarray(h, float)
    t = np.ascontiguousarray(t, float)
    return dict(_strain_rate(t.tobytes(), h.tobytes(), refine))


@functools.lru_cache(maxsize=4096)
def _strain_rate(t_bytes: bytes, h_bytes: bytes, refine: bool) -> tuple[tuple[str, float], ...]:
    t, h = np.frombuffer(t_bytes), np.frombuffer(h_bytes)
    h0 = float(h[0])
    t_max, h_max = peak(t, h, refine=refine)
    strain = (h_max - h0) / h0
    dt = t_max - float(t[0])
    s = strain / dt if dt > 0 else float("nan")
    return (("h0", h0), ("h_max", h_max), ("t_max", t_max), ("strain", strain), ("s", s))


def first_crossing_below(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """First time ``y`` falls to ``level`` or below (linear interpolation); NaN if never."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    below = np.nonzero(y <= level)[0]
    if len(below) == 0:
        return float("nan")
    j = int(below[0])
    if j == 0:
        return float(t[0])
    y0, y1 = y[j - 1], y[j]
    if y0 == y1:
        return float(t[j])
    return float(t[j - 1] + (level - y0) * (t[j] - t[j - 1]) / (y1 - y0))


def first_crossing_above(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """First time ``y`` rises to ``level`` or above (linear interpolation); NaN if never."""
    return first_crossing_below(t, -np.asarray(y, float), -level)


def release_time(t: np.ndarray, bound_total: np.ndarray, threshold: float) -> float:
    """``tau_total``: first time ``bound_total <= threshold * bound_total[0]``."""
    b = np.asarray(bound_total, float)
    if not (0.0 < threshold < 1.0):
        raise ValueError(f"threshold must lie in (0, 1), got {threshold}")
    if b[0] <= 0:
        return float("nan")
    return first_crossing_below(t, b, threshold * b[0])


def rise_time(t: np.ndarray, h: np.ndarray, fraction: float) -> float:
    """First time ``h - h0`` reaches ``fraction * (h_end - h0)`` (monotone rise)."""
    h = np.asarray(h, float)
    total = h[-1] - h[0]
    if total == 0:
        return float("nan")
    return first_crossing_above(t, (h - h[0]) / total, fraction)


def linear_fit(x: Sequence[float], y: Sequence[float]) -> dict[str, float]:
    """Least-squares line ``y = slope x + intercept`` and its coefficient of determination."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    keep = np.isfinite(x) & np.isfinite(y)
    x, y = x[keep], y[keep]
    if len(x) < 2:
        return {"slope": float("nan"), "intercept": float("nan"), "r2": float("nan"), "n": int(len(x))}
    slope, intercept = np.polyfit(x, y, 1)
    resid = y - (slope * x + intercept)
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(resid**2)) / ss_tot if ss_tot > 0 else 1.0
    return {"slope": float(slope), "intercept": float(intercept), "r2": r2, "n": int(len(x))}


def is_monotone(values: Sequence[float], increasing: bool = True, strict: bool = True) -> bool:
    v = np.asarray(values, float)
    if len(v) < 2 or not np.all(np.isfinite(v)):
        return False
    d = np.diff(v) if increasing else -np.diff(v)
    return bool(np.all(d > 0) if strict else np.all(d >= 0))


# ---------------------------------------------------------------------------- profiles
def cell_widths(Z: np.ndarray) -> np.ndarray:
    """Widths of cells with centres ``Z`` tiling [0, 1] (uniform or not)."""
    Z = np.asarray(Z, float)
    faces = np.empty(len(Z) + 1)
    faces[0] = 0.0
    faces[1:-1] = 0.5 * (Z[1:] + Z[:-1])
    faces[-1] = 1.0
    return np.diff(faces)


def gel_integral(Z: np.ndarray, field: np.ndarray) -> np.ndarray:
    """``int_0^1 field dZ`` by the midpoint rule; ``field`` is (N,) or (nt, N)."""
    return np.asarray(field, float) @ cell_widths(Z)


def body_forces(result: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """Height-averaged diffusiophoretic and elastic body forces f_DP(t), f_el(t)."""
    P = result["profiles"]
    return {
        "t": np.asarray(result["t"], float),
        "f_dp": gel_integral(P["Z"], P["diffusiophoretic_force"]),
        "f_el": gel_integral(P["Z"], P["elastic_force"]),
    }


def time_index(t: np.ndarray, when: float) -> int:
    """Index of the stored time closest to ``when``."""
    return int(np.argmin(np.abs(np.asarray(t, float) - when)))


def stored_index(t: np.ndarray, when: float) -> int | None:
    """Index of the stored time nearest ``when``, or None when ``when`` lies outside the simulated
    window [t_0, t_end] (a profile is never judged at a time of another window: t_end = 1e-6
    has no t = 0.1). Inside it, the nearest output time is at most half an output interval away."""
    t = np.asarray(t, float)
    if len(t) == 0 or not (t[0] - 1e-12 <= when <= t[-1] * (1 + 1e-9) + 1e-300):
        return None
    return time_index(t, when)


def profile_at(t: np.ndarray, field: np.ndarray, when: float) -> tuple[float, np.ndarray]:
    """Profile ``field[k]`` at the stored time closest to ``when``: (time used, profile)."""
    k = time_index(t, when)
    return float(np.asarray(t)[k]), np.asarray(field)[k]


def lab_heights(Z: np.ndarray, J: np.ndarray) -> np.ndarray:
    """Lab-frame heights z(Z) of the gel cell centres: z = int_0^Z J dZ'."""
    w = cell_widths(Z)
    J = np.asarray(J, float)
    return np.cumsum(J * w, axis=-1) - 0.5 * J * w


def agent_profile(result: Mapping[str, Any], when: float) -> dict[str, Any]:
    """True agent fraction phi0 across gel and supernatant at the stored time nearest ``when``.

    Gel: phi0 = Phi0 / J at lab heights z(Z); supernatant: the stored true fractions at
    ``z_supernatant``. Returns ``t, z, phi, z_gel, phi_gel, z_sup, phi_sup, h``.
    """
    P = result["profiles"]
    k = time_index(result["t"], when)
    J = P["J"][k]
    z_gel = lab_heights(P["Z"], J)
    phi_gel = P["free_copper"][k] / J
    z_sup = P["z_supernatant"][k]
    phi_sup = P["supernatant_copper"][k]
    return {
        "t": float(result["t"][k]), "h": float(result["h"][k]),
        "z_gel": z_gel, "phi_gel": phi_gel, "z_sup": z_sup, "phi_sup": phi_sup,
        "z": np.concatenate([z_gel, z_sup]), "phi": np.concatenate([phi_gel, phi_sup]),
    }


def nominal_profile(result: Mapping[str, Any], when: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Nominal agent fraction Phi0(Z) in the gel at the stored time nearest ``when``."""
    P = result["profiles"]
    k = time_index(result["t"], when)
    return float(result["t"][k]), P["Z"], P["free_copper"][k]


def linearity_deviation(z: np.ndarray, phi: np.ndarray, z_end: float, phi_in: float, phi_out: float) -> float:
    """max |phi - line| / |phi_in - phi_out| for the line from (0, phi_in) to (z_end, phi_out)."""
    z = np.asarray(z, float)
    line = phi_in + (phi_out - phi_in) * z / z_end
    scale = abs(phi_in - phi_out) or 1.0
    return float(np.max(np.abs(np.asarray(phi, float) - line)) / scale)


def relaxation_rate(t: np.ndarray, h: np.ndarray, t_start: float, upper: float = 0.7, lower: float = 0.2) -> float:
    """Exponential decay rate of ``h - h_end`` after ``t_start``.

    Fits log(h - h_end) linearly in t on the samples after ``t_start`` where the
    excess lies between ``lower`` and ``upper`` times its value at ``t_start``.
    Returns NaN when fewer than three samples qualify.
    """
    t = np.asarray(t, float)
    h = np.asarray(h, float)
    excess = h - h[-1]
    k0 = int(np.searchsorted(t, t_start))
    if k0 >= len(t) - 3:
        return float("nan")
    e0 = excess[k0]
    if e0 <= 0:
        return float("nan")
    sel = (t >= t_start) & (excess <= upper * e0) & (excess >= lower * e0)
    if sel.sum() < 3:
        return float("nan")
    slope = np.polyfit(t[sel], np.log(excess[sel]), 1)[0]
    return float(-slope)


def end_rate(t: np.ndarray, h: np.ndarray) -> tuple[float, float]:
    """(|dh/dt| over the last 10 % of the window, a least-squares slope; the largest |dh/dt| of
    the run, from differences of the stored heights). Their ratio says whether the run ends
    steady: a window too short to tell has a large one."""
    t, h = np.asarray(t, float), np.asarray(h, float)
    last = t >= t[0] + 0.9 * (t[-1] - t[0])
    if last.sum() < 2:
        last = slice(-2, None)
    end = abs(float(np.polyfit(t[last], h[last], 1)[0]))
    peak_rate = float(np.max(np.abs(np.diff(h) / np.diff(t)))) if len(t) > 1 else 0.0
    return end, peak_rate


def rise_exponent(t: np.ndarray, h: np.ndarray, lower: float = 0.1, upper: float = 0.9) -> float:
    """The exponent p of the swelling ``h - h0 ~ t^p``: a least-squares fit of log(h - h0)
    against log t over the rise, where h - h0 lies between ``lower`` and ``upper`` times
    h_max - h0 before t_max. Diffusive (poroelastic) swelling has p = 1/2 at early times;
    p > 1/2 is superdiffusive. NaN with fewer than three samples there."""
    t, h = np.asarray(t, float), np.asarray(h, float)
    m = strain_rate(t, h)
    rise = m["h_max"] - m["h0"]
    if not rise > 0:
        return float("nan")
    x = (h - m["h0"]) / rise
    sel = (t > t[0]) & (t <= m["t_max"]) & (x >= lower) & (x <= upper)
    if sel.sum() < 3:
        return float("nan")
    return float(np.polyfit(np.log(t[sel]), np.log(h[sel] - m["h0"]), 1)[0])


def leading_order_ratio(x: Sequence[float], y: Sequence[float]) -> float:
    """How far ``y(x)`` is from linear to leading order: a cubic fit about the midpoint of the
    range, y = a + b u + c u^2 + d u^3 with u = x - x_mid, and the size of the higher terms at
    the ends of the range against the linear one, (|c| w^2 + |d| w^3) / (|b| w), w the half-range.
    0 for a line (with any intercept); 0.25 for y = x^2 on [1, 3]. NaN with fewer than 5 points."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if len(x) < 5:
        return float("nan")
    mid, w = 0.5 * (x.max() + x.min()), 0.5 * (x.max() - x.min())
    d, c, b, _a = np.polyfit(x - mid, y, 3)
    if b == 0:
        return float("inf")
    return float((abs(c) * w**2 + abs(d) * w**3) / (abs(b) * w))


def convexity(Z: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """(how far ``y(Z)`` lies below its chord from the first to the last point, max over Z,
    relative to |y| at the first point; the share of interior points where the second
    difference is >= 0). A convex profile has both positive, a straight one (0, ...)."""
    Z, y = np.asarray(Z, float), np.asarray(y, float)
    chord = y[0] + (y[-1] - y[0]) * (Z - Z[0]) / (Z[-1] - Z[0])
    below = float(np.max(chord - y)) / (abs(float(y[0])) or 1.0)
    d2 = np.diff(y, 2) / (np.diff(Z)[1:] * np.diff(Z)[:-1])
    return below, float(np.mean(d2 >= -1e-12 * np.max(np.abs(d2)))) if len(d2) else float("nan")


def flow_speed(result: Mapping[str, Any]) -> np.ndarray:
    """Scenario 3 solvent flow speed U(t) (unitless; the engine's ``series/flow_speed``)."""
    return np.asarray(result["series"]["flow_speed"], float)


# ----------------------------------------------------------------------------- metrics
def case_metrics(result: Mapping[str, Any], analysis_cfg: Mapping[str, Any]) -> dict[str, Any]:
    """One row of scalar metrics for a case (or its failure)."""
    row: dict[str, Any] = {"case": result.get("case", ""), "status": result.get("status", STATUS_OK)}
    if not is_ok(result):
        row["reason"] = result.get("reason", "")
        return row
    row["reason"] = ""
    t, h = result["t"], result["h"]
    params = result["params"]
    sr = strain_rate(t, h)
    row.update(sr)
    row["h_end"] = float(h[-1])
    row["t_end"] = float(t[-1])
    row["model"] = params.get("model")
    row["scenario"] = params.get("scenario") if params.get("model") == "II" else None
    row["alpha"] = params.get("alpha")
    row["exclusion_radius_ratio"] = params.get("exclusion_radius_ratio")
    row["acid_fraction"] = params.get("acid_fraction")
    series = result["series"]
    if "bound_copper" in series and params.get("model") == "II":
        thr = float(analysis_cfg["release_threshold"])
        row["release_threshold"] = thr
        row["tau_total"] = release_time(t, series["bound_copper"], thr)
        for extra in analysis_cfg.get("release_thresholds_extra", []) or []:
            row[f"tau_total@{extra:.3g}"] = release_time(t, series["bound_copper"], float(extra))
        row["bound_copper_end"] = float(series["bound_copper"][-1])
    if params.get("model") == "I":
        frac = float(analysis_cfg.get("model1_rise_fraction", 0.9))
        t_rise = rise_time(t, h, frac)
        row["t_rise"] = t_rise
        row["strain_end"] = (float(h[-1]) - float(h[0])) / float(h[0])
        row["s_rise"] = row["strain_end"] / t_rise if t_rise and t_rise > 0 else float("nan")
        row["stored_fraction"] = (float(h[-1]) - sr["h0"]) / (sr["h_max"] - sr["h0"]) if sr["h_max"] > sr["h0"] else float("nan")
    if "parabolicity_margin" in series:
        row["min_parabolicity_margin"] = float(np.nanmin(series["parabolicity_margin"]))
    if "J" in result.get("profiles", {}):
        row["J_max"] = float(np.max(result["profiles"]["J"]))  # the engine's default cap (max_volume_change) is 10
    row["n_gel"] = params.get("n_gel")
    return row


def solver_timing(result: Mapping[str, Any]) -> dict[str, Any]:
    """The solver's work and wall-clock times of one result: measurements of the machine,
    kept apart from the metrics so that every results table is deterministic."""
    stats = result.get("solver_stats") or {} if is_ok(result) else {}
    return {"case": result.get("case", ""), "status": result.get("status", STATUS_OK),
            "steps": stats.get("steps"), "rhs_evaluations": stats.get("rhs_evaluations"),
            "jacobian_evaluations": stats.get("jacobian_evaluations"),
            "integrator_wall_s": stats.get("wall_time_s"), "controller_wall_s": stats.get("controller_wall_time_s")}


def tidy_series(result: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Long-format rows (case, t, h, phi_b_total, f_dp, f_el) of one successful result."""
    t = result["t"]
    forces = body_forces(result)
    bound = result["series"].get("bound_copper")
    rows = []
    for k in range(len(t)):
        rows.append({
            "case": result["case"], "t": float(t[k]), "h": float(result["h"][k]),
            "phi_b_total": float(bound[k]) if bound is not None and result["params"].get("model") == "II" else float("nan"),
            "f_dp": float(forces["f_dp"][k]), "f_el": float(forces["f_el"][k]),
        })
    return rows


def tidy_profiles(result: Mapping[str, Any], times: Iterable[float]) -> list[dict[str, Any]]:
    """Long-format rows (case, t_requested, t, Z, F_DP, strain_rate, J, Phi0, Phi_b) at ``times``."""
    P = result["profiles"]
    rows = []
    for when in times:
        k = time_index(result["t"], when)
        for i, Z in enumerate(P["Z"]):
            rows.append({
                "case": result["case"], "t_requested": float(when), "t": float(result["t"][k]), "Z": float(Z),
                "F_DP": float(P["diffusiophoretic_force"][k, i]), "strain_rate": float(P["strain_rate"][k, i]),
                "elastic_force": float(P["elastic_force"][k, i]), "J": float(P["J"][k, i]),
                "Phi0": float(P["free_copper"][k, i]),
                "Phi_b": float(P["bound_copper"][k, i]) if "bound_copper" in P else float("nan"),
            })
    return rows


def finite(x: Any) -> bool:
    try:
        return x is not None and math.isfinite(float(x))
    except (TypeError, ValueError):
        return False


def mass_drift(result: Mapping[str, Any]) -> dict[str, float]:
    """Largest relative drift of total copper and of acid (total minus net inflow).

    ``copper``: max_t |C(t) - C(0)| / C(0) with C = ``series/copper_total``, only where
    copper is closed in (Model II, and not Scenario 3 with the ``outflow`` top, where
    copper leaves untracked; Model I has fixed fractions at both ends, so it is open);
    ``acid``: the same for ``acid_total - acid_net_inflow``, relative to the largest
    acid amount present or delivered. NaN where the check does not apply.
    """
    out = {"copper": float("nan"), "acid": float("nan")}
    if not is_ok(result):
        return out
    s = result["series"]
    p = result.get("params", {})
    closed = p.get("model") == "II" and not (int(p.get("scenario", 1)) == 3 and p.get("outlet_condition") == "outflow")
    if closed and "copper_total" in s:
        c = np.asarray(s["copper_total"], float)
        if c[0] > 0:
            out["copper"] = float(np.max(np.abs(c - c[0])) / c[0])
    if "acid_total" in s:
        a = np.asarray(s["acid_total"], float)
        inflow = np.asarray(s.get("acid_net_inflow", np.zeros_like(a)), float)
        net = a - inflow
        scale = max(float(np.max(np.abs(a))), float(np.max(np.abs(inflow))))
        if scale > 1e-9:  # no acid at all (Scenario 3, 0 M): nothing to conserve
            out["acid"] = float(np.max(np.abs(net - net[0])) / scale)
    return out
