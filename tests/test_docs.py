"""The docs hold: every repository path, config key and `snakemake` target that README.md,
docs/*.md and the comments of config/*.yaml name exists (paths: the package's, the workflow's,
the tools' and the benchmarks' docstrings and comments too) -- a path in the checkout (or, under
results/, among the files the workflow's jobs write: a forced dry run of every target), a key
in the configuration's schema, a target in a dry run."""

from __future__ import annotations

import fnmatch
import re
from pathlib import Path

import pytest
import wfutil
import yaml

pytestmark = pytest.mark.xdist_group("docs")  # one worker makes the dry runs
ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
# the package's and the workflow's docstrings and comments name paths too (not the names of the
# groups inside a result file: profiles/..., series/...)
SOURCES = [*sorted((ROOT / "src" / "geldp").rglob("*.py")), ROOT / "Snakefile", *sorted((ROOT / "workflow" / "rules").glob("*.smk")),
           *sorted((ROOT / "tools").glob("*.py")), *sorted((ROOT / "benchmarks").glob("*.py"))]
HDF5_GROUPS = ("profiles/", "series/")
CONFIGS = sorted((ROOT / "config").glob("*.yaml"))
TOP = ("src", "workflow", "config", "docs", "tests", "tools", "profiles", "envs", "benchmarks", "results", ".ci")
PATH = re.compile(r"(?<![\w./@-])((?:%s)/[\w./{}<>*@,|-]*)" % "|".join(re.escape(t) for t in TOP))
# results/ that no planned job of a clean run declares: Snakemake's --report, what the set_aside
# jobs write (planned only for a file that cannot be used), the simulations' records of what they
# made (beside their results), what the benchmarks/ scripts write
OUTSIDE_JOBS = ("results/report.html", "results/report.zip", "results/quarantine/", "results/set_aside",
                "results/logs/set_aside/", "results/readings/*/plans/", "results/benchmarks/",
                "results/benchmark/goals.md")
# every target the docs name, made in one forced dry run (the listing gives every output and log)
TARGETS = ("all", "calibrate", "fidelity", "benchmark", "accuracy", "scaling", "stress", "study_cost")
FILE_SUFFIXES = {"py", "yaml", "md", "smk", "h5", "json", "csv", "html", "png", "pdf", "log", "txt", "zip", "rst"}
CODE = re.compile(r"`([^`\n]+)`")
TARGET_COMMAND = re.compile(r"\bsnakemake\b((?:\s+[^\s`|#;)]+)*)")


def _texts():
    """(file, text) of every document, and of every config file's comments."""
    for doc in DOCS:
        yield doc, doc.read_text()
    for cfg in CONFIGS:
        yield cfg, "\n".join(line.split("#", 1)[1] for line in cfg.read_text().splitlines() if "#" in line)


def _expand(pattern: str) -> list[str]:
    """``a/{x,y}/b`` -> ``a/x/b``, ``a/y/b`` (a shell brace list); a placeholder ``{x}`` or
    ``<x>`` -> ``*``."""
    m = re.search(r"\{([^{}]*,[^{}]*)\}", pattern)
    if m:
        return [p for alt in m.group(1).split(",") for p in _expand(pattern[: m.start()] + alt + pattern[m.end():])]
    return [re.sub(r"\{[^{}]*\}|<[^<>]*>", "*", pattern)]


def named_paths() -> list[tuple[str, str]]:
    out = []
    sources = [(f, f.read_text()) for f in SOURCES]
    for where, text in [*_texts(), *sources]:
        for m in PATH.finditer(text):
            path = m.group(1).rstrip(".,:;)|'\"")
            if where in SOURCES and path.startswith(HDF5_GROUPS):
                continue
            if path.count("/") and not path.endswith(("/.", "/..")):
                out.append((where.relative_to(ROOT).as_posix(), path))
    return out


@pytest.fixture(scope="module")
def workflow_copy(tmp_path_factory) -> Path:
    """A copy of the workflow with the repository's own configuration (its dry runs leave the
    checkout's results/ alone)."""
    return wfutil.copy_workflow(tmp_path_factory.mktemp("docs"))


@pytest.fixture(scope="module")
def job_files(workflow_copy) -> tuple[str, ...]:
    """Every output and log of every job of :data:`TARGETS` (a forced dry run of the repository's
    own configuration)."""
    return tuple(f for job in wfutil.jobs_of_dag(workflow_copy, *TARGETS, keys=("output:", "log:")) for f in job)


def missing_paths(paths, files) -> list[str]:
    bad = []
    for where, path in paths:
        found = "__pycache__" in path  # made by Python when a module is imported
        for pattern in _expand(path):
            pattern = pattern.rstrip("/")
            if pattern.startswith("results"):
                found |= any(fnmatch.fnmatch(f, pattern) or fnmatch.fnmatch(f, pattern + "/*") for f in files)
                found |= any(fnmatch.fnmatch(pattern, p.rstrip("/")) or fnmatch.fnmatch(pattern, p + "*")
                             for p in OUTSIDE_JOBS)
            else:
                found |= bool(list(ROOT.glob(pattern))) if "*" in pattern else (ROOT / pattern).exists()
        if not found:
            bad.append(f"{where}: {path}")
    return bad


