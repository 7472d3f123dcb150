"""The rain: exact volume, zero momentum, exact energy booking."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shallow import (EarthPressure, Grid, Numerics, Rain, Scene, Uniform, run)
from shallow import ledger as L
from shallow.exact import rained_layer_velocity
from shallow.problems import column_scene

G = 2.0


@settings(max_examples=40, deadline=None)
@given(geometry=st.sampled_from(["planar", "axisymmetric"]),
       aspect=st.floats(0.3, 30.0), cells=st.integers(50, 600),
       dt=st.one_of(st.none(), st.floats(1e-4, 3e-2)))
def test_rained_volume_is_exact(geometry, aspect, cells, dt):
    scene = column_scene(aspect, geometry=geometry, cells=cells)
    t_f = scene.rain.fall_time(G)
    scene = scene.replace(t_end=1.02 * t_f + 1e-3)
    r = run(scene, Numerics(dt=dt))
    column_area = 1.0 if geometry == "planar" else 0.5          # r0 or r0^2/2 (per radian)
    expected = (aspect - 0.1) * column_area
    assert abs(r.ledger[L.RAIN_VOLUME] - expected) <= 1e-12 * expected
    assert abs(r.mass_error) <= 1e-12


@pytest.mark.parametrize("solver", ["roe", "hlle"])
def test_rain_on_a_moving_layer_keeps_momentum(solver):
    u0, h_i, fall = 0.5, 0.1, 2.0
    scene = Scene(grid=Grid("planar", 1.0, 20), initial=Uniform(h_i, u0),
                  effects=(EarthPressure(1.0), Rain(radius=10.0, fall_height=fall)),
                  t_end=2.0, left="open", right="open", g=G)
    t_f = scene.rain.fall_time(G)
    times = [0.1, 0.5, 1.0, t_f]
    r = run(scene, Numerics(solver=solver, dt=1e-3), times=times)
    for t in times:
        h, hu = r.profiles[t]
        assert np.allclose(hu, u0 * h_i, rtol=1e-13)
        assert np.allclose(hu / h, rained_layer_velocity(t, u0, h_i, G), rtol=1e-12)
    assert np.allclose(r.h, h_i + fall, rtol=1e-13)
    # the energy lost mixing the rain in is booked exactly: nothing is left over
    e = r.energy_budget()
    assert abs(e["residual"]) < 1e-12 * e["Ei"]
    exact_Dq = 0.5 * (u0 * h_i) ** 2 * (1 / h_i - 1 / (h_i + fall))
    assert abs(e["Dq"] - exact_Dq) < 1e-12


def test_rain_energy_is_potential_energy_added():
    """On a layer at rest the rain adds exactly K g (h dh + dh^2/2) per area."""
    scene = Scene(grid=Grid("planar", 1.0, 20), initial=Uniform(0.1),
                  effects=(EarthPressure(1.0), Rain(radius=10.0, fall_height=1.0)),
                  t_end=2.0, left="wall", right="wall", g=G)
    r = run(scene, Numerics(stop_at_rest=False))
    e = r.energy_budget()
    assert abs(e["Eq"] - 0.5 * G * (1.1 ** 2 - 0.1 ** 2)) < 1e-12
    assert e["Dq"] == 0.0


def test_no_rain_no_rain_cost():
    """A scene without rain never books rain quantities."""
    r = run(column_scene(3.0, rain=False, cells=200))
    assert r.ledger[L.RAIN_VOLUME] == 0 and r.ledger[L.E_RAIN] == 0


def test_fall_time_and_column():
    s = column_scene(7.7)
    assert abs(s.rain.fall_time(G) - np.sqrt(2 * 7.6 / G)) < 1e-15
    r = run(s)
    summary = r.summary()
    assert summary["stopped"] and summary["duration"] > summary["fall_time"]
