"""Check the pipeline's configuration before any job runs, with one clear line per problem.

The static structure (keys, types, ranges) is ``workflow/schemas/config.schema.yaml``.
Two parts of it are generated here from the engine, so that no range is written twice:

* ``definitions.option_values``: one property per engine option
  (:data:`geldp.parameters.OPTIONS`: type, range, allowed values), no other keys;
* ``definitions.case_name``: the names in :data:`geldp.cases.CASES`.

After the schema, every option set the pipeline will pass (global ``overrides``, then each
case's ``case_overrides``) is resolved by the engine itself
(:func:`geldp.cases.case_parameters`), which also checks the cross-option rules (e.g. the
solid fraction below ``initial_height``).

>>> check_config(config, "workflow/schemas/config.schema.yaml")   # raises ConfigError

``python -m geldp.validation [CONFIG]`` checks a file; ``--schema`` prints the full schema.
"""

from __future__ import annotations

import copy
import json
import math
import re
import sys
import unicodedata
from pathlib import Path
from typing import Any, Mapping

import yaml

from ..engine.cases import CASES, case_parameters
from ..engine.parameters import OPTIONS, PROFILE_NAMES, Option, ParameterError, Parameters


class ConfigError(ValueError):
    """A bad pipeline configuration; ``str()`` is one line naming the key and what is allowed."""


# ----------------------------------------------------------------------------- schema
def _option_schema(opt: Option) -> dict[str, Any]:
    """JSON schema of one engine option, derived from its registry entry."""
    allowed = opt.describe_range()
    if opt.kind in (int, float) and opt.choices is None:
        kind = "integer" if opt.kind is int else "number"
        allowed = kind if allowed == "any" else f"{kind} {allowed}"
    if opt.default is None:  # estimated when absent ('auto')
        allowed += ", or auto"
    s: dict[str, Any] = {"description": opt.meaning, "x-allowed": allowed}
    if opt.choices is not None:
        s["enum"] = list(opt.choices)
    elif opt.kind is bool:
        s["type"] = "boolean"
    elif opt.kind in (int, float):
        s["type"] = "integer" if opt.kind is int else "number"
        if opt.low is not None:
            s["exclusiveMinimum" if opt.low_open else "minimum"] = opt.low
        if opt.high is not None:
            s["maximum"] = opt.high
    else:
        s["type"] = "string"
    if opt.default is None:
        s = {"description": s.pop("description"), "x-allowed": s.pop("x-allowed"),
             "anyOf": [s, {"enum": ["auto"]}]}
    return s


def option_values_schema() -> dict[str, Any]:
    return {
        "description": "geldp engine options (`geldp options`); generated from geldp.parameters.OPTIONS",
        "type": "object",
        "additionalProperties": False,
        "x-allowed-keys": "an engine option (see 'geldp options')",
        "properties": {key: _option_schema(opt) for key, opt in OPTIONS.items()},
    }


# libyaml's parser where PyYAML was built with it (PyPI wheels are): 8x faster than the
# pure-Python one, which took 0.3 s of every Snakemake start for the schema and config
_SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_SCHEMAS: dict[tuple, dict[str, Any]] = {}


def full_schema(schema_path: str | Path) -> dict[str, Any]:
    """The static schema file with the engine-generated definitions filled in.

    Built once per process and file version (the configuration check needs it three
    times per Snakemake start); the result is shared: read it, do not modify it."""
    path = Path(schema_path)
    stat = path.stat()
    key = (str(path.resolve()), stat.st_mtime_ns, stat.st_size)
    if key not in _SCHEMAS:
        _SCHEMAS[key] = _build_full_schema(path)
    return _SCHEMAS[key]


