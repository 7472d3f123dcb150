"""No data lost (issue 7, item 4): atomic writes, format version, checksum,
clear errors on truncated or corrupted files, and a sweep that resumes.

Files shallow writes: ``Result.save`` (npz), ``run_sweep(out=...)`` (CSV +
``<out>.deposits.npz``) and the sweep cache (one npz per point). Grain
checkpoint kill-resume tests belong to tests/grains (not duplicated here).
"""
import json
import os
import tokenize
import zlib

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import shallow.sweep as sweep_mod
from shallow import Numerics, load_result
from shallow.problems.column import solve_column
from shallow.storage import FORMAT_VERSION, atomic_write_bytes, load_npz, save_npz
from shallow.sweep import CACHE_KIND, column_points, point_key, run_sweep

from .counts import count

SMALL = dict(aspect=3.0, geometry="planar", cells=60)
NUM = Numerics()


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """A saved result (with profiles) and its bytes."""
    d = tmp_path_factory.mktemp("saved")
    path = str(d / "r.npz")
    r = solve_column(SMALL, NUM, times=(0.5, 1.0))
    r.save(path)
    with open(path, "rb") as f:
        data = f.read()
    return path, data, load_result(path)


def _write(tmp_path, name, data):
    p = tmp_path / name
    p.write_bytes(data)
    return str(p)


def _same(loaded, ref):
    (a, m), (b, n) = loaded, ref
    return (set(a) == set(b) and all(np.array_equal(a[k], b[k], equal_nan=True) for k in a)
            and json.dumps(m, sort_keys=True) == json.dumps(n, sort_keys=True))


def test_saved_result_carries_version_and_checksum(saved):
    path, data, (arrays, meta) = saved
    assert meta["format"] == {"kind": "shallow-result", "version": FORMAT_VERSION}
    assert len(meta["sha256"]) == 64
    assert {"r", "h", "hu", "t_front", "front", "profile_h", "ledger"} <= set(arrays)


# exceptions that escape storage.load_npz on corrupted files today (a defect):
# zlib.error (deflate stream), NotImplementedError (compression method field),
# RuntimeError (encryption flag), SyntaxError / tokenize.TokenError (numpy's
# literal_eval of a corrupted .npy header)
ESCAPES = (zlib.error, NotImplementedError, RuntimeError, SyntaxError, tokenize.TokenError)

CORRUPT = settings(max_examples=150, deadline=None, derandomize=True,
                   suppress_health_check=[HealthCheck.function_scoped_fixture])


@CORRUPT
@given(st.data())
def test_truncated_result_fails_with_its_name(saved, tmp_path, data):
    path, raw, ref = saved
    cut = data.draw(st.integers(0, len(raw) - 1), label="keep bytes")
    count("load_result: truncated file", False)
    p = _write(tmp_path, "cut.npz", raw[:cut])
    with pytest.raises(ValueError, match="cut.npz"):
        load_result(p)


@CORRUPT
@given(st.data())
def test_flipped_bytes_fail_or_load_unchanged(saved, tmp_path, data):
    """A flipped byte is either refused with the file's name or lands in bytes
    that carry no data (zip header padding, timestamps): then the data read
    back are exactly the original ones. Never silently different data."""
    path, raw, ref = saved
    where = data.draw(st.integers(0, len(raw) - 1), label="offset")
    mask = data.draw(st.integers(1, 255), label="xor")
    buf = bytearray(raw)
    buf[where] ^= mask
    p = _write(tmp_path, "flip.npz", bytes(buf))
    try:
        loaded = load_result(p)
    except ESCAPES as e:
        # known defect, held by test_every_byte_flip_is_refused_or_harmless
        count(f"load_result: flipped byte -> {type(e).__module__}.{type(e).__name__} (defect)", False)
        return
    except ValueError as e:
        count("load_result: flipped byte", False)
        assert "flip.npz" in str(e) and "\n" not in str(e)
        return
    count("load_result: flipped byte (harmless)", True)
    assert _same(loaded, ref), f"byte {where} ^ {mask} changed the data silently"


