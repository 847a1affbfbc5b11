"""Census of bad and extreme input: every engine option with extreme values, end to end.

    python tools/bad_input_census.py [--cases s1_1M,s3_5M,model1_alpha20] [--budget 2]

For each case, every option (``geldp options``) is set to each of a list of extreme values
(NaN, +-inf, 1e400, +-1e300, 1e-300, 0, -1, 2^70, 3.5, '', 'abc', true). Each attempt must
end in exactly one of:

* refused: :class:`geldp.engine.parameters.ParameterError`, one line naming the key (the CLI's
  exit status 2, nothing written);
* ran: the run finished and its result verifies (:func:`geldp.engine.io.result_bytes`);
* failed cleanly: :class:`geldp.engine.errors.SimulationError` (the CLI's exit status 3), within
  the wall-clock budget;

anything else (another exception, a message of several lines, a refusal that does not
name the key, a run over its budget) is a DEFECT and is listed. Runs use a short window
(t_end = 0.05, or the option's own value) and a small grid to keep the census quick.
Exit status 1 if there is any defect.
"""

from __future__ import annotations

import argparse
import collections
import sys
import time

EXTREMES = [float("nan"), float("inf"), -float("inf"), "1e400", 1e300, -1e300, 1e-300, 0, -1, 2**70, 3.5, "",
            "abc", True]
QUICK = {"t_end": 0.05, "n_gel": 12, "n_supernatant": 24, "n_output": 11, "store_trajectory": False}


def attempt(case: str, key: str, value, budget: float) -> tuple[str, str]:
    from geldp.engine.cases import case_parameters
    from geldp.engine.io import result_bytes
    from geldp.engine.parameters import ParameterError
    from geldp.engine.simulation import simulate
    from geldp.engine.solver import SimulationError

    options = {**QUICK, "max_wall_time": budget}
    options.pop(key, None)
    options[key] = value
    try:
        params = case_parameters(case, options)
    except ParameterError as err:
        text = str(err)
        if "\n" in text or key not in text:
            return "DEFECT", f"refusal does not name the key in one line: {text!r}"
        return "refused", text
    except Exception as err:  # noqa: BLE001 - that is what the census looks for
        return "DEFECT", f"{type(err).__name__} while resolving: {err}"
    start = time.perf_counter()
    try:
        result = simulate(params)
        result_bytes(result, case)
    except SimulationError as err:
        took = time.perf_counter() - start
        if took > params.max_wall_time + 5.0:
            return "DEFECT", f"failed after {took:.1f} s, over its budget {params.max_wall_time:g} s"
        return "failed cleanly", f"{err.category}: {str(err)[:120]}"
    except Exception as err:  # noqa: BLE001
        return "DEFECT", f"{type(err).__name__} in the run: {err}"
    took = time.perf_counter() - start
    if took > params.max_wall_time + 5.0:
        return "DEFECT", f"ran {took:.1f} s, over its budget"
    return "ran", ""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", default="s1_1M,s3_5M,model1_alpha20")
    ap.add_argument("--budget", type=float, default=2.0, help="max_wall_time of each run (s)")
    args = ap.parse_args(argv)
    from geldp.engine.parameters import OPTIONS

    counts: collections.Counter = collections.Counter()
    defects = []
    start = time.perf_counter()
    for case in args.cases.split(","):
        for key in OPTIONS:
            for value in EXTREMES:
                outcome, detail = attempt(case, key, value, args.budget)
                counts[outcome] += 1
                if outcome == "DEFECT":
                    defects.append(f"{case} {key}={value!r}: {detail}")
    total = sum(counts.values())
    print(f"{total} attempts ({len(OPTIONS)} options x {len(EXTREMES)} extreme values x "
          f"{len(args.cases.split(','))} cases) in {time.perf_counter() - start:.0f} s:")
    for outcome in ("refused", "ran", "failed cleanly", "DEFECT"):
        print(f"  {outcome:15s} {counts[outcome]}")
    for d in defects:
        print("DEFECT:", d)
    return 1 if defects else 0


if __name__ == "__main__":
    sys.exit(main())
