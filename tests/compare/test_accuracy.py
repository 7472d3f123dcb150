"""compare.accuracy: the named settings and the error estimates, on hand-made numbers."""
import numpy as np
import pandas as pd
import pytest

from compare.accuracy import (ACCURATE, PAPER, SETTINGS, check_table, get_setting,
                              richardson_error, scheme_name)


def test_richardson_error_is_the_difference_at_order_one_and_less_above():
    assert richardson_error(16.93, 16.91) == pytest.approx(0.02)
    assert richardson_error(16.93, 16.91, order=2) == pytest.approx(0.02 / 3)
    assert np.all(richardson_error(np.array([1.0, 2.0]), np.array([1.5, 2.0])) == [0.5, 0.0])
    with pytest.raises(ValueError, match="order"):
        richardson_error(1.0, 1.0, order=0)


def test_the_settings():
    assert get_setting("accurate") is ACCURATE and set(SETTINGS) == {"accurate", "fine", "paper"}
    assert ACCURATE.numerics.order == 2 and ACCURATE.numerics.limiter == "mc"
    assert ACCURATE.cells == 2 * ACCURATE.sweep_cells
    # the paper's own setting: first-order Roe, 1000 cells, dt = 1e-3
    assert (PAPER.numerics.order, PAPER.numerics.solver, PAPER.cells, PAPER.numerics.dt) == \
        (1, "roe", 1000, 1e-3)
    assert scheme_name(PAPER.numerics) == "first-order Roe"
    assert ACCURATE.as_dict()["scheme"] == "MUSCL-Hancock MC"
    with pytest.raises(ValueError, match="setting"):
        get_setting("fast")


def test_check_table_doubles_the_difference_at_order_one():
    sweep = pd.DataFrame({"geometry": ["planar", "planar"], "aspect": [2.0, 30.0],
                          "mu": [0.45, 0.45], "h_i": [0.1, 0.1], "cells": [1600, 1600],
                          "runout": [6.0, 27.0], "duration": [5.0, 14.0],
                          "final_height": [0.9, 2.7]})
    finer = sweep.iloc[[1]].assign(cells=3200, runout=27.3, duration=14.0, final_height=2.6)
    t = check_table(sweep, finer).set_index("quantity")
    assert list(t.index) == ["runout", "duration", "final_height"]
    assert t.loc["runout", "error"] == pytest.approx(0.6)
    assert t.loc["runout", "error_relative"] == pytest.approx(0.6 / 27.0)
    assert t.loc["duration", "error"] == 0.0
    assert t.loc["final_height", "error"] == pytest.approx(0.2)
    assert set(t["cells"]) == {1600} and set(t["finer_cells"]) == {3200}
