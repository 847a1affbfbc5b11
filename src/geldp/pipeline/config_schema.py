"""The configuration's schema and its one-line messages.

The static structure (keys, types, ranges) is ``workflow/schemas/config.schema.yaml``. Parts of
it are generated here from the package's registries, so that no range is written twice:

* ``definitions.option_values``: one property per engine option
  (:data:`geldp.engine.parameters.OPTIONS`: type, range, allowed values), no other keys;
* ``definitions.case_name``, ``option_name``, ``profile_name``, ``reading_name``,
  ``reading_combination``, ``scan_target``, ``window``: the names and ranges of the cases,
  options, profiles, readings and scan targets.

:func:`validate` checks a configuration against it and fills in its defaults (jsonschema's
own recipe: a ``properties`` validator that sets each missing key's ``default``), raising
:class:`ConfigError` with one line naming the key and what is allowed.
``python -m geldp.pipeline.config_schema --markdown`` prints the table of every key
(docs/config.md is that table; tests/test_config_docs.py keeps it current).
"""

from __future__ import annotations

import json
import re
import sys
import unicodedata
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from ..engine.cases import CASES
from ..engine.parameters import OPTIONS, PROFILE_NAMES, Option

SCHEMA = Path(__file__).resolve().parents[3] / "workflow" / "schemas" / "config.schema.yaml"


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
        "description": "geldp engine options (`geldp options`); generated from geldp.engine.parameters.OPTIONS",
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
    from ..study.claims import COUNTERFACTUALS, scan_targets
    from ..study.fidelity import CHOICES

    defs["reading_name"] = {"type": "string", "enum": list(CHOICES),
                            "x-allowed": "a reading of geldp.study.fidelity.CHOICES: " + ", ".join(CHOICES)}
    names = "|".join(re.escape(r) for r in CHOICES)
    defs["reading_combination"] = {"type": "string", "pattern": f"^({names})(\\+({names}))*$",
                                   "x-allowed": "reading names of geldp.study.fidelity.CHOICES joined by '+': "
                                                + ", ".join(CHOICES)}
    targets = scan_targets()
    defs["scan_target"] = {"type": "string", "enum": targets, "x-allowed": "one of " + ", ".join(targets)}
    defs["counterfactual_name"] = {"type": "string", "enum": list(COUNTERFACTUALS),
                                   "x-allowed": "one of geldp.study.claims.COUNTERFACTUALS: " + ", ".join(COUNTERFACTUALS)}
    schema["properties"]["figures"] = figures_schema(schema["properties"]["figures"]["description"])
    window = _option_schema(OPTIONS["t_end"])
    window["description"] = "a time window t/tau (the range of the engine option t_end)"
    defs["window"] = window
    return schema


def figures_schema(description: str) -> dict[str, Any]:
    """The ``figures`` section: one entry per figure of :data:`geldp.report.FIGURES`, each with
    the keys its declaration has (:data:`geldp.report.SETTINGS`) and their defaults."""
    import copy

    from ..report import FIGURES, SETTINGS

    entries = {}
    for label, figure in FIGURES.items():
        keys = {key: {"description": SETTINGS[key].description, **copy.deepcopy(dict(SETTINGS[key].schema)),
                      "default": copy.deepcopy(default)} for key, default in figure.settings.items()}
        entries[label] = {"description": f"{figure.title}; it draws {figure.kind} cases", "type": "object",
                          "additionalProperties": False, "properties": keys, "default": {}}
    return {"description": description, "type": "object", "additionalProperties": False, "properties": entries,
            "default": {}}


# ----------------------------------------------------------------------------- messages
def _name(part) -> str:
    """A key as it is shown in a one-line message: as written, or quoted when it holds
    characters that would break the line or hide text (control, invisible formatting)."""
    text = str(part)
    plain = text.isprintable() and not any(unicodedata.category(c) == "Cf" for c in text)
    return text if plain and text.strip() == text and text else repr(text)


def key_path(path) -> str:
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


