"""Cluster profiles (profiles/slurm, profiles/kubernetes): they parse, name an installed
executor plugin, give every rule of the full DAG its resources, and a dry run with each
plans the full DAG. Dry runs do not contact a cluster (Snakemake plans with its dry-run
executor), so the resources are checked in the planned jobs' listing."""

import re

import pytest
import wfutil
import yaml

from geldp.study.calibration.study import STAGES

pytestmark = pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp CLI not installed")

PLUGINS = {"slurm": "snakemake_executor_plugin_slurm", "kubernetes": "snakemake_executor_plugin_kubernetes"}


def _installed(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is not None


# both plugins are optional (envs/requirements-{slurm,kubernetes}.txt; .ci/run installs them
# and runs these tests again): without one, its cases are skipped with the reason
PROFILES = [pytest.param(name, marks=pytest.mark.skipif(
    not _installed(module),
    reason=f"snakemake-executor-plugin-{name} not installed (pip install -r envs/requirements-{name}.txt)"))
    for name, module in PLUGINS.items()]


@pytest.mark.parametrize("name", PROFILES)
def test_profile_parses_and_plugin_installed(name):
    import importlib

    cfg = yaml.safe_load((wfutil.ROOT / "profiles" / name / "config.yaml").read_text())
    assert cfg["executor"] == name
    importlib.import_module(PLUGINS[name])
    # one job per family of cases; the per-rule resources come from the config, not here
    assert "cluster={simulation_jobs: family}" in cfg["config"]
    assert "set-resources" not in cfg
    # it sizes the groups the rules carry (and every stage of the calibration), none other
    groups = set(re.findall(r'group:\s*\n\s*"(\w+)"', "".join(
        p.read_text() for p in (wfutil.ROOT / "workflow" / "rules").glob("*.smk"))))
    stages = {f"calibration{s}" for s in STAGES.values()}
    assert groups >= {"sims", "figures", "tables", "fidelity", "stress"}, groups
    assert set(cfg.get("group-components", {})) <= groups | stages
    assert name != "slurm" or stages <= set(cfg["group-components"])


@pytest.mark.parametrize("name", PROFILES)
def test_dry_run_plans_full_dag(name, tmp_path):
    wfutil.copy_workflow(tmp_path)  # the shipped configuration: every case
    extra = ["--default-storage-prefix", str(tmp_path / "storage")] if name == "kubernetes" else []
    proc = wfutil.smk(tmp_path, "--workflow-profile", str(tmp_path / "profiles" / name), "-n", *extra)
    out = proc.stdout + proc.stderr
    assert f"profiles/{name}" in out
    stats = wfutil.dry_run_jobs(out)
    local = wfutil.dry_run_jobs(wfutil.smk(tmp_path, "-n").stdout)
    readings = len(wfutil.base_config()["readings"])
    assert local["simulate"] == 21 * readings and local["check_simulation"] == 21 * readings
    # the cluster plans one simulation job per family of cases (Model I, Scenarios 1-3) and reading
    families = {"model1": 5, "s1": 3, "s2": 9, "s3": 4}
    assert {r: n for r, n in stats.items() if r.startswith(("simulate", "check"))} == {
        **{f"simulate_{f}": readings for f in families}, **{f"check_{f}": readings for f in families}}
    # and one job per reading for its counterfactual runs
    assert {r: stats.get(f"counterfactuals_{r}") for r in wfutil.base_config()["readings"]} == {
        r: 1 for r in wfutil.base_config()["readings"]}
    assert local["counterfactual"] > readings
    assert {r: n for r, n in stats.items() if not r.startswith(("simulate", "check", "counterfactual"))} == {
        r: n for r, n in local.items() if r not in ("simulate", "check_simulation", "counterfactual")}
    # the config's per-kind resources reach the jobs; a family asks for its cases' runtime
    for family, n in families.items():
        res = re.search(rf"rule simulate_{family}:.*?resources: ([^\n]*)", out, re.S).group(1)
        assert f"runtime={15 * n}" in res and "mem_mb=2000" in res, res
    fig = re.search(r"rule plot_model1:.*?resources: ([^\n]*)", out, re.S).group(1)
    assert "mem_mb=3000" in fig and "runtime=10" in fig
    if name == "kubernetes":
        assert "(send to storage)" in out  # outputs go through the fs storage provider
