"""HDF5 result files and failure markers: the one owner of the file format.

Layout of a result (all arrays float64):

* ``t`` (nt), ``h`` (nt): time t/tau and gel height h/H = int_0^1 J dZ.
* ``series/<name>`` (nt): integrated amounts (``bound_copper`` = phi^(b)_total,
  ``copper_total``, ``acid_total``, ...), the parabolicity margin,
  ``flow_speed`` U(t) (Scenario 3, Eq. flow) and ``interface_velocity`` dh/dt.
* ``profiles/Z`` (N) gel cell centres, ``profiles/z_supernatant`` (nt, M) lab-frame
  heights of the supernatant cell centres (units of H), ``profiles/<field>`` (nt, N)
  for J and the nominal gel fractions, ``profiles/supernatant_<species>`` (nt, M)
  true fractions, ``profiles/strain_rate`` d(eps)/dt = dJ/dt, ``profiles/mobility``
  nu_DP(Z, t), ``profiles/diffusiophoretic_force`` F_DP = -d(nu_DP Phi^(0))/dZ,
  ``profiles/elastic_force`` (1/2) d(J - 1/J)/dZ.
* ``times`` and ``data`` (optional): the raw py-pde FieldCollection trajectory in the
  layout of ``pde.FileStorage`` (readable with ``pde.FileStorage(path)``).
* attributes, each a JSON string (the convention of ``pde.FileStorage``): ``case``,
  ``params`` (every option), ``estimated``, ``solver_stats``, ``code_version``,
  ``py_pde_version``, ``created``, ``overrides``, ``command``, and
  ``content_sha256``: the digest of every dataset and attribute (see
  :func:`content_digest`), so an altered file is detected, not only a truncated one.

A *failure marker* (a run that failed or lost well-posedness) has no datasets and the
attributes ``status`` = ``"failed"``, ``category``, ``cause``, ``t_fail``, ``reason``,
``case``, ``overrides``, ``params`` (every resolved option, as a result's), ``code_version``
and ``content_sha256``, JSON-encoded like a result's.

Writing (:func:`save_result`, :func:`save_marker`) never opens the target with HDF5:
the file is built in memory (h5py on a :class:`io.BytesIO`), read back by HDF5 from those bytes
(a file image) and verified, then written with one ordinary write to a temporary name in the target
folder, flushed to disk and renamed. No file descriptor holding an HDF5 lock exists at
any time, so a process forked by another thread (Snakemake's jobs, ``git``) cannot
inherit one, and a full disk is an ordinary ``OSError`` instead of a crash inside HDF5.
Result files are write-once; every reader opens them with HDF5's advisory locking off
(:func:`open_h5`), which only guards a file being written while it is read, something
this layout never does. See docs/reliability.md, "Concurrency".
"""

from __future__ import annotations

import datetime
import hashlib
import io
import json
import os
import socket
import stat
import tempfile
from pathlib import Path
from typing import Any, BinaryIO

import h5py
import numpy as np
from h5py import h5d, h5f, h5o, h5s, h5t

from .. import __version__

DIGEST_ATTR = "content_sha256"
STATUS_OK = "ok"
STATUS_FAILED = "failed"


class CorruptResultError(ValueError):
    """A result file that cannot be trusted (truncated, incomplete, altered, inconsistent)."""


def _json_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return str(obj)


def _encode(value) -> str:
    return json.dumps(value, default=_json_default)


# ----------------------------------------------------------------------------- low level
def regular_file(path: str | os.PathLike) -> int:
    """The size of the regular file at ``path``; :class:`CorruptResultError` (one line) for
    anything else in its place (a directory, a FIFO, a device, a socket: opening a FIFO would
    block for ever). :class:`FileNotFoundError` when nothing is there."""
    info = os.stat(path)
    if not stat.S_ISREG(info.st_mode):
        what = next((name for test, name in _SPECIAL if test(info.st_mode)), "not a regular file")
        raise CorruptResultError(f"{path}: {what} in place of a result file, not a regular file")
    return info.st_size


