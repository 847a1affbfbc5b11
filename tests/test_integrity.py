"""Result files that cannot be trusted -- corrupt, truncated, altered, of another case, made
with other options -- detected before planning, set aside (results/quarantine/), re-made with
everything that reads them, never plotted; the loaders (geldp.engine.io.load) refuse the
corrupt ones too (geldp.pipeline.integrity)."""

import shutil

import pytest
import wfutil

from geldp.engine.io import CorruptResultError, load
from geldp.pipeline.integrity import classify, startup_pass

pytestmark = pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp CLI not installed")


def test_loaders_refuse_truncated_files(clean_run, tmp_path):
    clean = clean_run
    for case in ("s1_5M", "model1_alpha20"):
        good = clean / "results/readings/physical" / "sims" / f"{case}.h5"
        assert classify(good) == "result"
        data = good.read_bytes()
        for n, cut in enumerate((len(data) // 2, len(data) - 64, 1000)):
            bad = tmp_path / f"{case}-{n}.h5"
            bad.write_bytes(data[:cut])
            with pytest.raises((CorruptResultError, OSError)):
                load(bad)
            with pytest.raises(CorruptResultError):
                classify(bad)


def test_results_that_cannot_be_trusted_are_remade(clean_run, tmp_path):
    """Every kind of result file the start-up pass sets aside, planted at once in a finished run
    (in place on the shared clean run: a copy elsewhere would change the absolute paths of its
    library inputs and re-run everything): a truncated file, garbage with an HDF5 magic, an
    altered value (not even newer than its products), two stale temporary files, a valid
    result of another case, and a result made by hand (the engine's API, as `geldp simulate`
    does) with another acid level. One dry run names each in one line and plans exactly those
    cases, the figures that show them and the tables; the run re-makes them with the plan's
    numbers (docs/reliability.md)."""
    import os

    import h5py

    from geldp.engine.cases import case_parameters
    from geldp.engine.io import attributes, save_result
    from geldp.engine.simulation import simulate

    d = clean_run
    clean = tmp_path / "before"
    for name in wfutil.TABLES:
        (clean / wfutil.RESULTS / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(d / wfutil.RESULTS / name, clean / wfutil.RESULTS / name)
    sims = d / "results/readings/physical" / "sims"
    quarantine = d / "results" / "quarantine" / "physical"
    data = (sims / "s1_5M.h5").read_bytes()
    (sims / "s1_5M.h5").write_bytes(data[: len(data) // 3])  # truncated
    (sims / "s3_5M.h5").write_bytes(b"\x89HDF\r\n\x1a\n" + b"\0" * 100)  # garbage with an HDF5 magic
    (sims / ".s3_0M.h5.abc123.part").write_bytes(b"partial")  # a killed run's temporary file
    check_part = d / "results/readings/physical" / "checks" / ".s1_5M.json.def456.part"  # kill -9 while a check was written
    check_part.write_bytes(b"{")
    stamp = (sims / "s1_1M.h5").stat().st_mtime_ns
    with h5py.File(sims / "s1_1M.h5", "a") as f:  # a finite, plausible, wrong value (was trusted: S1b 0.128 -> 0.79)
        f["h"][10] = f["h"][10] + 0.5
    os.utime(sims / "s1_1M.h5", ns=(stamp, stamp))  # not even newer than its products
    shutil.copy(sims / "s2_R2.00.h5", sims / "s2_R1.00.h5")  # a valid file, of the wrong case
    planned = attributes(sims / "s3_0M.h5")["params"]
    by_hand = simulate(case_parameters("s3_0M", {**{k: planned[k] for k in ("n_gel", "n_supernatant", "n_output")},
                                                 "acid_fraction": 0.012}))
    save_result(sims / "s3_0M.h5", by_hand, "s3_0M")

    proc = wfutil.smk(d, "-n")
    err = proc.stderr
    lines = [x for x in err.splitlines() if x.startswith("integrity:")]
    assert len(lines) == 7, err
    assert "s1_5M.h5" in err and "s3_5M.h5" in err and err.count("stale temporary") == 2
    assert not check_part.exists()
    assert "s1_1M.h5: content does not match its digest" in err
    assert "results/readings/physical/sims/s2_R1.00.h5 holds case 's2_R2.00', planned 's2_R1.00'; it will be re-made" in err
    by_hand_line = next(x for x in lines if "s3_0M.h5 was made" in x)
    assert "acid_fraction = 0.012 (planned 0.0)" in by_hand_line and "a copy is kept" in by_hand_line
    assert len(list(quarantine.iterdir())) == 4  # three corrupt files moved, a copy of the one made by hand
    stats = wfutil.dry_run_jobs(proc.stdout)
    assert stats["simulate"] == 5 and stats["check_simulation"] == 5
    # exactly the figures that show the five cases (and the tables), nothing else
    remade = {"s1_5M", "s3_5M", "s1_1M", "s2_R1.00", "s3_0M"}
    figs = {r for r in stats if r.startswith("plot_")}
    assert figs == {f"plot_{f}" for f, cases in wfutil.SMALL_FIGURES.items() if remade & set(cases)}, stats
    wfutil.smk(d)  # (it names the two valid files again: they are still there, to be re-made)
    assert len(list(quarantine.iterdir())) == 4  # the copy is kept once
    for name in wfutil.TABLES:
        assert wfutil.table_differences(d / wfutil.RESULTS / name, clean / wfutil.RESULTS / name) == [], name
    assert attributes(sims / "s3_0M.h5")["params"] == planned and attributes(sims / "s2_R1.00.h5")["case"] == "s2_R1.00"
    assert "Nothing to be done" in wfutil.smk(d, "-n").stdout


def test_startup_pass_keeps_markers_and_results(faults_run, tmp_path):
    faults, _ = faults_run
    sims = tmp_path / "sims"
    shutil.copytree(faults / "results/readings/physical" / "sims", sims)
    assert startup_pass(sims, tmp_path / "q", tmp_path / "locks", checks=tmp_path / "checks") == {}
    assert not (tmp_path / "q").exists()
    assert sorted(p.name for p in sims.glob("*.h5")) == sorted(p.name for p in (faults / "results/readings/physical" / "sims").glob("*.h5"))
