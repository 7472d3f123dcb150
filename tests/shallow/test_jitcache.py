"""The numba caches: outside the package tree, named after the sources; the guard clears
stale in-tree caches where compiled code is first loaded, not at import."""
import os
import subprocess
import sys

from shallow import jitcache


def test_stamp_matches_sources_after_the_guard():
    jitcache.ensure_fresh_cache()
    assert open(jitcache.stamp_path()).read().strip() == jitcache.sources_digest()
    assert not jitcache.stamp_path().startswith(jitcache.PACKAGE + os.sep)


def _tree(root):
    out = {}
    for base, _, files in os.walk(root):
        for name in files:
            path = os.path.join(base, name)
            out[path] = os.stat(path).st_mtime_ns
    return out


def test_importing_shallow_writes_and_removes_nothing(tmp_path):
    """Import the package and every compiled module in a fresh process: the package tree
    is as it was (a stale in-tree cache file stays), and the cache root is not created."""
    stale = os.path.join(jitcache.PACKAGE, "__pycache__", "zz_probe.f-1.py311.nbi")
    os.makedirs(os.path.dirname(stale), exist_ok=True)
    with open(stale, "w") as f:
        f.write("stale")
    try:
        before = _tree(jitcache.PACKAGE)
        root = tmp_path / "numba-root"
        code = ("import shallow, shallow.loop, shallow.kernel, shallow.muscl\n"
                "from shallow import column_scene\n"
                "print(shallow.jitcache.cache_dir())\n")
        env = dict(os.environ, NUMBA_CACHE_DIR=str(root), PYTHONDONTWRITEBYTECODE="1")
        done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                              text=True, check=True, timeout=300)
        assert done.stdout.strip().startswith(str(root))
        assert _tree(jitcache.PACKAGE) == before
        assert not root.exists()
    finally:
        os.unlink(stale)


def test_changed_stamp_clears_caches(tmp_path, monkeypatch):
    fake = tmp_path / "pkg"
    (fake / "__pycache__").mkdir(parents=True)
    (fake / "kernel.py").write_text("x = 1\n")
    cache = fake / "__pycache__" / "a.f-1.py311.nbi"
    cache.write_text("stale")
    monkeypatch.setattr(jitcache, "PACKAGE", str(fake))
    monkeypatch.setattr(jitcache, "STAMP", str(fake / "__pycache__" / "jit-sources.sha256"))
    assert jitcache.ensure_fresh_cache() is True and not cache.exists()
    cache.write_text("fresh")
    assert jitcache.ensure_fresh_cache() is False and cache.exists()
    (fake / "kernel.py").write_text("x = 2\n")
    assert jitcache.ensure_fresh_cache() is True and not cache.exists()


class _SlowGlob:
    """glob with a delay: widens the window between reading the stamp and writing it,
    so that guards running together without the lock would all see it stale."""

    def glob(self, *args, **kwargs):
        import glob
        import time
        time.sleep(0.2)
        return glob.glob(*args, **kwargs)


def _guard_in_child(package, stamp, start, results):
    jitcache.PACKAGE, jitcache.STAMP = package, stamp      # inherited by fork; set again
    jitcache.glob = _SlowGlob()                            # this child process only
    start.wait()
    results.put(jitcache.ensure_fresh_cache())


