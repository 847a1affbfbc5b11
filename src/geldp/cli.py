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

from .engine.parameters import OPTIONS, ParameterError, Parameters, parse_assignments


def _cmd_cases(args) -> int:
    from .engine.cases import CASES

    for case in CASES.values():
        if case.group == "paper" or args.all:
            print(f"{case.name}\t{case.description}")
    return 0


def _cmd_options(args) -> int:
    for opt in OPTIONS.values():
        default = "auto" if opt.default is None else opt.default
        print(f"{opt.key}\tdefault={default}\t[{opt.describe_range()}]\t{opt.meaning}")
    return 0


def _cmd_estimate(args) -> int:
    values = Parameters(parse_assignments(args.set)).estimates()
    if args.json:
        print(json.dumps(values, indent=2))
    else:
        for key, value in values.items():
            print(f"{key}\t{value:.6g}")
    return 0


def _check_out(path: str) -> None:
    """Refuse an output path that cannot be written, before the run (exit status 2)."""
    import tempfile
    from pathlib import Path

    if not path.endswith((".h5", ".hdf5")):
        raise ParameterError(f"--out must name an .h5 file, got {path!r}")
    target = Path(path)
    if target.is_dir():
        raise ParameterError(f"--out {path}: is a directory (allowed: a file name ending in .h5)")
    folder = target.parent if str(target.parent) else Path(".")
    existing = folder
    while not existing.exists():  # the folder is created when the result is written
        existing = existing.parent
    if not existing.is_dir():
        raise ParameterError(f"--out {path}: {existing} is not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".geldp-probe-", dir=existing)
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise ParameterError(f"--out {path}: cannot write in {existing} ({err.strerror})") from None


@contextlib.contextmanager
def _integrator_messages_aside():
    """SUNDIALS writes its warnings and errors from C straight to file descriptors 1 and 2;
    keep them out of the terminal while the run lasts (our one-line messages and the
    progress bar still reach it, through copies of the original descriptors). The run's
    own message names the integrator's failure. GELDP_DEBUG=1 lets them through."""
    if os.environ.get("GELDP_DEBUG") or threading.current_thread() is not threading.main_thread():
        yield
        return
    import tempfile

    streams = {1: "stdout", 2: "stderr"}
    saved = {}
    with tempfile.TemporaryFile() as aside:
        for fd, name in streams.items():
            getattr(sys, name).flush()
            saved[fd] = (os.dup(fd), getattr(sys, name))
            os.dup2(aside.fileno(), fd)
            setattr(sys, name, os.fdopen(os.dup(saved[fd][0]), "w", buffering=1))
        try:
            yield
        finally:
            for fd, name in streams.items():
                copy, original = saved[fd]
                getattr(sys, name).flush()
                getattr(sys, name).close()
                setattr(sys, name, original)
                os.dup2(copy, fd)
                os.close(copy)


def _cmd_simulate(args) -> int:
    from .engine.cases import case_parameters
    from .engine.io import save_result
    from .engine.simulation import simulate

    overrides = parse_assignments(args.set)
    params = case_parameters(args.case, overrides)  # validates before anything is written
    _check_out(args.out)
    progress = args.progress if args.progress is not None else sys.stderr.isatty()
    with _integrator_messages_aside():
        result = simulate(params, progress=progress)
    try:
        save_result(args.out, result, args.case, extra={"overrides": overrides, "command": " ".join(sys.argv)})
    except OSError as err:
        raise OutputError(f"cannot write {args.out}: {err.strerror or err}; nothing written") from None
    if not args.quiet:
        s = result.stats
        print(f"{args.case}: h0 = {result.h[0]:.4f}, h_max = {result.h.max():.4f}, "
              f"steps = {s['steps']}, rhs = {s['rhs_evaluations']}, "
              f"wall = {s['wall_time_s']:.3f} s -> {args.out}", file=sys.stderr)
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


def main(argv: list[str] | None = None) -> int:
    """Exit status: 0 done, 2 bad input (nothing written), 3 the run failed or is ill-posed
    (nothing written), 4 the result could not be written, 128 + N interrupted by signal N
    (SIGINT 130, SIGTERM 143, SIGHUP 129; nothing written), 1 an internal error."""
    from .engine import control
    from .engine.io import CorruptResultError
    from .engine.solver import SimulationError

    parser = build_parser()
    args = parser.parse_args(argv)
    case = f"{args.case}: " if getattr(args, "case", None) else ""
    previous = {}
    if args.command == "simulate" and threading.current_thread() is threading.main_thread():
        # a signal stops the run inside its current step; a second one stops at once
        control.clear_stop()
        previous = control.install_signal_handlers(chain=False, second_interrupt_kills=True)
    try:
        return args.func(args)
    except ParameterError as err:
        print(f"geldp: error: {err}", file=sys.stderr)
        return EXIT_STATUS["bad input"]
    except SimulationError as err:
        print(f"geldp: simulation failed ({err.category}): {case}{err}", file=sys.stderr)
        return EXIT_STATUS["run failed"]
    except CorruptResultError as err:
        print(f"geldp: simulation failed (unphysical state): {case}the result does not verify: {err}", file=sys.stderr)
        return EXIT_STATUS["run failed"]
    except MemoryError:
        print(f"geldp: simulation failed (out of memory): {case}lower n_gel/n_supernatant/n_output or max_memory_gb",
              file=sys.stderr)
        return EXIT_STATUS["run failed"]
    except OutputError as err:
        print(f"geldp: error: {err}", file=sys.stderr)
        return EXIT_STATUS["output not written"]
    except control.RunInterrupted as err:
        print(f"geldp: {case}{err}; nothing written", file=sys.stderr)
        return control.exit_status(err.why)
    except BrokenPipeError:  # e.g. 'geldp options | head'
        sys.stderr.close()
        return 0
    except Exception as err:  # a bug: one line, the traceback on request
        if os.environ.get("GELDP_DEBUG"):
            raise
        print(f"geldp: internal error: {type(err).__name__}: {err} (GELDP_DEBUG=1 shows the traceback)", file=sys.stderr)
        return EXIT_STATUS["internal error"]
    finally:
        control.restore_signal_handlers(previous)
        control.clear_stop()


if __name__ == "__main__":
    sys.exit(main())
