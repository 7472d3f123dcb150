"""Checksummed result files: npz with JSON metadata, CSV tables with a JSON sidecar.

Every file carries ``format`` (kind and version) and a sha256 (of the arrays,
or of the CSV bytes); :func:`load_npz` and :func:`load_table` refuse a
truncated, altered or foreign file with a ``ValueError`` naming it. All
writes are atomic (:mod:`infra.files`).
"""
from __future__ import annotations

import hashlib
import io
import json

import numpy as np

from .files import atomic_write_bytes

FORMAT_VERSION = 1


def _digest(arrays: dict) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(name.encode())
        h.update(str(a.dtype).encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def jsonable(obj):
    """``json.dumps`` default: numpy scalars and arrays as Python values, else str."""
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return str(obj)


def save_npz(path: str, arrays: dict, meta: dict, kind: str) -> None:
    """Save arrays and metadata atomically, with format version and checksum."""
    meta = dict(meta)
    meta["format"] = {"kind": kind, "version": FORMAT_VERSION}
    meta["sha256"] = _digest(arrays)
    buf = io.BytesIO()
    np.savez_compressed(buf, __meta__=np.array(json.dumps(meta, default=jsonable)), **arrays)
    atomic_write_bytes(path, buf.getvalue())


def load_npz(path: str, kind: str):
    """Load and verify a file written by :func:`save_npz`: (arrays, meta)."""
    try:
        with np.load(path, allow_pickle=False) as f:
            meta = json.loads(str(f["__meta__"]))
            arrays = {k: f[k] for k in f.files if k != "__meta__"}
        if not isinstance(meta, dict):
            raise ValueError("metadata is not a mapping")
    except FileNotFoundError:
        raise ValueError(f"{path}: no such file") from None
    except Exception as e:     # a damaged zip/npy can raise almost anything (zlib, tokenize, ...)
        raise ValueError(f"{path}: not a readable {kind} file ({type(e).__name__}: {e})") from None
    fmt = meta.get("format", {})
    if fmt.get("kind") != kind or fmt.get("version") != FORMAT_VERSION:
        raise ValueError(f"{path}: expected format {kind} v{FORMAT_VERSION}, found {fmt}")
    if _digest(arrays) != meta.get("sha256"):
        raise ValueError(f"{path}: checksum mismatch, the file is corrupted")
    return arrays, meta


def save_table(path: str, table, meta: dict, kind: str) -> None:
    """Write a pandas table as CSV plus a sidecar ``<path>.meta.json`` holding
    the format, the metadata and the CSV's sha256 (both written atomically;
    the sidecar last, so a table without its sidecar is an unfinished write)."""
    data = table.to_csv(index=False).encode()
    side = {"format": {"kind": kind, "version": FORMAT_VERSION},
            "sha256": hashlib.sha256(data).hexdigest(), "rows": int(len(table)), **meta}
    atomic_write_bytes(path, data)
    atomic_write_bytes(path + ".meta.json", json.dumps(side, indent=1, default=jsonable).encode())


def load_table(path: str, kind: str):
    """Read a table written by :func:`save_table`, verifying its checksum: (table, meta)."""
    import pandas as pd
    try:
        with open(path, "rb") as f:
            data = f.read()
        with open(path + ".meta.json") as f:
            meta = json.load(f)
    except FileNotFoundError as e:
        raise ValueError(f"{path}: missing file {e.filename}") from None
    except (OSError, ValueError) as e:
        raise ValueError(f"{path}: unreadable ({type(e).__name__}: {e})") from None
    fmt = meta.get("format", {}) if isinstance(meta, dict) else {}
    if fmt.get("kind") != kind or fmt.get("version") != FORMAT_VERSION:
        raise ValueError(f"{path}: expected format {kind} v{FORMAT_VERSION}, found {fmt}")
    if hashlib.sha256(data).hexdigest() != meta.get("sha256"):
        raise ValueError(f"{path}: checksum mismatch, the file is truncated or corrupted")
    return pd.read_csv(io.BytesIO(data)), meta
