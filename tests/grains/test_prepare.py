"""Preparation: size distribution, non-overlapping rain, settling and the column measure."""

import numpy as np
import pytest

from grains.params import RunParams
from grains.prepare import (advance_preparation, grain_radii, measure_column,
                            rain_positions, start_preparation)


def test_radii_are_uniform_within_twenty_percent():
    p = RunParams(aspect=4)
    r = grain_radii(p, np.random.default_rng(0))
    assert len(r) == p.expected_grains
    assert r.min() >= 0.4 and r.max() <= 0.6
    assert r.mean() == pytest.approx(0.5, abs=0.01)
    assert np.std(r) == pytest.approx(0.2 / np.sqrt(12), rel=0.1)


def test_rain_starts_without_overlaps_inside_the_box():
    rng = np.random.default_rng(3)
    r = rng.uniform(0.4, 0.6, 500)
    x, y, _, _ = rain_positions(r, 12.0, rng)
    d = np.hypot(x[:, None] - x[None], y[:, None] - y[None])
    gap = d - r[:, None] - r[None]
    np.fill_diagonal(gap, np.inf)
    assert gap.min() > 0
    assert np.all(np.abs(x) + r <= 6.0) and np.all(y - r > 0)


def test_measure_column_on_a_square_lattice():
    # 10 x 20 unit disks filling a 10 d wide box: h0 = 20, packing pi/4
    xs, ys = np.meshgrid(np.arange(10) - 4.5, np.arange(20) + 0.5)
    col = measure_column(xs.ravel(), ys.ravel(), np.full(200, 0.5), 10.0)
    assert col.h0 == pytest.approx(20.0)
    assert col.r0 == 5.0 and col.aspect == pytest.approx(4.0)
    assert col.packing_fraction == pytest.approx(np.pi / 4)


def test_tiny_column_settles_and_is_measured(tiny_params):
    scene, state = start_preparation(tiny_params)
    while not state.settled:
        advance_preparation(scene, state, tiny_params)
    x, y, _, _, _ = scene.state_arrays()
    col = measure_column(x, y, scene.radius, tiny_params.width)
    assert state.mean_kinetic < tiny_params.settle_energy * scene.mass.mean()
    assert np.all(np.abs(x) + scene.radius <= 5.0 + 0.05)
    assert 0.7 < col.packing_fraction < 0.85
    assert col.aspect == pytest.approx(2.0, rel=0.2)


def test_layered_rain_builds_the_same_grains_into_a_column(tiny_params):
    import dataclasses

    params = dataclasses.replace(tiny_params, preparation="layers")
    columns = []
    for _ in range(2):
        scene, state = start_preparation(params)
        assert len(scene.bodies) < params.expected_grains  # only the first batch
        while not state.settled:
            advance_preparation(scene, state, params)
        x, y, vx, vy, _ = scene.state_arrays()
        columns.append((x, y))
        assert len(x) == params.expected_grains and state.pending is None
        assert np.all(np.abs(x) <= params.r0)  # inside the box
    assert np.array_equal(columns[0][0], columns[1][0])  # a function of the seed
    cloud, cstate = start_preparation(tiny_params)
    assert np.array_equal(np.sort(cloud.radius), np.sort(scene.radius))
