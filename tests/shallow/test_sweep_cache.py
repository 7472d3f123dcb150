"""The sweep cache is keyed on the solver's sources: any edit of a solver source
is a cache miss (no hand-bumped version to forget)."""
import os
import shutil

from shallow import jitcache, sweep
from shallow.numerics import Numerics
from shallow.sweep import column_points, point_key, run_sweep

POINTS = column_points(aspects=(2.0, 3.0), cells=(100,))
NUM = Numerics()


def test_an_edit_of_any_solver_source_changes_the_digest(tmp_path):
    copy = tmp_path / "shallow"
    shutil.copytree(jitcache.PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    before = jitcache.results_digest(str(copy))
    assert before == jitcache.results_digest(jitcache.PACKAGE)   # same files, same digest
    for name in ("riemann/roe.py", "kernel.py", "effects.py", "problems/column.py"):
        path = copy / name
        original = path.read_bytes()
        path.write_bytes(original + b"\n# edited\n")
        assert jitcache.results_digest(str(copy)) != before, name
        path.write_bytes(original)
    assert jitcache.results_digest(str(copy)) == before
    # the command line cannot change a result: not part of the digest
    (copy / "cli.py").write_bytes((copy / "cli.py").read_bytes() + b"\n# edited\n")
    assert jitcache.results_digest(str(copy)) == before


def test_the_cache_misses_after_a_source_edit(tmp_path, monkeypatch):
    cache = str(tmp_path / "cache")
    computed = []
    real = sweep._compute_point

    def counting(params, numerics):
        computed.append(params["aspect"])
        return real(params, numerics)
    monkeypatch.setattr(sweep, "_compute_point", counting)
    first = run_sweep(POINTS, NUM, progress=False, cache_dir=cache)
    run_sweep(POINTS, NUM, progress=False, cache_dir=cache)
    assert computed == [2.0, 3.0]                       # the second sweep read the cache
    key = point_key(POINTS[0], NUM)

    # "edit a solver source": the digest of the running code changes
    monkeypatch.setattr(jitcache, "results_digest", lambda package=None: "edited sources")
    assert point_key(POINTS[0], NUM) != key
    again = run_sweep(POINTS, NUM, progress=False, cache_dir=cache)
    assert computed == [2.0, 3.0, 2.0, 3.0]             # both points recomputed
    same = [c for c in first.columns if c != "wall_s"]    # a recomputation's wall time differs
    assert again[same].equals(first[same])
    assert len([f for f in os.listdir(cache) if f.endswith(".npz")]) == 4
