"""Whole runs on tiny columns: reproducibility and the reported results."""

import numpy as np
import pytest

from grains.params import RunParams
from grains.runner import run
from grains.snapshots import load_run


def test_same_seed_gives_identical_output(tmp_path, tiny_params):
    a = run(tiny_params, out=tmp_path / "a.npz")
    b = run(tiny_params, out=tmp_path / "b.npz")
    ra, rb = load_run(tmp_path / "a.npz"), load_run(tmp_path / "b.npz")
    for name in ("x", "y", "vx", "vy", "radius", "times"):
        assert np.array_equal(getattr(ra, name), getattr(rb, name))
    for key in ("runout", "runout_thick", "final_height", "duration", "stray_grains",
                "aspect_measured", "packing_fraction"):
        assert a[key] == b[key]


def test_different_seed_gives_different_output(tiny_params):
    import dataclasses

    a = run(tiny_params)
    b = run(dataclasses.replace(tiny_params, seed=1))
    assert a["aspect_measured"] != b["aspect_measured"]
    assert a["runout"] != b["runout"]


def test_results_are_consistent(tmp_path, tiny_params):
    meta = run(tiny_params, out=tmp_path / "r.npz")
    r = load_run(tmp_path / "r.npz")
    assert meta["grains"] == len(r.radius) == tiny_params.expected_grains
    assert meta["r0_d"] == 5.0
    assert meta["t0"] == pytest.approx(np.sqrt(10.0))
    assert meta["aspect_measured"] == pytest.approx(meta["h0_d"] / meta["r0_d"])
    assert meta["stopped_by"] in ("rest", "max_time")
    if meta["stopped_by"] == "rest":
        assert meta["duration_99"] <= meta["duration"] <= meta["end_time"]
    assert r.times[0] == 0.0 and r.times[-1] == pytest.approx(meta["end_time"])
    assert r.front.r[-1] == pytest.approx(meta["runout"])
    assert np.all(np.diff(r.front.t) > 0)
    # snapshot interval: a whole number of steps near 0.05 t0
    assert np.diff(r.times) == pytest.approx(meta["snapshot_interval_t0"])
    assert abs(meta["snapshot_interval_t0"] - 0.05) < tiny_params.dt / meta["t0"]
    assert meta["versions"]["pymunk"].startswith("7.")
    assert "git_commit" in meta and len(meta["code_sha256"]) == 64


def test_no_snapshots_keeps_initial_and_final_states(tmp_path):
    params = RunParams(aspect=2.0, width=10.0, snapshots=False)
    meta = run(params, out=tmp_path / "r.npz")
    r = load_run(tmp_path / "r.npz")
    assert r.x.shape == (2, meta["grains"])
    assert r.times[-1] == pytest.approx(meta["end_time"])
    assert len(r.front.t) > 2


def test_optional_effects_run(tiny_params):
    import dataclasses

    for change in ({"rough_floor": True}, {"rolling_resistance": 0.05}, {"sleeping": True}):
        meta = run(dataclasses.replace(tiny_params, **change))
        assert np.isfinite(meta["runout"])


def test_layered_run_stores_every_grain_in_its_frames(tmp_path, tiny_params):
    # the layered rain starts with one batch; its frames must still hold the whole column
    import dataclasses

    params = dataclasses.replace(tiny_params, preparation="layers", snapshots=False)
    meta = run(params, out=tmp_path / "l.npz")
    r = load_run(tmp_path / "l.npz")
    assert meta["grains"] == len(r.radius) == params.expected_grains
    assert r.x.shape == (2, params.expected_grains)
    settled = r.y[0] - r.radius
    assert settled.min() >= -0.05 and np.all(np.abs(r.x[0]) <= params.r0 + 0.05)
