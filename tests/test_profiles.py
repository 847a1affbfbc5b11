"""Cluster profiles (profiles/slurm, profiles/kubernetes): they parse, name an installed
executor plugin, give every rule of the full DAG its resources, and a dry run with each
plans the full DAG. Dry runs do not contact a cluster (Snakemake plans with its dry-run
executor), so the resources are checked in the planned jobs' listing."""

import re

import pytest
import wfutil
import yaml

pytestmark = pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp CLI not installed")

PROFILES = {"slurm": "snakemake_executor_plugin_slurm", "kubernetes": "snakemake_executor_plugin_kubernetes"}


@pytest.mark.parametrize("name", PROFILES)
def test_profile_parses_and_plugin_installed(name):
    import importlib

    cfg = yaml.safe_load((wfutil.ROOT / "profiles" / name / "config.yaml").read_text())
    assert cfg["executor"] == name
    importlib.import_module(PROFILES[name])
    rules = {"simulate", "check_simulation", "parameters", "parameter_table", "tables", "headline", "provenance"}
    rules |= {f"plot_{f}" for f in wfutil.SMALL_FIGURES}
    assert rules <= set(cfg["set-resources"]), rules - set(cfg["set-resources"])
    for rule, res in cfg["set-resources"].items():
        assert res["runtime"] > 0 and res["mem_mb"] > 0, rule


@pytest.mark.parametrize("name", PROFILES)
def test_dry_run_plans_full_dag(name, tmp_path):
    wfutil.copy_workflow(tmp_path)  # the shipped configuration: every case
    extra = ["--default-storage-prefix", str(tmp_path / "storage")] if name == "kubernetes" else []
    proc = wfutil.smk(tmp_path, "--workflow-profile", str(tmp_path / "profiles" / name), "-n", *extra)
    out = proc.stdout + proc.stderr
    assert f"profiles/{name}" in out
    stats = wfutil.dry_run_jobs(out)
    local = wfutil.dry_run_jobs(wfutil.smk(tmp_path, "-n").stdout)
    assert stats == local and stats["simulate"] == 21 and stats["check_simulation"] == 21
    assert sum(1 for r in stats if r.startswith("plot_")) == 8
    # the profile's per-rule resources reach the jobs
    sim = re.search(r"rule simulate:.*?resources: ([^\n]*)", out, re.S).group(1)
    assert "runtime=15" in sim and "mem_mb=2000" in sim
    fig = re.search(r"rule plot_model1:.*?resources: ([^\n]*)", out, re.S).group(1)
    assert "mem_mb=3000" in fig
    if name == "kubernetes":
        assert "(send to storage)" in out  # outputs go through the fs storage provider
