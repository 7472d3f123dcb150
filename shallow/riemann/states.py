"""Small helpers shared by the Riemann solvers: dry rule and physical flux."""
from numba import njit


@njit(cache=True, inline="always")
def momentum_carried(h, hu, h_dry):
    """Momentum a cell carries: zero in near-dry cells (h <= h_dry)."""
    return hu if h > h_dry else 0.0


@njit(cache=True, inline="always")
def velocity(h, hu, h_dry):
    """Depth-averaged velocity, zero in near-dry cells."""
    return hu / h if h > h_dry else 0.0
