"""Command-line entry point ``geldp``.

    geldp simulate CASE [--set KEY=VALUE ...] --out FILE.h5 [--progress]
    geldp cases [--all]        one case name per line, then its description
    geldp options              every option: key, default, range, meaning
    geldp estimate [--json]    gamma, chi, a, b from the equilibrium conditions

Bad input (unknown case or key, a value outside its range, an output path that cannot
be written) prints one line naming it and exits with status 2 before anything is
written; a failed or ill-posed run exits with status 3, a result that cannot be
written (a full disk) with 4, an interrupted run (SIGINT, SIGTERM, SIGHUP) with
128 + the signal number; none of them leaves an output or temporary file.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import threading

# Nothing heavier than the standard library is imported before main() runs: its first lines
# take the signals and the standard streams in hand, so Ctrl-C, a closed or a full stream
# at any moment gives one line and the documented exit status, never a traceback.


class ListingError(RuntimeError):
    """A listing (cases, options, estimate) could not be written to standard output."""


def _out(text: str) -> None:
    """A listing line on standard output (the command's product)."""
    try:
        print(text)
    except BrokenPipeError:  # e.g. 'geldp options | head': the reader has what it wanted
        raise
    except (OSError, ValueError, AttributeError) as err:
        raise ListingError(f"cannot write to standard output ({err.strerror if isinstance(err, OSError) else err})") from None


def say(text: str) -> None:
    """A message on standard error; one that cannot be written (a closed or full stream) is
    dropped: it never changes the outcome of a command."""
    try:
        print(text, file=sys.stderr, flush=True)
    except (OSError, ValueError, AttributeError):
        _silence(2)


def _fd_open(fd: int) -> bool:
    try:
        os.fstat(fd)
        return True
    except OSError:
        return False


def _silence(fd: int) -> None:
    """Point ``fd`` at /dev/null (what was buffered for it is dropped at exit, not raised)."""
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        if null != fd:
            os.dup2(null, fd)
            os.close(null)
    except OSError:
        pass


def _usable_streams() -> None:
    """A closed standard descriptor is opened on /dev/null, and its Python stream made, so that
    nothing later fails on it (a descriptor the run opens cannot take its number either)."""
    for fd, name, mode in ((0, "stdin", os.O_RDONLY), (1, "stdout", os.O_WRONLY), (2, "stderr", os.O_WRONLY)):
        if not _fd_open(fd):
            try:
                null = os.open(os.devnull, mode)
                if null != fd:
                    os.dup2(null, fd)
                    os.close(null)
            except OSError:
                continue
        if getattr(sys, name) is None:
            with contextlib.suppress(OSError):
                setattr(sys, name, os.fdopen(fd, "r" if fd == 0 else "w", buffering=1, closefd=False))


def _flush_streams() -> None:
    """Flush stdout and stderr now; a stream that cannot take it is pointed at /dev/null, so
    the interpreter's own flush at exit cannot fail (and set exit status 120)."""
    for fd, name in ((1, "stdout"), (2, "stderr")):
        stream = getattr(sys, name)
        try:
            if stream is not None:
                stream.flush()
        except (OSError, ValueError):
            _silence(fd)
            with contextlib.suppress(OSError, ValueError):
                stream.flush()


def _cmd_cases(args) -> int:
    from .engine.cases import CASES

    for case in CASES.values():
        if case.group == "paper" or args.all:
            _out(f"{case.name}\t{case.description}")
    return 0


def _cmd_options(args) -> int:
    from .engine.parameters import OPTIONS

    for opt in OPTIONS.values():
        default = "auto" if opt.default is None else opt.default
        _out(f"{opt.key}\tdefault={default}\t[{opt.describe_range()}]\t{opt.meaning}")
    return 0


def _cmd_estimate(args) -> int:
    from .engine.parameters import Parameters, parse_assignments

    values = Parameters(parse_assignments(args.set)).estimates()
    if args.json:
        _out(json.dumps(values, indent=2))
    else:
        for key, value in values.items():
            _out(f"{key}\t{value:.6g}")
    return 0


def _name_max(folder) -> int:
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError):
        return 255