def _build_full_schema(path: Path) -> dict[str, Any]:
    schema = yaml.load(path.read_text(), Loader=_SafeLoader)
    defs = schema.setdefault("definitions", {})
    defs["option_values"] = option_values_schema()
    defs["case_name"] = {
        "type": "string",
        "enum": list(CASES),
        "x-allowed": "a case name (see 'geldp cases --all')",
    }
    defs["option_name"] = {"type": "string", "enum": list(OPTIONS), "x-allowed": "an engine option (see 'geldp options')"}
    defs["profile_name"] = {"type": "string", "enum": list(PROFILE_NAMES),
                            "x-allowed": "one of " + ", ".join(PROFILE_NAMES)}
    from ..study.claims import scan_targets
    from ..study.fidelity import READINGS

    defs["reading_name"] = {"type": "string", "enum": list(READINGS),
                            "x-allowed": "a reading of geldp.study.fidelity.READINGS: " + ", ".join(READINGS)}
    names = "|".join(re.escape(r) for r in READINGS)
    defs["reading_combination"] = {"type": "string", "pattern": f"^({names})(\\+({names}))*$",
                                   "x-allowed": "reading names of geldp.study.fidelity.READINGS joined by '+': "
                                                + ", ".join(READINGS)}
    targets = scan_targets()
    defs["scan_target"] = {"type": "string", "enum": targets, "x-allowed": "one of " + ", ".join(targets)}
    window = _option_schema(OPTIONS["t_end"])
    window["description"] = "a time window t/tau (the range of the engine option t_end)"
    defs["window"] = window
    return schema


# ----------------------------------------------------------------------------- messages
def _name(part) -> str:
    """A key as it is shown in a one-line message: as written, or quoted when it holds
    characters that would break the line or hide text (control, invisible formatting)."""
    text = str(part)
    plain = text.isprintable() and not any(unicodedata.category(c) == "Cf" for c in text)
    return text if plain and text.strip() == text and text else repr(text)


def _key_path(path) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{_name(part)}" if out else _name(part))
    return out or "(top level)"


def _range_text(schema: Mapping[str, Any]) -> str:
    if "x-allowed" in schema:
        return str(schema["x-allowed"])
    if "enum" in schema:
        return "one of " + ", ".join(map(str, schema["enum"]))
    parts = []
    if "exclusiveMinimum" in schema:
        parts.append(f"> {schema['exclusiveMinimum']}")
    if "minimum" in schema:
        parts.append(f">= {schema['minimum']}")
    if "exclusiveMaximum" in schema:
        parts.append(f"< {schema['exclusiveMaximum']}")
    if "maximum" in schema:
        parts.append(f"<= {schema['maximum']}")
    text = " and ".join(parts)
    if "type" in schema:
        kind = schema["type"] if isinstance(schema["type"], str) else "/".join(schema["type"])
        text = f"{kind} {text}".strip()
    return text or "see workflow/schemas/config.schema.yaml"


def _schema_at(root: Mapping[str, Any], schema: Mapping[str, Any]) -> Mapping[str, Any]:
    """Follow a local ``$ref`` (one level is all the file uses)."""
    ref = schema.get("$ref") if isinstance(schema, Mapping) else None
    if ref and ref.startswith("#/"):
        node: Any = root
        for part in ref[2:].split("/"):
            node = node[part]
        return node
    return schema


def _message(err, root) -> str:
    """One line for a jsonschema ValidationError: the key, the problem, what is allowed."""
    v = err.validator
    where = _key_path(err.absolute_path)
    schema = _schema_at(root, err.schema)
    if err.parent is not None and err.parent.validator == "anyOf":  # an 'auto'-able option
        schema = err.parent.schema
    if v == "additionalProperties":
        props = schema.get("properties", {})
        extra = [k for k in err.instance if k not in props]
        key = _name(extra[0]) if extra else "?"
        allowed = schema.get("x-allowed-keys") or ("one of " + ", ".join(props) if props else "none")
        name = f"{where}.{key}" if err.absolute_path else key
        return f"config {name}: unknown key (allowed: {allowed})"
    if v == "required":
        missing = [_name(k) for k in err.validator_value if k not in err.instance]
        name = f"{where}.{missing[0]}" if err.absolute_path else missing[0]
        return f"config {name}: required key missing"
    if v in ("minItems",):
        return f"config {where}: empty list (at least {err.validator_value} entry required)"
    if "anyOf" in schema and "x-allowed" not in schema:  # e.g. a window or null: every branch
        schema = {"x-allowed": " or ".join(_range_text(_schema_at(root, b)) if "type" in b or "$ref" in b
                                            else _range_text(b) for b in schema["anyOf"])}
    if v in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
        return f"config {where}: {err.instance!r} is out of range (allowed: {_range_text(schema)})"
    if v == "enum":
        return f"config {where}: {err.instance!r} is not allowed (allowed: {_range_text(schema)})"
    if v == "type":
        return (f"config {where}: {err.instance!r} has the wrong type "
                f"(allowed: {_range_text(schema)})")
    if v == "anyOf":
        # an 'auto'-able option: report against the numeric branch
        sub = schema.get("anyOf", [{}])[0]
        return f"config {where}: {err.instance!r} is not allowed (allowed: {_range_text(schema) or _range_text(sub)})"
    if v == "propertyNames":
        return f"config {where}: unknown name {err.instance!r} (allowed: {_range_text(_schema_at(root, err.validator_value))})"
    if v in ("pattern", "maxLength", "minLength"):
        return f"config {where}: {err.instance!r} is not allowed (allowed: {_range_text(schema)})"
    return f"config {where}: {err.message}"


