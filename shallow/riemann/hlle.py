r"""HLLE (Harten-Lax-van Leer-Einfeldt) flux for granular shallow water.

Physical flux :math:`f(h, hu) = (hu,\; hu^2/h + K g h^2/2)`. Einfeldt's
speeds :math:`s_L = \min(u_L - c_L, \bar u - \bar c)`,
:math:`s_R = \max(u_R + c_R, \bar u + \bar c)` with the Roe averages make
the scheme positivity preserving for CFL <= 1 (also at dry states).
"""
from math import sqrt

from numba import njit

from .states import momentum_carried


@njit(cache=True)
def hlle_flux(hL, huL, hR, huR, gK, h_dry):
    """Numerical flux at a face from the left and right cell states.

    Parameters
    ----------
    hL, huL, hR, huR : float
        Depth and momentum either side.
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
    if hL <= 0.0 and hR <= 0.0:
        return 0.0, 0.0, 0.0
    huL = momentum_carried(hL, huL, h_dry)
    huR = momentum_carried(hR, huR, h_dry)
    uL = huL / hL if huL != 0.0 else 0.0
    uR = huR / hR if huR != 0.0 else 0.0
    sqL = sqrt(hL)
    sqR = sqrt(hR)
    cL = sqrt(gK * hL)
    cR = sqrt(gK * hR)
    ubar = (sqL * uL + sqR * uR) / (sqL + sqR)
    cbar = sqrt(0.5 * gK * (hL + hR))
    sL = min(uL - cL, ubar - cbar)
    sR = max(uR + cR, ubar + cbar)
    fhuL = huL * uL + 0.5 * gK * hL * hL
    fhuR = huR * uR + 0.5 * gK * hR * hR
    smax = max(abs(sL), abs(sR))
    if sL >= 0.0:
        return huL, fhuL, smax
    if sR <= 0.0:
        return huR, fhuR, smax
    inv = 1.0 / (sR - sL)
    Fh = (sR * huL - sL * huR + sL * sR * (hR - hL)) * inv
    Fhu = (sR * fhuL - sL * fhuR + sL * sR * (huR - huL)) * inv
    return Fh, Fhu, smax
