"""Regression: stored sweep rows, paired with invariants that hold exactly.

The stored numbers (tests/shallow/golden, made by make_golden.py there) catch
any change of results; the invariants say the stored numbers were right to
begin with: rained volume = (a - h_i) x column area, mass ledger closed,
numerical dissipation >= 0, final state at rest.
"""
import os

import numpy as np
import pandas as pd
import pytest

from shallow.sweep import column_points, run_sweep

GOLDEN = os.path.join(os.path.dirname(__file__), "golden", "sweep_rows.csv")
stored = pd.read_csv(GOLDEN)


@pytest.fixture(scope="module")
def fresh():
    points = [dict(geometry=r.geometry, aspect=r.aspect, mu=r.mu, K=r.K, h_i=r.h_i, eps=r.eps,
                   cells=int(r.cells), rain=bool(r.rain), length=None) for r in stored.itertuples()]
    return run_sweep(points, progress=False)


def test_stored_rows_satisfy_invariants():
    area = np.where(stored.geometry == "planar", 1.0, 0.5)
    assert np.all(stored.stopped)
    assert np.all(np.abs(stored.mass_error) <= 1e-12)
    assert np.all(stored.energy_residual >= -1e-12 * stored.energy_E0)
    expected_rain = (stored.aspect - stored.h_i) * area
    assert np.all(np.abs(stored.rain_volume - expected_rain) <= 1e-12 * expected_rain)
    assert np.all(stored.duration > stored.fall_time)
    assert np.all(stored.clipped_volume == 0)


def test_fresh_run_reproduces_stored_rows(fresh):
    for key in ("runout", "final_height", "energy_Eq", "energy_Dmu", "energy_Einf"):
        assert np.allclose(fresh[key], stored[key], rtol=1e-6, atol=1e-9), key
    # the stop time is a step boundary: allow a few steps of round-off difference
    assert np.allclose(fresh.duration, stored.duration, rtol=5e-3)