def _check_out(path: str) -> None:
    """Refuse an output path that cannot be written, before the run (exit status 2)."""
    import tempfile
    from pathlib import Path

    from .engine.parameters import ParameterError

    if not path.endswith((".h5", ".hdf5")):
        raise ParameterError(f"--out must name an .h5 file, got {path!r}")
    if "\0" in path:
        raise ParameterError("--out: the name holds a NUL character (allowed: a file name ending in .h5)")
    target = Path(path)
    try:
        if target.is_dir():
            raise ParameterError(f"--out {path}: is a directory (allowed: a file name ending in .h5)")
        folder = target.parent if str(target.parent) else Path(".")
        existing = folder
        while not existing.exists():  # the folder is created when the result is written
            existing = existing.parent
        if not existing.is_dir():
            raise ParameterError(f"--out {path}: {existing} is not a folder")
        limit = _name_max(existing)
        long = next((part for part in target.parts if len(os.fsencode(part)) > limit), None)
        if long is not None:
            raise ParameterError(f"--out: the name {long[:40]!r}... has {len(os.fsencode(long))} bytes "
                                 f"(allowed: at most {limit} per file or folder name)")
        fd, probe = tempfile.mkstemp(prefix=".geldp-probe-", dir=existing)
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise ParameterError(f"--out {path[:80]}: cannot write there ({err.strerror or err})") from None


def _flush_c_streams() -> None:
    """Flush the C library's stdio buffers (``fflush(NULL)``): SUNDIALS prints through them, and
    to a file they are flushed only at exit, after the descriptors were put back."""
    import ctypes

    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None).fflush(None)


@contextlib.contextmanager
def _integrator_messages_aside():
    """SUNDIALS writes its warnings and errors from C straight to file descriptors 1 and 2, and
    scikit-sundae prints its error handler's messages to ``sys.stdout``; keep them out of the
    terminal while the run lasts (our one-line messages and the progress bar, on ``sys.stderr``,
    still reach it, through a copy of the original descriptor). The run's own message names the
    integrator's failure. GELDP_DEBUG=1 lets them through."""
    if os.environ.get("GELDP_DEBUG") or threading.current_thread() is not threading.main_thread():
        yield
        return
    import tempfile

    saved = {}
    _flush_streams()
    with tempfile.TemporaryFile() as aside:
        for fd in (1, 2):
            saved[fd] = os.dup(fd)
            os.dup2(aside.fileno(), fd)
        original_stderr = sys.stderr  # sys.stdout still writes to descriptor 1: aside
        sys.stderr = os.fdopen(os.dup(saved[2]), "w", buffering=1)
        try:
            yield
        finally:
            with contextlib.suppress(OSError, ValueError, AttributeError):
                sys.stdout.flush()  # what was printed goes aside too, not to the terminal later
            _flush_c_streams()
            with contextlib.suppress(OSError, ValueError):
                sys.stderr.flush()
            with contextlib.suppress(OSError, ValueError):
                sys.stderr.close()
            sys.stderr = original_stderr
            for fd, copy in saved.items():
                os.dup2(copy, fd)
                os.close(copy)


def _cmd_simulate(args) -> int:
    from .engine import control
    from .engine.cases import case_parameters
    from .engine.parameters import parse_assignments

    overrides = parse_assignments(args.set)
    params = case_parameters(args.case, overrides)  # validates before anything is written
    _check_out(args.out)
    # the integrator and the result format (py-pde, numba, scipy, h5py) only for a valid run:
    # bad input is refused before they load
    from .engine.io import save_result
    from .engine.simulation import simulate
    try:
        progress = args.progress if args.progress is not None else sys.stderr.isatty()
    except (OSError, ValueError, AttributeError):
        progress = False
    with _integrator_messages_aside():
        result = simulate(params, progress=progress)
    try:
        # a stop request that arrives after the solve still wins: nothing is renamed into place
        save_result(args.out, result, args.case, extra={"overrides": overrides, "command": " ".join(sys.argv)},
                    before_commit=control.raise_if_stopped)
    except OSError as err:
        raise OutputError(f"cannot write {args.out}: {err.strerror or err}; nothing written") from None
    if not args.quiet:
        s = result.stats
        say(f"{args.case}: h0 = {result.h[0]:.4f}, h_max = {result.h.max():.4f}, "
            f"steps = {s['steps']}, rhs = {s['rhs_evaluations']}, "
            f"wall = {s['wall_time_s']:.3f} s -> {args.out}")
    return 0


