"""The readings the pipeline runs side by side (config ``readings``, ``reading_options``).

A *reading* of the paper is one complete choice at its open points, run as a set of engine
options on top of the engine defaults: ``physical`` (the engine's defaults), ``calibrated``
(the constants the joint calibration fitted to the paper's numbers, config/calibrated.yaml)
and ``as_printed`` (the literal text everywhere). Each one's results live under
``results/readings/<name>/``; no file of one reading is written by another.

The options of a case under a reading, later ones winning:

1. ``base``: discrete readings of the fidelity registry (:data:`geldp.study.fidelity.READINGS`),
   joined by ``+``;
2. the reading's ``overrides``, then its ``case_overrides`` of that case (e.g. a finer grid
   where the reading needs one to meet the accuracy target, docs/readings.md);
3. the configuration's ``overrides`` and ``case_overrides``, which apply to every reading.

A reading's ``analysis`` keys replace the configuration's (the calibrated release threshold).
``fitted`` says what was fitted to the paper's numbers (the calibrated reading): ``numbers``,
whether the reading was fitted to the claims registry's ``fit=True`` numbers (its headline marks
them *fitted*, not reproduced), and ``options``, the engine options and analysis keys whose
values are fitted constants.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Reading:
    name: str
    label: str
    description: str = ""
    base: str = "default"
    overrides: dict[str, Any] = field(default_factory=dict)
    case_overrides: dict[str, dict[str, Any]] = field(default_factory=dict)
    analysis: dict[str, Any] = field(default_factory=dict)
    fitted_numbers: bool = False
    fitted_options: tuple[str, ...] = ()

    def options(self, case: str | None, config: Mapping[str, Any]) -> dict[str, Any]:
        """The engine options of ``case`` (None: the parameter estimation) under this reading."""
        from ..study.fidelity import composed_overrides

        merged = composed_overrides(self.base)
        merged.update(self.overrides)
        if case is not None:
            merged.update(self.case_overrides.get(case) or {})
        merged.update(config.get("overrides") or {})
        if case is not None:
            merged.update((config.get("case_overrides") or {}).get(case) or {})
        return merged

    def analysis_config(self, config: Mapping[str, Any]) -> dict[str, Any]:
        """The configuration's ``analysis`` section with this reading's keys replacing its own."""
        return {**dict(config["analysis"]), **self.analysis}


def from_config(config: Mapping[str, Any]) -> dict[str, Reading]:
    """The readings config ``readings`` names, in its order (the first is the default
    reading), each defined by its ``reading_options`` entry."""
    defined = config.get("reading_options") or {}
    out = {}
    for name in config["readings"]:
        spec = dict(defined[name])
        out[name] = Reading(name=name, label=spec.get("label", name), description=spec.get("description", ""),
                            base=spec.get("base", "default"), overrides=dict(spec.get("overrides") or {}),
                            case_overrides={c: dict(v or {}) for c, v in (spec.get("case_overrides") or {}).items()},
                            analysis=dict(spec.get("analysis") or {}),
                            fitted_numbers=bool((spec.get("fitted") or {}).get("numbers", False)),
                            fitted_options=tuple((spec.get("fitted") or {}).get("options") or ()))
    return out


def assignments(options: Mapping[str, Any]) -> list[str]:
    """Sorted ``KEY=VALUE`` strings of ``options`` (the form of ``geldp simulate --set``)."""
    return [f"{k}={'true' if v is True else 'false' if v is False else v}" for k, v in sorted(options.items())]


def grid_of(params: Mapping[str, Any]) -> str:
    """A case's grid as the report shows it: gel cells / supernatant cells."""
    return f"{params.get('n_gel')}/{params.get('n_supernatant')}"


def grid_summary(plan: Mapping[str, Mapping[str, Any]]) -> str:
    """The grids of a reading's cases (``plan``: case -> planned identity), most common first:
    e.g. ``32/96 (s2_R2.25, s2_R2.50: 128/384)``."""
    by_grid: dict[str, list[str]] = {}
    for case, identity in plan.items():
        by_grid.setdefault(grid_of(identity["params"]), []).append(case)
    if not by_grid:
        return ""
    order = sorted(by_grid, key=lambda g: -len(by_grid[g]))
    main, rest = order[0], order[1:]
    return main + "".join(f" ({', '.join(by_grid[g])}: {g})" for g in rest)


def choice_values(reading: Reading, config: Mapping[str, Any]) -> dict[str, Any]:
    """Every resolved engine option of ``reading`` (its parameter estimation's options) and its
    analysis keys: what the readings' choices table (:func:`geldp.study.fidelity.reading_choices`)
    shows at each open point."""
    from ..engine.parameters import Parameters

    return {**Parameters(dict(reading.options(None, config))).as_dict(), **reading.analysis_config(config)}


def default_values(config: Mapping[str, Any]) -> dict[str, Any]:
    """The engine's default options and the configuration's analysis keys."""
    from ..engine.parameters import Parameters

    return {**Parameters().as_dict(), **dict(config["analysis"])}
