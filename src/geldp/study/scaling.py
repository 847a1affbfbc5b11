"""How the cost grows (``snakemake scaling``): one case, every solver, against the grid N (gel
and supernatant refined together) and against the time window; best of ``repeats``. Computed
here without file I/O; :mod:`geldp.pipeline.render` writes the tables and the figure."""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from typing import Any

from . import benchmarking as B
from .runs import run
from .workprecision import best_of

COLUMNS = ["case", "axis", "value", "solver", "status", "integrator_s", "total_s", "steps", "rhs", "jac", "reason"]


def runs(cfg: Mapping[str, Any], atol_ratio: float, say=print):
    """Every setting of config ``benchmark.scaling`` for every solver: a frame of ``COLUMNS``."""
    import pandas as pd

    from ..engine.cases import case_parameters

    warnings.simplefilter("ignore")
    case = cfg["case"]
    settings = B.scaling_settings(cfg, atol_ratio, case_parameters(case).t_end)
    rows = []
    for i, (axis, value, opts) in enumerate(settings, 1):
        for solver in cfg["solvers"]:
            options = B.scaling_options(cfg, opts, solver)
            best = best_of(lambda o=options: run(case, o).summary(), cfg["repeats"], long_s=5.0)
            rows.append({"case": case, "axis": axis, "value": value, "solver": solver, **best})
            say(f"[{i}/{len(settings)}] {axis}={value:g} {solver}: {best['status']}, integrator "
                f"{best.get('integrator_s', float('nan')):.3g} s, total {best['total_s']:.3g} s, "
                f"{best.get('steps', '')} steps")
    return pd.DataFrame([{k: r.get(k, "") for k in COLUMNS} for r in rows])


def summary(frame):
    """Per axis and solver: the log-log slope of the integrator time over the whole range and
    over its upper and lower halves, the time per step at the ends, and the first point where
    the local slope exceeds 1.5 (where the growth stops being close to linear)."""
    import pandas as pd

    out = []
    for (axis, solver), grp in frame.groupby(["axis", "solver"], sort=False):
        ok = grp[grp["status"] == "ok"].sort_values("value")
        x, y = ok["value"].to_numpy(float), ok["integrator_s"].to_numpy(float)
        half = len(x) // 2
        local = B.local_slopes(x, y)
        steep = [f"{x[i]:g} -> {x[i + 1]:g} (slope {s:.2f})" for i, s in enumerate(local) if s > 1.5]
        per_step = (ok["integrator_s"] / ok["steps"].astype(float)).to_numpy(float)
        out.append({"axis": axis, "solver": solver, "points ok": f"{len(ok)}/{len(grp)}",
                    "range": f"{x.min():g} ... {x.max():g}" if len(x) else "",
                    "slope (all)": B.loglog_slope(x, y), "slope (lower half)": B.loglog_slope(x[:half + 1], y[:half + 1]),
                    "slope (upper half)": B.loglog_slope(x[half:], y[half:]),
                    "integrator s at ends": f"{y[0]:.3g} / {y[-1]:.3g}" if len(y) else "",
                    "ms per step at ends": f"{1e3 * per_step[0]:.3g} / {1e3 * per_step[-1]:.3g}" if len(y) else "",
                    "steps at ends": f"{int(ok['steps'].iloc[0])} / {int(ok['steps'].iloc[-1])}" if len(y) else "",
                    "first steeper than 1.5": steep[0] if steep else "none"})
    return pd.DataFrame(out)
