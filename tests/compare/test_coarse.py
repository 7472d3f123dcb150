"""Coarse-graining on synthetic packings with known answers."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from compare.coarse import area_left_of, coarse_grain, front

from .synthetic import rectangle


def test_area_left_of_matches_quadrature():
    xc, R = 0.3, 0.7
    for c in (-1.0, 0.0, 0.3, 0.5, 0.95, 2.0):
        xs = np.linspace(xc - R, min(c, xc + R), 20001)
        quad = np.trapezoid(2 * np.sqrt(np.maximum(R ** 2 - (xs - xc) ** 2, 0)), xs) if c > xc - R else 0.0
        assert area_left_of(c, xc, R) == pytest.approx(quad, abs=1e-5)


def test_rectangle_gives_flat_thickness():
    # a column of half-width 10 d and height 30 d on a square lattice (phi = pi/4)
    x, y, r = rectangle(20.0, 30.0)
    phi = np.pi / 4
    edges = np.arange(0.0, 12.01, 1.0)          # bins of one lattice spacing
    p = coarse_grain(x, y, r, edges, phi)
    inside = p.centres < 10.0
    # every full bin holds exactly whole columns of disks: h = 30 d to round-off
    assert np.allclose(p.h[inside], 30.0, rtol=1e-12)
    assert np.all(p.h[~inside] == 0.0)
    assert np.allclose(p.h_top[inside], 30.0)


def test_rectangle_flat_on_bins_misaligned_with_the_lattice():
    x, y, r = rectangle(20.0, 30.0)
    edges = np.linspace(0.0, 9.0, 8)            # bins of 1.2857 d, not a lattice multiple
    p = coarse_grain(x, y, r, edges, np.pi / 4)
    # The lattice's own line density g(x) (period 1 d, mean 1) modulates h: a bin
    # of width w deviates from h0 by at most 2 E / w, E = max_c |int_0^c (g - 1) dx|,
    # computed here by independent quadrature (E = 0.0577, bound 0.0898).
    xs = np.linspace(0.0, 1.0, 200001)
    g = 2 * np.sqrt(np.maximum(0.25 - (xs - 0.5) ** 2, 0.0)) / (np.pi / 4)
    E = np.max(np.abs(np.cumsum(g - 1.0) * (xs[1] - xs[0])))
    w = edges[1] - edges[0]
    assert np.max(np.abs(p.h / 30.0 - 1.0)) <= 2 * E / w + 1e-6
    # whole lattice periods per bin: flat to round-off
    p3 = coarse_grain(x, y, r, np.linspace(0.0, 9.0, 4), np.pi / 4)
    assert np.allclose(p3.h, 30.0, rtol=1e-12)


def test_translating_packing_gives_uniform_velocity():
    x, y, r = rectangle(20.0, 12.0, x0=5.0)     # off-centre: some disks on each side
    x = x - 15.0
    vx = np.full(x.size, 0.7) * np.sign(x)       # both halves move outwards at 0.7
    p = coarse_grain(x, y, r, np.linspace(0.0, 12.0, 25), np.pi / 4, vx=vx)
    filled = p.area > 0
    assert filled.sum() > 10
    assert np.allclose(p.u[filled], 0.7, rtol=1e-12)
    assert np.all(p.u[~filled] == 0.0)


def test_folding_turns_leftward_motion_into_outward_velocity():
    x, y, r = rectangle(20.0, 5.0)               # centred
    vx = 0.3 * x                                 # symmetric spreading
    p = coarse_grain(x, y, r, np.linspace(0.0, 10.0, 11), np.pi / 4, vx=vx)
    assert np.all(p.u > 0)                       # outward on both halves
    assert np.all(np.diff(p.u) > 0)


@settings(max_examples=40, deadline=None)
@given(st.integers(min_value=0, max_value=10_000), st.integers(min_value=1, max_value=200),
       st.floats(min_value=0.2, max_value=3.0))
def test_binned_area_equals_total_grain_area(seed, n, width):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-20, 20, n)
    y = rng.uniform(0, 10, n)
    r = rng.uniform(0.3, 0.7, n)
    edges = np.arange(0.0, 21.0 + width, width)
    p = coarse_grain(x, y, r, edges, 0.8, vx=rng.normal(size=n))
    assert p.outside == pytest.approx(0.0, abs=1e-9)
    assert p.area.sum() == pytest.approx(np.sum(np.pi * r ** 2), rel=1e-12)
    # thickness times width times phi, both halves, is the area
    assert np.sum(p.h * 2 * np.diff(edges) * 0.8) == pytest.approx(np.sum(np.pi * r ** 2), rel=1e-12)


def test_area_beyond_last_edge_is_reported():
    x = np.array([1.0, 30.0])
    p = coarse_grain(x, np.ones(2), np.full(2, 0.5), np.linspace(0, 10, 11), 0.8)
    assert p.outside == pytest.approx(np.pi * 0.25)


def test_free_surface_height_over_partial_disk():
    p = coarse_grain([0.0 + 2.0], [3.0], [1.0], np.array([0.0, 1.5, 2.5, 3.5]), 0.8)
    # top of the disk in the middle bin, lower over the bins it only grazes
    assert p.h_top[1] == pytest.approx(4.0)
    assert p.h_top[0] == pytest.approx(3.0 + np.sqrt(1 - 0.5 ** 2))
    assert p.h_top[2] == pytest.approx(3.0 + np.sqrt(1 - 0.5 ** 2))


def test_front_uses_the_grains_rule():
    x, y, r = rectangle(20.0, 4.0)
    assert front(x, y, r) == pytest.approx(10.0)
    # a far stray grain is not part of the contiguous mass
    assert front(np.append(x, 40.0), np.append(y, 0.5), np.append(r, 0.5)) == pytest.approx(10.0)


@pytest.mark.parametrize("edges,match", [([0.0], "edges"), ([0.0, 1.0, 0.5], "edges"),
                                         ([1.0, 2.0], "edges")])
def test_bad_edges_name_the_parameter(edges, match):
    with pytest.raises(ValueError, match=match):
        coarse_grain([0.0], [0.0], [0.5], edges, 0.8)


def test_bad_packing_fraction_names_the_parameter():
    with pytest.raises(ValueError, match="packing_fraction"):
        coarse_grain([0.0], [0.0], [0.5], [0.0, 1.0], 1.5)
