"""Check the pipeline's configuration before any job runs, with one clear line per problem.

:func:`check_workflow_config` is the workflow's one check (workflow/rules/validate.smk, right
after ``configfile:``): every config file read strictly (duplicate keys), numbers given as text
on the command line parsed, no NaN or infinity, the schema with its defaults filled in
(:mod:`geldp.pipeline.config_schema`), the options the pipeline sets itself, and every option
set the pipeline and its studies will pass resolved by the engine itself
(:func:`geldp.engine.cases.case_parameters`), which also checks the cross-option rules.

``python -m geldp.pipeline.validation [CONFIG]`` checks a file.
"""

from __future__ import annotations

import math
import re
import sys
from pathlib import Path
from typing import Any, Mapping

import yaml

from ..engine.cases import case_parameters
from ..engine.parameters import OPTIONS, ParameterError, Parameters
from .config_schema import SCHEMA, ConfigError, full_schema, key_path, schema_at, validate, with_defaults

_SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


# ----------------------------------------------------------------------------- checks
def _plain(config: Mapping[str, Any]) -> dict[str, Any]:
    """The user's keys only (keys starting with '_' are set by the workflow itself)."""
    return {k: v for k, v in dict(config).items() if not str(k).startswith("_")}


def _coerce_options(values: Any) -> Any:
    """Engine option values given as strings (``snakemake --config`` passes nested values
    as text) parsed with the engine's own parser; what it cannot parse stays as it is,
    so the schema names the problem."""
    if not isinstance(values, Mapping):
        return values
    out = dict(values)
    for key, value in out.items():
        if isinstance(value, str) and key in OPTIONS and OPTIONS[key].kind is not str:
            try:
                out[key] = OPTIONS[key].parse(value)
            except ParameterError:
                pass
    return out


def _coerced(config: Mapping[str, Any]) -> dict[str, Any]:
    plain = _plain(config)
    if "overrides" in plain:
        plain["overrides"] = _coerce_options(plain["overrides"])
    if isinstance(plain.get("case_overrides"), Mapping):
        plain["case_overrides"] = {c: _coerce_options(v) for c, v in plain["case_overrides"].items()}
    if isinstance(plain.get("reading_options"), Mapping):
        plain["reading_options"] = {name: _coerced_reading(spec) for name, spec in plain["reading_options"].items()}
    return plain


def _coerced_reading(spec: Any) -> Any:
    if not isinstance(spec, Mapping):
        return spec
    out = dict(spec)
    if "overrides" in out:
        out["overrides"] = _coerce_options(out["overrides"])
    if isinstance(out.get("case_overrides"), Mapping):
        out["case_overrides"] = {c: _coerce_options(v) for c, v in out["case_overrides"].items()}
    return out


def check_schema(config: Mapping[str, Any], schema_path: str | Path = SCHEMA) -> None:
    """The schema, on a copy with engine options given as text parsed (the engine parses them)."""
    validate(_coerced(config), schema_path)


def check_engine_options(config: Mapping[str, Any], cases=None) -> None:
    """Resolve every option set the pipeline passes, with the engine's own checks: the
    configuration's overrides, then every case under every reading it runs."""
    from .readings import from_config

    glob = dict(config.get("overrides") or {})
    try:
        Parameters(glob)
    except ParameterError as err:
        raise ConfigError(f"config overrides: {err}") from None
    per_case = config.get("case_overrides") or {}
    for reading in from_config(config).values():
        names = list(dict.fromkeys([*(cases or []), *per_case, *reading.case_overrides]))
        for case in names:
            try:
                case_parameters(case, reading.options(case, config))
            except ParameterError as err:
                if case in per_case:
                    where, under = f"case_overrides.{case}", f" (reading {reading.name})"
                elif case in reading.case_overrides:
                    where, under = f"reading_options.{reading.name}.case_overrides.{case}", ""
                elif reading.overrides or reading.base != "default":
                    where, under = f"reading_options.{reading.name}", f" (case {case})"
                else:
                    where, under = "overrides", f" (case {case})"
                raise ConfigError(f"config {where}: {err}{under}") from None


def check_readings(config: Mapping[str, Any]) -> None:
    """Every reading config ``readings`` names is defined in ``reading_options``."""
    defined = config.get("reading_options") or {}
    for name in config.get("readings") or []:
        if name not in defined:
            known = ", ".join(defined) or "none"
            raise ConfigError(f"config readings: {name!r} is not defined in reading_options (defined: {known}; "
                              f"config/calibrated.yaml defines calibrated)")


