"""Bad configurations stop the workflow before any job, with one line naming the key and
what is allowed (geldp.pipeline.validation, included by the Snakefile right after `configfile:`)."""

import copy

import pytest
import wfutil
import yaml

from geldp.engine.parameters import OPTIONS
from geldp.pipeline.config_schema import full_schema
from geldp.pipeline.validation import ConfigError, check_config

SCHEMA = wfutil.ROOT / "workflow" / "schemas" / "config.schema.yaml"


def _set(cfg, path, value):
    keys = path.split(".")
    node = cfg
    for k in keys[:-1]:
        node = node.setdefault(k, {})
    node[keys[-1]] = value


def _del(cfg, path):
    keys = path.split(".")
    node = cfg
    for k in keys[:-1]:
        node = node[k]
    del node[keys[-1]]


# (id, mutation, substrings the one-line message must contain)
BAD = [
    ("unknown-top-key", lambda c: _set(c, "foo", 1), ["config foo:", "unknown key", "allowed"]),
    ("unknown-analysis-key", lambda c: _set(c, "analysis.bogus", 1), ["analysis.bogus", "unknown key"]),
    ("unknown-figure", lambda c: _set(c, "figures.fig99", {"cases": ["s1_1M"]}), ["figures.fig99", "unknown key", "model1"]),
    # a case of another kind than the figure draws: refused before any simulation runs for it
    ("figure-case-of-another-kind", lambda c: _set(c, "figures.ch2_figure1.cases", ["s1_1M", "s3_5M"]),
     ["config figures.ch2_figure1.cases: 's3_5M' is a Model II, Scenario 3 case", "draws Model II, Scenario 1 cases"]),
    ("figure-profile-case-of-another-kind", lambda c: _set(c, "figures.model1.profile_case", "s1_1M"),
     ["config figures.model1.profile_case: 's1_1M' is a Model II, Scenario 1 case", "draws Model I cases"]),
    ("unknown-engine-option", lambda c: _set(c, "overrides.nonsense", 1), ["overrides.nonsense", "unknown key", "geldp options"]),
    ("negative-diffusivity", lambda c: _set(c, "overrides.xi_copper", -1), ["overrides.xi_copper", "-1", "> 0"]),
    ("negative-diffusivity-case", lambda c: _set(c, "case_overrides", {"s1_1M": {"supernatant_acid_diffusivity": -3.0}}),
     ["case_overrides.s1_1M.supernatant_acid_diffusivity", "> 0"]),
    ("zero-diffusivity", lambda c: _set(c, "overrides.xi_acid", 0), ["overrides.xi_acid", "> 0"]),
    ("volume-fraction-above-1", lambda c: _set(c, "overrides.polymer_fraction", 1.2), ["overrides.polymer_fraction", "<= 0.5"]),
    ("volume-fraction-negative", lambda c: _set(c, "overrides.initial_bound_copper", -0.1),
     ["overrides.initial_bound_copper", ">= 0"]),
    ("volume-fraction-1", lambda c: _set(c, "overrides.acid_fraction", 1.0), ["overrides.acid_fraction", "<= 0.2"]),
    ("threshold-1", lambda c: _set(c, "analysis.release_threshold", 1.0), ["analysis.release_threshold", "< 1"]),
    ("threshold-0", lambda c: _set(c, "analysis.release_threshold", 0), ["analysis.release_threshold", "> 0"]),
    ("unknown-scenario", lambda c: _set(c, "overrides.scenario", 4), ["overrides.scenario", "one of 1, 2, 3"]),
    ("unknown-model", lambda c: _set(c, "overrides.model", "III"), ["overrides.model", "one of I, II"]),
    ("empty-case-list", lambda c: _set(c, "figures.ch2_figure1.cases", []), ["figures.ch2_figure1.cases", "empty list"]),
    ("unknown-case", lambda c: _set(c, "figures.ch2_figure5.cases", ["s2_R1.00", "s2_R9.00"]),
     ["figures.ch2_figure5.cases[1]", "s2_R9.00", "geldp cases"]),
    ("unknown-case-override", lambda c: _set(c, "case_overrides", {"s9_1M": {"n_gel": 8}}), ["case_overrides", "s9_1M", "geldp cases"]),
    ("unknown-profile-case", lambda c: _set(c, "figures.model1.profile_case", "model1_alpha3"),
     ["figures.model1.profile_case", "model1_alpha3", "geldp cases"]),
    ("missing-analysis", lambda c: _del(c, "analysis"), ["config analysis: required key missing"]),
    ("missing-tolerance", lambda c: _del(c, "headline.tolerance.relative"), ["headline.tolerance.relative", "required"]),
    ("dpi-type", lambda c: _set(c, "plot.dpi", "high"), ["plot.dpi", "wrong type", "integer"]),
    ("dpi-range", lambda c: _set(c, "plot.dpi", 10), ["plot.dpi", ">= 30"]),
    ("bool-type", lambda c: _set(c, "track_engine_sources", "yes"), ["track_engine_sources", "boolean"]),
    ("failed-runs", lambda c: _set(c, "failed_runs", "ignore"), ["failed_runs", "one of marker, fail"]),
    ("n-gel-low", lambda c: _set(c, "overrides.n_gel", 2), ["overrides.n_gel", ">= 4"]),
    ("n-gel-float", lambda c: _set(c, "overrides.n_gel", 10.5), ["overrides.n_gel", "integer"]),
    ("rtol-high", lambda c: _set(c, "overrides.rtol", 1), ["overrides.rtol", "<= 0.01"]),
    ("choice", lambda c: _set(c, "case_overrides", {"s2_R3.00": {"nu_dp_mode": "constantly"}}),
     ["case_overrides.s2_R3.00.nu_dp_mode", "constant, local_permeability"]),
    ("empty-times", lambda c: _set(c, "analysis.profile_times", []), ["analysis.profile_times", "empty list"]),
    ("negative-time", lambda c: _set(c, "analysis.profile_times", [-1.0]), ["analysis.profile_times[0]", ">= 0"]),
    ("share-above-1", lambda c: _set(c, "headline.checks.s2e_share", 1.5), ["headline.checks.s2e_share", "<= 1"]),
    ("inset-zero", lambda c: _set(c, "figures.ch2_figure3.inset_t_max", 0), ["figures.ch2_figure3.inset_t_max", "> 0"]),
    ("case-options-type", lambda c: _set(c, "case_overrides", {"s1_1M": 5}), ["case_overrides.s1_1M", "wrong type"]),
    ("bool-option", lambda c: _set(c, "overrides.check_parabolicity", "maybe"), ["overrides.check_parabolicity", "true/false"]),
    ("auto-option-negative", lambda c: _set(c, "overrides.gamma", -1), ["overrides.gamma", ">= 0", "auto"]),
    ("solid-fraction", lambda c: _set(c, "overrides", {"polymer_fraction": 0.5, "initial_bound_copper": 0.45}),
     ["config overrides:", "initial_height", "solid fraction"]),
    ("case-consistency", lambda c: _set(c, "case_overrides", {"s1_1M": {"polymer_fraction": 0.5, "initial_bound_copper": 0.45}}),
     ["config case_overrides.s1_1M:", "solid fraction"]),
    # non-finite numbers: a JSON schema bound never rejects NaN (NaN compares false)
    ("nan-threshold", lambda c: _set(c, "analysis.release_threshold", float("nan")),
     ["analysis.release_threshold", "not a finite number"]),
    ("nan-tolerance", lambda c: _set(c, "headline.tolerance.relative", float("nan")),
     ["headline.tolerance.relative", "finite"]),
    ("inf-profile-time", lambda c: _set(c, "analysis.profile_times", [0.1, float("inf")]),
     ["analysis.profile_times[1]", "finite"]),
    ("inf-inset", lambda c: _set(c, "figures.ch2_figure3.inset_t_max", float("inf")), ["inset_t_max", "finite"]),
    ("nan-rise-fraction", lambda c: _set(c, "analysis.model1_rise_fraction", float("nan")),
     ["analysis.model1_rise_fraction", "finite"]),
    ("profiles-set-by-user", lambda c: _set(c, "overrides.profiles", "none"),
     ["config overrides.profiles:", "set by the pipeline", "CONSUMERS"]),
    ("trajectory-set-by-user", lambda c: _set(c, "case_overrides", {"s1_1M": {"store_trajectory": True}}),
     ["case_overrides.s1_1M.store_trajectory", "set by the pipeline"]),
    ("profiles-of-the-wrong-type", lambda c: _set(c, "case_overrides", {"s1_2M": {"profiles": True}}),
     ["config case_overrides.s1_2M.profiles:", "set by the pipeline"]),
    ("unknown-stress-case", lambda c: _set(c, "stress.blocks.s1.case", "s9_1M"), ["stress.blocks.s1.case", "s9_1M", "geldp cases"]),
    ("unknown-stress-option", lambda c: _set(c, "stress.blocks.s1.axes.bogus", [1]),
     ["stress.blocks.s1.axes", "bogus", "geldp options"]),
    ("stress-value-out-of-range", lambda c: _set(c, "stress.blocks.s1.axes.n_gel", [20, 2]),
     ["stress.blocks.s1", "n_gel=2 is outside its range", ">= 4"]),
    # an empty sweep has no map to draw (the stress report failed with a KeyError traceback)
    ("stress-no-axes", lambda c: _set(c, "stress.blocks.s1.axes", {}), ["stress.blocks.s1.axes", "non-empty"]),
    ("stress-no-blocks", lambda c: _set(c, "stress.blocks", {}), ["stress.blocks", "non-empty"]),
    ("unknown-reading", lambda c: _set(c, "sensitivity.readings", ["default", "nonsense"]),
     ["sensitivity.readings[1]", "nonsense", "as_printed"]),
    ("unknown-scan-target", lambda c: _set(c, "sensitivity.scans.mixing.targets", ["S9z"]),
     ["sensitivity.scans.mixing.targets[0]", "S9z", "S1c 1M"]),
    ("scan-base-unknown", lambda c: _set(c, "sensitivity.scans.mixing.base", "nope"), ["sensitivity.scans.mixing.base", "nope"]),
    ("scan-value-out-of-range", lambda c: _set(c, "sensitivity.scans.mixing.values", [0, -5]),
     ["sensitivity.scans.mixing.values", "mixing_prefactor=-5", ">= 0"]),
    ("threshold-scan-out-of-range", lambda c: _set(c, "sensitivity.scans.release_threshold.values", [0.01, 1.5]),
     ["sensitivity.scans.release_threshold.values", "1.5", "between 0 and 1"]),
]


