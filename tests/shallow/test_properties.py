"""Properties over random piles (hypothesis): positivity, finiteness, mass
ledger, non-negative numerical dissipation, mirror symmetry."""
import numpy as np
from hypothesis import HealthCheck, assume, given, settings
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


def at_yield(scene, grid, h0, rel=1e-6):
    """Whether a face of the pile stands at its friction's yield slope to ``rel``: there
    whether a cell holds is decided by round-off, and a mirrored sum rounds differently."""
    mus = [e.mu for e in scene.effects if isinstance(e, CoulombFriction)]
    slopes = np.abs(np.diff(h0)) / grid.dx
    return bool(mus) and bool(np.any(np.abs(slopes - mus[0]) <= rel * mus[0]))


@SETTINGS
@given(piles())
def test_mirror_symmetry(case):
    """A planar walled box: mirrored data give the mirrored solution (unless the pile
    stands at its yield slope to round-off: test_mirror_symmetry_at_the_yield_slope)."""
    scene, numerics = case
    grid = Grid("planar", scene.grid.length, scene.grid.cells)
    h0, _ = scene.initial_state()
    assume(not at_yield(scene, grid, h0))
    a = scene.replace(grid=grid, left="wall", contain_front=False)
    b = a.replace(initial=CellValues(tuple(h0[::-1])))
    ra, rb = run(a, numerics), run(b, numerics)
    assert ra.steps == rb.steps
    assert np.max(np.abs(ra.h - rb.h[::-1])) <= 1e-12
    assert np.max(np.abs(ra.hu + rb.hu[::-1])) <= 1e-12


def test_mirror_symmetry_at_the_yield_slope():
    """The case hypothesis found: a pile whose slope is its friction's yield slope, 0.03 per
    0.06 cell against mu = 0.5. Round-off decides which cells hold, and the mirrored sums
    round differently (2e-2 apart after four steps); mu moved by 1e-9 gives mirrored
    solutions to round-off again. A discontinuous decision at the threshold, not an
    asymmetry of the scheme."""
    grid = Grid("planar", 3.0, 50)
    h0 = np.where(np.arange(50) < 25, 0.985 - 0.03 * np.arange(50), 0.0)
    for mu, tol in ((0.5, None), (0.5 * (1 + 1e-9), 1e-12), (0.5 * (1 - 1e-9), 1e-12)):
        scene = Scene(grid=grid, initial=CellValues(tuple(h0)), t_end=0.15, eps=2.7e-4,
                      effects=(EarthPressure(1.0), CoulombFriction(mu)), left="wall",
                      right="wall", contain_front=False)
        assert at_yield(scene, grid, scene.initial_state()[0])   # all three, to 1e-6
        ra = run(scene, Numerics())
        rb = run(scene.replace(initial=CellValues(tuple(h0[::-1]))), Numerics())
        gap = np.max(np.abs(ra.h - rb.h[::-1]))
        assert (gap <= tol) if tol is not None else (gap > 1e-6)