def used_cases(config: Mapping[str, Any]) -> list[str]:
    out = []
    for spec in (config.get("figures") or {}).values():
        out += list(spec.get("cases", []))
        if spec.get("profile_case"):
            out.append(spec["profile_case"])
    return list(dict.fromkeys(out))


def check_finite(node: Any, path: tuple = ()) -> None:
    """No NaN or infinity anywhere: JSON schema bounds do not catch them (NaN compares false)."""
    if isinstance(node, Mapping):
        for key, value in node.items():
            if not str(key).startswith("_") or path:
                check_finite(value, (*path, key))
    elif isinstance(node, (list, tuple)):
        for i, value in enumerate(node):
            check_finite(value, (*path, i))
    elif isinstance(node, float) and not math.isfinite(node):
        raise ConfigError(f"config {key_path(path)}: {node!r} is not a finite number (allowed: a finite number)")


# engine options the pipeline sets itself, from what each figure and table reads
# (geldp.pipeline.runner.CONSUMERS)
PIPELINE_OPTIONS = {
    "profiles": "a simulation stores the profiles its figures and tables read",
    "store_trajectory": "a simulation stores the raw trajectory only where a figure or table reads it",
}


def check_pipeline_options(config: Mapping[str, Any]) -> None:
    """Refuse the options the pipeline sets itself, whatever their value (before the schema,
    whose message would only say the value's type is wrong)."""
    per_case = config.get("case_overrides")
    sets = [("overrides", config.get("overrides"))]
    sets += [(f"case_overrides.{c}", v) for c, v in per_case.items()] if isinstance(per_case, Mapping) else []
    readings = config.get("reading_options")
    for name, spec in (readings.items() if isinstance(readings, Mapping) else []):
        if isinstance(spec, Mapping):
            sets.append((f"reading_options.{name}.overrides", spec.get("overrides")))
            cases = spec.get("case_overrides")
            sets += ([(f"reading_options.{name}.case_overrides.{c}", v) for c, v in cases.items()]
                     if isinstance(cases, Mapping) else [])
    for where, values in sets:
        for key, hint in PIPELINE_OPTIONS.items():
            if isinstance(values, Mapping) and key in values:
                raise ConfigError(f"config {where}.{key}: set by the pipeline ({hint}, geldp.pipeline.runner."
                                  f"CONSUMERS; allowed: any engine option except {', '.join(PIPELINE_OPTIONS)})")


def _resolve(where: str, case: str, options: Mapping[str, Any]) -> None:
    try:
        case_parameters(case, dict(options))
    except ParameterError as err:
        raise ConfigError(f"config {where}: {err}") from None


# a name that is part of a file name: no separator, no leading dot, within NAME_MAX with a suffix
SAFE_FILE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.+=,-]{0,199}$")


