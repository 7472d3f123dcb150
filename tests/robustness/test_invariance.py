"""Invariances of the model (issue 7, item 2), driven by hypothesis.

1. Similarity: lengths and heights x lambda, times x sqrt(lambda) (column_scene
   with r0 = lambda, g fixed) give the same dimensionless summary. For
   lambda = 4^n every floating-point operation of the scheme scales by a
   power of two, so the results are *bit-identical*; for other lambda they
   agree to round-off (measured: <= 3e-14 relative with a prelayer; the
   tolerance used is 1e-11 relative, 1e-12 E0 for energies).
2. Dimensional run (metres, seconds, g = 9.81, r0 = 5 cm) against the unit
   run (r0 = 1, g = 2): same dimensionless summary to round-off.
   With eps = 0 the agreement is only ~1e-12 (measured up to 2.5e-12 on
   the energy residual, 8e-13 on the runout): the dry tolerance of Numerics
   is floored at an absolute 1e-14 (numerics.py dry_depth), which does not
   scale with r0. Documented, not a defect of the model.
3. Domain length: with the same cell size, a longer domain gives
   bit-identical results inside (tolerance found: 0, exactly). It is exact,
   not just close, because the disturbance the front sends into the resting
   prelayer shrinks by a factor ~ c_eps dt / dx per cell and falls below one
   ulp of eps within a few cells: beyond them the prelayer is exactly eps
   and at rest, the fluxes between equal resting states are exactly zero,
   and the CFL step is set by the flow, not by the far field. A longer
   domain with a *different* cell size changes the results by the
   discretisation error (not tested as an invariance).
"""
import math

import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from shallow import DomainTooShortError, Numerics
from shallow.problems.column import auto_length, column_scene, scene_from_point
from shallow.solver import run

from .counts import count

SET = settings(max_examples=25, deadline=None, derandomize=True,
               suppress_health_check=[HealthCheck.too_slow])

SCALAR = ("runout", "front", "final_height", "duration", "front_stop_time", "fall_time", "t")
ENERGY = ("Ei", "Eq", "Dmu", "Dq", "Einf", "residual")


def dimensionless(result):
    s = result.summary()
    e = s["energy"]
    out = {k: s[k] for k in SCALAR}
    out.update({"E_" + k: e[k] / e["E0"] for k in ENERGY})
    out["steps"] = s["steps"]
    out["stopped"] = s["stopped"]
    return out


def assert_close(a, b, rel=1e-11, energy_abs=1e-12):
    assert a["steps"] == b["steps"] and a["stopped"] == b["stopped"]
    for k in a:
        x, y = a[k], b[k]
        if x is None or y is None or isinstance(x, bool):
            assert x == y, k
        elif k.startswith("E_"):
            assert abs(x - y) <= energy_abs, (k, x, y)
        else:
            assert abs(x - y) <= rel * max(abs(y), 1e-300), (k, x, y)


@st.composite
def columns(draw, eps=st.sampled_from([1e-7, 1e-12, 1e-8])):
    return dict(aspect=draw(st.floats(0.5, 30)),
                geometry=draw(st.sampled_from(["planar", "axisymmetric"])),
                mu=draw(st.floats(0.2, 1.0)), K=draw(st.floats(0.5, 2.0)),
                h_i=draw(st.floats(0.01, 0.4)), eps=draw(eps), cells=draw(st.integers(50, 300)),
                rain=draw(st.booleans()))


@SET
@given(columns(eps=st.sampled_from([1e-7, 1e-8])), st.integers(-4, 4))
def test_similarity_is_exact_for_powers_of_four(p, n):
    """Exact while the dry tolerance 2 eps r0 stays above its absolute floor 1e-14."""
    count("similarity r0 = 4^n (exact)", True)
    lam = 4.0 ** n
    a = run(scene_from_point(p))
    b = run(scene_from_point(dict(p, r0=lam)))
    assert dimensionless(b) == dimensionless(a)
    assert np.array_equal(b.h / lam, a.h) and np.array_equal(b.hu / lam ** 1.5, a.hu)
    # (the front history is sampled every Numerics.sample_every in the scene's own
    # time unit, so its sample times are not similar; only its end is compared)
    assert b.front[-1] / lam == a.front[-1]


@SET
@given(columns(), st.floats(1e-3, 1e3), st.floats(0.5, 20.0))
def test_similarity_any_scale(p, lam, g):
    count("similarity any r0, g (round-off)", True)
    a = run(scene_from_point(p))
    b = run(scene_from_point(dict(p, r0=lam, g=g)))
    assert_close(dimensionless(b), dimensionless(a))


