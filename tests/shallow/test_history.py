"""Streamed history: the same profiles as in memory, verified, atomic."""
import os

import numpy as np
import pytest

from shallow import run
from shallow.history import load_history
from shallow.problems import column_scene, dambreak_scene


def test_streamed_profiles_equal_in_memory_ones(tmp_path):
    scene = column_scene(3.0, cells=200)
    times = [0.0, 0.5, 1.0, 3.0, 50.0]          # 50: after the rest time
    mem = run(scene, times=times)
    path = str(tmp_path / "hist")
    streamed = run(scene, times=times, history=path)
    assert streamed.profiles == {} and not os.path.exists(path + ".partial")
    ts, r, h, hu, meta = load_history(path)
    assert list(ts) == times and np.array_equal(r, scene.grid.centres)
    for k, t in enumerate(times):
        assert np.array_equal(h[k], mem.profiles[t][0])
        assert np.array_equal(hu[k], mem.profiles[t][1])
    assert np.array_equal(streamed.h, mem.h)


def test_truncated_or_corrupted_history_is_refused(tmp_path):
    path = str(tmp_path / "hist")
    run(dambreak_scene(cells=100, t_end=0.2), times=[0.1, 0.2], history=path)
    raw = open(os.path.join(path, "h.f8"), "rb").read()
    flipped = bytearray(raw)
    flipped[10] ^= 1
    open(os.path.join(path, "h.f8"), "wb").write(bytes(flipped))
    with pytest.raises(ValueError, match="checksum"):
        load_history(path)
    open(os.path.join(path, "h.f8"), "wb").write(raw[:-8])
    with pytest.raises(ValueError, match="truncated"):
        load_history(path)


def test_failed_run_leaves_no_history(tmp_path):
    path = str(tmp_path / "hist")
    with pytest.raises(ValueError, match="^length"):
        run(column_scene(7.7, cells=200, length=4.0), times=[0.5, 1.0], history=path)
    assert not os.path.exists(path) and not os.path.exists(path + ".partial")
