"""The workflow uses only Snakemake's documented interface: no name that starts with an
underscore (of Snakemake's objects, or of the standard library's and matplotlib's in the
package: nothing is patched), no reach into its internals (the DAG, the scheduler, its
persistence, its executors), nothing of Snakemake imported by the package, and every rule
calls the package the same way."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# the workflow object's documented attributes this workflow reads
WORKFLOW_ATTRIBUTES = {"basedir", "current_basedir", "cores", "is_main_process", "configfiles", "source_path",
                       "snakefile"}
SNAKEMAKE_MODULES = {"utils"}  # `from snakemake.utils import min_version`
# a private attribute of anything (Snakemake's objects, the standard library's, matplotlib's):
# the package and the workflow read none (their own objects' are self._...)
INTERNAL = re.compile(r"(\w+|\))\.(_[a-z]\w*)")
DOCUMENTED = {"os._exit"}  # underscore names the standard library documents
WORKFLOW = re.compile(r"(?<![/\w.])workflow\.(\w+)")  # not a path (workflow/report/workflow.rst)
MODULE = re.compile(r"\b(?:from|import)\s+snakemake\.(\w+)|\bsnakemake\.(scheduling|dag|jobs|executors|persistence)\b")
# one way for a rule to call the package
RUN_CALL = re.compile(r"^\s+(?:jobs|study_jobs)\.\w+\(Job\(input, output, params, wildcards, log, threads, config\)\)$")


def workflow_files() -> list[Path]:
    return [ROOT / "Snakefile", *sorted((ROOT / "workflow" / "rules").glob("*.smk"))]


def package_files() -> list[Path]:
    return sorted((ROOT / "src" / "geldp").rglob("*.py"))


def offences(text: str, snakefile: bool) -> list[str]:
    """What in ``text`` is not Snakemake's documented interface (one entry per finding)."""
    found = [f"{m.group(0)} (an underscore name)" for m in INTERNAL.finditer(text)
             if m.group(1) not in ("self", "cls") and m.group(0) not in DOCUMENTED]
    if snakefile:
        found += [f"workflow.{a}" for a in WORKFLOW.findall(text) if a not in WORKFLOW_ATTRIBUTES and not a.startswith("_")]
        for m in MODULE.finditer(text):
            name = m.group(1) or m.group(2)
            if name not in SNAKEMAKE_MODULES:
                found.append(f"snakemake.{name}")
    elif re.search(r"^\s*(?:from|import)\s+snakemake\b", text, re.M):
        found.append("imports Snakemake")
    return found


def test_the_scanner_finds_what_it_forbids():
    planted = ("jobs = workflow.dag.needrun_jobs()\nt = workflow.scheduler._executor.run_uuid\n"
               "from snakemake.scheduling import job_scheduler\nx = rules._private\n")
    assert sorted(offences(planted, snakefile=True)) == [
        "rules._private (an underscore name)", "scheduler._executor (an underscore name)", "snakemake.scheduling",
        "workflow.dag", "workflow.scheduler"]
    assert offences("import snakemake.io\n", snakefile=False) == ["imports Snakemake"]
    assert offences("mathtext.MathTextParser._parse_cached = f\n", snakefile=False) == [
        "MathTextParser._parse_cached (an underscore name)"]
    assert offences("cores = workflow.cores\nfrom snakemake.utils import min_version\n", snakefile=True) == []


@pytest.mark.parametrize("path", workflow_files() + package_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_only_documented_snakemake_interfaces(path):
    assert offences(path.read_text(), snakefile=path.suffix != ".py") == []


def test_every_rule_calls_the_package_one_way():
    """Every ``run:`` holds exactly one line, the call of one job function with a Job; no
    ``script:`` or ``shell:`` rules (the gate of tests/wfutil.py is the tests' own)."""
    for path in workflow_files():
        lines = path.read_text().splitlines()
        for k, line in enumerate(lines):
            stripped = line.strip()
            assert not stripped.startswith(("script:", "shell:", "notebook:", "wrapper:")), f"{path.name}:{k + 1}"
            if stripped == "run:":
                body = [x for x in lines[k + 1:k + 3] if x.strip()]
                assert RUN_CALL.match(body[0]), f"{path.name}:{k + 2}: {body[0].strip()}"
                indent = len(body[0]) - len(body[0].lstrip())
                assert len(body) < 2 or len(body[1]) - len(body[1].lstrip()) < indent, f"{path.name}:{k + 3}"


# the one exception to `threads: THREADS`: it times whole Snakemake runs with every core held
WHOLE_MACHINE = {"study_cost": "workflow.cores"}
RULE = re.compile(r"^(?P<indent> *)rule(?: (?P<name>\w+))?:\n(?P<body>.*?)(?=^ *rule(?: \w+)?:\n|\Z)", re.S | re.M)


def rule_threads() -> dict[str, str | None]:
    """Every rule with a ``run:`` (its name, or its ``name:`` expression) -> its ``threads:``."""
    out = {}
    for path in workflow_files():
        for m in RULE.finditer(path.read_text()):
            body = m.group("body")
            if "    run:\n" not in body:
                continue
            name = m.group("name") or re.search(r"name:\s*\n\s*(\S+)", body).group(1)
            threads = re.search(r"^\s+threads: (.+)$", body, re.M)
            out[name] = threads.group(1).strip() if threads else None
    return out


def test_every_job_takes_the_same_threads():
    """One rule for every job (docs/pipeline.md): ``threads: THREADS`` (0 while the pool's
    workers bound the CPU work, else 1), the study-cost benchmark apart."""
    threads = rule_threads()
    assert len(threads) >= 30, sorted(threads)
    assert {n: t for n, t in threads.items() if t != "THREADS"} == WHOLE_MACHINE


def test_a_rule_without_threads_is_found():
    text = "rule a:\n    output:\n        'x'\n    run:\n        jobs.a(Job(input, output, params, wildcards, log, threads, config))\n"
    found = {m.group("name"): re.search(r"^\s+threads: (.+)$", m.group("body"), re.M) for m in RULE.finditer(text)}
    assert found == {"a": None}
