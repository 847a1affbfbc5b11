"""Run control: wall-clock budgets and cancellation, checked inside every time step.

A run must never hang and must stop promptly when the user (or a workflow manager)
asks it to. Both are checked where the integrators spend their time: in every call of
the right-hand side and of the Jacobian (CVODE, scipy BDF and py-pde's explicit Euler
all call back into :class:`geldp.engine.model.GelDiffusiophoresisPDE` many times per step),
not only between steps, so a single step that never ends is still caught.

* :class:`RunGuard` -- one per run: raises :class:`geldp.engine.errors.SimulationError`
  (cause ``out-of-time``) when the run's ``max_wall_time`` is used up and
  :class:`RunInterrupted` when a stop was requested.
* :func:`request_stop` / :func:`clear_stop` -- a process-wide stop request (a
  :class:`threading.Event`), set from a signal handler: every run in the process, in
  any thread, stops at its next right-hand-side call.
* :func:`install_signal_handlers` -- SIGINT, SIGTERM and SIGHUP request a stop and
  then call the handler that was installed before (so Snakemake's own graceful exit
  still happens, but after the engine's runs have already stopped).
* :func:`process_alive` -- whether a process runs (a zombie does not): a cluster job's
  watch on the process that started it, and the removal of a killed writer's temporary file
  (:func:`geldp.pipeline.integrity.remove_stale_parts`).

Nothing here writes files: the writers (:mod:`geldp.engine.io`) remove their temporary file
when the exception passes through them.
"""

from __future__ import annotations

import os
import signal
import threading
import time

_STOP = threading.Event()
_STOP_REASON = {"why": ""}


class RunInterrupted(Exception):
    """The run was stopped on request (a signal); no result was written."""

    def __init__(self, why: str = "", t: float | None = None):
        super().__init__(f"interrupted ({why or 'stop requested'})" + (f" at t = {t:.6g}" if t is not None else ""))
        self.why = why
        self.t = t

    def __reduce__(self):  # from a worker process (geldp.pipeline.pool), the same message
        return type(self), (self.why, self.t)


def request_stop(why: str = "stop requested") -> None:
    """Ask every run in this process to stop at its next right-hand-side evaluation."""
    _STOP_REASON["why"] = why
    _STOP.set()


def clear_stop() -> None:
    """Forget a stop request (tests; a new command in the same process)."""
    _STOP.clear()
    _STOP_REASON["why"] = ""


def stop_requested() -> bool:
    return _STOP.is_set()


def raise_if_stopped(t: float | None = None) -> None:
    """Raise :class:`RunInterrupted` if a stop was requested (e.g. just before a result is
    committed: a stop request that arrives after the solve still wins over the write)."""
    if _STOP.is_set():
        raise RunInterrupted(_STOP_REASON["why"], t)


def stop_reason() -> str:
    return _STOP_REASON["why"]


def process_stat(pid: int) -> list[str] | None:
    """The fields of Linux's ``/proc/<pid>/stat`` after the command name (which may hold spaces and
    parentheses): state, parent pid, process group, ...; None where it cannot be read."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split() or None
    except (OSError, IndexError):
        return None


def process_alive(pid: int) -> bool:
    """Whether process ``pid`` runs: it exists and is not a zombie. A zombie has ended but is not
    yet reaped, and a signal to it still succeeds; an init that reaps orphans late (some container
    inits do so every few seconds) keeps the workers of a run killed with SIGKILL as zombies for
    that long. Where ``/proc`` cannot be read, a process that exists runs."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: it exists
        pass
    fields = process_stat(pid)
    return fields is None or fields[0] not in ("Z", "X")


