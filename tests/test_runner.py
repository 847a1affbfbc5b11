"""The pipeline's simulation runner (geldp.pipeline.runner): what each simulation stores (its
consumers), one case run and written, the families of cases and the order they start in."""

import numpy as np
import pytest

from geldp.pipeline import runner as sim


def test_consumer_needs_union_window_and_sets(monkeypatch):
    figures = {"f1": {"cases": ["s1_1M", "s1_2M"], "profile_case": "s1_1M"}}
    monkeypatch.setattr(sim, "CONSUMERS", {
        "tables": sim.Consumer("all", ("J",)),
        "f1": sim.Consumer(profiles=("strain_rate",)),
        "f1_profile": sim.Consumer("figures.f1.profile_case", ("z_supernatant",), t_end=3.0),
        "short": sim.Consumer("figures.f1.cases", (), t_end=0.5),
    })
    needs = sim.consumer_needs(figures, {"f1": ["s1_1M", "s1_2M"]}, ["s1_1M", "s1_2M"])
    assert needs["s1_1M"]["profiles"] == {"J", "strain_rate", "z_supernatant"}
    assert needs["s1_1M"]["t_end"] == 3.0            # the longest window wins
    assert needs["s1_2M"]["t_end"] == 2.0            # the case's own window (0.5 is shorter)
    sets = sim.simulation_sets("s1_1M", needs, ["n_gel=12"])
    assert sets == ["n_gel=12", "profiles=J,z_supernatant,strain_rate", "store_trajectory=false", "t_end=3.0"]
    # the user's overrides win over what the consumers ask for
    assert "profiles=all" in sim.simulation_sets("s1_2M", needs, ["profiles=all"])


def test_run_case_writes_verified_result_and_failure_marker(tmp_path):
    import h5py

    out = tmp_path / "ok.h5"
    s = sim.run_case("s1_1M", str(out), ["n_gel=8", "n_supernatant=16", "n_output=21", "t_end=0.2",
                                          "profiles=J", "store_trajectory=false"], str(tmp_path / "ok.log"))
    assert s["status"] == "ok" and out.exists()
    log = (tmp_path / "ok.log").read_text()
    assert "timing {" in log and "integrator_s" in log
    with h5py.File(out) as f:
        assert list(f["profiles"]) == ["J", "Z"] and "data" not in f
    # Model I results (no bound species) pass the read-back; profiles=none stores only Z
    s1 = sim.run_case("model1_alpha20", str(tmp_path / "m1.h5"), ["n_gel=8", "n_supernatant=16", "n_output=11",
                                                                   "t_end=0.1", "profiles=none"])
    assert s1["status"] == "ok"
    with h5py.File(tmp_path / "m1.h5") as f:
        assert list(f["profiles"]) == ["Z"]
    # a run out of its wall-clock budget -> failure marker with the category
    bad = tmp_path / "bad.h5"
    s2 = sim.run_case("s3_5M", str(bad), ["solver=scipy_bdf", "max_wall_time=0.05", "profiles=J"], str(tmp_path / "bad.log"))
    assert s2["status"] == "failed" and s2["category"] == "out of time"
    from geldp.engine.io import attributes, kind

    a = attributes(bad)
    assert kind(bad) == "marker"
    assert a["status"] == "failed" and a["category"] == "out of time"
    assert a["cause"] == "out-of-time" and np.isfinite(a["t_fail"])
    assert "simulation failed (out of time): s3_5M:" in (tmp_path / "bad.log").read_text()


def test_run_case_bad_input_raises(tmp_path):
    from geldp.engine.parameters import ParameterError

    with pytest.raises(ParameterError):
        sim.run_case("s1_1M", str(tmp_path / "x.h5"), ["no_such_option=1"], str(tmp_path / "x.log"))
    assert not (tmp_path / "x.h5").exists()
    assert "error: ParameterError" in (tmp_path / "x.log").read_text()


def test_families_are_the_cases_figures_show_together():
    figures = {"a": ["x_1", "x_2"], "b": ["x_2", "x_3"], "c": ["y_1"], "d": ["z_1", "z_2"]}
    families = sim.simulation_families(figures, ["x_1", "x_2", "x_3", "y_1", "z_1", "z_2", "w_1"])
    assert families == {"x": ["x_1", "x_2", "x_3"], "y": ["y_1"], "z": ["z_1", "z_2"], "w": ["w_1"]}


def test_simulations_start_family_by_family_the_smallest_first():
    families = {"x": ["x_1", "x_2", "x_3"], "y": ["y_1"], "z": ["z_1", "z_2"]}
    priority = sim.simulation_priorities(families)
    started = sorted(priority, key=priority.get, reverse=True)
    assert started == ["y_1", "z_1", "z_2", "x_1", "x_2", "x_3"]
    assert len(set(priority.values())) == len(priority)  # one order, no ties


WORKER_RUN = """
import sys
from geldp.pipeline import pool, runner
pool.configure(2)  # a pool (>= 2 workers), as with --cores 2
pool.call(runner.run_case, case="s1_1M", out=sys.argv[1], log=sys.argv[2], summary=False,
          sets=["mixing_prefactor=1e300", "max_wall_time=5", "n_gel=16"])  # as jobs.simulate does
pool.shutdown()
"""


def test_integrator_messages_of_a_worker_run_go_to_its_log(tmp_path):
    """A step-size collapse at t = 0 in a pool worker (as in `snakemake --cores 2`): SUNDIALS' and
    scikit-sundae's messages ('[cvHandleFailure, Error: -4] ...') go to the case's log, not to
    the terminal the workflow runs in (they reached it before)."""
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k != "GELDP_DEBUG"}
    log = tmp_path / "s1_1M.log"
    proc = subprocess.run([sys.executable, "-c", WORKER_RUN, str(tmp_path / "s1_1M.h5"), str(log)],
                          capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    text = log.read_text()
    assert "FAILED (marker written)" in text
    assert "cvHandleFailure" not in proc.stdout + proc.stderr, (proc.stdout + proc.stderr)[-2000:]
    assert "integrator messages:" in text and "cvHandleFailure" in text
