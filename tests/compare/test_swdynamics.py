"""Shallow-water dynamics for figures 3, 5, 6."""
import numpy as np
import pytest

from compare.dynamics import comparison_edges, normalised_front
from compare.swdynamics import rebin, run_dynamics


@pytest.fixture(scope="module")
def dyn():
    return run_dynamics(7.7, cells=200, fractions=(0.3, 0.6, 1.0))


def test_profiles_at_fractions_of_t_inf(dyn):
    assert np.allclose(dyn["times"], np.array([0.3, 0.6, 1.0]) * dyn["duration_first"])
    # requesting profile times alters the steps, and t_inf with them (0.7 % at
    # 200 cells; 0 at 1000): the profiles are at fractions of the first run's t_inf
    assert dyn["duration"] == pytest.approx(dyn["duration_first"], rel=1e-2)
    assert dyn["h"].shape == (3, dyn["r"].size)
    # the column keeps rained mass: volume grows to a (half-width 1) by t_f
    dx = np.diff(dyn["edges"])
    vol = dyn["h"] @ dx
    assert vol[-1] == pytest.approx(7.7, rel=1e-6)
    assert np.all(dyn["u"][-1] == 0.0)          # at rest at t_inf


def test_rebin_conserves_volume_and_momentum(dyn):
    edges, h, u = rebin(dyn["edges"], dyn["h"], dyn["hu"], 4)
    w = np.diff(edges)
    n = (dyn["r"].size // 4) * 4
    dx = np.diff(dyn["edges"])[:n]
    assert np.allclose(h @ w, dyn["h"][:, :n] @ dx, rtol=1e-12)
    assert np.allclose((h * u) @ w, dyn["hu"][:, :n] @ dx, rtol=1e-12, atol=1e-14)
    factor, e2 = comparison_edges(dyn, 0.6)
    assert factor == round(0.6 / dx[0]) and np.isclose(e2[1] - e2[0], factor * dx[0])


def test_normalised_front_ends_at_one(dyn):
    f = normalised_front(dyn["t_front"], dyn["front"], dyn["duration"], dyn["runout"])
    i = np.searchsorted(np.linspace(0, 1.2, f.size), 1.0)
    assert f[i] == pytest.approx(1.0, abs=0.01)
    assert np.all(np.diff(f[np.isfinite(f)]) >= -1e-12)   # the front never retreats


def test_bad_fractions():
    with pytest.raises(ValueError, match="fractions"):
        run_dynamics(4.0, cells=100, fractions=(0.0, 1.5))


def test_pick_width_prefers_the_largest_ensemble_then_the_widest():
    import pandas as pd

    from compare.dynamics import pick_width
    runs = pd.DataFrame({"width": [30, 30, 40, 50, 50], "seed": range(5)})
    assert set(pick_width(runs)["width"]) == {50}
    assert set(pick_width(runs.iloc[:3])["width"]) == {30}
    assert len(pick_width(runs.iloc[:0])) == 0
