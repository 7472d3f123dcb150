"""Small helpers shared by the Riemann solvers: dry rule and cell quantities.

A Riemann solver sees each side as a *cell state*: (h, hu) and the derived
quantities u (zero in near-dry cells), sqrt(h) and c = sqrt(K g h). The
kernel computes them once per cell and step (:func:`cell_state`) and hands
them to both faces of the cell, instead of recomputing them at each face.
"""
from math import sqrt

from ..compiled import JIT, compiled


@compiled(forceinline=True, **JIT)
def momentum_carried(h, hu, h_dry):
    """Momentum a cell carries: zero in near-dry cells (h <= h_dry)."""
    return hu if h > h_dry else 0.0


@compiled(forceinline=True, **JIT)
def velocity(h, hu, h_dry):
    """Depth-averaged velocity, zero in near-dry cells."""
    return hu / h if h > h_dry else 0.0


@compiled(forceinline=True, **JIT)
def cell_state(h, hu, h_dry, sqrt_gK):
    """Derived quantities of one cell.

    Parameters
    ----------
    h, hu : float
        Depth (>= 0) and momentum.
    h_dry : float
        Dry tolerance.
    sqrt_gK : float
        sqrt(K g).

    Returns
    -------
    u, sq, c : float
        Velocity (0 if h <= h_dry), sqrt(h), wave speed sqrt(K g h).
    """
    sq = sqrt(h)
    return velocity(h, hu, h_dry), sq, sqrt_gK * sq
