"""On-disk cache of planned operators and steady states (``.npz``, atomically written).

Each entry is a set of named arrays stored as ``<dir>/<name>-<key>.npz`` together with the
key and a SHA-256 checksum of every array. A missing file, another key, a failed checksum
or an unreadable file all count as a miss: the entry is rebuilt and rewritten. The
directory is ``$SWEEP_CACHE`` if set, else ``~/.cache/sweep/flow``.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np


def default_cache_dir() -> Path:
    env = os.environ.get("SWEEP_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "sweep" / "flow"


def checksum(arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(name.encode())
        h.update(str(a.dtype).encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def load(path: Path, key: str) -> dict[str, np.ndarray] | None:
    """The arrays at ``path`` if it holds a valid entry for ``key``, else None."""
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except Exception:
        return None
    stored_key = arrays.pop("__key__", None)
    stored_sum = arrays.pop("__checksum__", None)
    if stored_key is None or stored_sum is None or str(stored_key) != key:
        return None
    if str(stored_sum) != checksum(arrays):
        return None
    return arrays


def save(path: Path, key: str, arrays: dict[str, np.ndarray]) -> None:
    """Write the entry atomically (temporary file + rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = dict(arrays)
    payload["__key__"] = np.array(key)
    payload["__checksum__"] = np.array(checksum(arrays))
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, allow_pickle=False, **payload)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def load_or_build(
    directory: Path | None,
    name: str,
    key: str,
    build: Callable[[], dict[str, np.ndarray]],
) -> tuple[dict[str, np.ndarray], bool]:
    """(arrays, hit): the cached entry, or ``build()`` saved under the key on a miss.

    ``directory=None`` disables the cache (always builds, never writes).
    """
    if directory is None:
        return build(), False
    path = Path(directory) / f"{name}-{key}.npz"
    arrays = load(path, key)
    if arrays is not None:
        return arrays, True
    arrays = build()
    try:
        save(path, key, arrays)
    except OSError as err:  # a read-only or full cache directory must not stop a run
        warnings.warn(f"could not write the flow cache {path}: {err}", stacklevel=2)
    return arrays, False