def _first_error(validator, config, root):
    import jsonschema

    errors = list(validator.iter_errors(config))
    if not errors:
        return None
    # the deepest error is the most specific; anyOf branches are reported by their parent
    err = jsonschema.exceptions.best_match(errors)
    while err.context:
        inner = jsonschema.exceptions.best_match(err.context)
        if err.validator == "anyOf" and inner.validator in ("type", "enum", "minimum", "maximum",
                                                              "exclusiveMinimum", "exclusiveMaximum"):
            break
        err = inner
    return err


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
    return plain


def check_schema(config: Mapping[str, Any], schema_path: str | Path) -> None:
    import jsonschema

    root = full_schema(schema_path)
    validator = jsonschema.Draft202012Validator(root)
    err = _first_error(validator, _coerced(config), root)
    if err is not None:
        raise ConfigError(_message(err, root))


def check_engine_options(config: Mapping[str, Any], cases=None) -> None:
    """Resolve every option set the pipeline passes, with the engine's own checks."""
    glob = dict(config.get("overrides") or {})
    try:
        Parameters(glob)
    except ParameterError as err:
        raise ConfigError(f"config overrides: {err}") from None
    per_case = config.get("case_overrides") or {}
    names = list(dict.fromkeys([*(cases or []), *per_case]))
    for case in names:
        merged = dict(glob)
        merged.update(per_case.get(case) or {})
        try:
            case_parameters(case, merged)
        except ParameterError as err:
            where = f"case_overrides.{case}" if case in per_case else f"overrides (case {case})"
            raise ConfigError(f"config {where}: {err}") from None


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
        raise ConfigError(f"config {_key_path(path)}: {node!r} is not a finite number (allowed: a finite number)")


# engine options the pipeline sets itself, from `consumers` (what each figure and table reads)
PIPELINE_OPTIONS = {
    "profiles": "declare the profiles a figure or table reads in consumers.<name>.profiles",
    "store_trajectory": "set consumers.<name>.trajectory: true",
}


def check_pipeline_options(config: Mapping[str, Any]) -> None:
    sets = [("overrides", config.get("overrides") or {})]
    sets += [(f"case_overrides.{c}", v or {}) for c, v in (config.get("case_overrides") or {}).items()]
    for where, values in sets:
        for key, hint in PIPELINE_OPTIONS.items():
            if key in values:
                raise ConfigError(f"config {where}.{key}: set by the pipeline from `consumers` ({hint}; "
                                  f"allowed: any engine option except {', '.join(PIPELINE_OPTIONS)})")


def check_consumers(config: Mapping[str, Any]) -> None:
    figures = config.get("figures") or {}
    for name, spec in (config.get("consumers") or {}).items():
        sel = (spec or {}).get("cases")
        if sel is None and name not in figures:
            raise ConfigError(f"config consumers.{name}.cases: required unless {name!r} is a figure "
                              f"(allowed: all, a case list, figures.<figure>.<key>)")
        if isinstance(sel, str) and sel != "all":
            _, fig, key = sel.split(".")
            if fig not in figures or key not in (figures[fig] or {}):
                raise ConfigError(f"config consumers.{name}.cases: {sel!r} names no figure entry "
                                  f"(allowed: all, a case list, figures.<figure>.<key> of config figures)")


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
        from ..study.benchmarking import stress_runs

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
    calibration = config.get("calibration")
    if calibration:
        from ..study.calibration import reading_options

        for reading in calibration.get("readings") or []:
            relaxed = {**reading_options(reading), "mixing_prefactor": calibration.get("m_max_relaxed", 64000.0)}
            for case in ("s1_1M", "s2_R3.00", "s3_5M"):
                _resolve(f"calibration.m_max_relaxed (reading {reading}, case {case})", case, relaxed)
    sens = config.get("sensitivity")
    if sens:
        from ..study.fidelity import READINGS
        from ..study.scans import scan_cases

        limits = dict(sens.get("limits") or {})
        for reading in sens.get("readings") or []:
            for case in sens.get("cases") or used_cases(config):
                _resolve(f"sensitivity (reading {reading}, case {case})", case, {**READINGS[reading].overrides, **limits})
        for name, scan in (sens.get("scans") or {}).items():
            if str(scan["option"]).startswith("analysis."):
                bad = [v for v in scan["values"] if not 0 < v < 1]
                if bad:
                    raise ConfigError(f"config sensitivity.scans.{name}.values: {bad[0]!r} is out of range "
                                      "(allowed: a release threshold between 0 and 1, exclusive)")
                continue
            base = dict(READINGS[scan.get("base", "default")].overrides)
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


