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

Planning writes nothing. While the workflow plans, :func:`planning_pass` reads every planned
result (read only) and names those that cannot be used: corrupt, or not the plan's (another
case, other options: a changed configuration, a file copied in). Each gets a ``set_aside`` job
(:func:`set_aside`: moved to ``results/quarantine/``, or a copy kept there when no plan of this
workflow made it), whose record is an input of the case's simulation, so Snakemake re-makes the
result and, by modification time, everything made from it, for any target and with or without
its own metadata in ``.snakemake/``. The simulation job records what it made
(:func:`made_record`, ``results/readings/<reading>/plans/``), which tells a result of an
earlier configuration of this workflow from a file no plan of it made (docs/reliability.md).
"""

from __future__ import annotations

import datetime
import hashlib
import json
import os
import re
import shutil
import time
from pathlib import Path
from typing import Any

from ..engine.control import process_alive
from ..engine.io import HOST, CorruptResultError, attributes, kind, part_writer, verify_result, write_bytes_atomic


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
    text = json.dumps(identity, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def made_record(folder, name: str, identity: dict[str, Any]) -> Path:
    """Record that this workflow made the result of ``identity`` under ``name`` (the case, or a
    counterfactual run ``<case>@<name>``): ``<folder>/<name>.<hash>.json``, written by the
    simulation job once the result is there. :func:`untrusted_results` reads these to tell a
    result of an earlier configuration of this workflow from a file no plan of it made."""
    path = Path(folder) / f"{name}.{identity_hash(identity)}.json"
    if not path.exists():
        write_bytes_atomic(path, (json.dumps(identity, indent=1, sort_keys=True) + "\n").encode())
    return path


def _untrusted(path: Path, why: str, action: str, quarantine_dir, line: str | None) -> dict[str, Any]:
    """One file to set aside (:func:`set_aside`): its token names the job's record, so the same
    file in the same state is one job, and a new state (a file written again) a new one."""
    st = path.lstat()
    token = hashlib.sha256(f"{path}|{why}|{st.st_size}|{st.st_mtime_ns}".encode()).hexdigest()[:16]
    return {"path": str(path), "why": why, "action": action, "quarantine": str(quarantine_dir),
            "token": token, "line": line}


def untrusted_results(sims, plan: dict[str, dict[str, Any]], records, quarantine_dir) -> list[dict[str, Any]]:
    """Read only (the workflow calls it while it plans, and a plan writes nothing): the results
    of the planned cases (``plan``: name -> :func:`planned_identity`) in ``sims`` that cannot be
    used, each a dict for :func:`set_aside` with ``why`` (one line) and ``action``:

    * ``move``: corrupt (:func:`classify` refuses it): moved to ``quarantine_dir``;
    * ``copy``: a valid file that is not its plan's and that no plan of this workflow made (no
      :func:`made_record` of its own identity in ``records``, e.g. a file copied in or made by
      ``geldp simulate``): a copy is kept in ``quarantine_dir``;
    * ``none``: a result an earlier configuration of this workflow made (``line`` None: the
      caller sums these up in one line).

    Each is re-made by its simulation job, which has the set-aside record as an input."""
    out = []
    for name, planned in plan.items():
        path = Path(sims) / f"{name}.h5"
        if not (path.exists() or path.is_symlink()):
            continue
        try:
            classify(path)
        except CorruptResultError as err:
            out.append(_untrusted(path, str(err), "move", quarantine_dir,
                                  f"integrity: {err}; it is moved to {quarantine_dir}/ and re-made"))
            continue
        attrs = attributes(path)
        why = plan_mismatch(attrs.get("case"), attrs.get("params"), planned, str(path))
        if not why:
            continue
        own = {"case": attrs.get("case"), "params": attrs.get("params")}
        # an earlier plan of this workflow made it: a record of its own identity, under its case
        # or under the name of its file (a counterfactual run <case>@<name>)
        known = isinstance(attrs.get("params"), dict) and any(
            (Path(records) / f"{n}.{identity_hash(own)}.json").exists() for n in (attrs.get("case"), path.stem))
        if known and attrs.get("case") == name.split("@")[0]:
            out.append(_untrusted(path, why, "none", quarantine_dir, None))
        elif known:
            out.append(_untrusted(path, why, "none", quarantine_dir, f"integrity: {why}; it will be re-made"))
        else:
            out.append(_untrusted(path, why, "copy", quarantine_dir,
                                  f"integrity: {why}; no plan of this workflow made it: a copy is kept in "
                                  f"{quarantine_dir}/; it will be re-made"))
    return out


def set_aside(item: dict[str, Any], out) -> Path | None:
    """The ``set_aside`` job: move (``action`` move) or copy (copy) the file of ``item``
    (:func:`untrusted_results`, :func:`broken_parts`) to its quarantine, then write the record
    ``out`` (the file, why, where it went), an input of the job that re-makes the file.
    Returns where the file went (None: nothing to keep, or gone already)."""
    path, dest = Path(item["path"]), None
    if item["action"] == "move" and (path.exists() or path.is_symlink()):
        dest = quarantine(path, item["quarantine"])
    elif item["action"] == "copy" and path.is_file():
        dest = quarantine(path, item["quarantine"], keep=True)
    record = {"item": item, "kept_as": str(dest) if dest else None,
              "at": datetime.datetime.now(datetime.timezone.utc).isoformat()}
    write_bytes_atomic(out, (json.dumps(record, indent=1, sort_keys=True) + "\n").encode())
    return dest


def set_aside_item(record) -> dict[str, Any]:
    """The item an earlier set_aside job recorded in ``record`` (its job's parameters then, the
    same now: Snakemake finds nothing changed), or {} for a record it cannot read."""
    try:
        return json.loads(Path(record).read_text())["item"]
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def set_aside_record(root, path, token: str) -> str:
    """Where the set_aside job of ``path`` (a file under ``root``'s parent, e.g. results/)
    records it: ``<root>/<path under the parent>.<token>.json``."""
    return f"{root}/{Path(path).relative_to(Path(root).parent).as_posix()}.{token}.json"


def set_aside_records(root) -> dict[str, list[str]]:
    """Read only: file -> its set_aside records under ``root`` (:func:`set_aside_record`). A
    record stays an input of the job that re-made its file, so that job's set of inputs, which
    Snakemake compares with the last run's, does not change again."""
    root = Path(root)
    out: dict[str, list[str]] = {}
    for record in sorted(root.rglob("*.json")) if root.is_dir() else []:
        m = re.fullmatch(r"(.+)\.[0-9a-f]{16}\.json", record.relative_to(root).as_posix())
        if m:
            out.setdefault((root.parent / m.group(1)).as_posix(), []).append(record.as_posix())
    return out


STALE_PART_AGE_S = 600.0  # a .part file lives for one write and fsync: seconds at most


def _writer_gone(tmp: Path) -> bool:
    """Whether the process that wrote ``tmp`` (:func:`geldp.engine.io.part_writer`) ran on this
    host and is gone: no process has its id, or it is a zombie (killed, not yet reaped)."""
    writer = part_writer(tmp.name)
    return writer is not None and writer[0] == HOST and not process_alive(writer[1])


def remove_stale_parts(folder, min_age_s: float = STALE_PART_AGE_S) -> list[Path]:
    """Remove the temporary files that killed runs left behind: those of a writer on this host
    that is gone, and any (``.geldp-*.part``, or ``.NAME.XXXX.part`` of earlier versions) not
    modified for ``min_age_s`` seconds; one that another run on this directory is still writing
    is never touched."""
    out = []
    now = time.time()
    for tmp in Path(folder).glob(".*.part"):
        try:
            if _writer_gone(tmp) or now - tmp.stat().st_mtime >= min_age_s:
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


def broken_parts(folder, names, quarantine_dir) -> list[dict[str, Any]]:
    """Read only: the calibration parts ``<folder>/<name>.json`` of ``names`` that
    :func:`read_part` refuses, each a dict for :func:`set_aside` (moved to ``quarantine_dir``,
    so that its job re-makes it)."""
    out = []
    for name in names:
        path = Path(folder) / f"{name}.json"
        if not (path.exists() or path.is_symlink()):
            continue
        try:
            read_part(path, name)
        except CorruptResultError as err:
            dest = Path(quarantine_dir) / Path(name).parent
            out.append(_untrusted(path, str(err), "move", dest, f"integrity: {err}; it is moved to {dest}/ and re-made"))
    return out


class SimulationFailed(RuntimeError):
    """A failed case under the policy ``failed_runs: fail`` (message: case, time, cause)."""


def check_case(case: str, path, policy: str, out, log, config=None, planned: dict[str, Any] | None = None
               ) -> dict[str, Any]:
    """The ``check_simulation`` job: read ``path`` back and apply the failure policy.

    A result must pass :func:`verify` and be the planned one (``planned``:
    :func:`planned_identity`; else the job fails, naming the differing keys, and the next
    run's :func:`planning_pass` has it re-made); a failure marker is recorded as ``not computed``
    (policy ``marker``) or raises :class:`SimulationFailed` naming the case, the time and
    the cause (policy ``fail``). Writes ``out`` (JSON: case, status, reason, size, SHA-256,
    provenance record) only when the check passes.
    """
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
    """Before any job, read only: ``folder`` (or, while it does not exist, the nearest folder
    above it) must be a writable folder on a file system that is neither read-only nor full.
    Raises :class:`NotWritable` naming the folder and the reason."""
    path = Path(folder)
    probe = path
    while not (probe.exists() or probe.is_symlink()) and probe != probe.parent:
        probe = probe.parent
    reason = None
    if not probe.is_dir():
        reason = "Not a directory"
    else:
        st = os.statvfs(probe)
        if st.f_flag & os.ST_RDONLY:
            reason = "Read-only file system"
        elif not os.access(probe, os.W_OK | os.X_OK):
            reason = "Permission denied"
        elif st.f_bavail == 0:
            reason = "No space left on device"
    if reason:
        raise NotWritable(f"{folder}/ cannot be written ({reason}); nothing was run "
                          f"(make it writable, or run in another directory with --directory)")


def planning_pass(sims, quarantine_dir, records, plan: dict[str, dict[str, Any]], out=None) -> list[dict[str, Any]]:
    """While the workflow plans (the main process only), read only: the results of one reading
    that cannot be used (:func:`untrusted_results`). Prints one line per file set aside or not
    made by this workflow, and one line for the results an earlier configuration made; the
    ``set_aside`` jobs (:func:`set_aside`) then move or copy them, and their simulations re-make
    them with everything made from them."""
    import sys

    out = out or sys.stderr
    try:
        items = untrusted_results(sims, plan, records, quarantine_dir) if Path(sims).is_dir() else []
    except OSError as err:
        raise NotWritable(f"the results cannot be checked ({err.strerror or err}: "
                          f"{getattr(err, 'filename', '') or sims}); nothing was run") from None
    for item in items:
        if item["line"]:
            print(item["line"], file=out)
    changed = [item["why"] for item in items if not item["line"]]
    if changed:
        print(f"plan: {len(changed)} result(s) made under other options of this workflow will be re-made "
              f"(first: {changed[0]})", file=out)
    return items
