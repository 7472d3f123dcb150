import numpy as np
import pytest

from shallow import Numerics


def bore_position(x, h, level):
    """Outermost crossing of ``level`` by the piecewise-linear h."""
    i = np.flatnonzero(h > level)[-1]
    return x[i] + (x[i + 1] - x[i]) * (h[i] - level) / (h[i] - h[i + 1])


@pytest.fixture
def roe():
    return Numerics(solver="roe")
