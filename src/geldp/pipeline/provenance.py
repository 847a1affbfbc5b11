"""Provenance of results and figures: code version, config hash, package versions.

* :func:`code_version`: ``geldp.__version__`` plus the git commit of the source tree
  (``+g<sha>``, ``.dirty`` when tracked files differ from it), when git is available.
* :func:`config_hash`: SHA-256 (first 16 hex digits) of the canonical JSON of the user's
  configuration (keys starting with ``_`` are set by the workflow and left out).
* :func:`options_hash`: the same for one case's effective option overrides.
* :func:`package_versions`: the versions of the packages that shape the numbers.

:func:`record` bundles them; :func:`figure_metadata` formats them for matplotlib's
``savefig(metadata=...)`` (PNG text chunks, PDF info dictionary); result files carry the
record of the run that made them as the attribute ``provenance`` (written by the pipeline's
simulate job, :func:`read_hdf5_provenance` reads it back).
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import platform
import shutil
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any, Mapping

from .. import __version__

PACKAGES = ("geldp", "numpy", "scipy", "numba", "py-pde", "scikit-sundae", "h5py", "pandas",
            "matplotlib", "snakemake")
SRC_ROOT = Path(__file__).resolve().parents[3]  # the repository (src/geldp/pipeline/provenance.py)


def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)


# how the work is run, not what it computes: left out of the config hash, so a cluster
# run and a local run of the same configuration carry the same hash
EXECUTION_KEYS = frozenset({"cluster"})


def user_config(config: Mapping[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in dict(config).items() if not str(k).startswith("_") and k not in EXECUTION_KEYS}


def config_hash(config: Mapping[str, Any]) -> str:
    return hashlib.sha256(_canonical(user_config(config)).encode()).hexdigest()[:16]


def options_hash(options: Mapping[str, Any] | list) -> str:
    return hashlib.sha256(_canonical(options).encode()).hexdigest()[:16]


@functools.lru_cache(maxsize=1)
def git_commit() -> str | None:
    """``<sha>`` or ``<sha>.dirty`` of the source tree, or None outside a git checkout."""
    git = shutil.which("git")
    if git is None or not (SRC_ROOT / ".git").exists():
        return None
    try:
        sha = subprocess.run([git, "-C", str(SRC_ROOT), "rev-parse", "--short=12", "HEAD"],
                             capture_output=True, text=True, timeout=10, check=True).stdout.strip()
        dirty = subprocess.run([git, "-C", str(SRC_ROOT), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return sha + (".dirty" if dirty else "") if sha else None


def code_version() -> str:
    commit = git_commit()
    return f"{__version__}+g{commit}" if commit else __version__


@functools.lru_cache(maxsize=1)
def _versions() -> tuple:
    out = [("python", platform.python_version())]
    for name in PACKAGES:
        try:
            out.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            out.append((name, "absent"))
    return tuple(out)


def package_versions() -> dict[str, str]:
    return dict(_versions())


def record(config: Mapping[str, Any] | None = None, **extra: Any) -> dict[str, Any]:
    """Everything a product should carry: code version, config hash, package versions."""
    out: dict[str, Any] = {"code_version": code_version()}
    if config is not None:
        out["config_hash"] = config_hash(config)
    out["packages"] = package_versions()
    out.update(extra)
    return out


def figure_metadata(config: Mapping[str, Any], fmt: str, **extra: Any) -> dict[str, str]:
    """``savefig(metadata=...)`` for ``fmt`` 'png' or 'pdf' (both readable back)."""
    rec = record(config, **extra)
    text = _canonical(rec)
    software = f"geldp {rec['code_version']}"
    if fmt == "pdf":
        return {"Creator": software, "Subject": "geldp provenance " + text,
                "Keywords": f"config_hash={rec['config_hash']}"}
    return {"Software": software, "Description": "geldp provenance " + text}


def read_figure_provenance(path: str | os.PathLike) -> dict[str, Any]:
    """The provenance record stored by :func:`figure_metadata` in a PNG or PDF."""
    path = Path(path)
    marker = b"geldp provenance "
    if path.suffix.lower() == ".png":
        from PIL import Image

        with Image.open(path) as im:
            text = im.text.get("Description", "")
        if not text.startswith(marker.decode()):
            raise ValueError(f"{path}: no geldp provenance")
        return json.loads(text[len(marker):])
    data = path.read_bytes()
    i = data.find(b"(" + marker)
    if i < 0:
        raise ValueError(f"{path}: no geldp provenance")
    j, depth, out = i + 1 + len(marker), 1, bytearray()
    while j < len(data):  # a PDF literal string: balanced parentheses, backslash escapes
        c = data[j:j + 1]
        if c == b"\\":
            out += data[j + 1:j + 2]
            j += 2
            continue
        depth += (c == b"(") - (c == b")")
        if depth == 0:
            break
        out += c
        j += 1
    return json.loads(out.decode())


def read_hdf5_provenance(path: str | os.PathLike) -> dict[str, Any]:
    """Provenance attributes of a result file or failure marker (JSON decoded)."""
    from ..engine.io import attributes

    keys = ("status", "case", "reason", "code_version", "py_pde_version", "provenance", "config_hash",
            "overrides", "params")
    a = attributes(path)
    return {k: a[k] for k in keys if k in a}
