"""Interruption: kill snakemake in the middle of a full run (SIGINT as Ctrl-C sends it to
the whole process group; SIGKILL to the group, as a crash or an out-of-memory kill would),
run it again, and check that it runs exactly the jobs whose outputs were missing or
incomplete, leaves every finished output untouched, and ends with the same tables as an
uninterrupted run.

Work is guaranteed to be pending when each signal is sent: the test's copy of the workflow
has one extra target, a *gate* job that waits for a file the test creates only before the
final run, so neither interrupted run can have finished (the signal is never late)."""

import base64
import os
import re
import signal
import subprocess
import time
from pathlib import Path

import forkrun
import pytest
import wfutil

pytestmark = pytest.mark.skipif(not wfutil.HAVE_GELDP, reason="geldp CLI not installed")


def outputs_of_dag(d: Path) -> set[str]:
    """Every output file the full DAG makes (from a forced dry run's job listing)."""
    out = wfutil.smk(d, "-n", "-F", "--quiet", "progress").stdout
    files = set()
    for block in out.split("\n\n"):
        for line in block.splitlines():
            line = line.strip()
            if line.startswith("output:"):
                files.update(x.strip() for x in line[len("output:"):].split(","))
    return files


def incomplete(d: Path) -> set[str]:
    """Outputs Snakemake marks incomplete (.snakemake/incomplete/<base64 of the path>)."""
    out = set()
    folder = d / ".snakemake" / "incomplete"
    for p in folder.rglob("*") if folder.is_dir() else []:
        if p.is_file():
            try:
                out.add(base64.urlsafe_b64decode(p.name + "=" * (-len(p.name) % 4)).decode())
            except (ValueError, UnicodeDecodeError):
                pass
    return out


def snapshot(d: Path, outputs: set[str]) -> dict[str, int]:
    """output -> mtime (ns) for the outputs present and complete."""
    inc = incomplete(d)
    return {o: (d / o).stat().st_mtime_ns for o in outputs if (d / o).exists() and o not in inc}


def run_and_kill(d: Path, sig: int, ready, timeout=240) -> int:
    """Start a run, wait until ``ready(d)``, send ``sig`` to its process group, wait."""
    # forked (tests/forkrun.py), the run a process group of its own
    proc = forkrun.start("snakemake", wfutil.smk_args(d), wfutil.env(), d / f"run-{sig}.log")
    t0 = time.time()
    while not ready(d):
        assert proc.poll() is None, "the run ended before it could be interrupted (the gate holds it open)"
        assert time.time() - t0 < timeout
        time.sleep(0.05)
    os.killpg(proc.pid, sig)
    try:
        rc = proc.wait(timeout=120)
    except subprocess.TimeoutExpired:
        alive = subprocess.run(["ps", "-o", "pid,stat,etime,args", "-g", str(proc.pid)],
                               capture_output=True, text=True).stdout
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        tail = (d / f"run-{sig}.log").read_text()[-3000:]
        pytest.fail(f"the run did not stop within 120 s of signal {sig}; still alive:\n{alive}\nlog tail:\n{tail}")
    return rc


def finished_jobs_logged(log: Path, rule_prefix: str = "") -> int:
    """Jobs of rules starting with ``rule_prefix`` that a run's log reports finished."""
    text = log.read_text() if log.exists() else ""
    return len(re.findall(r"Finished jobid: \d+ \(Rule: " + re.escape(rule_prefix), text))


def count(d: Path, pattern: str) -> int:
    return len(list((d / "results").glob(pattern)))


def resume_exactly_missing(d: Path, outputs: set[str], before: dict[str, int]) -> list[str]:
    proc = wfutil.smk(d)
    done = wfutil.finished_jobs(proc.stderr + proc.stdout)
    missing = {o for o in outputs if o not in before}
    after = {o: (d / o).stat().st_mtime_ns for o in outputs}
    # every finished output untouched, every missing one made
    assert {o for o in before if after[o] != before[o]} == set(), "a finished output was re-made"
    assert all((d / o).exists() for o in outputs)
    # as many jobs as there were jobs with a missing output (+ the 'all' target)
    return done, missing


# The trap matters: without it bash ignores a SIGINT that arrives while its ``sleep`` child
# is exiting normally (bash's wait-and-cooperative-exit rule), keeps looping, and Snakemake
# waits for it for ever (about 1 in 100 signals; CI hit it on 2026-12-17).
GATE = """

rule gate:
    output:
        "results/gate.done",
    shell:
        "trap 'exit 130' INT TERM; while [ ! -e release ]; do sleep 0.05; done; touch {output}"
"""


def add_gate(d: Path) -> None:
    """A target that cannot finish before the test creates ``release``."""
    snakefile = d / "Snakefile"
    text = snakefile.read_text()
    assert "        rules.captions.output,\n" in text
    text = text.replace("        rules.captions.output,\n", '        rules.captions.output,\n        "results/gate.done",\n')
    snakefile.write_text(text + GATE)


def test_interrupt_and_resume(clean_run, tmp_path_factory):
    clean = clean_run
    d = tmp_path_factory.mktemp("resume")
    wfutil.copy_workflow(d, wfutil.small_config())
    add_gate(d)
    outputs = outputs_of_dag(d)
    assert len(outputs) > 40 and "results/gate.done" in outputs

    # 1. Ctrl-C once a few simulations exist
    rc = run_and_kill(d, signal.SIGINT, lambda d: count(d, "sims/*.h5") >= 3)
    assert rc != 0
    before = snapshot(d, outputs)
    assert 0 < len(before) < len(outputs)
    planned = wfutil.dry_run_jobs(wfutil.smk(d, "-n").stdout)

    # 2. resume, and SIGKILL that run once it has finished a figure job. Snakemake logs
    # "Finished jobid" after it has recorded the job as complete; a new PNG alone is not
    # enough (the job may still be writing its PDF, and is then planned again)
    rc = run_and_kill(d, signal.SIGKILL, lambda d: finished_jobs_logged(d / f"run-{signal.SIGKILL}.log", "plot_") >= 1)
    assert rc == -signal.SIGKILL
    # SIGKILL leaves Snakemake's lock behind: the one manual step
    wfutil.smk(d, "--unlock")
    before2 = snapshot(d, outputs)
    assert len(before) <= len(before2) < len(outputs)
    planned2 = wfutil.dry_run_jobs(wfutil.smk(d, "-n").stdout)
    assert sum(planned2.values()) < sum(planned.values())

    # 3. open the gate, resume to the end: exactly the missing jobs run, nothing finished is re-made
    (d / "release").touch()
    done, missing = resume_exactly_missing(d, outputs, before2)
    assert sorted(done) == sorted(r for r, n in planned2.items() for _ in range(n))
    made = {o for o in outputs if o not in before2}
    assert made == missing and len(missing) > 0
    assert "Nothing to be done" in wfutil.smk(d, "-n").stdout
    assert not list((d / "results").rglob(".*.part"))

    # nothing lost: the same numbers as the uninterrupted run
    for name in wfutil.TABLES:
        assert wfutil.table_differences(d / "results" / name, clean / "results" / name) == [], name
    (d / "resume-summary.txt").write_text(
        f"interrupted 2 runs; outputs {len(outputs)}; present after SIGINT {len(before)}, after SIGKILL "
        f"{len(before2)}; re-run jobs {len(done)}\n")