def test_every_bad_config_gets_its_own_message():
    """Each bad configuration is caught and named differently (a check that caught two of
    them with the same generic line, or not at all, fails here)."""
    messages = []
    for _name, mutate, _ in BAD:
        cfg = copy.deepcopy(wfutil.base_config())
        mutate(cfg)
        with pytest.raises(ConfigError) as info:
            check_config(cfg, SCHEMA)
        messages.append(str(info.value))
    assert len(set(messages)) == len(BAD), [m for m in messages if messages.count(m) > 1]


def test_duplicate_yaml_keys_and_non_mapping_files(tmp_path):
    from geldp.pipeline.validation import check_yaml_file

    dup = tmp_path / "dup.yaml"
    dup.write_text("overrides: {}\nfailed_runs: marker\noverrides: {n_gel: 8}\n")
    with pytest.raises(ConfigError, match=r"line 3: duplicate key 'overrides' \(first at line 1"):
        check_yaml_file(dup)
    nested = tmp_path / "nested.yaml"
    nested.write_text("analysis:\n  release_threshold: 0.01\n  release_threshold: 0.02\n")
    with pytest.raises(ConfigError, match="duplicate key 'release_threshold'"):
        check_yaml_file(nested)
    listed = tmp_path / "list.yaml"
    listed.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match="not a mapping"):
        check_yaml_file(listed)
    assert check_yaml_file(wfutil.ROOT / "config" / "config.yaml")["failed_runs"] == "marker"


