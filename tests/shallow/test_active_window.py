"""The active window of shallow.loop: resting cells are not stepped, and nothing changes.

What it leaves out is counted (``Result.cell_steps``, the cells stepped summed over the
steps); that the results are bit for bit those of stepping every cell is the bitwise
regression test (tests/shallow/test_bitwise_regression.py: digests made before the window
existed, on columns, dam breaks, piles, open ends and sources), and here random piles with
resting parts at either end against ``Numerics(active_window=False)``, which steps every
cell.
"""
import dataclasses

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from shallow import (CellValues, CoulombFriction, EarthPressure, Grid, Numerics, Scene,
                     column_scene, run)


def test_the_paper_column_steps_a_fraction_of_its_cells():
    for numerics in (Numerics(), Numerics(order=2, limiter="mc")):
        res = run(column_scene(7.7, cells=800), numerics)
        full = res.scene.grid.cells * res.steps
        assert res.stopped and 0 < res.cell_steps < 0.5 * full


def test_without_friction_every_cell_is_stepped():
    res = run(column_scene(3.0, friction=None, cells=200, t_end=3.0), Numerics())
    assert res.cell_steps == res.scene.grid.cells * res.steps



@st.composite
def resting_piles(draw):
    """Walled, frictional piles with flat parts at either end: a pile against the far
    wall (its flat top is a resting suffix deeper than the flow) as well as the usual
    column on the axis over the prelayer."""
    geometry = draw(st.sampled_from(["planar", "axisymmetric"]))
    cells = draw(st.integers(64, 700))
    grid = Grid(geometry, 3.0, cells)
    knots = draw(st.integers(2, 5))
    xs = np.sort(draw(st.lists(st.floats(0.0, 1.0), min_size=knots, max_size=knots)))
    hs = draw(st.lists(st.floats(0.0, 1.0), min_size=knots, max_size=knots))
    h = np.interp(grid.centres, 3.0 * xs, hs)
    if draw(st.booleans()):
        h = h[::-1].copy()
    mu = draw(st.floats(0.2, 0.8))
    scene = Scene(grid=grid, initial=CellValues(tuple(h)),
                  effects=(EarthPressure(1.0), CoulombFriction(mu)), t_end=0.3,
                  eps=draw(st.floats(1e-6, 1e-3)), right="wall", contain_front=False)
    order = draw(st.sampled_from([1, 2]))
    return scene, Numerics(order=order, solver=draw(st.sampled_from(["roe", "hlle"])))


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(resting_piles())
def test_the_window_changes_no_bit(case):
    """Stepping only the active window gives the bits of stepping every cell."""
    scene, numerics = case
    windowed = run(scene, numerics)
    full = run(scene, dataclasses.replace(numerics, active_window=False))
    assert full.cell_steps == full.scene.grid.cells * full.steps
    assert windowed.steps == full.steps
    assert np.array_equal(windowed.h, full.h) and np.array_equal(windowed.hu, full.hu)
    assert np.array_equal(windowed.front, full.front)


def test_a_pile_against_the_far_wall_keeps_its_step():
    """The case hypothesis found (the flat top of a pile at the far wall rests deeper
    than every stepped cell once the pile's edge drains): the same steps and bits."""
    grid = Grid("planar", 3.0, 485)
    c = grid.centres
    h = np.interp(c, [c[75], c[242]], [0.75, 0.0])[::-1]     # flat 0.75 at the far wall
    scene = Scene(grid=grid, initial=CellValues(tuple(h)),
                  effects=(EarthPressure(1.0), CoulombFriction(0.5)), t_end=0.15,
                  eps=6.3e-4, right="wall", left="wall", contain_front=False)
    windowed = run(scene, Numerics())
    full = run(scene, Numerics(active_window=False))
    assert windowed.cell_steps < full.cell_steps
    assert windowed.steps == full.steps
    assert np.array_equal(windowed.h, full.h) and np.array_equal(windowed.hu, full.hu)
