"""HDF5 result files.

Layout (all arrays float64):

* ``t`` (nt), ``h`` (nt): time t/tau and gel height h/H = int_0^1 J dZ.
* ``series/<name>`` (nt): integrated amounts (``bound_copper`` = phi^(b)_total,
  ``copper_total``, ``acid_total``, ...), the parabolicity margin.
* ``profiles/Z`` (N) gel cell centres, ``profiles/z_supernatant`` (nt, M) lab-frame
  heights of the supernatant cell centres (units of H), ``profiles/<field>`` (nt, N)
  for J and the nominal gel fractions, ``profiles/supernatant_<species>`` (nt, M)
  true fractions, ``profiles/strain_rate`` d(eps)/dt = dJ/dt, ``profiles/mobility``
  nu_DP(Z, t), ``profiles/diffusiophoretic_force`` F_DP = -d(nu_DP Phi^(0))/dZ,
  ``profiles/elastic_force`` (1/2) d(J - 1/J)/dZ.
* ``series/flow_speed`` U(t) (Scenario 3, Eq. flow) and ``series/interface_velocity``
  dh/dt.
* ``times`` and ``data``: the raw py-pde FieldCollection trajectory written by
  ``pde.FileStorage`` (readable with ``pde.FileStorage(path)``).
* attributes (each a JSON string, as py-pde's FileStorage expects): ``case``,
  ``params`` (every option), ``estimated``, ``solver_stats`` (steps, RHS
  evaluations, Jacobians, wall time, ...), ``code_version``, ``py_pde_version``,
  ``created``, ``overrides``, ``command``.

Files are written to a temporary name in the target folder and renamed at the end,
so an interrupted or failed run never leaves a partial file under the final name.
"""

from __future__ import annotations

import contextlib
import datetime
import json
import os
import tempfile
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from . import __version__


def _json_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    return str(obj)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike):
    """Yield a temporary path next to ``path``; rename it to ``path`` on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(fd)
    os.unlink(tmp)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def profiles(result) -> dict[str, np.ndarray]:
    """Named profile arrays (nt, n) of a :class:`~geldp.simulation.Result`."""
    model = result.model
    out: dict[str, np.ndarray] = {"Z": model.Z}
    # physical heights of the supernatant cell centres (units of H; cell 0 moves with h)
    out["z_supernatant"] = np.array([model.cell_centres(y[model.i_height]) for y in result.states])
    gels = np.array([model.split(y)[0] for y in result.states])  # (nt, N, nvg)
    for i, name in enumerate(model.gel_fields):
        out[name] = gels[:, :, i]
    sup = np.array([model.supernatant_fractions(y) for y in result.states])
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
        f.attrs[key] = json.dumps(value, default=_json_default)


def write_result(path_or_file, result, case: str, extra: dict[str, Any] | None = None) -> None:
    """Add the named datasets and attributes to an HDF5 file (path or open h5py file)."""
    if isinstance(path_or_file, h5py.File):
        f = path_or_file
    else:
        f = h5py.File(path_or_file, "a")
    try:
        f.create_dataset("t", data=result.t)
        f.create_dataset("h", data=result.h)
        g = f.create_group("series")
        for key, value in result.series.items():
            g.create_dataset(key, data=value)
        g = f.create_group("profiles")
        g.create_dataset("Z", data=result.model.Z)
        wanted = result.params.profile_names
        if wanted:
            for key, value in profiles(result).items():
                if key in wanted:
                    g.create_dataset(key, data=value, compression="gzip", compression_opts=4)
        write_attrs(f, result, case, extra)
    finally:
        if f is not path_or_file:
            f.close()


def read_result(path: str | os.PathLike) -> dict[str, Any]:
    """Read a result file into plain numpy arrays and dicts."""
    with h5py.File(path, "r") as f:
        out: dict[str, Any] = {"t": f["t"][()], "h": f["h"][()]}
        out["series"] = {k: v[()] for k, v in f["series"].items()}
        out["profiles"] = {k: v[()] for k, v in f["profiles"].items()}
        for key in ("params", "solver_stats", "case", "code_version", "estimated"):
            out[key] = json.loads(f.attrs[key])
    return out


class CorruptResultError(ValueError):
    """A result file that cannot be trusted (truncated, incomplete, inconsistent)."""


REQUIRED_DATASETS = ("t", "h", "series/copper_total", "profiles/Z")
REQUIRED_MODEL_II = ("series/bound_copper", "series/acid_total")


def verify_result(path: str | os.PathLike) -> dict[str, Any]:
    """Open a result file and check it is complete; return its attributes (decoded).

    Raises :class:`CorruptResultError` naming the problem for an unreadable or
    truncated file, a missing dataset or attribute, inconsistent lengths, or
    non-finite heights.  Failure markers written by the pipeline (attribute
    ``status`` other than ``ok``) are not result files and are rejected too.
    """
    try:
        with h5py.File(path, "r") as f:
            attrs = {}
            for key, value in f.attrs.items():
                try:
                    attrs[key] = json.loads(value)
                except (TypeError, ValueError):
                    attrs[key] = value
            status = attrs.get("status", "ok")
            if status != "ok":
                raise CorruptResultError(f"{path}: not a result (status {status!r})")
            for key in ("params", "solver_stats", "code_version", "case"):
                if key not in attrs:
                    raise CorruptResultError(f"{path}: attribute {key!r} missing")
            required = REQUIRED_DATASETS
            if isinstance(attrs["params"], dict) and attrs["params"].get("model") == "II":
                required = required + REQUIRED_MODEL_II
            for name in required:
                if name not in f:
                    raise CorruptResultError(f"{path}: dataset {name!r} missing")
            n = f["t"].shape[0]
            if n < 2 or f["h"].shape != (n,):
                raise CorruptResultError(f"{path}: t and h have inconsistent lengths")
            for name, ds in f["series"].items():
                if ds.shape[0] != n:
                    raise CorruptResultError(f"{path}: series/{name} has {ds.shape[0]} rows, t has {n}")
            for name, ds in f["profiles"].items():
                if name != "Z" and ds.shape[0] != n:
                    raise CorruptResultError(f"{path}: profiles/{name} has {ds.shape[0]} rows, t has {n}")
            h = f["h"][()]
            if not np.all(np.isfinite(h)):
                raise CorruptResultError(f"{path}: non-finite heights")
            t = f["t"][()]
            if np.any(np.diff(t) <= 0):
                raise CorruptResultError(f"{path}: times not increasing")
    except CorruptResultError:
        raise
    except (OSError, KeyError, ValueError) as err:
        raise CorruptResultError(f"{path}: unreadable HDF5 file ({err})") from None
    return attrs
