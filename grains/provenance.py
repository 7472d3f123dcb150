"""Provenance recorded with every result: library versions, git commit, code hash."""

import hashlib
import pathlib
import platform
import subprocess
import sys


def versions() -> dict:
    """Return the versions of Python and the libraries a run depends on."""
    import numpy
    import pymunk
    import scipy

    return {"python": platform.python_version(), "pymunk": pymunk.version,
            "chipmunk": pymunk.chipmunk_version, "numpy": numpy.__version__,
            "scipy": scipy.__version__, "platform": platform.platform()}


def git_commit() -> str:
    """Return ``git rev-parse HEAD`` of the package's repository, or what git said."""
    root = pathlib.Path(__file__).resolve().parent.parent
    try:
        out = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"],
                             capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"unknown ({exc})"
    if out.returncode == 0:
        return out.stdout.strip()
    return "unknown (" + (out.stderr.strip().splitlines() or ["git failed"])[-1] + ")"


def code_hash() -> str:
    """Return the sha256 over the grains package's source files (sorted by name)."""
    h = hashlib.sha256()
    for path in sorted(pathlib.Path(__file__).resolve().parent.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


#: Hash of the source as imported (a forked worker keeps the code it started with).
CODE_SHA256 = code_hash()


def provenance() -> dict:
    """Return versions, git commit, code hash (at import) and the command line."""
    return {"versions": versions(), "git_commit": git_commit(), "code_sha256": CODE_SHA256,
            "argv": list(sys.argv)}
