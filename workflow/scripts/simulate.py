"""Run one case with the engine's CLI (in-process) and handle its exit status.

0: the engine wrote the result file. 3: the run failed or the model is ill-posed
there; write a failure marker (an HDF5 file with attributes status="failed", reason,
case, overrides and no datasets) so that tables and figures show the gap and its
reason. 2 (bad input) or anything else: fail the rule.
"""

import contextlib
import io
import json
import sys

import h5py

from geldp import __version__
from geldp.cli import main
from geldp.io import atomic_path

smk = snakemake  # noqa: F821 (injected by Snakemake)
case = smk.wildcards.case
out = smk.output[0]
sets = list(smk.params.sets)
argv = ["simulate", case, "--out", out, "--no-progress"]
for item in sets:
    argv += ["--set", item]

err, std = io.StringIO(), io.StringIO()
with contextlib.redirect_stderr(err), contextlib.redirect_stdout(std):
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse errors
        rc = exc.code if isinstance(exc.code, int) else 2
messages = (std.getvalue() + err.getvalue()).strip()

with open(smk.log[0], "w") as log:
    log.write("geldp " + " ".join(argv) + "\n")
    log.write(messages + "\n")
    log.write(f"exit status {rc}\n")

if rc == 3:
    lines = [ln for ln in messages.splitlines() if ln.strip()]
    reason = next((ln.split("simulation failed:", 1)[1].strip() for ln in lines if "simulation failed:" in ln),
                  lines[-1] if lines else "simulation failed (no message)")
    with atomic_path(out) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["status"] = "failed"
            f.attrs["exit_status"] = 3
            f.attrs["reason"] = reason
            f.attrs["case"] = case
            f.attrs["overrides"] = json.dumps(dict(s.split("=", 1) for s in sets))
            f.attrs["code_version"] = __version__
    print(f"simulate {case}: FAILED (marker written): {reason}", file=sys.stderr)
elif rc != 0:
    print(f"simulate {case}: geldp exited with status {rc}: {messages}", file=sys.stderr)
    sys.exit(rc)
