"""Guard numba's on-disk cache against stale compiled callees.

numba keys a cached function by its own source file only, and a cached
caller embeds the code of the functions it calls: after an edit to
``riemann/roe.py`` alone, ``kernel.advance`` would keep running the old
fluxes from its cache. Before any compiled function is loaded, this module
hashes the source files that compiled code is built from (``COMPILED``); if
the hash differs from the one
stamped beside the caches, all of the package's numba cache files are
removed (they are rebuilt on first use).
"""
from __future__ import annotations

import glob
import hashlib
import os

PACKAGE = os.path.dirname(os.path.abspath(__file__))
STAMP = os.path.join(PACKAGE, "__pycache__", "jit-sources.sha256")
COMPILED = ("kernel.py", "muscl.py", "ledger.py", "riemann/*.py")


def sources_digest() -> str:
    digest = hashlib.sha256()
    paths = sorted({p for pattern in COMPILED for p in glob.glob(os.path.join(PACKAGE, pattern))})
    for path in paths:
        digest.update(os.path.relpath(path, PACKAGE).encode())
        with open(path, "rb") as f:
            digest.update(f.read())
    return digest.hexdigest()


def ensure_fresh_cache() -> bool:
    """Remove the package's numba caches if any source changed; True if removed."""
    try:
        digest = sources_digest()
        if os.path.exists(STAMP) and open(STAMP).read().strip() == digest:
            return False
        removed = False
        for pattern in ("*.nbi", "*.nbc"):
            for path in glob.glob(os.path.join(PACKAGE, "**", "__pycache__", pattern),
                                  recursive=True):
                os.unlink(path)
                removed = True
        os.makedirs(os.path.dirname(STAMP), exist_ok=True)
        with open(STAMP, "w") as f:
            f.write(digest)
        return removed
    except OSError:      # a read-only install: numba then caches elsewhere or not at all
        return False