def _schema():
    """The configuration's full schema (the static file with the generated parts: the figures)."""
    from geldp.pipeline.config_schema import full_schema

    return full_schema(ROOT / "workflow" / "schemas" / "config.schema.yaml")


def _key_exists(schema: dict, parts: list[str]) -> bool:
    """Whether the schema has the key ``a.b.c`` (a part ``<x>`` or ``{x}`` stands for any key)."""

    def resolve(node):
        while "$ref" in node:
            ref = node["$ref"].lstrip("#/").split("/")
            node = schema
            for step in ref:
                node = node[step]
        while node.get("type") == "array" and isinstance(node.get("items"), dict):
            node = node["items"]
        return node

    node = resolve(schema)
    for part in parts:
        props = node.get("properties", {})
        extra = node.get("additionalProperties")
        pattern = node.get("patternProperties") or {}
        hit = next((v for k, v in pattern.items() if re.search(k, part)), None)
        if part in props:
            node = props[part]
        elif hit is not None:
            node = hit
        elif isinstance(extra, dict):
            node = extra
        elif re.fullmatch(r"<[^>]+>|\{[^}]+\}", part) and (props or pattern):
            node = next(iter({**props, **pattern}.values()))
        else:
            return False
        node = resolve(node)
    return True


def named_config_keys(top_keys) -> list[tuple[str, str]]:
    """`a.b.c` in code spans of the docs whose first part is a top-level config key."""
    out = []
    for where, text in _texts():
        for span in CODE.findall(text):
            for token in re.findall(r"(?<![\w./-])([a-z_]+(?:\.(?:[a-z_][\w]*|<[^<>]+>|\{[^{}]+\}))+)(?![\w/(-])", span):
                if token.split(".")[0] in top_keys and token.split(".")[-1] not in FILE_SUFFIXES and "," not in token:
                    out.append((where.relative_to(ROOT).as_posix(), token))
    return out


def _code(text: str) -> list[str]:
    """The code of a document: its fenced blocks' lines and its code spans (comments cut)."""
    out, fenced = [], False
    for line in text.splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        if fenced:
            out.append(line)
        else:
            out += CODE.findall(line)
    return [c.split("#", 1)[0] for c in out]


def named_targets() -> list[tuple[str, str]]:
    """The targets of every `snakemake ...` command the docs show."""
    out = []
    for where, text in _texts():
        if where.suffix != ".md":
            continue
        for m in (m for code in _code(text) for m in TARGET_COMMAND.finditer(code)):
            words, skip = m.group(1).split(), False
            for w in words:
                if skip:
                    skip = False
                    continue
                if w.startswith("-"):
                    skip = w in ("--cores", "-j", "--profile", "--config", "--configfile", "--report", "-s",
                                 "--directory", "--set-resources") and "=" not in w
                    continue
                if re.fullmatch(r"[a-z][\w]*|[a-z]\w*_<[a-z]+>", w) and w not in ("snakemake", "and", "or", "the", "a"):
                    out.append((where.relative_to(ROOT).as_posix(), w))
    return out


def test_every_repository_path_the_docs_name_exists(job_files):
    paths = named_paths()
    assert len(paths) > 100, len(paths)  # the scan finds the docs' paths
    bad = missing_paths(paths, job_files)
    assert bad == [], "\n".join(bad)


def test_every_config_key_the_docs_name_is_in_the_schema():
    schema = _schema()
    keys = named_config_keys(set(schema["properties"]))
    assert len(keys) > 20, keys
    bad = [f"{where}: {key}" for where, key in keys if not _key_exists(schema, key.split("."))]
    assert bad == [], "\n".join(bad)


def test_every_target_the_docs_name_is_planned(workflow_copy):
    from geldp.report import FIGURES

    readings = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())["readings"]
    named = {t for _, t in named_targets()}
    targets = set()
    for t in named:
        if t == "fig_<label>":
            targets.update(f"fig_{f}" for f in FIGURES)
        elif t == "figures_<reading>":
            targets.update(f"figures_{r}" for r in readings)
        elif "<" not in t:
            targets.add(t)
    assert {"all", "calibrate", "accuracy"} <= targets, named
    proc = wfutil.smk(workflow_copy, "-n", *sorted(targets), check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]


# the checks can fail: a path, a key and a target that do not exist are found
@pytest.mark.parametrize("path", ["src/geldp/model.py", "results/sims/{case}.h5", "results/tables/metrics.csv",
                                  "config/as_printed.yaml"])
def test_a_path_that_does_not_exist_is_found(path, job_files):
    assert missing_paths([("x", path)], job_files) == [f"x: {path}"]


def test_paths_that_exist_are_not_found(job_files):
    ok = ["src/geldp/engine/model.py", "results/readings/<reading>/sims/{case}.h5",
          "results/readings/physical/tables/metrics.csv", "src/geldp/{engine,study}/", "results/quarantine/physical/x"]
    assert missing_paths([("x", p) for p in ok], job_files) == []


def test_a_key_that_does_not_exist_is_found():
    schema = _schema()
    assert _key_exists(schema, ["plot", "dpi"]) and _key_exists(schema, ["figures", "<label>", "cases"])
    assert not _key_exists(schema, ["plot", "no_such_key"]) and not _key_exists(schema, ["nothing"])
