"""The numba cache guard clears stale caches when a source changes."""
import os

from shallow import jitcache


def test_stamp_matches_sources_after_import():
    assert open(jitcache.STAMP).read().strip() == jitcache.sources_digest()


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
