"""A symmetric full planar domain equals the half domain with the symmetry line."""
import numpy as np
import pytest

from shallow import Column, CoulombFriction, EarthPressure, Grid, Numerics, Scene, run


@pytest.mark.parametrize("solver", ["roe", "hlle"])
@pytest.mark.parametrize("friction", [False, True])
def test_full_domain_equals_half_domain(solver, friction):
    effects = (EarthPressure(1.0),) + ((CoulombFriction(0.45),) if friction else ())
    half = Scene(grid=Grid("planar", 10.0, 400), initial=Column(1.0, 2.0),
                 effects=effects, t_end=1.5)
    full_init = Column(1.0, 2.0)
    # the full domain [-10, 10]: a column of half-width 1 about x = 0
    from shallow import CellValues
    gfull = Grid("planar", 20.0, 800, origin=-10.0)
    h = np.where(np.abs(gfull.centres) < 1.0, 2.0, 0.0)
    full = Scene(grid=gfull, initial=CellValues(tuple(h)), effects=effects, t_end=1.5,
                 left="wall", right="wall")
    dt = 2e-3
    rh = run(half, Numerics(solver=solver, dt=dt, stop_at_rest=False))
    rf = run(full, Numerics(solver=solver, dt=dt, stop_at_rest=False))
    assert rh.steps == rf.steps
    right = rf.h[400:]
    left = rf.h[:400][::-1]
    assert np.max(np.abs(right - rh.h)) <= 1e-12
    assert np.max(np.abs(left - right)) <= 1e-12
    assert np.max(np.abs(rf.hu[400:] - rh.hu)) <= 1e-12
    assert np.max(np.abs(rf.hu[:400][::-1] + rf.hu[400:])) <= 1e-12