@SET
@given(columns(eps=st.sampled_from([0.0, 1e-7])))
def test_dimensional_run_matches_unit_run(p):
    """r0 = 5 cm, g = 9.81 m/s^2 (t0 = 0.101 s) against r0 = 1, g = 2."""
    count("dimensional run (SI)", True)
    a = run(scene_from_point(p))
    b = run(scene_from_point(dict(p, r0=0.05, g=9.81)))
    if p["eps"] == 0.0:      # absolute 1e-14 dry floor: ~1e-12 (see the module docstring)
        assert_close(dimensionless(b), dimensionless(a), rel=1e-10, energy_abs=1e-10)
    else:
        assert_close(dimensionless(b), dimensionless(a))


def test_dimensional_cli_units_are_t0_and_r0():
    """The dimensional run's own numbers really are dimensional (the test
    above would pass trivially if r0 and g were ignored)."""
    a = run(column_scene(cells=200))
    b = run(column_scene(cells=200, r0=0.05, g=9.81))
    t0 = math.sqrt(2 * 0.05 / 9.81)
    assert b.scene.grid.length == 0.05 * a.scene.grid.length
    assert abs(b.rest_time / t0 - a.rest_time / 1.0) <= 1e-12 * a.rest_time
    assert b.rest_time != a.rest_time


def containing_run(p, dx, cells):
    """The run on ``cells`` cells of size dx, grown by 1.5 (as solve_column does, keeping dx)
    until the flow stays inside: no DomainTooShortError and only resting prelayer in the
    last cells. The invariance is that of a domain that holds the flow; auto_length's
    estimate does not always (without rain at K = 2, a >= 10 and dx = 1/32 the runout
    converges to ~90 r0 beyond its 89.4 r0; with eps = 0 a film below the front
    threshold runs ahead of the front to the wall)."""
    eps = p["eps"]
    for _ in range(6):
        try:
            res = run(scene_from_point(dict(p, cells=cells, length=cells * dx)))
        except DomainTooShortError:
            res = None
        if res is not None and np.all(res.h[-2:] == eps) and np.all(res.hu[-2:] == 0.0):
            return res
        cells = int(math.ceil(1.5 * cells))
    raise AssertionError(f"no domain up to {cells * dx} r0 holds the flow of {p}")


@SET
@given(columns(eps=st.sampled_from([0.0, 1e-12, 1e-7, 1e-8])), st.integers(4, 6),
       st.floats(1.2, 2.0), st.booleans())
@example(dict(aspect=12.0, geometry="planar", mu=0.5, K=2.0, h_i=0.25, eps=0.0, cells=50,
              rain=False), 5, 2.0, False)       # auto_length too short: DomainTooShortError
@example(dict(aspect=10.0, geometry="planar", mu=0.5, K=2.0, h_i=0.25, eps=0.0, cells=50,
              rain=False), 5, 2.0, False)       # a film below the threshold reached the wall
def test_longer_domain_same_cells_changes_nothing_inside(p, log2_cells_per_r0, factor, frictionless):
    dx = 2.0 ** -log2_cells_per_r0               # exact cell size
    if frictionless:
        p = dict(p, mu=0.0, t_end=2.0)
    L = auto_length(p["aspect"], p["mu"], p["K"], p["geometry"], p["rain"], p.get("t_end", 60.0))
    a = containing_run(p, dx, int(math.ceil(L / dx)))
    n1 = a.scene.grid.cells
    n2 = int(math.ceil(factor * n1))
    count("domain length (same dx)", True)
    b = run(scene_from_point(dict(p, cells=n2, length=n2 * dx)))
    assert a.scene.grid.dx == b.scene.grid.dx
    assert np.array_equal(a.h, b.h[:n1]) and np.array_equal(a.hu, b.hu[:n1])
    eps = p["eps"]
    assert np.all(b.h[n1:] == eps) and np.all(b.hu[n1:] == 0.0)
    da, db = dimensionless(a), dimensionless(b)
    for k in ("runout", "final_height", "duration", "front_stop_time", "steps", "stopped"):
        assert da[k] == db[k], k
    np.testing.assert_array_equal(a.front, b.front)


def test_absolute_dry_floor_breaks_exact_similarity():
    """eps = 1e-12 at r0 = 4^-4: 2 eps r0 = 8e-15 < 1e-14, the floor of
    Numerics.dry_depth, so the run is no longer an exact rescaling; it still
    agrees to ~1e-11 (measured 5e-12 on the runout)."""
    p = dict(aspect=7.7, geometry="planar", mu=0.45, K=1.0, h_i=0.1, eps=1e-12, cells=300)
    a = run(scene_from_point(p))
    b = run(scene_from_point(dict(p, r0=4.0 ** -4)))
    da, db = dimensionless(a), dimensionless(b)
    assert da != db
    assert_close(db, da, rel=1e-10, energy_abs=1e-12)
