"""A flat layer at rest stays at rest to round-off, the axis included."""
import numpy as np
import pytest

from shallow import CoulombFriction, EarthPressure, Grid, Numerics, Scene, Uniform, run


@pytest.mark.parametrize("geometry", ["planar", "axisymmetric"])
@pytest.mark.parametrize("friction", [False, True])
@pytest.mark.parametrize("solver", ["roe", "hlle"])
def test_lake_at_rest_10k_steps(geometry, friction, solver):
    effects = (EarthPressure(1.0),) + ((CoulombFriction(0.45),) if friction else ())
    dt = 1e-3
    scene = Scene(grid=Grid(geometry, 2.0, 200), initial=Uniform(0.7), effects=effects,
                  t_end=1.0e3)
    r = run(scene, Numerics(solver=solver, dt=dt, stop_at_rest=False, max_steps=10_000))
    assert r.steps == 10_000
    assert np.max(np.abs(r.h - 0.7)) <= 1e-13
    assert np.max(np.abs(r.hu)) <= 1e-13
