"""Calibration of mu: identifiability on shallow-water runs used as fake grains."""
import numpy as np
import pandas as pd
import pytest

from compare.calibrate import INTERVAL_EXCLUDES, RunoutModel, calibrate, objective

CELLS = 200
ASPECTS = (3.0, 7.7)


@pytest.fixture(scope="module")
def model():
    return RunoutModel(cells=CELLS)


def fake_grains(model, mu, factors, aspects=ASPECTS, offset=0.0):
    """Runs whose runouts are shallow water's at mu at a measured aspect a (1 - offset)."""
    rows = [{"aspect": a, "aspect_measured": a * (1 - offset * (1 + 0.5 * k)), "seed": k}
            for a in aspects for k, _ in enumerate(factors)]
    for r, f in zip(rows, list(factors) * len(aspects)):
        r["runout"] = model(r["aspect_measured"], mu) * f
    return pd.DataFrame(rows)


def test_recovers_a_known_mu_exactly(model):
    runs = fake_grains(model, 0.6, (1.0, 1.0))
    out = calibrate(runs, n_boot=20, model=model)
    assert out["mu"] == pytest.approx(0.6, abs=2e-3)
    assert out["objective"] < 1e-5


def test_fits_at_the_measured_aspect_not_the_nominal(model):
    # the columns are 2-3 % lower than nominal: fitting at the nominal aspects would
    # overestimate the runout and bias mu upwards by about as much
    runs = fake_grains(model, 0.5, (1.0, 1.0), offset=0.02)
    out = calibrate(runs, n_boot=20, model=model)
    assert out["aspect_used"] == "measured"
    assert out["aspects_used"] == pytest.approx(list(runs["aspect_measured"]))
    assert out["mu"] == pytest.approx(0.5, abs=2e-3)
    nominal = calibrate(runs.drop(columns="aspect_measured"), n_boot=20, model=model)
    assert nominal["mu"] > out["mu"] + 5e-3


def test_recovers_mu_within_the_seed_scatter(model):
    # three "seeds" per aspect scattered by -1.5 %, 0, +1.5 % about the truth
    runs = fake_grains(model, 0.35, (0.985, 1.0, 1.015))
    out = calibrate(runs, n_boot=200, model=model)
    low, high = out["interval"]
    assert low < 0.35 < high
    assert out["mu"] == pytest.approx(0.35, rel=0.01)
    assert 0.0 < high - low < 0.1 * 0.35
    assert not out["degenerate"] and out["seeds_per_aspect"] == [3, 3]
    # at 200 cells the runout is quantised by the cell size, so the surrogate is
    # good to ~1 % only (1e-3 at the report's 1600 cells)
    assert out["spline_error"] < 2e-2


def test_reports_what_the_interval_leaves_out_and_the_numerics(model):
    runs = fake_grains(model, 0.45, (0.99, 1.01))
    out = calibrate(runs, n_boot=20, model=model)
    assert "seed scatter" in out["interval_includes"]
    assert out["interval_excludes"] == list(INTERVAL_EXCLUDES)
    assert any("discretisation" in x for x in out["interval_excludes"])
    assert out["numerics"]["scheme"] == "MUSCL-Hancock MC" and out["numerics"]["cells"] == CELLS
    # the half-grid estimate is finite, positive and small against mu
    assert 0.0 < out["mu_discretisation_error"] < 0.1 * out["mu"]


def test_surrogate_across_aspects_matches_the_solver(model):
    # four nominal aspects or more: the surrogate is a spline across aspects, checked at the fit
    runs = fake_grains(model, 0.45, (1.0,), aspects=(2.0, 3.0, 5.0, 7.7), offset=0.01)
    out = calibrate(runs, n_boot=10, model=model)
    assert out["mu"] == pytest.approx(0.45, rel=0.02)
    assert out["spline_error"] < 2e-2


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
    with pytest.raises(ValueError, match="mu_grid"):
        calibrate(pd.DataFrame({"aspect": [7.7], "runout": [14.0]}), cells=CELLS,
                  mu_grid=(0.3, 0.4))
