"""The report's deterministic, expensive stages, cached under a key of everything they read.

A stage here is a function that writes result files into the report's
directory and returns a small JSON-able summary (the dynamics, the
many-grain limit, with ``--inertial`` the mu(I) calibration). :meth:`StageCache.run`
keys it by a sha256 over

* the stage's name and its ``inputs``: tables, arrays, settings, numbers and
  the content of the files it reads (:func:`fingerprint`, :func:`file_digest`:
  grain runs by their bytes, saved results by their arrays and metadata);
* the sources of the code that can compute it (:func:`source_digest`: every
  ``.py`` file of ``compare``, ``shallow``, ``grains`` and ``infra``
  reachable by import, function-level imports included, from the stage's
  modules, with each package's ``__init__``), and the versions of Python,
  numpy, scipy, pandas and numba.

On a hit the files the stage wrote are copied back (each checked against its
sha256) and its summary returned; on a miss the stage runs and the files it
wrote (new or replaced: every writer here renames a fresh temporary file onto
its target, so a written file always has a new inode) are stored with a
manifest, which is written last, so an interrupted store is a miss.
Unknown input types are refused rather than hashed by ``str`` (a ``str``
that leaves out state would give false hits). Entries are never pruned:
``rm -r CACHE/stages`` clears them.
"""
from __future__ import annotations

import ast
import contextlib
import dataclasses
import hashlib
import json
import math
import os
import platform
import shutil
import tempfile

import numpy as np
import pandas as pd

from infra.files import atomic_write_bytes, sha256_file

#: The repository's own packages: imports of these are followed.
PACKAGES = ("compare", "shallow", "grains", "infra")
#: The repository root (the directory holding the packages).
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
#: Libraries whose version is part of every key (their numerics can move a result).
LIBRARIES = ("numpy", "scipy", "pandas", "numba")
MANIFEST = "manifest.json"
FORMAT = {"kind": "compare-stage-cache", "version": 1}


def _module_file(name, root, packages):
    """The source file of module ``name`` under ``root`` (a package's ``__init__``), or None."""
    parts = name.split(".")
    if parts[0] not in packages:
        return None
    base = os.path.join(root, *parts)
    if os.path.isfile(os.path.join(base, "__init__.py")):
        return os.path.join(base, "__init__.py")
    if os.path.isfile(base + ".py"):
        return base + ".py"
    return None


_IMPORTS: dict = {}
#: Parsed imports kept between processes, keyed by module and the file's sha256 (a file's
#: imports are a function of its bytes): parsing every source is most of a warm report's
#: digest time. In the user's cache directory, beside the numba caches, never in the tree.
_STORED: dict = {}
_STORED_LOADED = False
_UNSAVED: list = []


def _imports_file() -> str:
    from shallow.jitcache import cache_root
    return os.path.join(os.path.dirname(cache_root()), "compare-imports-v1.json")


def _imports(path, module):
    """Names of every module ``path`` (module ``module``) imports, anywhere in its body.

    Kept per (path, module, size, mtime) in the process and per (module, content sha256)
    on disk (:func:`_imports_file`): every digest walks the same few hundred files.
    """
    global _STORED_LOADED
    st = os.stat(path)
    memo = (path, module, st.st_size, st.st_mtime_ns)
    if memo not in _IMPORTS:
        if not _STORED_LOADED:
            _STORED_LOADED = True
            with contextlib.suppress(OSError, ValueError):
                with open(_imports_file()) as fh:
                    _STORED.update(json.load(fh))
        key = f"{module}:{sha256_file(path)}"
        if key not in _STORED:
            _STORED[key] = _parse_imports(path, module)
            _UNSAVED.append(key)
        _IMPORTS[memo] = list(_STORED[key])
    return list(_IMPORTS[memo])


def _save_stored() -> None:
    """Write the parsed imports if any is new (atomically; a cache: failing is no error)."""
    if not _UNSAVED:
        return
    _UNSAVED.clear()
    path = _imports_file()
    with contextlib.suppress(OSError):
        os.makedirs(os.path.dirname(path), exist_ok=True)
        atomic_write_bytes(path, json.dumps(_STORED, sort_keys=True).encode())


def _parse_imports(path, module):
    with open(path, "rb") as fh:
        tree = ast.parse(fh.read(), filename=path)
    package = module if path.endswith("__init__.py") else module.rpartition(".")[0]
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.extend(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[:len(parts) - (node.level - 1)])
                target = f"{base}.{node.module}" if node.module else base
            else:
                target = node.module
            names.append(target)
            # "from pkg import name": name may be a submodule
            names.extend(f"{target}.{alias.name}" for alias in node.names)
    return names


