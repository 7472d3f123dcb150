"""One power-law fit for the whole project, with one rule for bad points."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from infra.fits import MIN_POINTS, fit_power_law


def test_exact_law_with_range_selection():
    a = np.array([1.0, 2, 4, 8, 16, 32])
    y = np.where(a <= 8, 4.4 * a ** 0.65, 8.2 * a ** 0.35)
    fit = fit_power_law(a, y, a_min=1, a_max=8)
    assert (fit.prefactor, fit.exponent, fit.n) == (pytest.approx(4.4), pytest.approx(0.65), 4)
    assert (fit.a_min, fit.a_max) == (1.0, 8.0)
    assert fit(2.0) == pytest.approx(4.4 * 2 ** 0.65)


def test_nan_values_are_missing_points():
    a = np.array([2.0, 3, 4, 6])
    y = 2 * a ** 0.5
    with_nan = fit_power_law(a, np.where(a == 3, np.nan, y))
    assert with_nan.n == 3 and with_nan.exponent == pytest.approx(0.5)


@pytest.mark.parametrize("y", [[1.0, 0.0, 3.0, 4.0], [1.0, -2.0, 3.0, 4.0]])
def test_non_positive_values_are_refused_not_dropped(y):
    with pytest.raises(ValueError, match="positive"):
        fit_power_law([1.0, 2.0, 3.0, 4.0], y)


def test_a_non_positive_value_outside_the_range_is_not_used():
    fit = fit_power_law([0.5, 2.0, 3.0, 4.0], [-1.0, 2.0, 3.0, 4.0], a_min=1.0)
    assert fit.n == 3 and fit.exponent == pytest.approx(1.0)


def test_fewer_than_three_points_have_no_error_and_are_refused():
    assert MIN_POINTS == 3
    with pytest.raises(ValueError, match=">= 3 points"):
        fit_power_law([2.0, 4.0], [1.0, 2.0])
    with pytest.raises(ValueError, match=">= 3 points"):
        fit_power_law([2.0, 4.0, 8.0, np.nan], [1.0, 2.0, np.nan, 3.0])
    with pytest.raises(ValueError, match="different"):
        fit_power_law([2.0, 2.0, 2.0], [1.0, 2.0, 3.0])


def test_both_dict_forms():
    fit = fit_power_law([2.0, 3.0, 4.0, 6.0], [1.1, 1.3, 1.6, 1.9])
    d = fit.to_dict()
    assert d["points"] == fit.points == fit.n == 4
    assert d["exponent_ci"][0] < fit.exponent < d["exponent_ci"][1]
    flat = fit.as_dict("runout_")
    assert flat["runout_exponent_lo"] == fit.exponent_ci[0] and flat["runout_n"] == 4


@settings(max_examples=60, deadline=None)
@given(prefactor=st.floats(0.01, 100), exponent=st.floats(-2, 2),
       a=st.lists(st.floats(0.1, 100), min_size=3, max_size=20, unique=True).filter(
           lambda v: max(v) / min(v) > 1.01))
def test_exact_power_laws_are_recovered(prefactor, exponent, a):
    """Any exact power law on >= 3 distinct positive a: the fit returns it, its
    interval contains it, and a NaN added anywhere changes nothing."""
    a = np.array(a)
    y = prefactor * a ** exponent
    fit = fit_power_law(a, y)
    assert fit.exponent == pytest.approx(exponent, abs=1e-8)
    assert fit.prefactor == pytest.approx(prefactor, rel=1e-8)
    assert fit.exponent_ci[0] - 1e-8 <= fit.exponent <= fit.exponent_ci[1] + 1e-8
    again = fit_power_law(np.append(a, 5.0), np.append(y, np.nan))
    assert (again.prefactor, again.exponent, again.n) == (fit.prefactor, fit.exponent, fit.n)
