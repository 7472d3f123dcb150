r"""Roe's linearised Riemann solver with the Harten-Hyman entropy fix.

Roe averages :math:`\bar u = (\sqrt{h_L}u_L + \sqrt{h_R}u_R)/(\sqrt{h_L}+\sqrt{h_R})`,
:math:`\bar c = \sqrt{K g (h_L + h_R)/2}`; waves
:math:`\mathcal W_p = \alpha_p (1, \bar u \mp \bar c)` with
:math:`\alpha_1 = ((\bar u + \bar c)\Delta h - \Delta(hu))/(2\bar c)`,
:math:`\alpha_2 = (\Delta(hu) - (\bar u - \bar c)\Delta h)/(2\bar c)`.
The flux is :math:`F = f(q_L) + \mathcal A^-\Delta q`.

Entropy fix (Harten & Hyman, as in Clawpack's ``rp1_shallow_roe_with_efix``):
when wave p is a transonic rarefaction -- its characteristic speed is
negative on its left and positive on its right -- only the fraction
:math:`s_l (s_r - \lambda_p)/(s_r - s_l)` of it is counted as left-going.
Without the fix a dam break keeps a stationary expansion shock at the dam.

Dry states: where a side is at or below the dry tolerance, or Roe's middle
depth is not positive (no linearised solver is positive there, Einfeldt et
al. 1991), the face falls back to HLLE.
"""
from math import sqrt

from numba import njit

from .hlle import hlle_flux
from .states import momentum_carried


@njit(cache=True)
def roe_flux(hL, huL, hR, huR, gK, h_dry, efix):
    """Roe flux at a face; ``efix`` switches the Harten-Hyman fix on.

    Parameters and returns as :func:`shallow.riemann.hlle.hlle_flux`, plus
    a fourth return value, 1 when Roe's middle depth was not positive and
    the face fell back to HLLE, else 0 (dry sides use HLLE uncounted).
    """
    if hL <= h_dry or hR <= h_dry:
        # a dry side: HLLE is the routine choice there, not counted as a fallback
        Fh, Fhu, smax = hlle_flux(hL, huL, hR, huR, gK, h_dry)
        return Fh, Fhu, smax, 0
    uL = huL / hL
    uR = huR / hR
    sqL = sqrt(hL)
    sqR = sqrt(hR)
    ubar = (sqL * uL + sqR * uR) / (sqL + sqR)
    cbar = sqrt(0.5 * gK * (hL + hR))
    dh = hR - hL
    dhu = huR - huL
    a1 = 0.5 * ((ubar + cbar) * dh - dhu) / cbar
    a2 = 0.5 * (dhu - (ubar - cbar) * dh) / cbar
    s1 = ubar - cbar
    s2 = ubar + cbar
    hm = hL + a1
    if not hm > 0.0:
        Fh, Fhu, smax = hlle_flux(hL, huL, hR, huR, gK, h_dry)
        return Fh, Fhu, smax, 1
    smax = max(abs(s1), abs(s2))
    fhuL = huL * uL + 0.5 * gK * hL * hL
    amdq_h = 0.0
    amdq_hu = 0.0
    if not efix:
        if s1 < 0.0:
            amdq_h += s1 * a1
            amdq_hu += s1 * a1 * s1
        if s2 < 0.0:
            amdq_h += s2 * a2
            amdq_hu += s2 * a2 * s2
        return huL + amdq_h, fhuL + amdq_hu, smax, 0
    # 1-wave: characteristic speed u - c on its left (cell L) and right (middle state)
    sl = uL - sqrt(gK * hL)
    if sl >= 0.0 and s1 > 0.0:
        return huL, fhuL, smax, 0          # everything moves right
    hum = huL + a1 * s1
    sr = hum / hm - sqrt(gK * hm)
    if sl < 0.0 and sr > 0.0:
        frac = sl * (sr - s1) / (sr - sl)
    elif s1 < 0.0:
        frac = s1
    else:
        frac = 0.0
    amdq_h = frac * a1
    amdq_hu = frac * a1 * s1
    # 2-wave: u + c on its left (middle state, seen from the right) and right (cell R)
    sr = uR + sqrt(gK * hR)
    hm2 = hR - a2
    if not hm2 > 0.0:
        Fh, Fhu, smax = hlle_flux(hL, huL, hR, huR, gK, h_dry)
        return Fh, Fhu, smax, 1
    sl = (huR - a2 * s2) / hm2 + sqrt(gK * hm2)
    if sl < 0.0 and sr > 0.0:
        frac = sl * (sr - s2) / (sr - sl)
    elif s2 < 0.0:
        frac = s2
    else:
        frac = 0.0
    amdq_h += frac * a2
    amdq_hu += frac * a2 * s2
    return huL + amdq_h, fhuL + amdq_hu, smax, 0
