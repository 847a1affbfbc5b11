"""Command-line entry point ``geldp``.

    geldp simulate CASE [--set KEY=VALUE ...] --out FILE.h5 [--progress]
    geldp cases [--all]        one case name per line, then its description
    geldp options              every option: key, default, range, meaning
    geldp estimate [--json]    gamma, chi, a, b from the equilibrium conditions

Bad input (unknown case or key, a value outside its range) prints one line naming
it and exits with status 2 before anything is written; a failed or ill-posed run
exits with status 3 and leaves no output file.
"""

from __future__ import annotations

import argparse
import json
import sys

from .parameters import OPTIONS, ParameterError, Parameters, parse_assignments


def _cmd_cases(args) -> int:
    from .cases import CASES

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
    params = Parameters(parse_assignments(args.set))
    values = {
        "gamma": params.gamma, "chi": params.chi, "perm_a": params.perm_a,
        "perm_b": params.perm_b, "mixing_prefactor": params.mixing_prefactor,
        "mixing_prefactor_table_units": params.mixing_prefactor_table_units,
        "initial_height": params.initial_height,
    }
    if args.json:
        print(json.dumps(values, indent=2))
    else:
        for key, value in values.items():
            print(f"{key}\t{value:.6g}")
    return 0


def _cmd_simulate(args) -> int:
    import h5py
    import pde

    from .cases import case_parameters
    from .io import atomic_path, write_result
    from .simulation import simulate

    overrides = parse_assignments(args.set)
    params = case_parameters(args.case, overrides)  # validates before anything is written
    if not args.out.endswith((".h5", ".hdf5")):
        raise ParameterError(f"--out must name an .h5 file, got {args.out!r}")
    progress = args.progress if args.progress is not None else sys.stderr.isatty()
    with atomic_path(args.out) as tmp:
        storage = pde.FileStorage(str(tmp), write_mode="truncate") if params.store_trajectory else None
        result = simulate(params, storage=storage, progress=progress)
        if storage is not None:
            storage.close()
        with h5py.File(tmp, "a") as f:
            write_result(f, result, args.case, extra={"overrides": overrides, "command": " ".join(sys.argv)})
    if not args.quiet:
        s = result.stats
        print(f"{args.case}: h0 = {result.h[0]:.4f}, h_max = {result.h.max():.4f}, "
              f"steps = {s['steps']}, rhs = {s['rhs_evaluations']}, "
              f"wall = {s['wall_time_s']:.3f} s -> {args.out}", file=sys.stderr)
    return 0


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


def main(argv: list[str] | None = None) -> int:
    from .solver import SimulationError

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ParameterError as err:
        print(f"geldp: error: {err}", file=sys.stderr)
        return 2
    except SimulationError as err:
        case = f"{args.case}: " if getattr(args, "case", None) else ""
        print(f"geldp: simulation failed ({err.category}): {case}{err}", file=sys.stderr)
        return 3
    except BrokenPipeError:  # e.g. 'geldp options | head'
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