class OutputError(RuntimeError):
    """The result could not be written (a full disk, a vanished folder): exit status 4."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="geldp", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("simulate", help="solve one case and write an HDF5 file")
    p.add_argument("case", help="case name (see 'geldp cases')")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override an option (repeatable)")
    p.add_argument("--out", required=True, help="output file (.h5)")
    p.add_argument("--progress", dest="progress", action="store_true", default=None, help="show a progress bar")
    p.add_argument("--no-progress", dest="progress", action="store_false")
    p.add_argument("--quiet", action="store_true", help="no summary line")
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser("cases", help="list the cases: name, then description")
    p.add_argument("--all", action="store_true", help="include verification cases")
    p.set_defaults(func=_cmd_cases)

    p = sub.add_parser("options", help="list every option with its default, range and meaning")
    p.set_defaults(func=_cmd_options)

    p = sub.add_parser("estimate", help="estimate gamma, chi, a, b (appendix)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_estimate)
    return parser


EXIT_STATUS = {"ok": 0, "internal error": 1, "bad input": 2, "run failed": 3, "output not written": 4}


_SIGNAL_NAMES = {2: "SIGINT (Ctrl-C)", 15: "SIGTERM", 1: "SIGHUP"}


def _take_signals(simulate: bool, received: list[int] | None):
    """The command's signal handling (main thread only). ``simulate``: a signal asks the run
    to stop inside its current step (the imports before it included), a second one stops at
    once; a listing: Ctrl-C raises KeyboardInterrupt, SIGTERM and SIGHUP end the process.
    A signal that arrived earlier (``received``, :mod:`geldp.__main__`) is a stop request.
    Returns (the engine's control module or None, the handlers to restore)."""
    import signal

    if threading.current_thread() is not threading.main_thread():
        return None, {}
    if not simulate:
        for sig, handler in ((signal.SIGINT, signal.default_int_handler), (signal.SIGTERM, signal.SIG_DFL),
                             (signal.SIGHUP, signal.SIG_DFL)):
            if signal.getsignal(sig) is not signal.SIG_IGN:
                signal.signal(sig, handler)
        return None, {}
    from .engine import control

    control.clear_stop()
    previous = control.install_signal_handlers(chain=False, second_interrupt_kills=True)
    return control, previous


def main(argv: list[str] | None = None, received: list[int] | None = None) -> int:
    """Exit status: 0 done, 2 bad input (nothing written), 3 the run failed or is ill-posed
    (nothing written), 4 the result (or a listing) could not be written, 128 + N interrupted
    by signal N (SIGINT 130, SIGTERM 143, SIGHUP 129; nothing written), 1 an internal error.
    ``received``: signals that arrived before this function ran (:mod:`geldp.__main__`)."""
    _usable_streams()
    previous: dict = {}
    stop_control = None
    case = ""
    try:
        args = build_parser().parse_args(argv)
        case = f"{args.case}: " if getattr(args, "case", None) else ""
        stop_control, previous = _take_signals(args.command == "simulate", received)
        if received:
            signum = received[0]
            say(f"geldp: {case}interrupted ({_SIGNAL_NAMES.get(signum, f'signal {signum}')}) before the run "
                "started; nothing written")
            return 128 + signum
        return _run(args, case)
    except KeyboardInterrupt:  # Ctrl-C before the handlers took over, or in a listing
        say(f"geldp: {case}interrupted (SIGINT (Ctrl-C)); nothing written")
        return 130
    except SystemExit as exc:  # argparse: usage errors (2) and --help (0)
        return exc.code if isinstance(exc.code, int) else 2
    except (OSError, ValueError):  # argparse could not print its message (a full stream)
        return 2
    finally:
        if stop_control is not None:
            stop_control.restore_signal_handlers(previous)
            stop_control.clear_stop()
        _flush_streams()


def _run(args, case: str) -> int:
    """Run the command; every failure is one line on stderr and an exit status."""
    from .engine import control
    from .engine.errors import SimulationError
    from .engine.io import CorruptResultError
    from .engine.parameters import ParameterError

    try:
        return args.func(args)
    except ParameterError as err:
        say(f"geldp: error: {err}")
        return EXIT_STATUS["bad input"]
    except SimulationError as err:
        say(f"geldp: simulation failed ({err.category}): {case}{err}")
        return EXIT_STATUS["run failed"]
    except CorruptResultError as err:
        say(f"geldp: simulation failed (unphysical state): {case}the result does not verify: {err}")
        return EXIT_STATUS["run failed"]
    except MemoryError:
        say(f"geldp: simulation failed (out of memory): {case}lower n_gel/n_supernatant/n_output or max_memory_gb")
        return EXIT_STATUS["run failed"]
    except (OutputError, ListingError) as err:
        say(f"geldp: error: {err}")
        return EXIT_STATUS["output not written"]
    except control.RunInterrupted as err:
        say(f"geldp: {case}{err}; nothing written")
        return control.exit_status(err.why)
    except BrokenPipeError:  # e.g. 'geldp options | head'
        _silence(1)
        return 0
    except KeyboardInterrupt:
        raise
    except Exception as err:  # a bug: one line, the traceback on request
        if os.environ.get("GELDP_DEBUG"):
            raise
        say(f"geldp: internal error: {type(err).__name__}: {err} (GELDP_DEBUG=1 shows the traceback)")
        return EXIT_STATUS["internal error"]


if __name__ == "__main__":
    sys.exit(main())
