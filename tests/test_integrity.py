"""Result files that cannot be trusted -- corrupt, truncated, altered, of another case, made
with other options -- detected before planning, set aside (results/quarantine/), re-made with
everything that reads them, never plotted; the loaders (geldp.engine.io.load) refuse the
corrupt ones too (geldp.pipeline.integrity)."""

import os
import shutil
import subprocess
import sys
import time

import pytest
import wfutil

from geldp.engine.io import CorruptResultError, load
from geldp.pipeline.integrity import classify, planning_pass, set_aside, untrusted_results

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
    """Every kind of result file the planning pass sets aside, planted at once in a finished run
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

    hour_ago = stamp / 1e9 - 3600  # a temporary file nobody writes any more
    for tmp in (sims / ".s3_0M.h5.abc123.part", check_part):
        os.utime(tmp, (hour_ago, hour_ago))
    before = wfutil.tree_state(d / "results")

    proc = wfutil.smk(d, "-n")
    err = proc.stderr
    lines = [x for x in err.splitlines() if x.startswith("integrity:")]
    assert len(lines) == 5, err
    assert "s1_5M.h5" in err and "s3_5M.h5" in err
    assert "s1_1M.h5: content does not match its digest" in err
    assert "results/readings/physical/sims/s2_R1.00.h5 holds case 's2_R2.00', planned 's2_R1.00'; it will be re-made" in err
    by_hand_line = next(x for x in lines if "s3_0M.h5 was made" in x)
    assert "acid_fraction = 0.012 (planned 0.0)" in by_hand_line and "a copy is kept" in by_hand_line
    assert wfutil.tree_state(d / "results") == before  # the plan moved, copied and removed nothing
    stats = wfutil.dry_run_jobs(proc.stdout)
    assert stats["set_aside"] == 5 and stats["simulate"] == 5 and stats["check_simulation"] == 5
    # exactly the figures that show the five cases (and the tables), nothing else
    remade = {"s1_5M", "s3_5M", "s1_1M", "s2_R1.00", "s3_0M"}
    figs = {r for r in stats if r.startswith("plot_")}
    assert figs == {f"plot_{f}" for f, cases in wfutil.SMALL_FIGURES.items() if remade & set(cases)}, stats
    proc = wfutil.smk(d)
    assert (proc.stdout + proc.stderr).count("removed stale temporary file") == 2 and not check_part.exists()
    assert len(list(quarantine.iterdir())) == 4  # three corrupt files moved, a copy of the one made by hand
    for name in wfutil.TABLES:
        assert wfutil.table_differences(d / wfutil.RESULTS / name, clean / wfutil.RESULTS / name) == [], name
    assert attributes(sims / "s3_0M.h5")["params"] == planned and attributes(sims / "s2_R1.00.h5")["case"] == "s2_R1.00"
    assert "Nothing to be done" in wfutil.smk(d, "-n").stdout


def test_the_planning_pass_keeps_markers_and_results(faults_run, tmp_path):
    from geldp.engine.io import attributes

    faults, _ = faults_run
    sims = tmp_path / "sims"
    shutil.copytree(faults / "results/readings/physical" / "sims", sims)
    plan = {p.stem: {"case": attributes(p)["case"], "params": attributes(p)["params"]} for p in sims.glob("*.h5")}
    assert any(classify(p) == "marker" for p in sims.glob("*.h5"))
    assert untrusted_results(sims, plan, tmp_path / "plans", tmp_path / "q") == []
    assert not (tmp_path / "q").exists()
    assert sorted(p.name for p in sims.glob("*.h5")) == sorted(p.name for p in (faults / "results/readings/physical" / "sims").glob("*.h5"))


@pytest.fixture(scope="module")
def small_result(tmp_path_factory):
    """A real result file of a small run (the engine's API, as `geldp simulate` writes it)."""
    from geldp.engine.cases import case_parameters
    from geldp.engine.io import save_result
    from geldp.engine.simulation import simulate

    path = tmp_path_factory.mktemp("small") / "s1_1M.h5"
    save_result(path, simulate(case_parameters("s1_1M", {"n_gel": 8, "n_supernatant": 8, "t_end": 0.05,
                                                          "n_output": 5})), "s1_1M")
    return path


def _peak_rss_mb() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


@pytest.mark.parametrize("shape", [(10**13,), (2 * 10**8,), (10**6, 10**6)])
def test_a_crafted_dataset_shape_is_refused_before_anything_is_allocated(small_result, tmp_path, shape):
    """A dataset added with a huge shape and few chunks written (a file of a few hundred KB
    claiming up to 72 TiB) is refused by its layout and sizes, in one line, before any
    allocation; the set_aside job quarantines it and the process does not grow."""
    import h5py

    bad = tmp_path / "sims" / "s1_1M.h5"
    bad.parent.mkdir()
    shutil.copy(small_result, bad)
    with h5py.File(bad, "a") as f:
        f.create_dataset("series/crafted", shape=shape, dtype="f8", chunks=tuple(min(n, 1024) for n in shape))
        f["series/crafted"][(0,) * len(shape)] = 1.0  # one chunk written
    assert bad.stat().st_size < 10**7
    before = _peak_rss_mb()
    with pytest.raises(CorruptResultError) as err:
        classify(bad)
    assert "claims shape" in str(err.value) and "\n" not in str(err.value)
    (item,) = untrusted_results(tmp_path / "sims", {"s1_1M": {}}, tmp_path / "plans", tmp_path / "quarantine")
    assert item["action"] == "move" and bad.exists()  # found while planning, read only
    set_aside(item, tmp_path / "record.json")  # the set_aside job
    assert not bad.exists() and len(list((tmp_path / "quarantine").iterdir())) == 1, item
    assert _peak_rss_mb() - before < 100


def test_a_dataset_stored_elsewhere_is_refused(small_result, tmp_path):
    """An external-storage dataset (its bytes in another file, here /etc/hostname) is never read."""
    import h5py

    bad = tmp_path / "s1_1M.h5"
    shutil.copy(small_result, bad)
    with h5py.File(bad, "a") as f:
        f.create_dataset("series/elsewhere", shape=(4,), dtype="u1", external=[("/etc/hostname", 0, 4)])
    with pytest.raises(CorruptResultError, match="external file"):
        classify(bad)


@pytest.mark.parametrize("kind", ["fifo", "directory"])
def test_a_special_file_in_place_of_a_result_never_blocks_and_is_set_aside(tmp_path, kind):
    """A FIFO (opening it would block for ever) or a directory where a result belongs: one line,
    at once, while the workflow plans, and set aside by its set_aside job."""
    import os
    import threading

    sims = tmp_path / "sims"
    sims.mkdir()
    path = sims / "s3_2M.h5"
    os.mkfifo(path) if kind == "fifo" else path.mkdir()
    seen = {}

    def run():  # in a thread: a reader that opens the FIFO would block this test for ever
        import io

        try:
            classify(path)
        except CorruptResultError as err:
            seen["error"] = str(err)
        out = io.StringIO()
        seen["items"] = planning_pass(sims, tmp_path / "quarantine", tmp_path / "plans", {"s3_2M": {}}, out=out)
        seen["lines"] = out.getvalue().splitlines()
        seen["left"] = path.exists()
        set_aside(seen["items"][0], tmp_path / "record.json")

    t = threading.Thread(target=run, daemon=True)
    t.start()
    t.join(10)
    assert not t.is_alive(), f"blocked on the {kind}"
    error, lines = seen.get("error", ""), seen.get("lines")
    assert ("a FIFO" if kind == "fifo" else "a directory") in error and "\n" not in error, error
    assert seen["left"] and len(lines) == 1 and "moved to" in lines[0], lines  # the plan only names it
    assert not path.exists() and len(list((tmp_path / "quarantine").iterdir())) == 1


def test_a_broken_calibration_part_is_named_while_planning_and_moved_by_its_job(tmp_path):
    """geldp.pipeline.integrity.broken_parts (read only, while the workflow plans) names a
    truncated part among the planned ones and leaves it; its set_aside job moves it to the
    quarantine (its folder kept), so the part's job re-makes it."""
    import json

    from geldp.pipeline.integrity import broken_parts

    parts = tmp_path / "parts"
    (parts / "fits").mkdir(parents=True)
    good = {"part": "fits/a", "result": {}, "line": "", "counters": {}, "wall_s": 0.1}
    (parts / "fits" / "a.json").write_text(json.dumps(good))
    (parts / "fits" / "b.json").write_text(json.dumps({**good, "part": "fits/b"})[:20])  # truncated
    (parts / "other.json").write_text("{")  # not a planned part: not this workflow's to set aside
    (item,) = broken_parts(parts, ["fits/a", "fits/b"], tmp_path / "quarantine")
    assert item["path"] == str(parts / "fits" / "b.json") and "not a complete calibration part" in item["line"]
    assert (parts / "fits" / "b.json").exists()
    set_aside(item, tmp_path / "record.json")
    assert not (parts / "fits" / "b.json").exists() and len(list((tmp_path / "quarantine" / "fits").iterdir())) == 1
    assert json.loads((tmp_path / "record.json").read_text())["item"] == item


def _zombie() -> subprocess.Popen:
    """A child that has exited and is not reaped (held until the caller waits for it)."""
    from geldp.engine.control import process_stat

    child = subprocess.Popen([sys.executable, "-c", "pass"])
    deadline = time.monotonic() + 30
    while (process_stat(child.pid) or ["?"])[0] != "Z":
        assert time.monotonic() < deadline, "the child did not exit"
        time.sleep(0.01)
    return child


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs Linux's /proc")
def test_a_stale_part_of_a_killed_writer_is_removed_while_it_is_a_zombie(tmp_path):
    """A worker killed with SIGKILL stays a zombie until init reaps it (about 2 s on the machine
    the tests run on) and a signal to it still succeeds: its temporary file is removed all the
    same. A live writer's file is kept; a gone writer's file is removed."""
    from geldp.engine.control import process_alive
    from geldp.engine.io import HOST
    from geldp.pipeline.integrity import remove_stale_parts

    zombie = _zombie()
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    try:
        assert process_alive(os.getpid()) and not process_alive(zombie.pid) and not process_alive(gone.pid)
        parts = {who: tmp_path / f".geldp-{HOST}-{pid}-abcd1234.part"
                 for who, pid in (("live", os.getpid()), ("zombie", zombie.pid), ("gone", gone.pid))}
        for part in parts.values():
            part.write_bytes(b"partial")
        assert sorted(p.name for p in remove_stale_parts(tmp_path)) == sorted(parts[w].name for w in ("zombie", "gone"))
        assert [p.name for p in tmp_path.iterdir()] == [parts["live"].name]
    finally:
        zombie.wait()
