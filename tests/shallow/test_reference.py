"""The compiled kernel and the plain-numpy reference take the same step."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shallow import kernel as kn
from shallow import ledger as L
from shallow.grid import Grid
from shallow.records import physics
from shallow.reference import step as reference_step


@settings(max_examples=60, deadline=None)
@given(geometry=st.sampled_from(["planar", "axisymmetric"]),
       solver=st.sampled_from(["roe", "roe-nofix", "hlle"]),
       mu=st.sampled_from([None, 0.2, 0.45, 2.0]),
       rain=st.booleans(), seed=st.integers(0, 2**31 - 1))
def test_kernel_matches_numpy_reference(geometry, solver, mu, rain, seed):
    rng = np.random.default_rng(seed)
    n = 64
    grid = Grid(geometry, 2.0, n)
    h = np.maximum(rng.uniform(-0.3, 1.0, n), 1e-7)
    hu = np.where(rng.random(n) < 0.3, 0.0, rng.normal(0, 0.3, n) * h)
    hu[h <= 2e-7] = 0.0
    gK, g, h_dry = 2.0, 2.0, 2e-7
    weight = grid.overlap_fraction(0.0, 0.7)
    depth = 0.01 if rain else 0.0
    dt = 0.5 * kn.stable_width_over_speed(h, hu, grid.cfl_width, gK, h_dry)
    from shallow.riemann import SOLVERS
    hk, huk = h.copy(), hu.copy()
    out = np.zeros(L.SIZE)
    kn.step(hk, huk, grid, dt, physics(g, gK, h_dry), SOLVERS[solver].id, mu=mu,
            rain=(depth, weight), ledger=out)
    hr, hur = reference_step(h, hu, grid, dt, gK, g, solver, h_dry, mu=mu,
                             rain_depth=depth, rain_weight=weight)
    assert np.allclose(hk, hr, rtol=1e-12, atol=1e-14)
    assert np.allclose(huk, hur, rtol=1e-12, atol=1e-14)
