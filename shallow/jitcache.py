"""Source digests of the solver: numba's cache guard and the sweep cache key.

numba keys a cached function by its own source file only, and a cached
caller embeds the code of the functions it calls: after an edit to
``riemann/roe.py`` alone, ``kernel.advance`` would keep running the old
fluxes from its cache. :func:`ensure_fresh_cache` hashes the source files
that compiled code is built from (``COMPILED``); if the hash differs from
the one stamped beside the caches, it removes the package's numba cache
files (rebuilt on first use) and stamps the new hash.

That alone left a hazard (seen): a long-running process that had loaded
older sources wrote its cache files into ``__pycache__`` *after* a newer
process had cleared them, so for a while new runs silently loaded the old
compiled code. :func:`install_cache_locator` closes it: the package's
numba caches live in a directory named after the compiled sources' digest,
``shallow/__pycache__/numba-<digest>/`` (under ``$NUMBA_CACHE_DIR`` when it
is set), computed when the package is imported, i.e. from the code the
process runs. A process can only read and write the caches of its own
sources, so old and new code never share a cache file; the directories of
older sources are left in place (a process still running them may write
there; delete ``shallow/__pycache__/numba-*`` when no shallow process
runs to reclaim the space).

Both run once per process, from ``shallow/__init__.py`` (before any compiled
function can be loaded): library callers (studies, benchmarks, tests) need
the guard as much as the CLIs do. It is safe when many processes import
``shallow`` together (pool or Dask workers): the check, the removal and the
stamp happen under an exclusive lock on ``jit-sources.lock``, the stamp is
written atomically, and a file already removed by another process is no
error. Only the first process after an edit removes anything.

:func:`results_digest` hashes every source that can change a solver
result (all of the package but its command line and Dask driver); the sweep
cache (:func:`shallow.sweep.point_key`) is keyed on it, so any edit of the
solver recomputes the sweep points instead of reusing stale numbers.
"""
from __future__ import annotations

import contextlib
import glob
import hashlib
import os
import tempfile

PACKAGE = os.path.dirname(os.path.abspath(__file__))
STAMP = os.path.join(PACKAGE, "__pycache__", "jit-sources.sha256")
COMPILED = ("kernel.py", "muscl.py", "ledger.py", "loop.py", "passes.py", "records.py",
            "sources.py", "riemann/*.py")
#: Sources that cannot change a result (excluded from :func:`results_digest`).
NOT_RESULTS = ("cli.py", "__main__.py", "distributed.py")


def _digest(package: str, paths) -> str:
    digest = hashlib.sha256()
    for path in sorted(paths):
        digest.update(os.path.relpath(path, package).replace(os.sep, "/").encode())
        with open(path, "rb") as f:
            digest.update(f.read())
    return digest.hexdigest()


def sources_digest(package: str | None = None) -> str:
    """sha256 over the compiled sources (``COMPILED``) of ``package`` (default: shallow)."""
    package = package or PACKAGE
    return _digest(package, {p for pattern in COMPILED
                             for p in glob.glob(os.path.join(package, pattern))})


def results_digest(package: str | None = None) -> str:
    """sha256 over every ``.py`` file of ``package`` (default: shallow, as imported) that
    can change a result: all but ``NOT_RESULTS``.

    The default is computed once per process (the code that is running, even
    if files are edited later); an explicit ``package`` is hashed every call.
    """
    global _RESULTS_DIGEST
    if package is None and _RESULTS_DIGEST is not None:
        return _RESULTS_DIGEST
    root = package or PACKAGE
    paths = [p for p in glob.glob(os.path.join(root, "**", "*.py"), recursive=True)
             if os.path.relpath(p, root) not in NOT_RESULTS]
    digest = _digest(root, paths)
    if package is None:
        _RESULTS_DIGEST = digest
    return digest


_RESULTS_DIGEST = None
results_digest()        # at import: the sources of the code this process runs


#: {package directory: its numba cache directory}, set by :func:`install_cache_locator`.
_CACHE_DIRS: dict = {}


def cache_dir(package: str | None = None) -> str:
    """The numba cache directory of ``package``'s compiled sources, as they are now.

    ``<NUMBA_CACHE_DIR or package/__pycache__>/numba-<sources_digest[:16]>``.
    """
    package = os.path.abspath(package or PACKAGE)
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(package, "__pycache__")
    if os.environ.get("NUMBA_CACHE_DIR"):
        base = os.path.join(base, os.path.basename(package))
    return os.path.join(base, "numba-" + sources_digest(package)[:16])


def _locator_class():
    from numba.core import caching

    class DigestCacheLocator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
        """Caches of a registered package's functions in its sources' digest directory."""

        def __init__(self, py_func, py_file, root, package):
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            self._cache_path = os.path.normpath(os.path.join(
                root, os.path.relpath(os.path.dirname(os.path.abspath(py_file)), package)))

        def get_cache_path(self):
            return self._cache_path

        @classmethod
        def from_function(cls, py_func, py_file):
            path = os.path.abspath(py_file)
            for package, root in _CACHE_DIRS.items():
                if path.startswith(package + os.sep) and os.path.exists(path):
                    self = cls(py_func, py_file, root, package)
                    try:
                        self.ensure_cache_path()
                    except OSError:     # read-only: numba's own locators decide
                        return None
                    return self
            return None

    return DigestCacheLocator


_LOCATOR = None


def install_cache_locator(package: str | None = None) -> str:
    """Put the numba caches of ``package`` (default: shallow) in :func:`cache_dir`.

    Registers, once per process, a numba cache locator ahead of numba's own;
    it applies to the functions defined in the registered packages' files and
    must run before they are decorated (``shallow/__init__.py`` calls it
    before importing any compiled module). Returns the directory.
    """
    global _LOCATOR
    from numba.core import caching
    package = os.path.abspath(package or PACKAGE)
    _CACHE_DIRS[package] = cache_dir(package)
    if _LOCATOR is None:
        _LOCATOR = _locator_class()
        caching.CacheImpl._locator_classes.insert(0, _LOCATOR)
    return _CACHE_DIRS[package]


@contextlib.contextmanager
def _locked(path):
    import fcntl
    with open(path, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def ensure_fresh_cache() -> bool:
    """Remove the package's numba caches if a compiled source changed; True if removed.

    Idempotent and safe under concurrency (see the module docstring).
    """
    try:
        digest = sources_digest()
        os.makedirs(os.path.dirname(STAMP), exist_ok=True)
        with _locked(STAMP + ".lock"):
            with contextlib.suppress(FileNotFoundError):
                with open(STAMP) as f:
                    if f.read().strip() == digest:
                        return False
            removed = False
            for pattern in ("*.nbi", "*.nbc"):
                for path in glob.glob(os.path.join(PACKAGE, "**", "__pycache__", pattern),
                                      recursive=True):
                    with contextlib.suppress(FileNotFoundError):
                        os.unlink(path)
                        removed = True
            fd, tmp = tempfile.mkstemp(dir=os.path.dirname(STAMP), prefix=".tmp-stamp-")
            with os.fdopen(fd, "w") as f:
                f.write(digest)
            os.replace(tmp, STAMP)
            return removed
    except OSError:      # a read-only install: numba then caches elsewhere or not at all
        return False
