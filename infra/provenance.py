"""Provenance recorded with results: library versions, git commit, source hashes."""
from __future__ import annotations

import hashlib
import importlib
import pathlib
import platform
import subprocess

#: The repository root (``infra``'s parent directory).
ROOT = pathlib.Path(__file__).resolve().parent.parent


def library_versions(names=("numpy",)) -> dict:
    """Return ``{"python": ..., name: version}`` for the importable modules ``names``."""
    out = {"python": platform.python_version()}
    for name in names:
        module = importlib.import_module(name)
        out[name] = getattr(module, "__version__", getattr(module, "version", "unknown"))
    return out


def git_commit(root=ROOT) -> str:
    """Return ``git rev-parse HEAD`` of the repository at ``root``, or what git said."""
    try:
        out = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"],
                             capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"unknown ({exc})"
    if out.returncode == 0:
        return out.stdout.strip()
    return "unknown (" + (out.stderr.strip().splitlines() or ["git failed"])[-1] + ")"


def source_digest(directory, patterns=("*.py",)) -> str:
    """Return the sha256 over the files matching ``patterns`` under ``directory``.

    Each file contributes its path relative to ``directory`` and its bytes,
    in sorted order of those paths, so the digest changes when a file is
    edited, added, removed or renamed.
    """
    directory = pathlib.Path(directory)
    paths = sorted({p for pattern in patterns for p in directory.glob(pattern) if p.is_file()})
    h = hashlib.sha256()
    for path in paths:
        h.update(path.relative_to(directory).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()
