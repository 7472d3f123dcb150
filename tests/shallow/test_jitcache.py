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