_SPECIAL = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
            (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def open_h5(source: str | os.PathLike | BinaryIO | bytes, mode: str = "r") -> h5py.File:
    """Open a result file for reading, without HDF5 locks: a path (a regular file only:
    :func:`regular_file`), a file-like object, or the file's bytes (read by HDF5 from memory:
    about 10 % less time than the same bytes as a file-like object, whose every read is a
    Python call)."""
    if isinstance(source, (str, os.PathLike)):
        if mode == "r":
            regular_file(source)
        return h5py.File(source, mode, locking=False)
    if isinstance(source, bytes):
        if mode != "r":
            raise ValueError("a file's bytes are opened read-only")
        if hasattr(h5f, "open_file_image"):
            try:
                return h5py.File(h5f.open_file_image(source))
            except ValueError:  # HDF5's refusal reads "Not a file id"
                raise OSError("not a complete HDF5 file (truncated, or not HDF5)") from None
        source = io.BytesIO(source)
    return h5py.File(source, mode)


def read_attrs(f: h5py.File) -> dict[str, Any]:
    """Root attributes, JSON-decoded (a value that is not JSON is returned as text)."""
    return _decode(dict(f.attrs.items()))


# the storage layouts this format writes (contiguous numbers; the trajectory chunked, to be
# extendable as pde.FileStorage's); compact is HDF5's choice for tiny data
_LAYOUTS = {h5d.CONTIGUOUS, h5d.CHUNKED, h5d.COMPACT}


def _dataset_layout(f: h5py.File, name: str):
    """Open dataset ``name`` and check, before anything is read or allocated, that it is what
    this format writes: numbers (real or integer), a simple shape, its own bytes in this file
    (no external file, no virtual dataset, no filter), and as many bytes stored as its shape
    claims (a crafted shape of 10^13 elements in a 400 KB file is refused, never allocated).
    Returns the open dataset and the bytes it holds."""
    dset = h5d.open(f.id, name.encode())
    dtype = dset.dtype
    if dtype.kind not in "biuf" or dset.get_space().get_simple_extent_type() != h5s.SIMPLE:
        raise CorruptResultError(f"dataset {name!r} is not an array of numbers ({dtype}), as this format writes")
    plist = dset.get_create_plist()
    if plist.get_layout() not in _LAYOUTS or plist.get_external_count() or plist.get_nfilters():
        raise CorruptResultError(f"dataset {name!r} is stored in a way this format never writes "
                                 "(an external file, a virtual dataset or a filter)")
    nbytes = int(np.prod(dset.shape, dtype=object)) * dtype.itemsize
    stored = dset.get_storage_size()
    if nbytes > stored:
        raise CorruptResultError(f"dataset {name!r} claims shape {tuple(dset.shape)} ({nbytes:.3g} bytes) "
                                 f"but stores {stored} bytes")
    return dset, nbytes


def _read_all(f: h5py.File, size: int | None = None) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Every dataset (name -> array, read once) and every raw root attribute of an open file.
    Each dataset's layout and size is checked first (:func:`_dataset_layout`), and with the
    file's ``size`` in bytes also their sum: nothing is allocated that the file cannot hold."""
    names: list[str] = []

    def visit(name, info):
        if info.type == h5o.TYPE_DATASET:
            names.append(name.decode() if isinstance(name, bytes) else name)

    h5o.visit(f.id, visit, info=True)
    opened = {name: _dataset_layout(f, name) for name in names}
    total = sum(nbytes for _, nbytes in opened.values())
    if size is not None and total > size:
        raise CorruptResultError(f"its datasets claim {total} bytes, more than the file's {size}")
    out = {}
    for name, (dset, _) in opened.items():
        out[name] = np.empty(dset.shape, dtype=dset.dtype)
        if out[name].size:  # numbers, straight into the array (~5x less overhead than f[name][()])
            dset.read(h5s.ALL, h5s.ALL, out[name])
    return out, dict(f.attrs.items())


def _digest(datasets: dict[str, np.ndarray], raw_attrs: dict[str, Any]) -> str:
    h = hashlib.sha256()
    for name in sorted(datasets):
        data = datasets[name]
        h.update(f"{name}|{data.dtype.str}|{data.shape}|".encode())
        h.update(np.ascontiguousarray(data).reshape(-1).view(np.uint8))  # its bytes, not copied
    for key in sorted(raw_attrs):
        if key == DIGEST_ATTR:
            continue
        value = raw_attrs[key]
        h.update(f"@{key}=".encode())
        h.update(value.encode() if isinstance(value, str) else np.asarray(value).tobytes())
    return h.hexdigest()


def content_digest(f: h5py.File) -> str:
    """SHA-256 over every dataset (name, dtype, shape, values) and every root attribute
    except the digest itself, in sorted order."""
    return _digest(*_read_all(f))


def _decode(raw_attrs: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in raw_attrs.items():
        if isinstance(value, bytes):
            value = value.decode()
        try:
            out[key] = json.loads(value)
        except (TypeError, ValueError):
            out[key] = value if isinstance(value, str) else str(value)
    return out


def _file_mode() -> int:
    """0o666 minus the process umask (read without changing it: os.umask is not thread-safe)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return 0o666 & ~int(line.split()[1], 8)
    except OSError:
        pass
    return 0o644


# this host's name as a temporary file carries it (write_bytes_atomic)
HOST = "".join(c if c.isalnum() or c in ".-" else "_" for c in socket.gethostname())[:32] or "host"


def part_writer(name: str) -> tuple[str, int] | None:
    """(host, process id) of the writer of the temporary file ``name`` (``.geldp-HOST-PID-
    XXXXXXXX.part``, :func:`write_bytes_atomic`), or None for a name of another form."""
    if not (name.startswith(".geldp-") and name.endswith(".part")):
        return None
    head, _, rest = name[len(".geldp-"):-len(".part")].rpartition("-")
    host, _, pid = head.rpartition("-")
    return (host, int(pid)) if host and pid.isdigit() and rest else None


def write_bytes_atomic(path: str | os.PathLike, data: bytes, before_commit=None) -> None:
    """Write ``data`` to ``path``: temporary file in the same folder, fsync, rename.

    The temporary name is short (``.geldp-HOST-PID-XXXXXXXX.part``: the writer's host, at most
    32 characters, and process id, so a later run can tell one a killed process left from one
    still being written), so any name the folder accepts can be written. The descriptor is not inheritable (PEP 446) and holds no lock;
    ``before_commit()``, when given, is called just before the rename and may raise (a stop
    request: :func:`geldp.engine.control.raise_if_stopped`); on any error (a full disk, an
    interruption) the temporary file is removed and the target is left as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".geldp-{HOST}-{os.getpid()}-", suffix=".part", dir=path.parent)
    try:
        os.fchmod(fd, _file_mode())
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        if before_commit is not None:
            before_commit()
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def _finish(build) -> bytes:
    """Run ``build(f)`` on an in-memory HDF5 file, add the digest, return the bytes.

    ``build`` returns every dataset it wrote (name -> the array it passed to HDF5), so the
    digest is computed from those arrays instead of reading the file back; the read-back
    (:func:`verify_result` of the bytes, by the caller) then checks that HDF5 stored exactly
    them: a dataset written but not returned, or stored differently, fails it."""
    buf = io.BytesIO()
    with h5py.File(buf, "w") as f:
        datasets = build(f) or {}
        f.attrs[DIGEST_ATTR] = _encode(_digest(datasets, dict(f.attrs.items())))
    return buf.getvalue()


def _put(f: h5py.Group, datasets: dict[str, np.ndarray], name: str, data, **kwargs) -> None:
    """Create dataset ``name`` and remember the array (for the digest). A plain array of
    numbers goes through h5py's low-level API (contiguous layout, as ``create_dataset``
    makes it; about half its overhead); options (``maxshape``) through ``create_dataset``."""
    data = np.ascontiguousarray(data)
    path = f"{f.name.rstrip('/')}/{name}".lstrip("/")
    if kwargs or data.dtype.kind not in "biuf" or data.ndim == 0:
        f.create_dataset(name, data=data, **kwargs)
    else:
        dset = h5d.create(f.id, name.encode(), h5t.py_create(data.dtype), h5s.create_simple(data.shape))
        if data.size:
            dset.write(h5s.ALL, h5s.ALL, data)
    datasets[path] = data


# ----------------------------------------------------------------------------- results
def profiles(result) -> dict[str, np.ndarray]:
    """Named profile arrays (nt, n) of a :class:`~geldp.simulation.Result`."""
    model = result.model
    out: dict[str, np.ndarray] = {"Z": model.Z}
    # physical heights of the supernatant cell centres (units of H; cell 0 moves with h)
    out["z_supernatant"] = model.cell_centres_all(result.states[:, model.i_height])
    gels = model.gel_states(result.states)  # (nt, N, nvg)
    for i, name in enumerate(model.gel_fields):
        out[name] = gels[:, :, i]
    sup = model.supernatant_fractions_all(result.states)
    out["supernatant_copper"] = sup[:, :, 0]
    if model.model2:
        out["supernatant_acid"] = sup[:, :, 1]
    out["strain_rate"] = result.rates["strain_rate"]
    out["mobility"] = result.rates["mobility"]
    # F_DP = -d(nu_DP Phi^(0))/dZ (Fig. app_figure2), second-order differences
    out["diffusiophoretic_force"] = -np.gradient(out["mobility"] * out["free_copper"], model.Z, axis=1)
    J = out["J"]
    out["elastic_force"] = np.gradient(0.5 * (J - 1.0 / J), model.Z, axis=1)
    return out


def write_attrs(f: h5py.File, result, case: str, extra: dict[str, Any] | None = None) -> None:
    """Root attributes, each JSON-encoded (the convention of ``pde.FileStorage``)."""
    import pde

    attrs = {
        "case": case,
        "params": result.params.as_dict(),
        "estimated": result.params.estimated,
        "solver_stats": result.stats,
        "code_version": __version__,
        "py_pde_version": pde.__version__,
        "created": datetime.datetime.now(datetime.timezone.utc).isoformat(),
    }
    attrs.update(extra or {})
    for key, value in attrs.items():
        f.attrs[key] = _encode(value)


def _write_trajectory(f: h5py.File, trajectory, datasets: dict[str, np.ndarray]) -> None:
    """The raw py-pde trajectory (a ``pde.MemoryStorage``) in ``pde.FileStorage``'s layout."""
    from pde.tools.misc import hdf_write_attributes

    data = np.asarray(trajectory.data)
    _put(f, datasets, "times", np.asarray(trajectory.times, dtype=float), maxshape=(None,))
    _put(f, datasets, "data", data, maxshape=(None, *data.shape[1:]))
    info = dict(trajectory.info)
    info["data_length"] = len(data)
    hdf_write_attributes(f, info)


def write_result(f: h5py.File, result, case: str, extra: dict[str, Any] | None = None) -> dict[str, np.ndarray]:
    """The datasets and attributes of a result, into an open (in-memory) HDF5 file; returns
    the datasets written (name -> array)."""
    datasets: dict[str, np.ndarray] = {}
    _put(f, datasets, "t", result.t)
    _put(f, datasets, "h", result.h)
    g = f.create_group("series")
    for key, value in result.series.items():
        _put(g, datasets, key, value)
    g = f.create_group("profiles")
    _put(g, datasets, "Z", result.model.Z)
    wanted = result.params.profile_names
    if wanted:
        for key, value in profiles(result).items():
            if key in wanted:
                _put(g, datasets, key, value)  # uncompressed: gzip saves ~12 % on these floats and costs 5x the write
    trajectory = getattr(result, "trajectory", None)
    if trajectory is not None and len(trajectory) > 0:
        _write_trajectory(f, trajectory, datasets)
    write_attrs(f, result, case, extra)
    return datasets


def result_bytes(result, case: str, extra: dict[str, Any] | None = None) -> bytes:
    """A complete, verified result file as bytes (raises CorruptResultError otherwise)."""
    data = _finish(lambda f: write_result(f, result, case, extra))
    verify_result(data, name=f"result of {case}")
    return data


def save_result(path: str | os.PathLike, result, case: str, extra: dict[str, Any] | None = None,
                before_commit=None) -> None:
    """Build, verify and atomically write a result file.

    Args:
        path: the target (its folder is created).
        result: a :class:`~geldp.engine.simulation.Result`.
        case: the case name stored with it.
        extra: more root attributes (JSON-encoded), e.g. the overrides, the command, provenance.
        before_commit: called just before the file is renamed into place (see
            :func:`write_bytes_atomic`).

    Raises:
        CorruptResultError: the built file does not verify (nothing is written).
        OSError: it could not be written (a full disk); nothing is left behind.
    """
    write_bytes_atomic(path, result_bytes(result, case, extra), before_commit)


def marker_bytes(case: str, overrides: dict[str, Any], error, params: dict[str, Any] | None = None) -> bytes:
    """A failure marker for a run that raised :class:`geldp.engine.errors.SimulationError`;
    ``params``: every resolved option of the run (what a reader compares with its plan)."""

    def build(f):
        attrs = {
            "status": STATUS_FAILED, "exit_status": 3, "category": error.category, "cause": str(error.cause),
            "t_fail": None if error.t is None else float(error.t), "reason": str(error), "case": case,
            "overrides": dict(overrides), "code_version": __version__,
            "created": datetime.datetime.now(datetime.timezone.utc).isoformat(),
        }
        if params is not None:
            attrs["params"] = dict(params)
        for key, value in attrs.items():
            f.attrs[key] = _encode(value)

    data = _finish(build)
    verify_marker(data, name=f"marker of {case}")
    return data


def save_marker(path: str | os.PathLike, case: str, overrides: dict[str, Any], error,
                params: dict[str, Any] | None = None, before_commit=None) -> None:
    write_bytes_atomic(path, marker_bytes(case, overrides, error, params), before_commit)


# ----------------------------------------------------------------------------- reading
REQUIRED_DATASETS = ("t", "h", "series/copper_total", "profiles/Z")
REQUIRED_MODEL_II = ("series/bound_copper", "series/acid_total")
REQUIRED_ATTRS = ("params", "solver_stats", "code_version", "case")
MARKER_ATTRS = ("status", "category", "reason", "case")


def _check_digest(datasets, raw_attrs, attrs: dict[str, Any], name) -> None:
    stored = attrs.get(DIGEST_ATTR)
    if not isinstance(stored, str):
        raise CorruptResultError(f"{name}: no content digest ({DIGEST_ATTR}); not written by this geldp, cannot be trusted")
    if _digest(datasets, raw_attrs) != stored:
        raise CorruptResultError(f"{name}: content does not match its digest (the file was altered after it was written)")


def _open_checked(source, name):
    try:
        return open_h5(source)
    except (OSError, ValueError) as err:
        raise CorruptResultError(f"{name}: unreadable HDF5 file ({err})") from None


def _verified(source, name: str | None, expect: str | None = None):
    """Read every dataset and attribute of ``source`` once and check them: its layout (a result's
    or a marker's, by its ``status``; ``expect`` names the one required) and its digest.
    Returns (kind, datasets, decoded attributes); any problem is a :class:`CorruptResultError`."""
    name = name or ("a file's bytes" if isinstance(source, bytes) else str(source))
    size = len(source) if isinstance(source, bytes) else None
    if isinstance(source, (str, os.PathLike)):
        try:
            size = regular_file(source)
        except OSError as err:
            raise CorruptResultError(f"{name}: unreadable HDF5 file ({err.strerror or err})") from None
    f = _open_checked(source, name)
    try:
        with f:
            datasets, raw = _read_all(f, size)
    except CorruptResultError as err:
        raise CorruptResultError(f"{name}: {err}") from None
    except (OSError, KeyError, ValueError, TypeError, MemoryError) as err:
        raise CorruptResultError(f"{name}: unreadable HDF5 file ({err})") from None
    attrs = _decode(raw)
    what = "result" if attrs.get("status", STATUS_OK) == STATUS_OK else "marker"
    if expect == "result" and what != "result":
        raise CorruptResultError(f"{name}: not a result (status {attrs.get('status')!r})")
    if expect == "marker" and what != "marker":
        raise CorruptResultError(f"{name}: not a failure marker")
    (_check_result if what == "result" else _check_marker)(datasets, attrs, name)
    _check_digest(datasets, raw, attrs, name)
    return what, datasets, attrs


def _check_result(data: dict[str, np.ndarray], attrs: dict[str, Any], name) -> None:
    for key in REQUIRED_ATTRS:
        if key not in attrs:
            raise CorruptResultError(f"{name}: attribute {key!r} missing")
    required = REQUIRED_DATASETS
    if isinstance(attrs["params"], dict) and attrs["params"].get("model") == "II":
        required = required + REQUIRED_MODEL_II
    for ds in required:
        if ds not in data:
            raise CorruptResultError(f"{name}: dataset {ds!r} missing")
    t, h = data["t"], data["h"]
    n = t.shape[0]
    if n < 2 or h.shape != (n,):
        raise CorruptResultError(f"{name}: t and h have inconsistent lengths")
    for key, ds in data.items():
        group, _, short = key.partition("/")
        if group == "series":
            if ds.shape[0] != n:
                raise CorruptResultError(f"{name}: series/{short} has {ds.shape[0]} rows, t has {n}")
            if not np.all(np.isfinite(ds)):
                raise CorruptResultError(f"{name}: series/{short} has non-finite values")
        elif group == "profiles" and short != "Z" and ds.shape[0] != n:
            raise CorruptResultError(f"{name}: profiles/{short} has {ds.shape[0]} rows, t has {n}")
    if not (np.all(np.isfinite(h)) and np.all(np.isfinite(t))):
        raise CorruptResultError(f"{name}: non-finite heights or times")
    if np.any(np.diff(t) <= 0):
        raise CorruptResultError(f"{name}: times not increasing")


def _check_marker(data, attrs: dict[str, Any], name) -> None:
    for key in MARKER_ATTRS:
        if key not in attrs:
            raise CorruptResultError(f"{name}: marker attribute {key!r} missing")


def verify_result(source: str | os.PathLike | BinaryIO | bytes, name: str | None = None) -> dict[str, Any]:
    """Check that a result file is complete and unaltered; return its decoded attributes.

    Raises :class:`CorruptResultError` naming the problem for an unreadable or
    truncated file, a missing dataset or attribute, inconsistent lengths, non-finite
    values, times not increasing, or content that does not match the stored digest.
    Failure markers (attribute ``status`` other than ``ok``) are rejected too.
    """
    return _verified(source, name, "result")[2]


def verify_marker(source, name: str | None = None) -> dict[str, Any]:
    """Check a failure marker (its attributes and digest); return its decoded attributes."""
    return _verified(source, name, "marker")[2]


def kind(source) -> str:
    """'result' or 'marker' (either verified); raises :class:`CorruptResultError` otherwise."""
    return _verified(source, None)[0]


def _result_dict(datasets: dict[str, np.ndarray], attrs: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {"t": datasets["t"], "h": datasets["h"]}
    for group in ("series", "profiles"):
        out[group] = {k.partition("/")[2]: v for k, v in datasets.items() if k.startswith(group + "/")}
    for key in ("params", "solver_stats", "case", "code_version", "estimated"):
        out[key] = attrs.get(key)
    out["status"] = STATUS_OK
    return out


def read_result(path: str | os.PathLike) -> dict[str, Any]:
    """Read a (verified) result file into plain numpy arrays and dicts."""
    return _result_dict(*_verified(path, None, "result")[1:])


def load(path: str | os.PathLike) -> dict[str, Any]:
    """A verified result (``status`` = ``ok``) or failure marker (``status`` = ``failed``,
    ``case``, ``reason``, ``category``, ``params`` = its overrides) as a plain dict, read
    once.

    Raises :class:`CorruptResultError` for anything else: a figure or table is never
    made from a file that does not verify.
    """
    what, datasets, a = _verified(path, None)
    if what == "marker":
        return {"status": STATUS_FAILED, "case": a.get("case", ""), "reason": a.get("reason", "unknown"),
                "category": a.get("category", ""), "t_fail": a.get("t_fail"), "overrides": a.get("overrides") or {},
                "params": a.get("params") or {}}
    return _result_dict(datasets, a)


def attributes(path: str | os.PathLike) -> dict[str, Any]:
    """The decoded root attributes of a result or marker (no verification)."""
    with open_h5(path) as f:
        return read_attrs(f)
