"""The pymunk scene: arrays, energies, walls, rough floor, rolling resistance."""

import math

import numpy as np
import pytest

from grains.scene import Scene


def test_arrays_and_energies_of_known_bodies():
    s = Scene(iterations=10, collision_slop=0.01)
    s.add_grains([0.0, 3.0], [0.5, 2.0], [0.5, 0.4], vx=[1.0, 0.0], vy=[0.0, -2.0])
    x, y, vx, vy, w = s.state_arrays()
    assert x.tolist() == [0.0, 3.0] and vy.tolist() == [0.0, -2.0]
    m = math.pi * np.array([0.25, 0.16])
    kinetic, potential = s.energies()
    assert kinetic == pytest.approx(0.5 * m[0] * 1 + 0.5 * m[1] * 4)
    assert potential == pytest.approx(m[0] * 0.5 + m[1] * 2.0)
    assert s.moment == pytest.approx(0.5 * m * np.array([0.25, 0.16]))


def test_walls_hold_and_release():
    s = Scene(10, 0.01)
    s.add_walls(2.0, 10.0)
    s.add_grains([1.4], [0.5], [0.5], vx=[3.0])
    s.step(0.02, 50)
    assert s.state_arrays()[0][0] <= 1.5 + 0.02
    s.remove_walls()
    assert s.walls == []
    s.bodies[0].velocity = (3.0, 0.0)
    s.step(0.02, 50)
    assert s.state_arrays()[0][0] > 2.0
    assert s.time == pytest.approx(100 * 0.02)


def test_rough_floor_adds_fixed_disks():
    s = Scene(10, 0.01)
    before = len(s.space.shapes)
    s.add_rough_floor(10.0)
    assert len(s.space.shapes) - before == 21


def test_rolling_resistance_slows_spin_without_reversing():
    s = Scene(10, 0.01)
    s.space.gravity = (0.0, 0.0)
    s.add_grains([0.0], [5.0], [0.5])
    s.bodies[0].angular_velocity = 1.0
    s.step(0.01, 10, rolling_resistance=0.1)
    # 2 mu_r g dt / r = 2 * 0.1 * 1 * 0.01 / 0.5 = 0.004 per step
    assert s.bodies[0].angular_velocity == pytest.approx(1.0 - 10 * 0.004)
    s.step(0.01, 300, rolling_resistance=0.1)
    assert s.bodies[0].angular_velocity == 0.0