def schema_at(root: Mapping[str, Any], schema: Mapping[str, Any]) -> Mapping[str, Any]:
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
    where = key_path(err.absolute_path)
    schema = schema_at(root, err.schema)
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
    if v in ("minItems", "maxItems"):
        n, entries = err.validator_value, "entry" if err.validator_value == 1 else "entries"
        bound = "at least" if v == "minItems" else "at most"
        have = "empty list" if not err.instance else f"{len(err.instance)} {'entry' if len(err.instance) == 1 else 'entries'}"
        return f"config {where}: {have} (allowed: {bound} {n} {entries})"
    if v == "uniqueItems":
        return f"config {where}: {err.instance!r} repeats an entry (allowed: each entry once)"
    if "anyOf" in schema and "x-allowed" not in schema:  # e.g. a window or null: every branch
        schema = {"x-allowed": " or ".join(_range_text(schema_at(root, b)) if "type" in b or "$ref" in b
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
        return f"config {where}: unknown name {err.instance!r} (allowed: {_range_text(schema_at(root, err.validator_value))})"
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


def with_defaults(validator_class):
    """jsonschema's recipe for defaults: the ``properties`` validator first sets every missing
    key that has a ``default`` (a copy), then validates as usual."""
    import copy

    from jsonschema import validators

    validate_properties = validator_class.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema):
        if isinstance(instance, dict):
            for key, sub in properties.items():
                if isinstance(sub, Mapping) and "default" in sub and key not in instance:
                    instance[key] = copy.deepcopy(sub["default"])
        yield from validate_properties(validator, properties, instance, schema)

    return validators.extend(validator_class, {"properties": set_defaults})


def validate(config: dict, schema_path: str | Path = SCHEMA, set_defaults: bool = False) -> None:
    """Check ``config`` against the full schema; raise :class:`ConfigError` (one line) for the
    first problem. ``set_defaults``: fill in the schema's defaults (in place) as it goes."""
    import jsonschema

    root = full_schema(schema_path)
    cls = with_defaults(jsonschema.Draft202012Validator) if set_defaults else jsonschema.Draft202012Validator
    err = _first_error(cls(root), config, root)
    if err is not None:
        raise ConfigError(_message(err, root))


# ------------------------------------------------------------------------ the key table
def _rows(root: Mapping[str, Any], schema: Mapping[str, Any], prefix: str, depth: int = 0):
    schema = schema_at(root, schema)
    for key, raw in (schema.get("properties") or {}).items():
        sub = schema_at(root, raw)
        name = f"{prefix}.{key}" if prefix else key
        options = raw.get("$ref") == "#/definitions/option_values"  # the engine's: `geldp options`
        leaf = "properties" not in sub or depth >= 2 or options
        if leaf or depth == 0 or "description" in raw or "description" in sub:
            default = raw.get("default", sub.get("default"))
            text = " ".join(str(raw.get("description", sub.get("description", ""))).split())
            allowed = "engine options (`geldp options`)" if options else _range_text(sub) if leaf else "see below"
            yield name, text, allowed, "" if default is None else json.dumps(default)
        if not leaf:
            yield from _rows(root, sub, name, depth + 1)


def markdown_table(schema_path: str | Path = SCHEMA) -> str:
    """Every key of the configuration: its meaning, what is allowed, its default (docs/config.md)."""
    root = full_schema(schema_path)
    lines = ["# Configuration keys", "",
             "Generated from `workflow/schemas/config.schema.yaml` by "
             "`python -m geldp.pipeline.config_schema --markdown` (the engine options under `overrides` are "
             "those of `geldp options`). `config/config.yaml` holds the values; a key without a default there "
             "is required.", "",
             "| key | meaning | allowed | default |", "|---|---|---|---|"]
    for name, text, allowed, default in _rows(root, root, ""):
        cells = [f"`{name}`", text, allowed, f"`{default}`" if default else ""]
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python -m geldp.pipeline.config_schema", description=__doc__.split("\n\n")[0])
    p.add_argument("--markdown", action="store_true", help="the table of every key (docs/config.md)")
    p.add_argument("--schema-file", default=str(SCHEMA))
    args = p.parse_args(argv)
    print(markdown_table(args.schema_file) if args.markdown else json.dumps(full_schema(args.schema_file), indent=2),
          end="" if args.markdown else "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
