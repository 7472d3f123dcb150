"""Calibration of mu: identifiability on shallow-water runs used as fake grains."""
import numpy as np
import pandas as pd
import pytest

from compare.calibrate import RunoutModel, calibrate, objective

CELLS = 200
ASPECTS = (3.0, 7.7)


@pytest.fixture(scope="module")
def model():
    return RunoutModel(cells=CELLS)


def fake_grains(model, mu, factors):
    rows = [{"aspect": a, "seed": k, "runout": model(a, mu) * f}
            for a in ASPECTS for k, f in enumerate(factors)]
    return pd.DataFrame(rows)


def test_recovers_a_known_mu_exactly(model):
    runs = fake_grains(model, 0.6, (1.0, 1.0))
    out = calibrate(runs, n_boot=20, grid=12, model=model)
    assert out["mu"] == pytest.approx(0.6, abs=1e-3)
    assert out["objective"] < 1e-6


def test_recovers_mu_within_the_seed_scatter(model):
    # three "seeds" per aspect scattered by -1.5 %, 0, +1.5 % about the truth
    runs = fake_grains(model, 0.35, (0.985, 1.0, 1.015))
    out = calibrate(runs, n_boot=200, grid=16, model=model)
    low, high = out["interval"]
    assert low < 0.35 < high
    assert out["mu"] == pytest.approx(0.35, rel=0.01)
    assert 0.0 < high - low < 0.1 * 0.35
    assert not out["degenerate"] and out["seeds_per_aspect"] == [3, 3]
    # at 200 cells the runout is quantised by the cell size (0.15 r0), so the
    # spline through the mu grid is good to ~0.2 % only (8e-5 at 1000 cells)
    assert out["spline_error"] < 1e-2


def test_objective_is_minimal_at_the_fit(model):
    runs = fake_grains(model, 0.6, (1.0,))
    a, r = runs["aspect"].to_numpy(), runs["runout"].to_numpy()
    j = [objective(m, a, r, model) for m in (0.5, 0.6, 0.7)]
    assert j[1] < j[0] and j[1] < j[2]


def test_no_usable_runs_is_an_error():
    with pytest.raises(ValueError, match="runs"):
        calibrate(pd.DataFrame({"aspect": [7.7], "runout": [np.nan]}), cells=CELLS)
    with pytest.raises(ValueError, match="n_boot"):
        calibrate(pd.DataFrame({"aspect": [7.7], "runout": [14.0]}), cells=CELLS, n_boot=0)
