"""Corrupt and truncated result files: detected before planning, moved to
results/quarantine/, re-made with everything that reads them, never plotted; the loaders
(geldp.engine.io.load) refuse them too."""

import shutil

import pytest
import wfutil

from geldp.engine.io import CorruptResultError, load
from geldp.pipeline.integrity import classify, startup_pass

pytestmark = pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp CLI not installed")


def test_loaders_refuse_truncated_files(clean_run, tmp_path):
    clean = clean_run
    for case in ("s1_5M", "model1_alpha20"):
        good = clean / "results" / "sims" / f"{case}.h5"
        assert classify(good) == "result"
        data = good.read_bytes()
        for n, cut in enumerate((len(data) // 2, len(data) - 64, 1000)):
            bad = tmp_path / f"{case}-{n}.h5"
            bad.write_bytes(data[:cut])
            with pytest.raises((CorruptResultError, OSError)):
                load(bad)
            with pytest.raises(CorruptResultError):
                classify(bad)


def test_corrupt_results_are_remade(clean_run, tmp_path):
    # in place on the shared clean run (a copy elsewhere would change the absolute paths of
    # its library inputs and re-run everything); its tables are kept to compare with
    d = clean_run
    clean = tmp_path / "before"
    for name in wfutil.TABLES:
        (clean / "results" / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(d / "results" / name, clean / "results" / name)
    sims = d / "results" / "sims"
    data = (sims / "s1_5M.h5").read_bytes()
    (sims / "s1_5M.h5").write_bytes(data[: len(data) // 3])  # truncated
    (sims / "s3_5M.h5").write_bytes(b"\x89HDF\r\n\x1a\n" + b"\0" * 100)  # garbage with an HDF5 magic
    (sims / ".s3_0M.h5.abc123.part").write_bytes(b"partial")  # a killed run's temporary file
    check_part = d / "results" / "checks" / ".s1_5M.json.def456.part"  # kill -9 while a check was written
    check_part.write_bytes(b"{")
    import h5py

    stamp = (sims / "s1_1M.h5").stat().st_mtime_ns
    with h5py.File(sims / "s1_1M.h5", "a") as f:  # a finite, plausible, wrong value (was trusted: S1b 0.128 -> 0.79)
        f["h"][10] = f["h"][10] + 0.5
    import os

    os.utime(sims / "s1_1M.h5", ns=(stamp, stamp))  # not even newer than its products
    proc = wfutil.smk(d, "-n")
    err = proc.stderr
    assert err.count("integrity:") == 5, err
    assert "s1_5M.h5" in err and "s3_5M.h5" in err and err.count("stale temporary") == 2
    assert not check_part.exists()
    assert "s1_1M.h5: content does not match its digest" in err
    assert len(list((d / "results" / "quarantine").iterdir())) == 3
    stats = wfutil.dry_run_jobs(proc.stdout)
    assert stats["simulate"] == 3 and stats["check_simulation"] == 3
    # exactly the figures that show the three cases (and the tables), nothing else (cases that
    # share figures: three of the eight are re-drawn)
    figs = {r for r in stats if r.startswith("plot_")}
    need = {f"plot_{f}" for f, cases in wfutil.SMALL_FIGURES.items() if {"s1_5M", "s3_5M", "s1_1M"} & set(cases)}
    assert figs == need and 0 < len(need) < len(wfutil.SMALL_FIGURES), stats
    wfutil.smk(d)
    for name in wfutil.TABLES:
        assert wfutil.table_differences(d / "results" / name, clean / "results" / name) == [], name
    assert "Nothing to be done" in wfutil.smk(d, "-n").stdout


def test_startup_pass_keeps_markers_and_results(faults_run, tmp_path):
    faults, _ = faults_run
    sims = tmp_path / "sims"
    shutil.copytree(faults / "results" / "sims", sims)
    assert startup_pass(sims, tmp_path / "q", tmp_path / "locks", checks=tmp_path / "checks") == {}
    assert not (tmp_path / "q").exists()
    assert sorted(p.name for p in sims.glob("*.h5")) == sorted(p.name for p in (faults / "results" / "sims").glob("*.h5"))
