"""The end of a workflow run (geldp.pipeline.shutdown): the scheduler's timers are cancelled,
and nothing else."""

from __future__ import annotations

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
