"""The stability stress map (``snakemake stress``): blocks of option sweeps (the cartesian
product of a block's ``axes`` on top of its ``set``, from a base case), each run with a
wall-clock budget and classified as ok or by the engine's failure class, with its evidence.
Computed here without file I/O; :mod:`geldp.pipeline.render` writes the map.
"""

from __future__ import annotations

import itertools
import os
import platform
import time
from collections.abc import Mapping
from typing import Any

# outcome classes of the stress map: ok plus the engine's SimulationError.category values
CLASSES = ("ok", "ill-posed", "step-size collapse", "unphysical state", "out of time")
COLUMNS = ["block", "case", "class", "cause", "t_fail", "evidence", "wall_s", "steps", "h_max", "options"]


def _fmt(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def stress_runs(blocks: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """run id -> {block, case, options} for blocks {name: {case, set?, axes: {opt: [values]}}}.

    Each block is the cartesian product of its axes on top of its fixed ``set`` options.
    Ids are ``<block>__<opt>=<value>__...`` (stable under reordering of other blocks)."""
    runs: dict[str, dict[str, Any]] = {}
    for name, block in blocks.items():
        axes = dict(block.get("axes") or {})
        keys = list(axes)
        for combo in itertools.product(*(axes[k] for k in keys)) if keys else [()]:
            opts = dict(block.get("set") or {})
            opts.update(zip(keys, combo, strict=True))
            rid = "__".join([name] + [f"{k}={_fmt(v)}" for k, v in zip(keys, combo, strict=True)])
            if rid in runs:
                raise ValueError(f"stress: duplicate run {rid!r}")
            runs[rid] = {"block": name, "case": block["case"], "options": opts,
                         "axes": {k: v for k, v in zip(keys, combo, strict=True)}}
    return runs


def option_sets(options: Mapping[str, Any]) -> list[str]:
    """KEY=VALUE strings (the CLI's --set) of an option dict, sorted."""
    return [f"{k}={_fmt(v)}" for k, v in sorted(options.items())]


def classify(summary: Mapping[str, Any]) -> dict[str, Any]:
    """Class and evidence of one run summary (``status``, ``category``, ``cause``, ``t_fail``,
    ``reason`` as returned by the pipeline's run_case).

    ``ok`` for a successful run; otherwise the engine's category (one of :data:`CLASSES`);
    an unknown category is kept verbatim (and flagged by ``known`` = False)."""
    if summary.get("status", "ok") == "ok":
        return {"class": "ok", "known": True, "cause": "", "t_fail": float("nan"), "evidence": ""}
    cat = str(summary.get("category") or "unknown")
    reason = str(summary.get("reason", "")).splitlines()[0] if summary.get("reason") else ""
    return {"class": cat, "known": cat in CLASSES, "cause": str(summary.get("cause", "")),
            "t_fail": float(summary.get("t_fail", float("nan"))), "evidence": reason}


def run_one(run_id: str, spec: Mapping[str, Any], max_wall_time: float) -> dict[str, Any]:
    """One run of the map (``spec``: an entry of :func:`stress_runs`) without a result file:
    its class, evidence and cost."""
    from ..engine.parameters import parse_assignments
    from .runs import run

    sets = option_sets({**spec["options"], "max_wall_time": max_wall_time})
    t0 = time.perf_counter()
    outcome = run(spec["case"], parse_assignments(sets))
    summary: dict[str, Any] = {"status": "ok", "category": "ok", "cause": "", "t_fail": float("nan"), "reason": ""}
    h = None
    if outcome.ok:
        h = outcome.result.h
    else:
        err = outcome.error
        summary.update(status="failed", category=err.category, cause=str(err.cause),
                       t_fail=float("nan") if err.t is None else float(err.t), reason=f"{err}")
    stats = outcome.result.stats if outcome.ok else {}
    return {"id": run_id, "block": spec["block"], "case": spec["case"], "axes": spec["axes"], "options": spec["options"],
            "sets": sets, **classify(summary), "reason": summary["reason"], "wall_s": time.perf_counter() - t0,
            "integrator_s": outcome.timing.get("integrator_s"), "steps": stats.get("steps"),
            "h_max": float(max(h)) if h is not None else None, "h_end": float(h[-1]) if h is not None else None}


def table(runs: list[Mapping[str, Any]], max_wall_time: float):
    """(the map as a frame, one row per run, the counts per class, the one-line head)."""
    import pandas as pd

    rows = []
    for r in runs:
        flat = {"id": r["id"], "block": r["block"], "case": r["case"], "class": r["class"], "cause": r["cause"],
                "t_fail": r["t_fail"], "wall_s": r["wall_s"], "integrator_s": r["integrator_s"], "steps": r["steps"],
                "h_max": r["h_max"], "evidence": r["evidence"], "options": " ".join(r["sets"])}
        flat.update(r["axes"])
        rows.append(flat)
    df = pd.DataFrame(rows)
    when = f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores; {time.strftime('%Y-%m-%d %H:%M %Z')}"
    counts = df["class"].value_counts().to_dict()
    head = (f"{len(df)} runs, wall-clock budget {max_wall_time:g} s each; "
            + ", ".join(f"{k}: {v}" for k, v in counts.items()) + f". Machine: {when}.")
    return df, counts, head, when
