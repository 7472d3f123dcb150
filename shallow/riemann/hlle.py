r"""HLLE (Harten-Lax-van Leer-Einfeldt) flux for granular shallow water.

Physical flux :math:`f(h, hu) = (hu,\; hu^2/h + K g h^2/2)`. Einfeldt's
speeds :math:`s_L = \min(u_L - c_L, \bar u - \bar c)`,
:math:`s_R = \max(u_R + c_R, \bar u + \bar c)` with the Roe averages make
the scheme positivity preserving for CFL <= 1 (also at dry states).

:func:`hlle_flux_cells` takes each side as a cell-state tuple
``(h, hu, u, sqrt h, c)`` (:func:`shallow.riemann.states.cell_state`); :func:`hlle_flux` computes them
from (h, hu) and calls it. Both are pure functions of the two states.
"""
from math import sqrt

from numba import njit

from ..compiled import JIT, compiled
from .states import cell_state, momentum_carried


@compiled(forceinline=True, **JIT)
def hlle_from_averages(L, R, ubar, cbar, gK, h_dry):
    """HLLE flux given the Roe averages ubar, cbar (shared with the Roe solver).

    Returns (Fh, Fhu, smax) as :func:`hlle_flux_cells`.
    """
    hL, huL, uL, _, cL = L
    hR, huR, uR, _, cR = R
    huL = momentum_carried(hL, huL, h_dry)
    huR = momentum_carried(hR, huR, h_dry)
    sL = min(uL - cL, ubar - cbar)
    sR = max(uR + cR, ubar + cbar)
    fhuL = huL * uL + 0.5 * gK * hL * hL
    fhuR = huR * uR + 0.5 * gK * hR * hR
    smax = max(abs(sL), abs(sR))
    inv = 1.0 / (sR - sL)
    Fh = (sR * huL - sL * huR + sL * sR * (hR - hL)) * inv
    Fhu = (sR * fhuL - sL * fhuR + sL * sR * (huR - huL)) * inv
    # written as selections, not branches, so that loops over faces vectorise
    left = sL >= 0.0
    right = sR <= 0.0
    Fh = huL if left else (huR if right else Fh)
    Fhu = fhuL if left else (fhuR if right else Fhu)
    empty = (hL <= 0.0) & (hR <= 0.0)
    return (0.0 if empty else Fh), (0.0 if empty else Fhu), (0.0 if empty else smax)


@compiled(forceinline=True, **JIT)
def hlle_flux_cells(L, R, gK, h_dry):
    """HLLE flux from two cell states with their derived quantities.

    Parameters
    ----------
    L, R : tuple of float (h, hu, u, sq, c)
        Each side's cell state: depth, momentum, velocity (0 if dry),
        sqrt(h) and sqrt(K g h).
    gK : float
        K g (earth-pressure coefficient times gravity).
    h_dry : float
        Depth at or below which a cell carries no velocity.

    Returns
    -------
    Fh, Fhu : float
        Mass and momentum fluxes.
    smax : float
        Largest wave speed magnitude used (for the CFL check).
    """
    hL, _, uL, sqL, _ = L
    hR, _, uR, sqR, _ = R
    ubar = (sqL * uL + sqR * uR) / (sqL + sqR)
    cbar = sqrt(0.5 * gK * (hL + hR))
    return hlle_from_averages(L, R, ubar, cbar, gK, h_dry)


@njit(**JIT)  # an entry: the pure-function interface Python calls
def hlle_flux(hL, huL, hR, huR, gK, h_dry):
    """Numerical flux at a face from the left and right cell states.

    Parameters and returns as :func:`hlle_flux_cells`, without the derived
    quantities (computed here).
    """
    s = sqrt(gK)
    uL, sqL, cL = cell_state(hL, huL, h_dry, s)
    uR, sqR, cR = cell_state(hR, huR, h_dry, s)
    return hlle_flux_cells((hL, huL, uL, sqL, cL), (hR, huR, uR, sqR, cR), gK, h_dry)