def test_default_config_is_valid():
    cfg = wfutil.base_config()
    assert cfg["readings"] and cfg["figures"]  # the shipped files, merged
    assert check_config(cfg, SCHEMA) is None  # accepted: no ConfigError


@pytest.mark.parametrize("name,mutate,expected", BAD, ids=[b[0] for b in BAD])
def test_bad_config_one_clear_line(name, mutate, expected):
    cfg = copy.deepcopy(wfutil.base_config())
    mutate(cfg)
    with pytest.raises(ConfigError) as info:
        check_config(cfg, SCHEMA)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith("config "), msg
    for part in expected:
        assert part in msg, f"{name}: {part!r} not in {msg!r}"


def _walk(node, path="", out=None):
    out = [] if out is None else out
    if isinstance(node, dict):
        if "properties" in node:
            out.append((path, node))
        for k, v in node.items():
            _walk(v, f"{path}/{k}", out)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            _walk(v, f"{path}/{i}", out)
    return out


def test_schema_is_complete():
    """Every engine option and case is in the generated schema; every object lists its keys
    (no unknown key passes) and every key has a type, allowed values or a reference."""
    schema = full_schema(SCHEMA)
    opts = schema["definitions"]["option_values"]
    assert set(opts["properties"]) == set(OPTIONS) and opts["additionalProperties"] is False
    for path, obj in _walk(schema):
        assert obj.get("additionalProperties") is False, f"{path}: unknown keys would pass"
        for key, sub in obj["properties"].items():
            assert any(k in sub for k in ("type", "enum", "$ref", "anyOf", "oneOf")), f"{path}/{key}: untyped"
    # every key of the shipped config is described
    cfg = wfutil.base_config()
    assert set(cfg) <= set(schema["properties"])


