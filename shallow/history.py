"""Profiles streamed to disk as a run goes, never accumulated in memory.

A history is a folder: ``h.f8`` and ``hu.f8`` (raw float64, one row of N
cells per stored time, appended as the run reaches each time), ``r.f8``
(cell centres) and ``meta.json`` (times, format version, sha256 of each
array file, anything the caller adds). It is written under ``<path>.partial``
and renamed to ``<path>`` only when complete, so a killed run never leaves a
history that looks whole. :func:`load_history` memory-maps the arrays after
verifying them.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil

import numpy as np

from .storage import FORMAT_VERSION

KIND = "shallow-history"
FIELDS = ("h", "hu")


class HistoryWriter:
    """Append profiles (t, h, hu) of an N-cell run to the folder ``path``."""

    def __init__(self, path: str, r: np.ndarray):
        self.path = os.path.abspath(path)
        self.partial = self.path + ".partial"
        parent = os.path.dirname(self.path)
        if not os.path.isdir(parent) or not os.access(parent, os.W_OK):
            from .errors import ParameterError
            raise ParameterError("history", f"cannot write to {path!r}")
        if os.path.exists(self.partial):
            shutil.rmtree(self.partial)
        os.makedirs(self.partial)
        self.cells = int(r.size)
        np.ascontiguousarray(r, dtype=np.float64).tofile(os.path.join(self.partial, "r.f8"))
        self.files = {f: open(os.path.join(self.partial, f + ".f8"), "wb") for f in FIELDS}
        self.digests = {f: hashlib.sha256() for f in FIELDS}
        self.times = []

    def append(self, t: float, h: np.ndarray, hu: np.ndarray) -> None:
        for name, values in zip(FIELDS, (h, hu)):
            data = np.ascontiguousarray(values, dtype=np.float64).tobytes()
            self.files[name].write(data)
            self.digests[name].update(data)
        self.times.append(float(t))

    def __contains__(self, t):
        return float(t) in self.times

    def close(self, meta: dict | None = None) -> None:
        """Finish: flush, write meta.json, rename the folder into place."""
        for f in self.files.values():
            f.flush()
            os.fsync(f.fileno())
            f.close()
        with open(os.path.join(self.partial, "r.f8"), "rb") as f:
            r_digest = hashlib.sha256(f.read()).hexdigest()
        info = {"format": {"kind": KIND, "version": FORMAT_VERSION}, "cells": self.cells,
                "times": self.times, "sha256": {**{f: d.hexdigest() for f, d in self.digests.items()},
                                                "r": r_digest}, **(meta or {})}
        with open(os.path.join(self.partial, "meta.json"), "w") as f:
            json.dump(info, f, default=str)
        if os.path.exists(self.path):
            shutil.rmtree(self.path)
        os.replace(self.partial, self.path)

    def abort(self) -> None:
        for f in self.files.values():
            f.close()
        shutil.rmtree(self.partial, ignore_errors=True)


def load_history(path: str, verify: bool = True):
    """(times, r, h, hu, meta) of a history; h and hu are read-only memory maps
    of shape (n_times, cells). Raises ValueError naming ``path`` if it is
    incomplete, of another format, or corrupted."""
    try:
        with open(os.path.join(path, "meta.json")) as f:
            meta = json.load(f)
    except (OSError, ValueError) as e:
        raise ValueError(f"{path}: not a complete history ({type(e).__name__}: {e})") from None
    fmt = meta.get("format", {})
    if fmt.get("kind") != KIND or fmt.get("version") != FORMAT_VERSION:
        raise ValueError(f"{path}: expected format {KIND} v{FORMAT_VERSION}, found {fmt}")
    n, cells = len(meta["times"]), int(meta["cells"])
    arrays = {}
    for name in FIELDS + ("r",):
        file = os.path.join(path, name + ".f8")
        expected = (n * cells if name != "r" else cells) * 8
        if not os.path.exists(file) or os.path.getsize(file) != expected:
            raise ValueError(f"{path}: {name}.f8 is missing or truncated")
        if verify:
            digest = hashlib.sha256()
            with open(file, "rb") as f:
                for chunk in iter(lambda: f.read(1 << 20), b""):
                    digest.update(chunk)
            if digest.hexdigest() != meta["sha256"][name]:
                raise ValueError(f"{path}: checksum mismatch in {name}.f8, the file is corrupted")
        shape = (n, cells) if name != "r" else (cells,)
        arrays[name] = np.memmap(file, dtype=np.float64, mode="r", shape=shape) if n or name == "r" \
            else np.zeros((0, cells))
    return np.array(meta["times"]), arrays["r"], arrays["h"], arrays["hu"], meta
