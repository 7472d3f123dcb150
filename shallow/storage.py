"""Atomic, checksummed npz files and tables: the names of :mod:`infra.storage`.

The one implementation lives in ``infra`` (shared with ``grains``); this
module keeps ``shallow``'s imports in one place.
"""
from __future__ import annotations

from infra.files import atomic_write_bytes
from infra.storage import FORMAT_VERSION, load_npz, load_table, save_npz, save_table

__all__ = ["FORMAT_VERSION", "atomic_write_bytes", "save_npz", "load_npz", "save_table",
           "load_table"]
