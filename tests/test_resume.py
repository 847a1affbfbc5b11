"""Interruption: kill snakemake in the middle of a full run (SIGINT as Ctrl-C sends it to
the whole process group; SIGKILL to the group, as a crash or an out-of-memory kill would),
run it again, and check that it runs exactly the jobs whose outputs were missing or
incomplete, leaves every finished output untouched, and ends with the same tables as an
uninterrupted run.

The run is the session fixture ``resumed_run`` (tests/wfutil.py: ``resumed_run``, which
says how work is guaranteed to be pending at each signal); tests/test_determinism.py
compares its tables with the uninterrupted run's, byte for byte."""

import signal

import pytest
import wfutil

pytestmark = pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp CLI not installed")


def test_interrupt_and_resume(resumed_run, clean_run):
    r, d = resumed_run, resumed_run.dir
    assert len(r.outputs) > 40 and "results/gate.done" in r.outputs

    # 1. Ctrl-C once a few simulations are done: some outputs complete, not all
    assert r.rc_sigint != 0
    assert 0 < len(r.after_sigint) < len(r.outputs)

    # 2. the resumed run, SIGKILLed once it has finished a figure job (whose outputs were not
    # complete before): more outputs complete, not all
    assert r.rc_sigkill == -signal.SIGKILL
    assert set(r.after_sigint) < set(r.after_sigkill) < r.outputs

    # 3. the gate opened, resumed to the end: exactly the missing jobs ran, nothing finished was re-made
    before = r.after_sigkill
    assert {o for o in before if r.final_mtimes.get(o) != before[o]} == set(), "a finished output was re-made"
    assert set(r.final_mtimes) == r.outputs, sorted(r.outputs - set(r.final_mtimes))
    done = wfutil.finished_jobs(r.final_run)
    assert sorted(done) == sorted(rule for rule, n in r.planned_after_sigkill.items() for _ in range(n))
    assert "Nothing to be done" in r.dry_run_after
    assert not list((d / "results").rglob(".*.part"))

    # nothing lost: the same numbers as the uninterrupted run
    for name in wfutil.TABLES:
        assert wfutil.table_differences(d / wfutil.RESULTS / name, clean_run / wfutil.RESULTS / name) == [], name
    (d / "resume-summary.txt").write_text(
        f"interrupted 2 runs; outputs {len(r.outputs)}; present after SIGINT {len(r.after_sigint)}, after "
        f"SIGKILL {len(before)}; re-run jobs {len(done)}\n")
