"""Properties over random piles (hypothesis): positivity, finiteness, mass
ledger, non-negative numerical dissipation, mirror symmetry."""
import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from shallow import CellValues, CoulombFriction, EarthPressure, Grid, Numerics, Scene, run

SETTINGS = settings(max_examples=40, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


@st.composite
def piles(draw):
    geometry = draw(st.sampled_from(["planar", "axisymmetric"]))
    cells = draw(st.integers(50, 2000))
    mu = draw(st.floats(0.0, 1.0))
    eps = draw(st.floats(1e-12, 1e-3))
    solver = draw(st.sampled_from(["roe", "hlle"]))
    knots = draw(st.integers(2, 6))
    xs = np.sort(draw(st.lists(st.floats(0.0, 1.0), min_size=knots, max_size=knots)))
    hs = draw(st.lists(st.floats(0.0, 2.0), min_size=knots, max_size=knots))
    grid = Grid(geometry, 3.0, cells)
    h = np.interp(grid.centres, 1.5 * xs, hs, left=hs[0], right=0.0)
    effects = (EarthPressure(1.0),) + ((CoulombFriction(mu),) if mu > 0 else ())
    return Scene(grid=grid, initial=CellValues(tuple(h)), effects=effects, t_end=0.15,
                 eps=eps, right="wall"), Numerics(solver=solver)


@SETTINGS
@given(piles())
def test_positive_finite_conservative_dissipative(case):
    scene, numerics = case
    r = run(scene, numerics)
    assert np.all(np.isfinite(r.h)) and np.all(np.isfinite(r.hu))
    assert np.all(r.h >= 0)
    assert abs(r.mass_error) <= 1e-12
    assert r.ledger[2] == 0.0          # no clipping was needed
    e = r.energy_budget()
    assert e["residual"] >= -1e-12 * max(e["Ei"], 1e-300)


@SETTINGS
@given(piles())
def test_mirror_symmetry(case):
    """A planar walled box: mirrored data give the mirrored solution."""
    scene, numerics = case
    grid = Grid("planar", scene.grid.length, scene.grid.cells)
    h0, _ = scene.initial_state()
    a = scene.replace(grid=grid, left="wall", contain_front=False)
    b = a.replace(initial=CellValues(tuple(h0[::-1])))
    ra, rb = run(a, numerics), run(b, numerics)
    assert ra.steps == rb.steps
    assert np.max(np.abs(ra.h - rb.h[::-1])) <= 1e-12
    assert np.max(np.abs(ra.hu + rb.hu[::-1])) <= 1e-12