def check_studies(config: Mapping[str, Any]) -> None:
    """Every run the stress map, the benchmark and scaling studies, the calibration's relaxed
    fit and the fidelity scans will make is resolved by the engine now, so a bad value fails
    here, not at job time."""
    stress = config.get("stress")
    if stress:
        from ..study.stress import stress_runs

        for run_id, run in stress_runs(stress.get("blocks") or {}).items():
            if not SAFE_FILE_NAME.match(run_id):
                raise ConfigError(f"config stress.blocks.{run['block']}: the run name {run_id!r} cannot be a file name "
                                  "(allowed: axis values of letters, digits and _ . + - = , and at most 200 characters)")
            _resolve(f"stress.blocks.{run['block']} (run {run_id})", run["case"],
                     {**run["options"], "max_wall_time": stress.get("max_wall_time", 5.0)})
    bench = config.get("benchmark")
    if bench:
        from ..study.benchmarking import planned_runs

        for where, case, options in planned_runs(bench):
            _resolve(where, case, options)
        explicit = bench["explicit"]
        if not explicit["dt_min"] <= explicit["dt_start"] <= explicit["window"]:
            raise ConfigError(f"config benchmark.explicit: dt_min {explicit['dt_min']:g} <= dt_start "
                              f"{explicit['dt_start']:g} <= window {explicit['window']:g} does not hold "
                              "(allowed: steps no longer than the window, the first no shorter than the last)")
        if bench["solvers"][0] != "cvode":
            raise ConfigError(f"config benchmark.solvers: {bench['solvers'][0]!r} first (allowed: cvode first, the "
                              "baseline of every ratio)")
        coarse, medium, fine = sorted(bench["gci"]["n_gel"])
        if abs(fine / medium - medium / coarse) > 1e-9 * fine / medium:
            raise ConfigError(f"config benchmark.gci.n_gel: {coarse}, {medium}, {fine} do not refine by one ratio "
                              "(allowed: three grids, each the last times the same factor, e.g. 64, 128, 256)")
    calibration = config.get("calibration")
    if calibration:
        from ..study.calibration.targets import reading_options

        for reading in calibration.get("readings") or []:
            relaxed = {**reading_options(reading), "mixing_prefactor": calibration.get("m_max_relaxed", 64000.0)}
            for case in ("s1_1M", "s2_R3.00", "s3_5M"):
                _resolve(f"calibration.m_max_relaxed (reading {reading}, case {case})", case, relaxed)
    sens = config.get("sensitivity")
    if sens:
        from ..study.fidelity import CHOICES
        from ..study.scans import scan_cases

        limits = dict(sens.get("limits") or {})
        for reading in sens.get("readings") or []:
            for case in sens.get("cases") or used_cases(config):
                _resolve(f"sensitivity (reading {reading}, case {case})", case, {**CHOICES[reading].overrides, **limits})
        for name, scan in (sens.get("scans") or {}).items():
            if str(scan["option"]).startswith("analysis."):
                bad = [v for v in scan["values"] if not 0 < v < 1]
                if bad:
                    raise ConfigError(f"config sensitivity.scans.{name}.values: {bad[0]!r} is out of range "
                                      "(allowed: a release threshold between 0 and 1, exclusive)")
                continue
            base = dict(CHOICES[scan.get("base", "default")].overrides)
            cases = sorted({c for t in scan["targets"] for c in scan_cases(t)})
            for value in scan["values"]:
                for case in cases:
                    _resolve(f"sensitivity.scans.{name}.values ({scan['option']}={value!r}, case {case})", case,
                             {**base, **limits, scan["option"]: value})


def check_yaml_file(path: str | Path) -> dict[str, Any]:
    """Load a configuration file strictly: one line for a duplicate key (YAML would keep the
    last value silently) or a top level that is not a mapping."""
    try:
        text = Path(path).read_text()
    except (OSError, UnicodeDecodeError) as err:
        why = err.strerror if isinstance(err, OSError) and err.strerror else str(err)
        raise ConfigError(f"config file {path}: cannot be read ({why})") from None

    class StrictLoader(_SafeLoader):
        pass

    def construct_mapping(loader, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            key = loader.construct_object(key_node, deep=deep)
            if key in seen:
                raise ConfigError(f"config file {path}, line {key_node.start_mark.line + 1}: duplicate key {key!r} "
                                  f"(first at line {seen[key] + 1}; YAML would silently keep the last value)")
            seen[key] = key_node.start_mark.line
        return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)

    StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, construct_mapping)
    try:
        data = yaml.load(text, Loader=StrictLoader)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f", line {mark.line + 1}" if mark is not None else ""
        raise ConfigError(f"config file {path}{where}: not valid YAML ({getattr(err, 'problem', err)})") from None
    if data is None:
        return {}
    if not isinstance(data, Mapping):
        raise ConfigError(f"config file {path}: the top level is a {type(data).__name__}, not a mapping of keys "
                          "(allowed: key: value entries, see config/config.yaml)")
    return dict(data)


def apply_defaults(config: dict, schema_path: str | Path = SCHEMA) -> dict:
    """Fill in the schema's ``default`` values (in place), as Snakemake's
    ``validate(..., set_default=True)`` would (jsonschema's recipe; problems are the check's)."""
    import jsonschema

    root = full_schema(schema_path)
    for _ in with_defaults(jsonschema.Draft202012Validator)(root).iter_errors(config):
        pass
    return config