def test_altered_array_and_wrong_version_are_refused(tmp_path, saved):
    path, raw, (arrays, meta) = saved
    # same container, one value changed, checksum kept: refused
    meta2 = {k: v for k, v in meta.items() if k not in ("format", "sha256")}
    a2 = dict(arrays)
    a2["h"] = a2["h"].copy()
    a2["h"][3] += 1e-15
    import io
    buf = io.BytesIO()
    np.savez_compressed(buf, __meta__=np.array(json.dumps(dict(meta2, format=meta["format"],
                                                               sha256=meta["sha256"]))), **a2)
    p = _write(tmp_path, "edited.npz", buf.getvalue())
    with pytest.raises(ValueError, match="edited.npz.*checksum"):
        load_result(p)
    # another version / another kind of file: refused, named
    bad = str(tmp_path / "v2.npz")
    save_npz(bad, arrays, meta2, "shallow-result")
    with np.load(bad) as f:
        m = json.loads(str(f["__meta__"]))
        stored = {k: f[k] for k in f.files if k != "__meta__"}
    m["format"]["version"] = FORMAT_VERSION + 1
    buf = io.BytesIO()
    np.savez_compressed(buf, __meta__=np.array(json.dumps(m)), **stored)
    _write(tmp_path, "v2.npz", buf.getvalue())
    with pytest.raises(ValueError, match="v2.npz.*version|v2.npz.*format"):
        load_result(bad)
    other = str(tmp_path / "cache.npz")
    save_npz(other, {"r": arrays["r"]}, {}, CACHE_KIND)
    with pytest.raises(ValueError, match="cache.npz"):
        load_result(other)
    with pytest.raises(ValueError, match="missing.npz"):
        load_result(str(tmp_path / "missing.npz"))


def test_interrupted_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    """The write goes to a temporary file renamed into place: a crash before
    the rename leaves the previous file intact and nothing else."""
    target = tmp_path / "r.npz"
    r = solve_column(SMALL, NUM)
    r.save(str(target))
    before = target.read_bytes()

    def crash(*a, **k):
        raise KeyboardInterrupt("killed during fsync")
    monkeypatch.setattr(os, "fsync", crash)
    r2 = solve_column(dict(SMALL, aspect=4.0), NUM)
    with pytest.raises(KeyboardInterrupt):
        r2.save(str(target))
    assert target.read_bytes() == before
    assert os.listdir(tmp_path) == ["r.npz"]
    with pytest.raises(KeyboardInterrupt):
        atomic_write_bytes(str(tmp_path / "new.csv"), b"a,b\n")
    assert os.listdir(tmp_path) == ["r.npz"]


# -- sweeps ----------------------------------------------------------------
POINTS = column_points(geometries=("planar", "axisymmetric"), aspects=(1.0, 2.0, 3.0), cells=(60,))


@pytest.fixture
def counted(monkeypatch):
    """Count the points actually computed (in-process, workers = 1)."""
    calls = []
    real = sweep_mod._compute_point

    def compute(params, numerics):
        calls.append((params["geometry"], params["aspect"]))
        return real(params, numerics)
    monkeypatch.setattr(sweep_mod, "_compute_point", compute)
    return calls


def _strip(table):
    return table.drop(columns=["wall_s"])


def test_interrupted_sweep_resumes_without_recomputing(tmp_path, monkeypatch, counted):
    cache = str(tmp_path / "cache")
    fresh = run_sweep(POINTS, NUM, progress=False)             # reference, no cache
    counted.clear()
    real = sweep_mod._compute_point
    n = {"k": 0}

    def dies_at_the_fourth(params, numerics):
        n["k"] += 1
        if n["k"] == 4:
            raise KeyboardInterrupt("sweep killed")
        return real(params, numerics)
    monkeypatch.setattr(sweep_mod, "_compute_point", dies_at_the_fourth)
    out = str(tmp_path / "s.csv")
    with pytest.raises(KeyboardInterrupt):
        run_sweep(POINTS, NUM, out=out, progress=False, cache_dir=cache)
    assert not os.path.exists(out) and not os.path.exists(out + ".deposits.npz")
    assert len([f for f in os.listdir(cache) if f.endswith(".npz")]) == 3
    assert not [f for f in os.listdir(cache) if f.startswith(".tmp")]

    calls = []

    def compute(params, numerics):
        calls.append(params["aspect"])
        return real(params, numerics)
    monkeypatch.setattr(sweep_mod, "_compute_point", compute)
    resumed = run_sweep(POINTS, NUM, out=out, progress=False, cache_dir=cache)
    assert len(calls) == len(POINTS) - 3                       # only the unfinished points
    pd.testing.assert_frame_equal(_strip(resumed), _strip(fresh))
    # a third run computes nothing and gives the same table, bit for bit
    calls.clear()
    again = run_sweep(POINTS, NUM, out=out, progress=False, cache_dir=cache)
    assert calls == []
    pd.testing.assert_frame_equal(again, resumed)


