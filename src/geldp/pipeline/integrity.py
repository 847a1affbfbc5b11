"""Read-back checks of simulation files, used before planning and in every loader.

Two questions are asked of every result file before anything reads it:

* is it intact? :func:`verify` (:func:`geldp.engine.io.verify_result`: layout and content
  digest) and :func:`classify` (a result or a failure marker; anything else raises
  :class:`~geldp.engine.io.CorruptResultError`). The digest protects against accidents (a
  truncated copy, a disk error, an edit by hand), not against a file made on purpose.
* is it the planned one? :func:`plan_mismatch` compares the case and every resolved option
  stored in the file with the ones the configuration plans for it
  (:func:`planned_identity`). A file of another case, or of the same case under other options,
  is valid and still wrong: it is never read as if it were planned.

Each planned identity has a *plan stamp*, ``results/readings/<reading>/plans/<case>.<hash>.json``, an input of
the case's simulation: a new plan is a new stamp, newer than the result, so Snakemake re-makes
the result and, by modification time, everything made from it, for any target and with or
without its own metadata in ``.snakemake/``. :func:`startup_pass`, before the workflow plans
anything, moves corrupt files to ``results/quarantine/`` and renews the stamp of every result
that is not its plan's (a copy goes to the quarantine when no plan of this workflow made it),
so these are re-made too (docs/reliability.md).
"""

from __future__ import annotations

import datetime
import json
import os
import shutil
from pathlib import Path
from typing import Any

from ..engine.io import CorruptResultError, attributes, kind, verify_result, write_bytes_atomic


class PlanMismatch(CorruptResultError):
    """A valid result file that is not the planned one (another case, or other options)."""


def _json_normal(value: Any) -> Any:
    """``value`` as it reads back from a result file's JSON attributes."""
    return json.loads(json.dumps(value, default=str))


def planned_identity(case: str, sets) -> dict[str, Any]:
    """What the result of ``case`` under the ``KEY=VALUE`` options ``sets`` must store: the
    case name and every resolved engine option (``Parameters.as_dict()``), as they read back."""
    from ..engine.cases import case_parameters
    from ..engine.parameters import parse_assignments

    params = case_parameters(case, parse_assignments(list(sets))).as_dict()
    return {"case": case, "params": _json_normal(params)}


def _show(value: Any) -> str:
    return repr(value) if isinstance(value, str) else f"{value}"


def plan_mismatch(stored_case: Any, stored_params: Any, planned: dict[str, Any], name: str) -> str | None:
    """One line saying how a file's stored case and options differ from ``planned``
    (:func:`planned_identity`), or None when they agree."""
    if stored_case != planned["case"]:
        return f"{name} holds case {stored_case!r}, planned {planned['case']!r}"
    if not isinstance(stored_params, dict) or not stored_params:
        return f"{name} records no resolved options (made by an older geldp), planned those of {planned['case']}"
    want = planned["params"]
    keys = sorted(k for k in set(want) | set(stored_params) if stored_params.get(k, "(absent)") != want.get(k, "(absent)"))
    if not keys:
        return None
    shown = ", ".join(f"{k} = {_show(stored_params.get(k, '(absent)'))} (planned {_show(want.get(k, '(absent)'))})"
                      for k in keys[:4])
    more = f" and {len(keys) - 4} more" if len(keys) > 4 else ""
    return f"{name} was made with other options than planned: {shown}{more}"


def check_planned(path, attrs: dict[str, Any], planned: dict[str, Any] | None) -> None:
    """Raise :class:`PlanMismatch` (one line) when the file at ``path`` with the decoded
    attributes ``attrs`` is not the planned result; a result stores its options as ``params``,
    a failure marker (since this check) too."""
    if planned is None:
        return
    why = plan_mismatch(attrs.get("case"), attrs.get("params"), planned, str(path))
    if why:
        raise PlanMismatch(why)


