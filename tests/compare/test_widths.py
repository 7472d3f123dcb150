"""compare.widths: the box-width table, from hand-made runs with known statistics."""
import numpy as np
import pandas as pd
import pytest

from compare.widths import COLUMNS, width_study


def _runs():
    return pd.DataFrame({
        "aspect": [7.7, 7.7, 7.7, 7.7, 4.0, 4.0],
        "width": [30.0, 30.0, 60.0, 60.0, 30.0, 30.0],
        "grains": [3500, 3500, 14000, 14000, 1800, 1800],
        "runout": [12.0, 14.0, 15.0, 15.2, 7.0, 7.2],
        "duration_99": [9.0, 9.4, 8.5, 8.7, 10.0, 10.2]})


def _sweep():
    return pd.DataFrame({
        "geometry": ["planar", "planar", "axisymmetric", "planar"],
        "aspect": [7.7, 4.0, 7.7, 7.7], "mu": [0.45, 0.45, 0.45, 0.6],
        "runout": [16.0, 9.0, 10.0, 11.0], "duration": [9.3, 7.0, 8.0, 7.5]})


def test_only_aspects_with_two_widths_are_tabled():
    w = width_study(_runs(), _sweep())
    assert tuple(w.columns) == COLUMNS
    assert list(w["aspect"]) == [7.7, 7.7] and list(w["width"]) == [30.0, 60.0]


def test_statistics_and_the_shallow_water_reference():
    w = width_study(_runs(), _sweep()).set_index("width")
    assert w.loc[30.0, "seeds"] == 2 and w.loc[60.0, "grains"] == 14000
    assert w.loc[30.0, "runout_mean"] == pytest.approx(13.0)
    assert w.loc[30.0, "runout_std"] == pytest.approx(np.std([12.0, 14.0], ddof=1))
    assert w.loc[60.0, "duration_99_mean"] == pytest.approx(8.6)
    # planar, mu = 0.45: not the axisymmetric run, not the mu = 0.6 one
    assert set(w["sw_runout"]) == {16.0} and set(w["sw_duration"]) == {9.3}
    assert w.loc[60.0, "runout_difference"] == pytest.approx((16.0 - 15.1) / 15.1)


def test_single_seed_has_no_spread_and_missing_sweep_is_nan():
    runs = _runs().iloc[[0, 2]]
    w = width_study(runs, _sweep().iloc[[1]])
    assert w["runout_std"].isna().all()
    assert w["sw_runout"].isna().all() and w["runout_difference"].isna().all()


def test_no_runs_gives_an_empty_table():
    w = width_study(_runs().iloc[:0], _sweep())
    assert len(w) == 0 and tuple(w.columns) == COLUMNS