def source_files(modules, root=ROOT, packages=PACKAGES) -> list:
    """Every source file of ``packages`` that importing ``modules`` can run (sorted paths)."""
    seen, todo = set(), list(modules)
    while todo:
        parts = todo.pop().split(".")
        # importing a.b.c runs a/__init__ and a/b/__init__ first
        for i in range(1, len(parts) + 1):
            name = ".".join(parts[:i])
            path = _module_file(name, root, packages)
            if path is None or path in seen:
                continue
            seen.add(path)
            todo.extend(_imports(path, name))
    _save_stored()
    return sorted(seen)


_DIGESTS: dict = {}


def source_digest(modules, root=ROOT, packages=PACKAGES) -> str:
    """sha256 over the paths and bytes of :func:`source_files` and the library versions.

    For the repository's own root it is computed once per process and kept:
    the code that is running, even if files are edited later (call it at
    import, as :mod:`compare.report.build` does); another ``root`` is hashed every call.
    """
    memo = (tuple(modules), tuple(packages)) if root == ROOT else None
    if memo in _DIGESTS:
        return _DIGESTS[memo]
    digest = _source_digest(modules, root, packages)
    if memo is not None:
        _DIGESTS[memo] = digest
    return digest


def _source_digest(modules, root, packages) -> str:
    import importlib.metadata as md
    h = hashlib.sha256()
    for path in source_files(modules, root, packages):
        h.update(os.path.relpath(path, root).replace(os.sep, "/").encode() + b"\0")
        with open(path, "rb") as fh:
            h.update(hashlib.sha256(fh.read()).digest())
    versions = {"python": platform.python_version()}
    for lib in LIBRARIES:
        with contextlib.suppress(md.PackageNotFoundError):
            versions[lib] = md.version(lib)
    h.update(json.dumps(versions, sort_keys=True).encode())
    return h.hexdigest()


def file_digest(path, arrays=False) -> str:
    """sha256 of a file's bytes, or with ``arrays`` of an ``.npz``'s arrays (the report's own
    npz files carry zip timestamps, so equal results differ in bytes).

    A missing file has its own digest, so appearing or vanishing changes a key.
    """
    path = os.fspath(path)
    if not os.path.exists(path):
        return "missing"
    h = hashlib.sha256()
    if arrays:
        with np.load(path, allow_pickle=False) as f:
            for name in sorted(f.files):
                h.update(name.encode() + b"\0" + _array_digest(f[name]).encode())
        return h.hexdigest()
    return sha256_file(path)


def _array_digest(a) -> str:
    a = np.ascontiguousarray(a)
    if a.dtype.hasobject:
        raise TypeError("inputs: object arrays have no stable digest")
    h = hashlib.sha256(f"{a.dtype.str}{a.shape}".encode())
    h.update(a.tobytes())
    return h.hexdigest()


def fingerprint(obj):
    """A JSON-able value that is equal for equal inputs and differs when any value differs.

    Tables by their CSV text (floats as exact repr) and dtypes, arrays by their
    bytes, floats by ``repr``, dataclasses by every field; anything else is refused.
    """
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return {"float": repr(v)} if math.isfinite(v) else {"float": str(v)}
    if isinstance(obj, pd.DataFrame):
        return {"frame": obj.to_csv(index=True, float_format=None),
                "dtypes": [str(t) for t in obj.dtypes]}
    if isinstance(obj, pd.Series):
        return fingerprint(obj.to_frame())
    if isinstance(obj, np.ndarray):
        return {"array": _array_digest(obj)}
    if isinstance(obj, dict):
        return {"dict": [[fingerprint(k), fingerprint(v)]
                         for k, v in sorted(obj.items(), key=lambda kv: repr(kv[0]))]}
    if isinstance(obj, (list, tuple)):
        return {"list": [fingerprint(v) for v in obj]}
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {"dataclass": f"{type(obj).__module__}.{type(obj).__qualname__}",
                "fields": {f.name: fingerprint(getattr(obj, f.name))
                           for f in dataclasses.fields(obj)}}
    raise TypeError(f"inputs: no fingerprint for {type(obj).__name__} (give plain data)")


def draw_once(target, files, modules, plot) -> bool:
    """Call ``plot()`` to write the figure ``target`` unless it was drawn before from these
    very ``files`` (their bytes) by this code (the sources of ``modules``).

    The key is stamped beside the figure (``.NAME.sha256``), removed before drawing and
    written after, so a drawing cut short is drawn again. Returns whether it drew.
    """
    key = hashlib.sha256(json.dumps({
        "figure": os.path.basename(target), "files": [file_digest(f) for f in files],
        "code": source_digest(tuple(modules))}, sort_keys=True).encode()).hexdigest()
    stamp = os.path.join(os.path.dirname(target) or ".", f".{os.path.basename(target)}.sha256")
    if os.path.exists(target) and os.path.exists(stamp):
        with open(stamp) as fh:
            if fh.read().strip() == key:
                return False
    with contextlib.suppress(FileNotFoundError):
        os.unlink(stamp)
    plot()
    atomic_write_bytes(stamp, (key + "\n").encode())
    return True


