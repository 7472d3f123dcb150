"""Source digests of the solver: numba's cache guard and the sweep cache key.

numba keys a cached function by its own source file only, and a cached
caller embeds the code of the functions it calls: after an edit to
``riemann/roe.py`` alone, numba's own in-tree cache would keep running the
old fluxes inside a scheme's loop. :func:`install_cache_locator` closes
that: the package's numba caches live in a directory named after the
compiled sources' digest (``COMPILED``), computed when the package is
imported, i.e. from the code the process runs; a process can only read and
write the caches of its own sources, so old and new code never share a
cache file (the directories of older sources are left in place: a process
still running them may write there).

Where (:func:`cache_root`): ``$NUMBA_CACHE_DIR`` when it is set, else the
user's cache directory (``$XDG_CACHE_HOME`` or ``~/.cache``, then
``granular-collapse/numba``), else the system's temporary directory -- never
the package tree, so a checkout stays as it was cloned and every process of
the machine (however many workers) shares one compiled copy of each source
version: ``<root>/shallow-<hash of the package path>/numba-<digest>/``.
Importing the package writes and removes nothing: the locator only names
the directory; numba creates it when it first saves compiled code.

:func:`ensure_fresh_cache` is the older guard, kept for the caches numba's
own in-tree locator may have written beside the sources (an earlier version
of this package, or a process in which this locator was not installed): if
the compiled sources' digest differs from the stamp beside the caches, those
``*.nbi``/``*.nbc`` files are removed. It runs where compiled code is first
loaded, once per process (:func:`prepare`, called by :func:`shallow.solver.run`),
not at import; it is safe when many processes run it together (the check,
the removal and the stamp happen under an exclusive lock, the stamp is
written atomically, a file already removed by another process is no error).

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
#: The guard's stamp file (None: ``stamp_path()``, beside the package's caches).
STAMP = None
COMPILED = ("compiled.py", "kernel.py", "muscl.py", "ledger.py", "loop.py", "passes.py", "records.py",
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


def _writable(path: str) -> bool:
    """Whether ``path`` could be created and written, judged without writing: its
    nearest existing ancestor is a writable directory."""
    path = os.path.abspath(path)
    while not os.path.exists(path):
        parent = os.path.dirname(path)
        if parent == path:
            return False
        path = parent
    return os.path.isdir(path) and os.access(path, os.W_OK | os.X_OK)


def cache_root() -> str:
    """The directory of the numba caches (see the module docstring); nothing is created."""
    env = os.environ.get("NUMBA_CACHE_DIR")
    candidates = [env] if env else []
    user = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    candidates.append(os.path.join(user, "granular-collapse", "numba"))
    uid = os.getuid() if hasattr(os, "getuid") else 0
    candidates.append(os.path.join(tempfile.gettempdir(), f"granular-collapse-numba-{uid}"))
    for path in candidates:
        if _writable(path):
            return path
    return candidates[-1]


def _package_dir(package: str) -> str:
    """``<cache_root>/<name>-<hash of the package's path>``: one per checkout."""
    tag = hashlib.sha256(package.encode()).hexdigest()[:8]
    return os.path.join(cache_root(), f"{os.path.basename(package)}-{tag}")


def stamp_path(package: str | None = None) -> str:
    """The guard's stamp of ``package`` (default shallow), outside the package tree."""
    return os.path.join(_package_dir(os.path.abspath(package or PACKAGE)), "jit-sources.sha256")


def cache_dir(package: str | None = None) -> str:
    """The numba cache directory of ``package``'s compiled sources, as they are now.

    ``<cache_root>/<name>-<path hash>/numba-<sources_digest[:16]>`` (not created here).
    """
    package = os.path.abspath(package or PACKAGE)
    return os.path.join(_package_dir(package), "numba-" + sources_digest(package)[:16])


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
            # no file-system effect here (the decorator runs at import): numba creates
            # the directory (ensure_cache_path) when it first saves compiled code
            path = os.path.abspath(py_file)
            for package, root in _CACHE_DIRS.items():
                if path.startswith(package + os.sep) and os.path.exists(path):
                    if not _writable(root):     # read-only: numba's own locators decide
                        return None
                    return cls(py_func, py_file, root, package)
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
    stamp = STAMP or stamp_path()
    try:
        digest = sources_digest()
        os.makedirs(os.path.dirname(stamp), exist_ok=True)
        with _locked(stamp + ".lock"):
            with contextlib.suppress(FileNotFoundError):
                with open(stamp) as f:
                    if f.read().strip() == digest:
                        return False
            removed = False
            for pattern in ("*.nbi", "*.nbc"):
                for path in glob.glob(os.path.join(PACKAGE, "**", "__pycache__", pattern),
                                      recursive=True):
                    with contextlib.suppress(FileNotFoundError):
                        os.unlink(path)
                        removed = True
            fd, tmp = tempfile.mkstemp(dir=os.path.dirname(stamp), prefix=".tmp-stamp-")
            with os.fdopen(fd, "w") as f:
                f.write(digest)
            os.replace(tmp, stamp)
            return removed
    except OSError:      # a read-only install: numba then caches elsewhere or not at all
        return False


_PREPARED = False


def prepare() -> None:
    """Once per process, before compiled code is first loaded: :func:`ensure_fresh_cache`.

    Called by :func:`shallow.solver.run`; forked workers inherit the flag.
    """
    global _PREPARED
    if not _PREPARED:
        _PREPARED = True
        ensure_fresh_cache()


def compile_side_by_side(calls) -> int:
    """Run ``calls`` (callables that compile kernels: one small run per scheme) at once.

    The first runs in this process; each other one first runs in a forked
    process, which compiles its kernels and saves them in the shared cache,
    and then here, loading them from it. The loop is compiled once per scheme
    (:data:`shallow.loop.LOOPS`), so two schemes compile on two cores in
    about the time of one; the callees both need are compiled in both (the
    same code under the same cache key). A child that fails costs time only:
    its call, run here afterwards, compiles whatever is missing.

    Sequential where ``fork`` is unavailable or the machine has one CPU.
    Returns the number of processes that compiled.
    """
    import multiprocessing
    calls = list(calls)
    prepare()
    side = calls[1:]
    if not side or (os.cpu_count() or 1) < 2 \
            or "fork" not in multiprocessing.get_all_start_methods():
        for call in calls:
            call()
        return 1
    ctx = multiprocessing.get_context("fork")
    children = [ctx.Process(target=call, daemon=True) for call in side]
    for child in children:
        child.start()
    calls[0]()
    for child in children:
        child.join()
    for call in side:
        call()
    return 1 + len(children)