def quarantine(path, quarantine_dir, keep: bool = False) -> Path:
    """Move ``path`` to ``quarantine_dir`` under a time-stamped name, or (``keep``) copy it there
    under a name with its content's digest, once (a file seen again is not copied again);
    returns the quarantined path."""
    import hashlib

    Path(quarantine_dir).mkdir(parents=True, exist_ok=True)
    if keep:
        digest = hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]
        dest = Path(quarantine_dir) / f"{Path(path).name}.{digest}"
        if not dest.exists():
            shutil.copy2(path, dest)
        return dest
    stamp = datetime.datetime.now().strftime("%Y%m%dT%H%M%S%f")
    dest = Path(quarantine_dir) / f"{Path(path).name}.{stamp}"
    shutil.move(str(path), str(dest))
    return dest


def verify(path) -> dict[str, Any]:
    """:func:`geldp.engine.io.verify_result` (model-aware, digest-checked); returns the decoded attributes."""
    return verify_result(path)


def classify(path) -> str:
    """'result' or 'marker' (each verified, digest included); raises CorruptResultError."""
    return kind(path)


def identity_hash(identity: dict[str, Any]) -> str:
    """16 hex digits of SHA-256 over the canonical JSON of a planned identity."""
    import hashlib

    text = json.dumps(identity, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def plan_stamp(folder, case: str, identity: dict[str, Any], renew: bool = False) -> Path:
    """The stamp of ``identity`` (``<folder>/<case>.<hash>.json``), written when missing, and
    rewritten with ``renew`` (its content changes too, so Snakemake, which compares a small
    input's checksum as well as its time, re-runs the jobs that read it)."""
    path = Path(folder) / f"{case}.{identity_hash(identity)}.json"
    if renew or not path.exists():
        stamp = {**identity, "written": datetime.datetime.now(datetime.timezone.utc).isoformat()}
        write_bytes_atomic(path, (json.dumps(stamp, indent=1, sort_keys=True) + "\n").encode())
    return path


def quarantine_corrupt(folder, quarantine_dir) -> list[tuple[Path, Path, str]]:
    """Move every corrupt ``*.h5`` in ``folder`` to ``quarantine_dir``; return (from, to, why)."""
    moved = []
    for path in sorted(Path(folder).glob("*.h5")):
        try:
            classify(path)
        except CorruptResultError as err:
            moved.append((path, quarantine(path, quarantine_dir), str(err)))
    return moved


def outdated_results(folder, plan: dict[str, dict[str, Any]], stamps) -> list[tuple[Path, str, bool, bool]]:
    """The (intact) results in ``folder`` of planned cases that are not their plan's: (path,
    one line naming the difference, whether a plan stamp of this workflow has the file's own
    identity (an earlier plan made it), whether it holds the planned case)."""
    out = []
    for case, planned in plan.items():
        path = Path(folder) / f"{case}.h5"
        if not path.exists():
            continue
        attrs = attributes(path)
        why = plan_mismatch(attrs.get("case"), attrs.get("params"), planned, str(path))
        if why:
            own = {"case": attrs.get("case"), "params": attrs.get("params")}
            # an earlier plan of this workflow made it: a stamp of its own identity, under its case
            # or under the name of its file (a counterfactual run <case>@<name>)
            known = isinstance(attrs.get("params"), dict) and any(
                (Path(stamps) / f"{name}.{identity_hash(own)}.json").exists() for name in (attrs.get("case"), path.stem))
            out.append((path, why, known, attrs.get("case") == case.split("@")[0]))
    return out


def remove_stale_parts(folder) -> list[Path]:
    """Remove temporary files (``.geldp-XXXX.part``, or ``.NAME.XXXX.part`` of earlier
    versions) that killed runs left behind."""
    out = []
    for tmp in Path(folder).glob(".*.part"):
        try:
            os.unlink(tmp)
            out.append(tmp)
        except FileNotFoundError:
            pass
    return out


# ------------------------------------------------------------------- the calibration's parts
# what every part holds (geldp.study.calibration.study.run); written at once (write_bytes_atomic)
PART_KEYS = ("part", "result", "line", "counters", "wall_s")
MAX_PART_BYTES = 64 * 2**20  # a part is a few KB to a few MB of JSON


def read_part(path, name: str | None = None) -> dict[str, Any]:
    """A calibration part (``results/calibration/parts/<name>.json``), checked before it is used:
    a regular file of at most :data:`MAX_PART_BYTES`, JSON, an object with every key of
    :data:`PART_KEYS` and its own name. Anything else (a truncated copy, an edit, a special file)
    is a :class:`~geldp.engine.io.CorruptResultError` of one line naming the file."""
    from ..engine.io import regular_file

    path = Path(path)
    try:
        size = regular_file(path)
        if size > MAX_PART_BYTES:
            raise CorruptResultError(f"{path}: {size} bytes, more than a calibration part holds ({MAX_PART_BYTES})")
        part = json.loads(path.read_bytes())
    except CorruptResultError:
        raise
    except (OSError, ValueError, RecursionError) as err:  # JSONDecodeError, UnicodeDecodeError
        raise CorruptResultError(f"{path}: not a complete calibration part ({type(err).__name__}: "
                                 f"{' '.join(str(err).split())})") from None
    missing = [k for k in PART_KEYS if not isinstance(part, dict) or k not in part]
    if missing:
        raise CorruptResultError(f"{path}: not a complete calibration part (no {', '.join(missing)})")
    if name is not None and part["part"] != name:
        raise CorruptResultError(f"{path}: holds the part {str(part['part'])!r}, expected {name!r}")
    return part


def quarantine_broken_parts(folder, quarantine_dir) -> list[tuple[Path, Path, str]]:
    """Move every calibration part under ``folder`` that :func:`read_part` refuses to
    ``quarantine_dir``, so that Snakemake re-makes it; return (from, to, why)."""
    folder = Path(folder)
    moved = []
    for path in sorted(folder.rglob("*.json")) if folder.is_dir() else []:
        try:
            read_part(path, path.relative_to(folder).with_suffix("").as_posix())
        except CorruptResultError as err:
            moved.append((path, quarantine(path, Path(quarantine_dir) / path.parent.relative_to(folder)), str(err)))
    return moved


class SimulationFailed(RuntimeError):
    """A failed case under the policy ``failed_runs: fail`` (message: case, time, cause)."""


def check_case(case: str, path, policy: str, out, log, config=None, planned: dict[str, Any] | None = None
               ) -> dict[str, Any]:
    """The ``check_simulation`` job: read ``path`` back and apply the failure policy.

    A result must pass :func:`verify` and be the planned one (``planned``:
    :func:`planned_identity`; else the job fails, naming the differing keys, and the next
    run's :func:`startup_pass` has it re-made); a failure marker is recorded as ``not computed``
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
        check_planned(path, attributes(path), planned)
    except PlanMismatch as err:
        msg = f"check_simulation {case}: not the planned result: {err}; it is re-made on the next run"
        _finish(msg)
        raise PlanMismatch(msg) from None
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


# ------------------------------------------------------------------------------ the report
REPORT_CHECK_ENV = "GELDP_REPORT_CHECK"  # set in the dry run below (it must not check again)


def report_requested(argv) -> bool:
    """Whether the command line ``argv`` makes Snakemake's report without running the workflow
    (``--report [FILE]`` without ``--report-after-run``)."""
    args = list(argv)
    wants = any(a == "--report" or a.startswith("--report=") for a in args)
    return wants and "--report-after-run" not in args and not os.environ.get(REPORT_CHECK_ENV)


def report_pending(argv, python: str | None = None, timeout: float = 600.0) -> str | None:
    """One line naming what a report made now would embed that is not current, or None.

    ``argv`` is the ``snakemake --report ...`` command line; the same command without
    ``--report`` and as a dry run (Snakemake's own decision of what is out of date: a missing
    output, a newer input, changed code or parameters, a result not of the current plan) must
    have nothing to do."""
    import subprocess
    import sys

    args, skip = [], False
    for i, a in enumerate(list(argv)[1:], start=1):
        if skip:
            skip = False
            continue
        if a == "--report":
            nxt = list(argv)[i + 1] if i + 1 < len(argv) else ""
            skip = nxt.endswith((".html", ".zip"))
            continue
        if a.startswith("--report="):
            continue
        args.append(a)
    cmd = [python or sys.executable, "-m", "snakemake", *args, "--dry-run"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, REPORT_CHECK_ENV: "1"})
    out = proc.stdout + proc.stderr
    if proc.returncode == 0 and "Nothing to be done" in out:
        return None
    if proc.returncode != 0:
        last = [line for line in out.splitlines() if line.strip()][-1:] or ["no output"]
        return f"the workflow's dry run failed ({last[0].strip()})"
    counts = []
    for line in out.split("Job stats:", 1)[-1].splitlines()[3:]:
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit() and parts[0] != "total":
            counts.append(f"{parts[0]} {parts[1]}")
        elif counts:
            break
    return f"{len(counts) and sum(int(c.split()[1]) for c in counts)} job(s) would run first ({', '.join(counts[:6])}" + (
        ", ...)" if len(counts) > 6 else ")")


class NotWritable(OSError):
    """A folder the workflow writes into cannot be written (one line: which, and why)."""


def check_writable(folder="results") -> None:
    """Before any job: ``folder`` (created if missing) must take a new file. Raises
    :class:`NotWritable` naming the folder and the reason (read-only, no permission, full)."""
    import tempfile

    path = Path(folder)
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".geldp-probe-", dir=path)
        try:
            os.write(fd, b"x")
        finally:
            os.close(fd)
            os.unlink(probe)
    except OSError as err:
        raise NotWritable(f"{folder}/ cannot be written ({err.strerror or err}); nothing was run "
                          f"(make it writable, or run in another directory with --directory)") from None


def startup_pass(sims, quarantine_dir, locks=".snakemake/locks", out=None, checks=None,
                 plan: dict[str, dict[str, Any]] | None = None, stamps=None) -> dict[str, Path]:
    """Before the workflow plans anything (the main process only):

    * corrupt result files go to ``quarantine_dir`` and their check records
      (``checks/{case}.json``, which the default target needs) are removed, so Snakemake
      re-makes them;
    * every planned case (``plan``: case -> :func:`planned_identity`) gets its plan stamp
      (:func:`plan_stamp`); a result that is not its plan's has the stamp renewed, so it is
      re-made, with everything made from it; when no plan stamp of this workflow has the file's
      own identity (a file copied in, or made by hand) a copy is kept in ``quarantine_dir``;
    * when no Snakemake holds this directory, temporary files of killed runs are removed.

    Prints one line per file set aside or not made by this workflow, and one line for the
    results an earlier configuration made; returns case -> the path of its plan stamp."""
    import sys

    out = out or sys.stderr
    sims = Path(sims)
    plan = plan or {}
    try:
        stamp_of = {case: plan_stamp(stamps, case, identity) for case, identity in plan.items()}
        if not sims.is_dir():
            return stamp_of
        moved = quarantine_corrupt(sims, quarantine_dir)
        for src, dest, why in moved:
            print(f"integrity: {why}; moved to {dest}, it will be re-made", file=out)
            if checks is not None:
                (Path(checks) / f"{src.stem}.json").unlink(missing_ok=True)
        changed = []  # made by an earlier plan of this workflow for the same case: the config changed
        for path, why, known, same_case in outdated_results(sims, plan, stamps):
            plan_stamp(stamps, path.stem, plan[path.stem], renew=True)
            if known and same_case:
                changed.append(why)
                continue
            kept = ""
            if not known:
                dest = quarantine(path, quarantine_dir, keep=True)
                kept = f"; no plan of this workflow made it: a copy is kept as {dest}"
            print(f"integrity: {why}{kept}; it will be re-made", file=out)
        if changed:
            print(f"plan: {len(changed)} result(s) made under other options of this workflow will be re-made "
                  f"(first: {changed[0]})", file=out)
    except OSError as err:
        raise NotWritable(f"the results cannot be checked and set aside ({err.strerror or err}: "
                          f"{getattr(err, 'filename', '') or sims}); nothing was run") from None
    lockdir = Path(locks)
    if not (lockdir.is_dir() and any(lockdir.iterdir())):
        # every folder written with write_bytes_atomic: results and markers, check records, stamps
        for folder in (sims, checks, stamps):
            if folder is not None and Path(folder).is_dir():
                for tmp in remove_stale_parts(folder):
                    print(f"integrity: removed stale temporary file {tmp}", file=out)
    return stamp_of