def apply_defaults(config: dict, schema_path: str | Path) -> dict:
    """Fill in the schema's ``default`` values (in place, recursively through ``properties``
    and ``$ref``s), as Snakemake's ``validate(..., set_default=True)`` would."""
    root = full_schema(schema_path)

    def fill(node: Any, schema: Mapping[str, Any]) -> None:
        schema = _schema_at(root, schema)
        if not isinstance(node, dict):
            return
        for key, raw in (schema.get("properties") or {}).items():
            sub = _schema_at(root, raw)
            default = raw.get("default", sub.get("default"))
            if key not in node and default is not None:
                node[key] = copy.deepcopy(default)
            if key in node:
                fill(node[key], sub)
        extra = schema.get("additionalProperties")
        if isinstance(extra, Mapping):
            for key, value in node.items():
                if key not in (schema.get("properties") or {}):
                    fill(value, extra)

    fill(config, root)
    return config


def coerce_text(config: dict, schema_path: str | Path) -> dict:
    """Numbers and booleans given as text where the schema wants them, parsed (in place).

    ``snakemake --config key="{a: {b: 1}}"`` reads nested values as strings ('1');
    text that does not parse stays as it is (and the schema check names it)."""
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

    def walk(node: Any, schema: Mapping[str, Any]) -> None:
        schema = _schema_at(root, schema)
        if not isinstance(node, dict):
            return
        props = schema.get("properties") or {}
        for key, value in node.items():
            sub = props.get(key, schema.get("additionalProperties"))
            if not isinstance(sub, Mapping):
                continue
            sub = _schema_at(root, sub)
            kinds = sub.get("type")
            kinds = {kinds} if isinstance(kinds, str) else set(kinds or ())
            if isinstance(value, str) and kinds & {"integer", "number", "boolean"}:
                node[key] = parse(value, kinds)
            else:
                walk(value, sub)

    walk(config, root)
    return config


def check_workflow_config(config: dict, files, schema_path: str | Path) -> dict:
    """The workflow's one configuration check (workflow/rules/validate.smk): every config file
    read strictly, numbers given as text on the command line parsed (:func:`coerce_text`),
    then :func:`check_config`, then the schema's defaults filled in (in place)."""
    for path in files:
        check_yaml_file(path)
    coerce_text(config, schema_path)
    check_config(config, schema_path)
    return apply_defaults(config, schema_path)


def check_config(config: Mapping[str, Any], schema_path: str | Path) -> None:
    """Raise :class:`ConfigError` (one line) for the first problem in ``config``."""
    if not isinstance(config, Mapping):
        raise ConfigError(f"config: the top level is a {type(config).__name__}, not a mapping of keys")
    check_finite(_plain(config))
    check_schema(config, schema_path)
    check_pipeline_options(config)
    check_consumers(config)
    check_engine_options(config, used_cases(config))
    check_studies(config)


def main(argv: list[str] | None = None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python -m geldp.validation", description=__doc__.split("\n\n")[0])
    p.add_argument("config", nargs="?", default="config/config.yaml")
    p.add_argument("--schema-file", default="workflow/schemas/config.schema.yaml")
    p.add_argument("--schema", action="store_true", help="print the full (generated) schema as JSON")
    args = p.parse_args(argv)
    if args.schema:
        print(json.dumps(full_schema(args.schema_file), indent=2))
        return 0
    try:
        config = check_yaml_file(args.config)
        check_config(config, args.schema_file)
    except ConfigError as err:
        print(err, file=sys.stderr)
        return 2
    print(f"{args.config}: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