def coerce_text(config: dict, schema_path: str | Path) -> dict:
    """Numbers and booleans given as text where the schema wants them, parsed (in place).

    ``snakemake --config key="{a: {b: 1}}"`` reads nested values as strings ('1'), in lists
    too (``[0.05, 0.2]``: ['0.05', '0.2']); text that does not parse stays as it is (and the
    schema check names it)."""
    root = full_schema(schema_path)

    def parse(value: str, kinds: set):
        text = value.strip()
        if "boolean" in kinds and text.lower() in ("true", "false"):
            return text.lower() == "true"
        if "integer" in kinds:
            try:
                return int(text)
            except ValueError:
                pass
        if "number" in kinds:
            try:
                return float(text)
            except ValueError:
                pass
        return value

    def convert(value: Any, schema: Mapping[str, Any]) -> Any:
        schema = schema_at(root, schema)
        kinds = schema.get("type")
        kinds = {kinds} if isinstance(kinds, str) else set(kinds or ())
        if isinstance(value, str) and kinds & {"integer", "number", "boolean"}:
            return parse(value, kinds)
        if isinstance(value, dict):
            props = schema.get("properties") or {}
            for key, item in value.items():
                sub = props.get(key, schema.get("additionalProperties"))
                if isinstance(sub, Mapping):
                    value[key] = convert(item, sub)
        elif isinstance(value, list) and isinstance(schema.get("items"), Mapping):  # inside lists too
            value[:] = [convert(item, schema["items"]) for item in value]
        return value

    convert(config, root)
    return config


def check_workflow_config(config: dict, files, schema_path: str | Path = SCHEMA) -> dict:
    """The workflow's one configuration check (workflow/rules/validate.smk): every config file
    read strictly, numbers given as text on the command line parsed (:func:`coerce_text`),
    then :func:`check_config`, then the schema's defaults filled in (in place)."""
    for path in files:
        check_yaml_file(path)
    coerce_text(config, schema_path)
    check_config(config, schema_path)
    return apply_defaults(config, schema_path)


def check_figure_cases(config: Mapping[str, Any]) -> None:
    """Every case a figure is given is of the kind it draws (geldp.report.Figure.kind): one
    line before any job, not a simulation run for a figure that cannot draw it."""
    from ..engine.cases import CASES
    from ..report import FIGURES

    for label, spec in (config.get("figures") or {}).items():
        figure = FIGURES[label]
        for key in ("cases", "profile_case"):
            given = spec.get(key)
            given = [given] if isinstance(given, str) else list(given or [])
            bad = [c for c in given if c in CASES and CASES[c].kind != figure.kind]
            if bad:
                raise ConfigError(f"config figures.{label}.{key}: {bad[0]!r} is a {CASES[bad[0]].kind} case; "
                                  f"{label} draws {figure.kind} cases")


def check_config(config: Mapping[str, Any], schema_path: str | Path = SCHEMA) -> None:
    """Raise :class:`ConfigError` (one line) for the first problem in ``config``."""
    if not isinstance(config, Mapping):
        raise ConfigError(f"config: the top level is a {type(config).__name__}, not a mapping of keys")
    check_finite(_plain(config))
    check_pipeline_options(config)
    check_schema(config, schema_path)
    import copy

    filled = apply_defaults(copy.deepcopy(_coerced(config)), schema_path)
    check_readings(filled)
    check_figure_cases(filled)
    check_engine_options(filled, used_cases(filled))
    check_studies(config)


def merged_files(paths) -> dict[str, Any]:
    """Config files read strictly and merged as Snakemake merges them (a later file's mappings
    update the earlier ones' key by key; any other value replaces)."""
    def update(into: dict, new: Mapping) -> dict:
        for key, value in new.items():
            if isinstance(value, Mapping) and isinstance(into.get(key), Mapping):
                into[key] = update(dict(into[key]), value)
            else:
                into[key] = value
        return into

    config: dict[str, Any] = {}
    for path in paths:
        config = update(config, check_yaml_file(path))
    return config


# the files the Snakefile reads, in its order
WORKFLOW_FILES = ["config/config.yaml", "config/calibrated.yaml"]


def main(argv: list[str] | None = None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python -m geldp.pipeline.validation", description=__doc__.split("\n\n")[0])
    p.add_argument("config", nargs="*", default=WORKFLOW_FILES,
                   help="config files, merged in this order (default: the Snakefile's)")
    p.add_argument("--schema-file", default=str(SCHEMA))
    args = p.parse_args(argv)
    try:
        config = merged_files(args.config)
        check_config(config, args.schema_file)
    except ConfigError as err:
        print(err, file=sys.stderr)
        return 2
    print(f"{', '.join(args.config)}: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