class RunGuard:
    """The wall-clock budget and the stop request of one run.

    ``check(t)`` is cheap (a clock read and an event test, ~0.1 us) and is called from
    every right-hand-side and Jacobian evaluation.
    """

    def __init__(self, max_wall_time: float = float("inf")):
        self.max_wall_time = float(max_wall_time)
        self.start = time.perf_counter()
        self.deadline = self.start + self.max_wall_time
        self.t = 0.0  # last model time seen

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def check(self, t: float | None = None) -> None:
        if t is not None and t == t and abs(t) != float("inf"):  # trial times can be NaN
            self.t = float(t)
        if _STOP.is_set():
            raise RunInterrupted(_STOP_REASON["why"], self.t)
        if time.perf_counter() > self.deadline:
            from .errors import SimulationError

            raise SimulationError(
                f"wall-clock budget of {self.max_wall_time:g} s used up at t = {self.t:.6g} "
                "(checked inside the time step)", self.t, "out-of-time")


_SIGNALS = {"SIGINT": "SIGINT (Ctrl-C)", "SIGTERM": "SIGTERM", "SIGHUP": "SIGHUP"}


def install_signal_handlers(chain: bool = True, second_interrupt_kills: bool = False,
                            graceful_interrupt: bool = False) -> dict:
    """SIGINT/SIGTERM/SIGHUP -> :func:`request_stop`, then the previous handler.

    ``chain``: call the handler that was installed before (Snakemake's graceful exit on
    SIGTERM, in a thread of its own; Python's KeyboardInterrupt on SIGINT); SIGHUP, whose default kills the
    process at once, is chained to the SIGTERM handler instead. Without ``chain`` the
    handlers only request the stop (the CLI: the run raises :class:`RunInterrupted`).
    ``graceful_interrupt`` (with ``chain``): the first SIGINT is chained to the SIGTERM handler
    too, a second one to the SIGINT handler (the workflow: Ctrl-C ends the run as SIGTERM does,
    each interrupted job failed and cleaned up by Snakemake, and a second Ctrl-C interrupts at
    once). ``second_interrupt_kills``: a second signal restores the default action (so a second
    Ctrl-C stops at once). Must be called from the main thread; returns the previous
    handlers by signal name.
    """
    previous = {}
    for name in _SIGNALS:
        sig = getattr(signal, name, None)
        if sig is None:
            continue
        previous[name] = signal.getsignal(sig)

    def make(name, label):
        sig = getattr(signal, name)
        before = previous.get(name)
        if name == "SIGHUP" and chain:
            before = previous.get("SIGTERM")
        graceful = previous.get("SIGTERM") if name == "SIGINT" and chain and graceful_interrupt else None

        def handler(signum, frame):
            first = not _STOP.is_set()
            request_stop(label)
            if second_interrupt_kills and not first:
                signal.signal(sig, signal.SIG_DFL)
                signal.raise_signal(sig)
                return
            target = graceful if first and callable(graceful) else before
            if not chain or not callable(target) or target in (signal.SIG_IGN, signal.SIG_DFL):
                return
            if target is signal.default_int_handler:  # raises KeyboardInterrupt: in the main thread
                target(signum, frame)
                return
            # any other handler in a thread of its own: this one may have interrupted the main
            # thread while it holds a lock that the handler takes (Snakemake's graceful exit takes
            # its scheduler's lock, which the main thread holds while it finishes jobs: called
            # here, it would wait for ever)
            threading.Thread(target=target, args=(signum, None), name=f"geldp-{name}", daemon=True).start()

        return handler

    for name, label in _SIGNALS.items():
        if name in previous:
            signal.signal(getattr(signal, name), make(name, label))
    return previous


def restore_signal_handlers(previous: dict) -> None:
    """Put back the handlers :func:`install_signal_handlers` returned."""
    for name, handler in previous.items():
        if handler is not None:
            signal.signal(getattr(signal, name), handler)


def exit_status(why: str) -> int:
    """Conventional exit status 128 + signal number for a stop requested by a signal."""
    for name in _SIGNALS:
        if why.startswith(name):
            return 128 + int(getattr(signal, name))
    return 130
