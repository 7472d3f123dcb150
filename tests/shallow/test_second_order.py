"""The second-order option (MUSCL-Hancock, minmod and MC): order ~2 on a
smooth flow, positive on a dry dam break, closer to Ritter than first order,
and the exactness properties of first order kept (lake at rest, static pile)."""
import numpy as np
import pytest

from shallow import (CellValues, CoulombFriction, EarthPressure, Grid, Numerics,
                     ParameterError, Profile, Scene, Uniform, run)
from shallow import ledger as L
from shallow.exact import ritter
from shallow.problems import dambreak_scene

GK = 2.0
LIMITERS = ["minmod", "mc"]


def smooth_wave(cells, numerics, t_end=0.5):
    """A smooth hump released at rest in a walled box: no shock before t = 0.5."""
    grid = Grid("planar", 10.0, cells)

    def hump(x):
        return 1.0 + 0.1 * np.exp(-((x - 5.0) / 1.0) ** 2), 0.0 * x

    # exact cell averages of the hump (fine midpoint quadrature per cell)
    sub = 64
    xs = grid.edges[:-1, None] + grid.dx * (np.arange(sub) + 0.5) / sub
    h0 = hump(xs)[0].mean(axis=1)
    scene = Scene(grid=grid, initial=CellValues(tuple(h0)), effects=(EarthPressure(1.0),),
                  t_end=t_end, left="wall", right="wall", g=2.0, contain_front=False)
    return run(scene, numerics)


def coarsen(a):
    return 0.5 * (a[0::2] + a[1::2])


def self_convergence_orders(numerics, cells=(100, 200, 400, 800)):
    """L1 differences between successive grids (averaged onto the coarser)."""
    sols = [smooth_wave(n, numerics) for n in cells]
    errs = []
    for coarse, fine in zip(sols[:-1], sols[1:]):
        dx = coarse.scene.grid.dx
        errs.append(np.sum(np.abs(coarse.h - coarsen(fine.h))) * dx)
    errs = np.array(errs)
    return np.log2(errs[:-1] / errs[1:])


@pytest.mark.parametrize("limiter", LIMITERS)
def test_observed_order_two_on_a_smooth_wave(limiter):
    orders = self_convergence_orders(Numerics(order=2, limiter=limiter, cfl=0.45,
                                              stop_at_rest=False))
    assert orders[-1] > 1.7, orders


def test_first_order_is_first_order_on_the_same_wave():
    """The same measurement separates the schemes (so it can fail)."""
    orders = self_convergence_orders(Numerics(order=1, stop_at_rest=False))
    assert 0.8 < orders[-1] < 1.3, orders


@pytest.mark.parametrize("limiter", LIMITERS)
@pytest.mark.parametrize("solver", ["roe", "hlle"])
def test_dry_dam_break_stays_positive(limiter, solver):
    scene = dambreak_scene(cells=400, t_end=1.0, eps=0.0)
    r = run(scene, Numerics(order=2, limiter=limiter, solver=solver))
    assert np.all(np.isfinite(r.h)) and np.all(np.isfinite(r.hu))
    assert np.all(r.h >= 0.0)
    assert r.ledger[L.CLIPPED] == 0.0
    assert abs(r.mass_error) < 1e-13


def ritter_l1(cells, numerics):
    scene = dambreak_scene(cells=cells, t_end=1.0)
    r = run(scene, numerics)
    he, _ = ritter(r.r, 1.0, 1.0, 20.0, GK)
    return np.sum(np.abs(r.h - he)) * scene.grid.dx


@pytest.mark.parametrize("limiter", LIMITERS)
def test_ritter_more_accurate_than_first_order(limiter):
    first = ritter_l1(500, Numerics(order=1))
    second = ritter_l1(500, Numerics(order=2, limiter=limiter))
    assert second < 0.7 * first, (first, second)


@pytest.mark.parametrize("geometry", ["planar", "axisymmetric"])
@pytest.mark.parametrize("limiter", LIMITERS)
def test_lake_at_rest(geometry, limiter):
    scene = Scene(grid=Grid(geometry, 2.0, 200), initial=Uniform(0.7),
                  effects=(EarthPressure(1.0),), t_end=1e3)
    r = run(scene, Numerics(order=2, limiter=limiter, dt=1e-3, stop_at_rest=False,
                            max_steps=2000))
    assert r.steps == 2000
    assert np.max(np.abs(r.h - 0.7)) <= 1e-13 and np.max(np.abs(r.hu)) <= 1e-13


@pytest.mark.parametrize("geometry", ["planar", "axisymmetric"])
def test_static_pile_bit_identical(geometry):
    mu = 0.45
    grid = Grid(geometry, 4.0, 200)
    h = np.maximum(1.0 - 0.99 * mu * grid.centres, 0.0)
    scene = Scene(grid=grid, initial=CellValues(tuple(h)),
                  effects=(EarthPressure(1.0), CoulombFriction(mu)), t_end=2.0)
    h0, _ = scene.initial_state()
    r = run(scene, Numerics(order=2, stop_at_rest=False, dt=1e-3))
    assert r.steps >= 2000
    assert np.array_equal(r.h, h0) and np.all(r.hu == 0)


@pytest.mark.parametrize("kwargs,name", [
    (dict(order=3), "order"), (dict(order=2, limiter="superbee"), "limiter"),
    (dict(order=2, cfl=0.9), "cfl"), (dict(order=True), "order"),
])
def test_bad_second_order_options(kwargs, name):
    with pytest.raises(ParameterError, match=f"^{name}"):
        Numerics(**kwargs)


def test_default_cfl_depends_on_order():
    assert Numerics().cfl == 0.9 and Numerics(order=2).cfl == 0.45