def test_corrupted_cache_point_is_recomputed(tmp_path, monkeypatch, counted):
    cache = str(tmp_path / "cache")
    run_sweep(POINTS[:2], NUM, progress=False, cache_dir=cache)
    assert len(counted) == 2
    path = os.path.join(cache, point_key(POINTS[0], NUM) + ".npz")
    with open(path, "r+b") as f:
        f.truncate(os.path.getsize(path) // 2)
    with pytest.raises(ValueError, match=os.path.basename(path)):
        load_npz(path, CACHE_KIND)
    counted.clear()
    run_sweep(POINTS[:2], NUM, progress=False, cache_dir=cache)
    assert counted == [(POINTS[0]["geometry"], POINTS[0]["aspect"])]
    # other numerics are another cache key: recomputed, not confused
    counted.clear()
    run_sweep(POINTS[:1], Numerics(cfl=0.5), progress=False, cache_dir=cache)
    assert len(counted) == 1


def test_sweep_cache_resume_across_processes(tmp_path):
    """With two workers (no monkeypatching possible) a rerun reads the cache:
    the cache files are not rewritten (same mtime and inode) and the table
    is the same."""
    cache = str(tmp_path / "cache")
    first = run_sweep(POINTS[:4], NUM, workers=2, progress=False, cache_dir=cache)
    files = sorted(os.listdir(cache))
    assert len(files) == 4
    stat = {f: (os.stat(os.path.join(cache, f)).st_mtime_ns, os.stat(os.path.join(cache, f)).st_ino)
            for f in files}
    second = run_sweep(POINTS[:4], NUM, workers=2, progress=False, cache_dir=cache)
    assert {f: (os.stat(os.path.join(cache, f)).st_mtime_ns, os.stat(os.path.join(cache, f)).st_ino)
            for f in files} == stat
    pd.testing.assert_frame_equal(second, first)


def test_sweep_outputs_are_atomic_and_verified(tmp_path):
    out = str(tmp_path / "s.csv")
    table = run_sweep(POINTS[:2], NUM, out=out, progress=False)
    assert sorted(os.listdir(tmp_path)) == ["s.csv", "s.csv.deposits.npz", "s.csv.meta.json"]
    arrays, meta = load_npz(out + ".deposits.npz", "shallow-deposits")
    assert meta["format"]["version"] == FORMAT_VERSION and meta["rows"] == 2
    assert set(arrays) == {"r_0", "h_0", "r_1", "h_1"}
    raw = open(out + ".deposits.npz", "rb").read()
    open(out + ".deposits.npz", "wb").write(raw[: len(raw) // 2])
    with pytest.raises(ValueError, match="deposits.npz"):
        load_npz(out + ".deposits.npz", "shallow-deposits")
    pd.testing.assert_frame_equal(pd.read_csv(out), table, check_dtype=False)


def test_sweep_csv_truncation_is_detected(tmp_path):
    """(Once a defect: the CSV had no version or checksum.) The sweep table has a
    checksummed sidecar, and load_sweep refuses a truncated table, naming it."""
    from shallow.sweep import load_sweep
    out = str(tmp_path / "s.csv")
    run_sweep(POINTS[:3], NUM, out=out, progress=False)
    side = open(out + ".meta.json").read()
    assert "version" in side and "sha256" in side
    table, _ = load_sweep(out)
    assert len(table) == 3
    text = open(out).read()
    open(out, "w").write(text[: int(len(text) * 0.6)])
    with pytest.raises(ValueError, match="s.csv"):
        load_sweep(out)


def test_every_byte_flip_is_refused_or_harmless(saved, tmp_path):
    path, raw, ref = saved
    for where in range(len(raw)):
        buf = bytearray(raw)
        buf[where] ^= 0x02
        p = _write(tmp_path, "flip.npz", bytes(buf))
        try:
            loaded = load_result(p)
        except ValueError as e:
            assert "flip.npz" in str(e)
            continue
        assert _same(loaded, ref), where


def test_sweep_recomputes_a_cache_file_with_a_flipped_byte(tmp_path):
    cache = str(tmp_path / "cache")
    run_sweep(POINTS[:1], NUM, progress=False, cache_dir=cache)
    path = os.path.join(cache, point_key(POINTS[0], NUM) + ".npz")
    raw = open(path, "rb").read()
    for where in range(40, len(raw)):            # find a flip that zlib itself rejects
        buf = bytearray(raw)
        buf[where] ^= 2
        open(path, "wb").write(bytes(buf))
        try:
            with np.load(path) as f:             # numpy's own reader, below our wrapper
                [f[k] for k in f.files]
        except zlib.error:
            break
        except Exception:
            pass
    else:
        pytest.fail("no flip reached the deflate stream")
    with pytest.raises(ValueError, match=os.path.basename(path)):
        load_npz(path, CACHE_KIND)               # (once a defect: zlib.error escaped)
    table = run_sweep(POINTS[:1], NUM, progress=False, cache_dir=cache)
    assert len(table) == 1
