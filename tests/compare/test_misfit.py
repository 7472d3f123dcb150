"""Misfit measures on profiles with known distances."""
import numpy as np
import pytest

from compare.misfit import l1_distance, l1_relative, relative_difference


def test_relative_difference():
    assert relative_difference(16.6, 16.03) == pytest.approx(0.57 / 16.03)
    assert np.isnan(relative_difference(1.0, float("nan")))
    assert np.isnan(relative_difference(1.0, 0.0))


def test_l1_of_shifted_boxes():
    edges = np.linspace(0.0, 10.0, 101)
    c = 0.5 * (edges[1:] + edges[:-1])
    a = (c < 5.0).astype(float)
    b = (c < 6.0).astype(float)
    assert l1_distance(edges, a, b) == pytest.approx(1.0)
    assert l1_relative(edges, a, b) == pytest.approx(1.0 / 11.0)
    assert l1_relative(edges, a, a) == 0.0
    assert l1_relative(edges, a, np.zeros_like(a)) == pytest.approx(1.0)


def test_l1_shape_mismatch_is_an_error():
    with pytest.raises(ValueError, match="a, b"):
        l1_distance([0, 1, 2], [1.0], [1.0, 2.0])
