"""Coulomb friction: a real stop, no reversal, no creep of a deposit."""
import numpy as np
import pytest

from shallow import (CellValues, CoulombFriction, EarthPressure, Grid, Numerics, Scene,
                     Uniform, run)
from shallow.exact import sliding_slab_velocity
from shallow.problems import column_scene

MU, G = 0.45, 2.0


def pile_scene(geometry, slope, cells=200, length=4.0, top=1.0):
    grid = Grid(geometry, length, cells)
    h = np.maximum(top - slope * grid.centres, 0.0)
    return Scene(grid=grid, initial=CellValues(tuple(h)),
                 effects=(EarthPressure(1.0), CoulombFriction(MU)), t_end=2.0, g=G)


@pytest.mark.parametrize("geometry", ["planar", "axisymmetric"])
def test_pile_below_friction_slope_is_bit_identical(geometry):
    scene = pile_scene(geometry, 0.99 * MU)
    h0, hu0 = scene.initial_state()
    r = run(scene, Numerics(stop_at_rest=False, dt=1e-3))
    assert r.steps >= 2000
    assert np.array_equal(r.h, h0) and np.all(r.hu == 0)
    assert r.energy_budget()["Dmu"] == 0.0


@pytest.mark.parametrize("geometry", ["planar", "axisymmetric"])
def test_pile_above_friction_slope_flows(geometry):
    scene = pile_scene(geometry, 1.02 * MU)
    h0, _ = scene.initial_state()
    r = run(scene, Numerics(stop_at_rest=False, dt=1e-3), times=[0.01])
    h_early, hu_early = r.profiles[0.01]
    assert np.max(np.abs(hu_early)) > 0
    assert not np.array_equal(r.h, h0)


@pytest.mark.parametrize("solver", ["roe", "hlle"])
def test_sliding_slab_decelerates_at_mu_g_and_stops(solver):
    u0, dt = 1.3, 1e-3
    scene = Scene(grid=Grid("planar", 1.0, 20), initial=Uniform(0.5, u0),
                  effects=(EarthPressure(1.0), CoulombFriction(MU)), t_end=3.0,
                  left="open", right="open", g=G)
    times = [0.2, 0.5, 1.0, 1.4]
    r = run(scene, Numerics(solver=solver, dt=dt), times=times)
    for t in times:
        u = r.profiles[t][1] / r.profiles[t][0]
        assert np.allclose(u, sliding_slab_velocity(t, u0, MU, G), rtol=0, atol=1e-12)
    t_stop = u0 / (MU * G)
    assert r.stopped
    assert abs(r.rest_time - t_stop) <= dt * (1 + 1e-9)
    assert np.all(r.hu == 0.0)


@pytest.mark.parametrize("geometry", ["planar", "axisymmetric"])
def test_stopped_column_deposit_stays_bit_identical(geometry):
    scene = column_scene(4.0, geometry=geometry, cells=300)
    r = run(scene)
    assert r.stopped
    h_rest = r.h.copy()
    more = scene.replace(initial=CellValues(tuple(h_rest)), effects=scene.effects[:2],
                         t_end=1e6)
    r2 = run(more, Numerics(stop_at_rest=False, max_steps=10_000))
    assert r2.steps == 10_000
    assert np.array_equal(r2.h, h_rest) and np.all(r2.hu == 0)


def test_friction_never_reverses_flow():
    """A layer pushed by a slope but braked hard never changes sign."""
    grid = Grid("planar", 4.0, 200)
    h = 0.2 + 0.05 * np.exp(-((grid.centres - 2) ** 2) * 4)
    hu = 0.3 * h
    scene = Scene(grid=grid, initial=CellValues(tuple(h), tuple(hu)),
                  effects=(EarthPressure(1.0), CoulombFriction(2.0)), t_end=1.0)
    r = run(scene, times=[0.005, 0.01, 0.02, 0.05])
    for t in (0.005, 0.01, 0.02, 0.05):
        assert np.all(r.profiles[t][1] >= 0)
    assert r.stopped