def stage_key(name, inputs, modules, root=ROOT, packages=PACKAGES) -> str:
    """The cache key of stage ``name``: its inputs and the sources of ``modules``."""
    blob = json.dumps({"stage": name, "inputs": fingerprint(inputs),
                       "sources": source_digest(modules, root, packages)}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()


def _files(directory) -> dict:
    """{name: (inode, mtime_ns, size)} of the plain files directly in ``directory``."""
    out = {}
    with os.scandir(directory) as it:
        for e in it:
            if e.is_file(follow_symlinks=False) and not e.name.startswith("."):
                s = e.stat(follow_symlinks=False)
                out[e.name] = (s.st_ino, s.st_mtime_ns, s.st_size)
    return out


def tree_digest(directory) -> list:
    """[relative path, :func:`file_digest`] of every file under ``directory``, sorted."""
    out = []
    for base, dirs, names in os.walk(directory):
        dirs.sort()
        for n in sorted(names):
            p = os.path.join(base, n)
            out.append([os.path.relpath(p, directory).replace(os.sep, "/"), file_digest(p)])
    return out


def _sha256(path) -> str:
    with open(path, "rb") as fh:
        return hashlib.sha256(fh.read()).hexdigest()


class StageCache:
    """Stage results in ``cache_dir/stages`` (None: no cache, every stage runs).

    ``hits`` and ``misses`` list the stage names served each way.
    """

    def __init__(self, cache_dir, root=ROOT, packages=PACKAGES):
        self.dir = os.path.join(cache_dir, "stages") if cache_dir else None
        self.root, self.packages = root, tuple(packages)
        self.hits, self.misses = [], []

    def run(self, name, out_dir, inputs, modules, compute):
        """``compute()``'s summary, from the cache or by running it (see the module docstring).

        Parameters
        ----------
        name : str
            The stage (part of the key, and of the entry's directory name).
        out_dir : str
            Where the stage writes its files.
        inputs : object
            Everything the stage reads besides code (:func:`fingerprint`).
        modules : sequence of str
            The modules whose functions compute the stage (:func:`source_files`).
        compute : callable
            Runs the stage; returns a JSON-able summary.
        """
        if self.dir is None:
            self.misses.append(name)
            return compute()
        key = stage_key(name, inputs, modules, self.root, self.packages)
        entry = os.path.join(self.dir, f"{name}-{key[:32]}")
        summary = self._restore(entry, key, out_dir)
        if summary is not None:
            self.hits.append(name)
            return summary["value"]
        before = _files(out_dir)
        # through JSON now, so a miss returns what a hit would (lists, not tuples)
        value = json.loads(json.dumps(compute()))
        after = _files(out_dir)
        written = sorted(n for n, s in after.items() if before.get(n) != s)
        self._store(entry, key, name, out_dir, written, value)
        self.misses.append(name)
        return value

    def _restore(self, entry, key, out_dir):
        path = os.path.join(entry, MANIFEST)
        try:
            with open(path) as fh:
                manifest = json.load(fh)
            if manifest.get("format") != FORMAT or manifest.get("key") != key:
                raise ValueError("foreign entry")
            data = {}
            for fname, digest in manifest["files"].items():
                with open(os.path.join(entry, fname), "rb") as fh:
                    data[fname] = fh.read()
                if hashlib.sha256(data[fname]).hexdigest() != digest:
                    raise ValueError(f"{fname}: checksum mismatch")
        except FileNotFoundError:
            return None
        except (OSError, ValueError, KeyError, TypeError):
            # damaged: drop it and recompute
            shutil.rmtree(entry, ignore_errors=True)
            return None
        for fname, blob in data.items():
            atomic_write_bytes(os.path.join(out_dir, fname), blob)
        return {"value": manifest["summary"]}

    def _store(self, entry, key, name, out_dir, written, value) -> None:
        os.makedirs(self.dir, exist_ok=True)
        tmp = tempfile.mkdtemp(prefix=f".{name}-", dir=self.dir)
        try:
            files = {}
            for fname in written:
                shutil.copyfile(os.path.join(out_dir, fname), os.path.join(tmp, fname))
                files[fname] = _sha256(os.path.join(tmp, fname))
            manifest = {"format": FORMAT, "stage": name, "key": key, "files": files,
                        "summary": value}
            atomic_write_bytes(os.path.join(tmp, MANIFEST),
                               (json.dumps(manifest, indent=1) + "\n").encode())
            os.chmod(tmp, 0o777 & ~_umask())
            shutil.rmtree(entry, ignore_errors=True)
            os.replace(tmp, entry)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise


def _umask() -> int:
    from infra.files import current_umask
    return current_umask()