# the five the issue names, through snakemake itself: it stops before planning any job
# through snakemake itself (the others are checked in this process, by the function the Snakefile calls)
CLI = {
    "unknown key": ({"colour": "red"}, "config colour: unknown key"),
    "NaN": ({"analysis": {"release_threshold": float("nan")}}, "config analysis.release_threshold: nan is not a finite number"),
}


def _merge(base, extra):
    for k, v in extra.items():
        if isinstance(v, dict) and isinstance(base.get(k), dict) and v:
            _merge(base[k], v)
        else:
            base[k] = v
    return base


@pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp CLI not installed")
def test_snakemake_stops_before_any_job(tmp_path):
    wfutil.copy_workflow(tmp_path)
    for label, (extra, expected) in CLI.items():
        cfg = _merge(copy.deepcopy(wfutil.base_config()), extra)
        path = tmp_path / "bad.yaml"
        path.write_text(yaml.safe_dump(cfg))
        # replace, not merge: the bad file is the whole configuration
        (tmp_path / "config" / "config.yaml").write_text(path.read_text())
        proc = wfutil.smk(tmp_path, check=False, timeout=120, process=True)
        lines = [ln for ln in proc.stderr.splitlines() if ln.strip() and not ln.startswith("Using workflow specific profile")]
        assert proc.returncode != 0, label
        assert lines == [expected] or (len(lines) == 1 and lines[0].startswith(expected)), (label, proc.stderr)
        assert not (tmp_path / "results").exists(), label
        assert "Building DAG" not in proc.stdout + proc.stderr
    # a duplicate key in the config file (YAML keeps the last value silently)
    text = (wfutil.ROOT / "config" / "config.yaml").read_text()
    (tmp_path / "config" / "config.yaml").write_text(text + "\nfailed_runs: fail\n")
    proc = wfutil.smk(tmp_path, check=False, timeout=120, process=True)
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip() and not ln.startswith("Using workflow specific profile")]
    assert proc.returncode != 0 and len(lines) == 1 and "duplicate key 'failed_runs'" in lines[0], proc.stderr


def test_command_line_option_strings_are_parsed_by_the_engine():
    """`snakemake --config 'case_overrides={...}'` passes nested values as text."""
    cfg = wfutil.base_config()
    cfg["case_overrides"] = {"s1_1M": {"n_gel": "40", "rtol": "1e-6"}}
    check_config(cfg, SCHEMA)
    cfg["case_overrides"] = {"s1_1M": {"n_gel": "forty"}}
    with pytest.raises(ConfigError, match="n_gel"):
        check_config(cfg, SCHEMA)


def test_numbers_given_as_text_inside_lists_are_parsed():
    """`--config 'analysis={release_thresholds_extra: [0.05, 0.2]}'` gives ['0.05', '0.2']: parsed
    as numbers inside lists as at the top level, and the configuration is accepted."""
    from geldp.pipeline.validation import coerce_text

    cfg = wfutil.base_config()
    cfg["analysis"]["release_thresholds_extra"] = ["0.05", "0.2"]
    cfg["figures"]["model1"]["profile_times"] = ["0.0", "1.0"]
    coerce_text(cfg, SCHEMA)
    assert cfg["analysis"]["release_thresholds_extra"] == [0.05, 0.2]
    assert cfg["figures"]["model1"]["profile_times"] == [0.0, 1.0]
    check_config(cfg, SCHEMA)
    cfg["figures"]["model1"]["profile_times"] = ["0.0", "one"]  # what does not parse is still named
    with pytest.raises(ConfigError, match="profile_times"):
        check_config(coerce_text(cfg, SCHEMA), SCHEMA)
