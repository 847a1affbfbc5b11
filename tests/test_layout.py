"""The package's architecture, checked: imports run one way (engine <- study <- pipeline),
nothing in the library imports Snakemake, and the public API resolves."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
import wfutil

PKG = Path(__file__).resolve().parents[1] / "src" / "geldp"
# what each layer may import from the package (besides itself)
ALLOWED = {
    "engine": {"geldp"},  # geldp.__version__ only
    "study": {"geldp", "engine"},
    "pipeline": {"geldp", "engine", "study", "plotting", "report"},
    "plotting": {"geldp", "study", "engine"},
    "report": {"geldp", "study"},
    "cli": {"geldp", "engine"},
    "__main__": {"geldp", "cli"},
}


def _layer(path: Path) -> str:
    rel = path.relative_to(PKG).parts
    return rel[0] if len(rel) > 1 else path.stem


def _imports(path: Path):
    """(top-level module, layer imported) for every import of the package in ``path``."""
    tree = ast.parse(path.read_text())
    here = path.relative_to(PKG).with_suffix("").parts
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against the module's package
                base = list(here[:-1])[: len(here) - node.level]
                target = base + (node.module.split(".") if node.module else [])
            elif node.module and node.module.split(".")[0] == "geldp":
                target = node.module.split(".")[1:]
            else:
                if node.module and node.module.split(".")[0] == "snakemake":
                    yield "snakemake"
                continue
            yield target[0] if target else "geldp"
        elif isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                if parts[0] == "snakemake":
                    yield "snakemake"
                elif parts[0] == "geldp":
                    yield parts[1] if len(parts) > 1 else "geldp"


@pytest.mark.parametrize("path", sorted(p for p in PKG.rglob("*.py") if p.name != "__init__.py" or p.parent != PKG),
                         ids=lambda p: str(p.relative_to(PKG)))
def test_imports_run_one_way(path):
    layer = _layer(path)
    allowed = ALLOWED[layer] | {layer}
    bad = sorted({m for m in _imports(path) if m not in allowed})
    assert not bad, f"{path.relative_to(PKG)} ({layer}) imports {bad}; allowed: {sorted(allowed)}"


def test_public_api_resolves():
    import geldp

    for name in geldp.__all__:
        assert getattr(geldp, name) is not None, name
    with pytest.raises(AttributeError):
        geldp.no_such_thing  # noqa: B018


def test_simulation_jobs_do_not_import_the_table_stack():
    """A study job's worker (the benchmark's and the fidelity study's simulation jobs;
    geldp.pipeline.pool) imports this module once, and a cluster job imports it for one job:
    it must not pull in pandas, matplotlib or Snakemake (pandas alone is 0.4 s)."""
    import subprocess
    import sys

    code = ("import sys; import geldp.pipeline.study_jobs, geldp.study.runs; "
            "print(sorted(m for m in ('pandas', 'matplotlib', 'snakemake') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]", out


def test_planning_the_workflow_does_not_import_scipy_or_the_engine():
    """Every Snakemake invocation (a dry run, each cluster job) imports the modules its rule
    files import while it parses them; scipy.optimize alone took 1.0 s of a 2.4 s dry run when
    the calibration's graph imported it."""
    import subprocess
    import sys

    code = ("import sys; import geldp.pipeline.jobs, geldp.pipeline.study_jobs, geldp.pipeline.validation, "
            "geldp.study.calibration.study, geldp.study.stress, geldp.report; "
            "print(sorted(m for m in ('scipy', 'pandas', 'matplotlib', 'numba', 'pde') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]", out


def test_shared_runs_are_reached_through_their_fixtures():
    """A test that made a shared pipeline run by calling wfutil directly would escape its
    xdist group (tests/conftest.py: SHARED_RUNS) and could read the run on one worker while
    a test on the other modifies it in place, or make it twice."""
    from conftest import SHARED_RUNS

    makers = {name for name in SHARED_RUNS if callable(getattr(wfutil, name, None))}
    assert {"clean_run", "resumed_run", "faults_run"} <= makers
    tests = Path(__file__).resolve().parent
    offenders = []
    for path in sorted(tests.glob("test_*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and isinstance(node.func.value, ast.Name) and node.func.value.id == "wfutil"
                    and node.func.attr in makers):
                offenders.append(f"{path.name}:{node.lineno} wfutil.{node.func.attr}()")
    assert offenders == [], "use the session fixtures of tests/conftest.py instead: " + ", ".join(offenders)


def test_test_workers_respect_a_cpu_quota(tmp_path):
    """-n auto starts one test worker per usable core: a container's CPU quota lowers it."""
    from conftest import usable_cores

    free = usable_cores(tmp_path / "none")  # no cgroup files: the CPU affinity
    assert free >= 1
    v2 = tmp_path / "v2"
    v2.mkdir()
    (v2 / "cpu.max").write_text("100000 100000\n")  # one core's worth
    assert usable_cores(v2) == 1
    (v2 / "cpu.max").write_text("max 100000\n")  # no quota
    assert usable_cores(v2) == free
    v1 = tmp_path / "v1" / "cpu"
    v1.mkdir(parents=True)
    (v1 / "cpu.cfs_quota_us").write_text("50000\n")
    (v1 / "cpu.cfs_period_us").write_text("100000\n")
    assert usable_cores(v1.parent) == 1
    (v1 / "cpu.cfs_quota_us").write_text("-1\n")
    assert usable_cores(v1.parent) == free
