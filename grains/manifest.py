"""sha256 manifest of a data directory (``MANIFEST.json``), written and verified."""

import json
import os

from .atomic import sha256_file, write_json
from .parking import PARKED_SUFFIXES

MANIFEST_NAME = "MANIFEST.json"


def _files(directory):
    for root, dirs, files in os.walk(directory):
        dirs[:] = sorted(d for d in dirs if not d.endswith(".partial"))
        for name in sorted(files):
            # parked unfinished runs are transient, like their work directories
            if name == MANIFEST_NAME or name.startswith(".") or name.endswith(PARKED_SUFFIXES):
                continue
            path = os.path.join(root, name)
            yield os.path.relpath(path, directory).replace(os.sep, "/"), path


def write_manifest(directory) -> str:
    """Write ``directory/MANIFEST.json`` with the sha256 and size of every file."""
    if not os.path.isdir(directory):
        raise ValueError(f"data directory {directory} does not exist")
    entries = {rel: {"sha256": sha256_file(path), "bytes": os.path.getsize(path)}
               for rel, path in _files(directory)}
    path = os.path.join(directory, MANIFEST_NAME)
    write_json(path, {"files": entries})
    return path


def verify_manifest(directory) -> dict:
    """Check every file listed in the manifest (and that no file is unlisted).

    Raises ValueError naming the first bad file; returns the manifest entries.
    """
    path = os.path.join(directory, MANIFEST_NAME)
    try:
        with open(path, encoding="utf-8") as fh:
            entries = json.load(fh)["files"]
    except (OSError, ValueError, KeyError) as exc:
        raise ValueError(f"cannot read manifest {path}: {exc}") from None
    for rel, entry in entries.items():
        full = os.path.join(directory, rel)
        if not os.path.exists(full):
            raise ValueError(f"{full} listed in {path} is missing")
        if sha256_file(full) != entry["sha256"]:
            raise ValueError(f"{full} does not match its sha256 in {path}")
    unlisted = [rel for rel, _ in _files(directory) if rel not in entries]
    if unlisted:
        raise ValueError(f"{os.path.join(directory, unlisted[0])} is not in {path}")
    return entries
