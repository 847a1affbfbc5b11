"""The `geldp` command line: outputs, file contents, and clean failures."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pde
import pytest
import wfutil

from geldp.cli import main
from geldp.engine.cases import CASES
from geldp.engine.parameters import OPTIONS


def run_cli(*args):
    return wfutil.geldp(*args)


def test_simulate_writes_complete_file(tmp_path):
    out = tmp_path / "sub" / "s1.h5"
    assert main(["simulate", "s1_1M", "--set", "t_end=0.4", "--quiet", "--no-progress", "--out", str(out)]) == 0
    with h5py.File(out) as f:
        t, h = f["t"][()], f["h"][()]
        assert t[0] == 0.0 and t[-1] == pytest.approx(0.4)
        assert h[0] == pytest.approx(0.9057) and h.shape == t.shape
        assert f["series/bound_copper"][0] == pytest.approx(0.018)
        assert f["profiles/J"].shape == (len(t), 32)
        assert f["profiles/strain_rate"].shape == (len(t), 32)
        params = json.loads(f.attrs["params"])
        assert params["t_end"] == 0.4 and set(params) == set(OPTIONS)
        stats = json.loads(f.attrs["solver_stats"])
        assert stats["steps"] > 0 and stats["rhs_evaluations"] > 0 and stats["wall_time_s"] > 0
        assert json.loads(f.attrs["code_version"]) and json.loads(f.attrs["case"]) == "s1_1M"
    # the py-pde trajectory in the same file is readable with py-pde
    storage = pde.FileStorage(str(out), write_mode="read_only")
    assert len(storage) == len(t)
    np.testing.assert_allclose(storage.times, t)
    assert not list(tmp_path.glob("sub/.*part"))  # no temporary files left


@pytest.mark.parametrize(
    "args, message",
    [
        (["simulate", "nope"], "unknown case 'nope'"),
        (["simulate", "s1_1M", "--set", "gamma2=1"], "unknown option 'gamma2'"),
        (["simulate", "s1_1M", "--set", "n_gel=2"], "n_gel=2 is outside its range"),
        (["simulate", "s1_1M", "--set", "rtol"], "--set expects KEY=VALUE"),
    ],
)
def test_bad_input_one_line_nothing_written(tmp_path, capsys, args, message):
    out = tmp_path / "x.h5"
    assert main([*args, "--out", str(out)]) == 2  # the command, in this process
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0]
    assert not out.exists() and not list(tmp_path.iterdir())


def test_ill_posed_run_fails_cleanly(tmp_path):
    out = tmp_path / "x.h5"
    res = run_cli("simulate", "s2_R3.00", "--set", "nu_dp_mode=constant", "--no-progress", "--out", str(out))
    assert res.returncode == 3
    assert "loss of parabolicity at t =" in res.stderr.strip().splitlines()[-1]
    assert not out.exists() and not list(tmp_path.iterdir())


def test_only_requested_profiles_are_stored(tmp_path):
    out = tmp_path / "small.h5"
    args = ["simulate", "s1_1M", "--set", "t_end=0.2", "--set", "profiles=J,strain_rate",
            "--set", "store_trajectory=false", "--quiet", "--no-progress", "--out", str(out)]
    assert main(args) == 0
    with h5py.File(out) as f:
        assert sorted(f["profiles"]) == ["J", "Z", "strain_rate"]
        assert "data" not in f and "t" in f and "h" in f
    assert main(["simulate", "s1_1M", "--set", "profiles=J,nonsense", "--out", str(tmp_path / "x.h5")]) == 2


def test_cases_and_options_listing(capsys):
    assert main(["cases"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    names = [line.split("\t")[0] for line in lines]
    assert names == [n for n, c in CASES.items() if c.group == "paper"]
    assert all(len(line.split("\t")) == 2 for line in lines)
    assert main(["options"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [line.split("\t")[0] for line in lines] == list(OPTIONS)


def test_estimate_json(capsys):
    assert main(["estimate", "--json"]) == 0
    values = json.loads(capsys.readouterr().out)
    assert values["gamma"] == pytest.approx(6.0855, abs=1e-4)
    assert values["perm_b"] == pytest.approx(2.5e8)


def test_verify_result_detects_truncation_and_missing_data(tmp_path):
    from geldp.engine.io import CorruptResultError, verify_result

    out = tmp_path / "ok.h5"
    assert main(["simulate", "s1_1M", "--set", "t_end=0.2", "--quiet", "--no-progress", "--out", str(out)]) == 0
    assert verify_result(out)["case"] == "s1_1M"
    data = out.read_bytes()
    assert verify_result(data)["case"] == "s1_1M"  # the same check of the file's bytes (the write's read-back)
    with pytest.raises(CorruptResultError, match="unreadable"):
        verify_result(data[: len(data) // 2])
    bad = tmp_path / "truncated.h5"
    bad.write_bytes(data[: len(data) // 2])
    with pytest.raises(CorruptResultError, match="unreadable"):
        verify_result(bad)
    partial = tmp_path / "partial.h5"
    partial.write_bytes(data)
    with h5py.File(partial, "a") as f:
        del f["series/bound_copper"]
    with pytest.raises(CorruptResultError, match="bound_copper"):
        verify_result(partial)
    model1 = tmp_path / "model1.h5"
    assert main(["simulate", "model1_alpha20", "--set", "t_end=0.1", "--set", "profiles=none",
                 "--quiet", "--no-progress", "--out", str(model1)]) == 0
    assert verify_result(model1)["case"] == "model1_alpha20"  # no bound species in Model I
    garbage = tmp_path / "garbage.h5"
    garbage.write_text("not hdf5")
    with pytest.raises(CorruptResultError):
        verify_result(garbage)


def test_integrator_messages_stay_out_of_the_terminal(tmp_path):
    """A step-size collapse at t = 0 (mixing_prefactor=1e300): SUNDIALS' and scikit-sundae's own
    messages ('[cvHandleFailure, Error: -4] ...', printed to sys.stdout) stay out of stdout and
    stderr, which hold our one line only; GELDP_DEBUG=1 lets them through."""
    import os
    import subprocess
    import sys

    cmd = [sys.executable, "-m", "geldp", "simulate", "s1_1M", "--set", "mixing_prefactor=1e300",
           "--set", "max_wall_time=5", "--out", str(tmp_path / "b.h5")]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 3 and proc.stdout == "", (proc.stdout, proc.stderr)
    assert len(proc.stderr.splitlines()) == 1 and "step-size collapse" in proc.stderr, proc.stderr
    debug = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env={**os.environ, "GELDP_DEBUG": "1"})
    assert "cvHandleFailure" in debug.stdout + debug.stderr
