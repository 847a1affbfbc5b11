"""The end of a workflow run (geldp.pipeline.shutdown): the scheduler's timers are cancelled,
and nothing else; the heap is frozen at exit, and a file nobody closed still gets its data."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import threading

from geldp.pipeline import shutdown


class _Scheduler:
    """Starts its timers the way Snakemake's JobScheduler does (a lambda in a method of that name)."""

    def __init__(self):
        self.released = threading.Event()

    def _schedule_reevalutation(self, delay):
        timer = threading.Timer(delay, lambda: self.released.set())
        timer.start()
        return timer


def test_only_the_schedulers_timers_are_cancelled():
    scheduler = _Scheduler()
    ours = scheduler._schedule_reevalutation(30.0)
    other = threading.Timer(30.0, lambda: None)
    other.start()
    try:
        assert shutdown.release_scheduler_timers() == 1
        ours.join(5.0)
        assert not ours.is_alive(), "the scheduler's timer still holds the process"
        assert not scheduler.released.is_set(), "a cancelled timer must not call its function"
        assert other.is_alive(), "a timer that is not the scheduler's was cancelled"
        assert shutdown.release_scheduler_timers() == 0
    finally:
        other.cancel()
        ours.cancel()


def test_snakemake_still_names_its_timer_so():
    """The timers are recognised by the method that starts them: a Snakemake that renames
    it makes this fail (and the exit wait of up to 1 s would be back)."""
    import inspect

    from snakemake.scheduling.job_scheduler import JobScheduler

    method = getattr(JobScheduler, shutdown._SCHEDULER_TIMER)
    assert "threading.Timer(" in inspect.getsource(method)


_CHILD = textwrap.dedent(
    """
    import atexit, gc, sys
    from geldp.pipeline import shutdown

    out, mode = sys.argv[1], sys.argv[2]
    if mode in ("hook", "frozen at the start"):
        shutdown.skip_final_collection()
        shutdown.skip_final_collection()  # registered once
    elif mode == "freeze only":  # the hook without its flush: what it guards against
        atexit.register(gc.freeze)

    class Cycle:
        def __del__(self):
            with open(out + ".collected", "w") as fh:
                fh.write("yes")

    a, b = Cycle(), Cycle()
    a.other, b.other = b, a
    del a, b
    unclosed = open(out, "w")  # never closed: its buffer is written when it is destroyed
    unclosed.write("the data")
    if mode == "frozen at the start":  # onstart's freeze, after the file was opened
        assert shutdown.freeze_planned_heap() > 0
    """
)


def test_the_frozen_exit_keeps_the_data_of_a_file_nobody_closed(tmp_path):
    got = {}
    for mode in ("hook", "freeze only", "plain", "frozen at the start"):
        out = tmp_path / mode.replace(" ", "_")
        proc = subprocess.run([sys.executable, "-c", _CHILD, str(out), mode], capture_output=True, text=True,
                              timeout=60)
        assert proc.returncode == 0 and not proc.stderr, proc.stderr
        collected = out.with_name(out.name + ".collected").exists()
        got[mode] = (out.read_text(), collected)
    assert got["plain"] == ("the data", True)  # the interpreter's own exit: flushed, cycle collected
    assert got["freeze only"] == ("", False)  # the failure the flush prevents: the data is lost
    assert got["hook"] == ("the data", False)  # frozen (the final collection skipped the cycle), and flushed
    assert got["frozen at the start"] == ("the data", False)  # a file frozen with the heap is flushed too
