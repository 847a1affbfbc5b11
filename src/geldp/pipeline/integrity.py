"""Read-back checks of simulation files, used before planning and in every loader.

:func:`verify` is :func:`geldp.io.verify_result`;
:func:`classify` tells a result from a failure marker and raises
:class:`~geldp.io.CorruptResultError` for anything else; :func:`quarantine_corrupt` moves
corrupt files out of the way so that the workflow re-makes them (docs/reliability.md).
"""

from __future__ import annotations

import datetime
import json
import os
import shutil
from pathlib import Path
from typing import Any

from ..engine.io import CorruptResultError, attributes, kind, verify_result, write_bytes_atomic


def verify(path) -> dict[str, Any]:
    """:func:`geldp.io.verify_result` (model-aware, digest-checked); returns the decoded attributes."""
    return verify_result(path)


def classify(path) -> str:
    """'result' or 'marker' (each verified, digest included); raises CorruptResultError."""
    return kind(path)


def quarantine_corrupt(folder, quarantine) -> list[tuple[Path, Path, str]]:
    """Move every corrupt ``*.h5`` in ``folder`` to ``quarantine``; return (from, to, why)."""
    moved = []
    for path in sorted(Path(folder).glob("*.h5")):
        try:
            classify(path)
        except CorruptResultError as err:
            Path(quarantine).mkdir(parents=True, exist_ok=True)
            stamp = datetime.datetime.now().strftime("%Y%m%dT%H%M%S%f")
            dest = Path(quarantine) / f"{path.name}.{stamp}"
            shutil.move(str(path), str(dest))
            moved.append((path, dest, str(err)))
    return moved


def remove_stale_parts(folder) -> list[Path]:
    """Remove temporary files (``.NAME.XXXX.part``) that killed runs left behind."""
    out = []
    for tmp in Path(folder).glob(".*.part"):
        try:
            os.unlink(tmp)
            out.append(tmp)
        except FileNotFoundError:
            pass
    return out


class SimulationFailed(RuntimeError):
    """A failed case under the policy ``failed_runs: fail`` (message: case, time, cause)."""


def check_case(case: str, path, policy: str, out, log, config=None) -> dict[str, Any]:
    """The ``check_simulation`` job: read ``path`` back and apply the failure policy.

    A result must pass :func:`verify`; a failure marker is recorded as ``not computed``
    (policy ``marker``) or raises :class:`SimulationFailed` naming the case, the time and
    the cause (policy ``fail``). Writes ``out`` (JSON: case, status, reason, size, SHA-256,
    provenance record) only when the check passes.
    """
    import hashlib

    from . import provenance

    path = Path(path)
    lines = [f"check {path} (failed_runs: {policy})"]

    def _finish(message=None):
        if message:
            lines.append(message)
        Path(log).parent.mkdir(parents=True, exist_ok=True)
        Path(log).write_text("\n".join(lines) + "\n")

    try:
        what = classify(path)
    except CorruptResultError as err:
        msg = f"check_simulation {case}: corrupt result: {err}; it is re-made on the next run"
        _finish(msg)
        raise CorruptResultError(msg) from None
    record: dict[str, Any] = {"case": case}
    if what == "marker":
        a = attributes(path)
        reason = a.get("reason") or "no reason recorded"
        category = a.get("category")
        cause = f"({category}) {reason}" if category else reason
        if policy == "fail":
            msg = f"check_simulation {case}: simulation failed {cause} [failed_runs: fail]"
            _finish(msg)
            raise SimulationFailed(msg)
        record.update(status="not computed", reason=cause)
    else:
        attrs = attributes(path)  # verified by classify() above
        record.update(status="ok", reason="", result_code_version=attrs.get("code_version"),
                      py_pde_version=attrs.get("py_pde_version"))
    data = path.read_bytes()
    record.update(size_bytes=len(data), sha256=hashlib.sha256(data).hexdigest())
    record["provenance"] = provenance.record(config or {})
    write_bytes_atomic(out, (json.dumps(record, indent=2, sort_keys=True) + "\n").encode())
    _finish(f"{case}: {record['status']} {record['reason']}".rstrip())
    return record


def startup_pass(sims="results/sims", quarantine="results/quarantine", locks=".snakemake/locks", out=None,
                 checks="results/checks") -> int:
    """Before the workflow plans anything: quarantine corrupt result files and remove their
    check records (``checks/{case}.json``, which the default target needs, so Snakemake
    re-makes the file and then, by modification time, everything that reads it; Snakemake
    does not re-make a missing intermediate file on its own) and, when no Snakemake holds
    this directory, remove temporary files of killed runs. Prints one line per file;
    returns the number of files moved."""
    import sys

    out = out or sys.stderr
    sims = Path(sims)
    if not sims.is_dir():
        return 0
    moved = quarantine_corrupt(sims, quarantine)
    for src, dest, why in moved:
        print(f"integrity: {why}; moved to {dest}, it will be re-made", file=out)
        if checks is not None:
            (Path(checks) / f"{src.stem}.json").unlink(missing_ok=True)
    lockdir = Path(locks)
    if not (lockdir.is_dir() and any(lockdir.iterdir())):
        # every folder written with write_bytes_atomic: results and markers, check records
        for folder in (sims, checks):
            if folder is not None and Path(folder).is_dir():
                for tmp in remove_stale_parts(folder):
                    print(f"integrity: removed stale temporary file {tmp}", file=out)
    return len(moved)