def test_concurrent_imports_clear_once_and_agree(tmp_path):
    """Pool workers importing shallow together: exactly one removes the stale caches,
    none fails, and the stamp ends up naming the sources."""
    import multiprocessing

    fake = tmp_path / "pkg"
    (fake / "riemann" / "__pycache__").mkdir(parents=True)
    (fake / "__pycache__").mkdir()
    (fake / "kernel.py").write_text("x = 1\n")
    (fake / "riemann" / "roe.py").write_text("y = 1\n")
    stale = [fake / "__pycache__" / f"k.f-{i}.py311.nbc" for i in range(20)]
    stale += [fake / "riemann" / "__pycache__" / "r.f-1.py311.nbi"]
    for path in stale:
        path.write_text("stale")
    stamp = str(fake / "__pycache__" / "jit-sources.sha256")
    ctx = multiprocessing.get_context("fork")
    start, results = ctx.Barrier(6), ctx.Queue()
    procs = [ctx.Process(target=_guard_in_child, args=(str(fake), stamp, start, results))
             for _ in range(6)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
    assert [p.exitcode for p in procs] == [0] * 6
    removed = sorted(results.get(timeout=5) for _ in procs)
    assert removed == [False] * 5 + [True]
    assert not any(path.exists() for path in stale)
    old_package = jitcache.PACKAGE
    try:
        jitcache.PACKAGE = str(fake)
        assert open(stamp).read().strip() == jitcache.sources_digest()
    finally:
        jitcache.PACKAGE = old_package


# -- the numba caches live in a directory named after the compiled sources ----------
FAKE_KERNEL = """from numba import njit
from .riemann.roe import flux

@njit(cache=True)
def step(x):
    return flux(x) + 1.0
"""
FAKE_ROE = """from numba import njit

@njit(cache=True)
def flux(x):
    return {} * x
"""
RUN_FAKE = """import os, sys
from shallow import jitcache
package, use_locator = sys.argv[1], sys.argv[2] == "1"
root = jitcache.install_cache_locator(package) if use_locator else ""
sys.path.insert(0, os.path.dirname(package))
from fakepkg.kernel import step
print(root or "-", step(1.0))
"""


def _fake_package(tmp_path, factor):
    pkg = tmp_path / "fakepkg"
    (pkg / "riemann").mkdir(parents=True, exist_ok=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "riemann" / "__init__.py").write_text("")
    (pkg / "kernel.py").write_text(FAKE_KERNEL)
    (pkg / "riemann" / "roe.py").write_text(FAKE_ROE.format(factor))
    return pkg


def _run_fake(pkg, use_locator):
    import subprocess
    import sys
    done = subprocess.run([sys.executable, "-c", RUN_FAKE, str(pkg), "1" if use_locator else "0"],
                          capture_output=True, text=True, timeout=300,
                          env=dict(os.environ, NUMBA_CACHE_DIR=""))
    assert done.returncode == 0, done.stderr
    root, value = done.stdout.split()
    return root, float(value)


def test_cache_directory_is_named_after_the_compiled_sources(tmp_path):
    pkg = _fake_package(tmp_path, 2.0)
    first = jitcache.cache_dir(str(pkg))
    assert not first.startswith(str(pkg))                # out of the package tree
    assert os.path.basename(first).startswith("numba-")
    (pkg / "cli.py").write_text("x = 1\n")             # not a compiled source
    assert jitcache.cache_dir(str(pkg)) == first
    (pkg / "riemann" / "roe.py").write_text(FAKE_ROE.format(3.0))
    assert jitcache.cache_dir(str(pkg)) != first


def test_shallow_caches_go_to_the_digest_directory():
    import shallow.kernel as kernel
    import shallow.riemann.roe as roe
    assert jitcache.cache_dir() == jitcache._CACHE_DIRS[jitcache.PACKAGE]
    assert kernel.first_order_step._cache._impl.locator.get_cache_path() == jitcache.cache_dir()
    paths = {d._cache._impl.locator.get_cache_path() for d in vars(roe).values()
             if hasattr(d, "_cache") and hasattr(d._cache, "_impl")}
    assert paths == {os.path.join(jitcache.cache_dir(), "riemann")}


def test_an_edited_callee_gets_a_fresh_cache_and_new_code(tmp_path):
    """numba keys a cache by the caller's own file: after an edit of the callee alone it
    serves the old compiled caller (shown below without the locator). With the caches in
    the sources' digest directory, the edited sources get a fresh directory and new code;
    the old directory (which a process still running the old sources may use) is kept."""
    pkg = _fake_package(tmp_path, 2.0)
    root_old, value = _run_fake(pkg, True)
    assert value == 3.0 and any(f.endswith(".nbi") for f in os.listdir(root_old))
    old_files = sorted(os.listdir(root_old))
    (pkg / "riemann" / "roe.py").write_text(FAKE_ROE.format(5.0))
    root_new, value = _run_fake(pkg, True)
    assert root_new != root_old and value == 6.0
    assert any(f.endswith(".nbi") for f in os.listdir(root_new))
    assert sorted(os.listdir(root_old)) == old_files
    assert _run_fake(pkg, True) == (root_new, 6.0)             # and it is reused


def test_without_the_locator_numba_serves_the_stale_caller(tmp_path):
    """The hazard the digest directory removes (numba's own in-tree cache)."""
    pkg = _fake_package(tmp_path, 2.0)
    assert _run_fake(pkg, False)[1] == 3.0
    (pkg / "riemann" / "roe.py").write_text(FAKE_ROE.format(5.0))
    assert _run_fake(pkg, False)[1] == 3.0        # stale: the edit of flux is not seen


def test_side_by_side_runs_every_call_here_and_the_others_in_children(tmp_path):
    """compile_side_by_side: the first call here once, every other one in a forked child
    and then here (a child's failure costs nothing but its rerun)."""
    import os

    from shallow import jitcache
    here = []

    def mark(name, fail=False):
        def call():
            with open(tmp_path / f"{name}-{os.getpid()}", "w"):
                pass
            here.append(name)
            if fail and os.getpid() != parent:
                raise RuntimeError("a child that fails")
        return call

    parent = os.getpid()
    n = jitcache.compile_side_by_side([mark("a"), mark("b"), mark("c", fail=True)])
    files = sorted(p.name for p in tmp_path.iterdir())
    assert here == ["a", "b", "c"]                     # all here, the first only once
    if n > 1:
        assert n == 3
        children = [f for f in files if not f.endswith(f"-{parent}")]
        assert sorted(f.split("-")[0] for f in children) == ["b", "c"]
