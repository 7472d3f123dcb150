"""Method of manufactured solutions: observed order ~ 1 in both geometries.

h = 1 + 0.2 cos(pi s) (1 + 0.3 sin t),  u = 0.25 sin(pi s) cos t,  s = (r - r_a)/span,
with walls at both ends (u = 0, h_r = 0 there). The source that makes it
exact is S_h = h_t + (hu)_r + k hu/r, S_hu = (hu)_t + (hu^2)_r + k hu^2/r + K g h h_r.
"""
import numpy as np
import pytest

from shallow import EarthPressure, ExternalSource, Grid, Numerics, Profile, Scene, run

GK = 2.0


def manufactured(r_a, span, k):
    w = np.pi / span

    def fields(r, t):
        s = w * (r - r_a)
        h = 1 + 0.2 * np.cos(s) * (1 + 0.3 * np.sin(t))
        h_t = 0.2 * np.cos(s) * 0.3 * np.cos(t)
        h_r = -0.2 * w * np.sin(s) * (1 + 0.3 * np.sin(t))
        u = 0.25 * np.sin(s) * np.cos(t)
        u_t = -0.25 * np.sin(s) * np.sin(t)
        u_r = 0.25 * w * np.cos(s) * np.cos(t)
        return h, h_t, h_r, u, u_t, u_r

    def source(r, t):
        h, h_t, h_r, u, u_t, u_r = fields(r, t)
        hu_r = h_r * u + h * u_r
        s_h = h_t + hu_r + k * h * u / r
        hu_t = h_t * u + h * u_t
        huu_r = h_r * u * u + 2 * h * u * u_r
        s_hu = hu_t + huu_r + k * h * u * u / r + GK * h * h_r
        return s_h, s_hu

    def initial(r):
        h, _, _, u, _, _ = fields(r, 0.0)
        return h, h * u

    def exact(r, t):
        h, _, _, u, _, _ = fields(r, t)
        return h, h * u

    return source, initial, exact


def mms_errors(geometry, r_a, span, cells, t_end=0.4, solver="roe"):
    k = 1 if geometry == "axisymmetric" else 0
    source, initial, exact = manufactured(r_a, span, k)
    grid = Grid(geometry, span, cells, origin=r_a)
    scene = Scene(grid=grid, initial=Profile(initial),
                  effects=(EarthPressure(1.0), ExternalSource(source)), t_end=t_end,
                  left="symmetry" if r_a == 0 else "wall", right="wall", g=2.0)
    res = run(scene, Numerics(solver=solver, cfl=0.9))
    he, hue = exact(grid.centres, res.t)
    V = grid.volume / grid.volume.sum()
    near = grid.centres < r_a + 0.2 * span
    return (np.sum(V * np.abs(res.h - he)), np.sum(V * np.abs(res.hu - hue)),
            np.max(np.abs(res.h - he)[near]), res)


CASES = [("planar", 0.0), ("axisymmetric", 0.0), ("axisymmetric", 0.5)]
CELLS = (50, 100, 200, 400)


@pytest.mark.parametrize("geometry,r_a", CASES)
@pytest.mark.parametrize("solver", ["roe", "hlle"])
def test_manufactured_first_order(geometry, r_a, solver):
    errs = np.array([mms_errors(geometry, r_a, 1.0, n, solver=solver)[:3] for n in CELLS])
    orders = np.log2(errs[:-1] / errs[1:])
    # L1 of h and hu over the whole domain (the axis included when r_a = 0)
    assert np.all((orders[-1, :2] > 0.9) & (orders[-1, :2] < 1.2)), orders
    near_left_end = orders[-1, 2]
    if r_a == 0.0 and geometry == "axisymmetric":
        # at the axis the first-order truncation error carries a log: the max
        # error there falls as dr log(1/dr) (measured: log-corrected order 0.97)
        corrected = near_left_end + np.log2(np.log(CELLS[-1]) / np.log(CELLS[-2]))
        assert 0.85 < corrected < 1.2, (near_left_end, corrected)
    else:
        assert 0.85 < near_left_end < 1.2, orders


def test_manufactured_mass_ledger_includes_source():
    *_, res = mms_errors("axisymmetric", 0.0, 1.0, 100)
    assert abs(res.mass_error) < 1e-12
