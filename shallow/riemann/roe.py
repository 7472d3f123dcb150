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
Most faces are *regular* (both sides wet, positive middle depths, no wave
that can be transonic) and :func:`roe_regular` computes them without
branches; a wave can only be a transonic rarefaction if the middle state's
:math:`u_m - c_m > 0` (resp. :math:`u_m + c_m < 0`), which needs
:math:`(hu)_m > 0` and :math:`(hu)_m^2 > K g h_m^3`: a test without division
or square root, taken with a margin. The other faces take
:func:`roe_special`, which decides exactly.

Dry states: where a side is at or below the dry tolerance, or Roe's middle
depth is not positive (no linearised solver is positive there, Einfeldt et
al. 1991), the face falls back to HLLE.

:func:`roe_flux_cells` takes each side as a *cell-state tuple*
``(h, hu, u, sqrt h, c)`` (:func:`shallow.riemann.states.cell_state`),
computed once per cell by the kernel; :func:`roe_flux` computes them from (h, hu). Both are pure functions
of the two states.
"""
from math import sqrt

from numba import njit

from ..compiled import JIT, compiled
from .hlle import hlle_flux_cells, hlle_from_averages
from .states import cell_state

MARGIN = 1.0 - 1e-9   # the division-free transonic pre-test is looser than the exact one


@compiled(forceinline=True, **JIT)
def roe_waves(L, R, gK):
    """Roe averages and wave strengths of the cell states L, R: (ubar, cbar, a1, a2)."""
    hL, huL, uL, sqL, _ = L
    hR, huR, uR, sqR, _ = R
    sqs = sqL + sqR
    cbar = sqrt(0.5 * gK * (hL + hR))
    inv = 1.0 / (sqs * cbar)                 # one division for 1/(sqL + sqR) and 1/cbar
    ubar = (sqL * uL + sqR * uR) * (cbar * inv)
    half_over_c = 0.5 * (sqs * inv)
    dh = hR - hL
    dhu = huR - huL
    a1 = ((ubar + cbar) * dh - dhu) * half_over_c
    a2 = (dhu - (ubar - cbar) * dh) * half_over_c
    return ubar, cbar, a1, a2


@compiled(forceinline=True, **JIT)
def roe_wet(L, R, gK, efix):
    r"""Roe flux between two wet cells in the regular case, without branches.

    Regular: positive middle depths and (with ``efix``) no wave that might be
    a transonic rarefaction. There the flux is
    :math:`f(q_L) + \sum_p \min(\lambda_p, 0)\, \mathcal W_p`.

    Returns
    -------
    Fh, Fhu, smax : float
        Valid only where ``regular``.
    regular : bool
        False where :func:`roe_special` must decide.
    """
    hL, huL, uL, sqL, cL = L
    hR, huR, uR, sqR, cR = R
    ubar, cbar, a1, a2 = roe_waves(L, R, gK)
    s1 = ubar - cbar
    s2 = ubar + cbar
    hm = hL + a1
    regular = hm > 0.0
    if efix:
        sl = uL - cL
        right_all = (sl >= 0.0) & (s1 > 0.0)          # everything moves right
        hum = huL + a1 * s1
        maybe1 = (sl < 0.0) & (hum > 0.0) & (hum * hum > MARGIN * gK * hm * hm * hm)
        sr = uR + cR
        hm2 = hR - a2
        hum2 = huR - a2 * s2
        maybe2 = (sr > 0.0) & (hum2 < 0.0) & (hum2 * hum2 > MARGIN * gK * hm2 * hm2 * hm2)
        regular = regular & (right_all | ((hm2 > 0.0) & ~maybe1 & ~maybe2))
    f1 = s1 if s1 < 0.0 else 0.0
    f2 = s2 if s2 < 0.0 else 0.0
    fhuL = huL * uL + 0.5 * gK * hL * hL
    Fh = huL + (f1 * a1 + f2 * a2)
    Fhu = fhuL + (f1 * a1 * s1 + f2 * a2 * s2)
    smax = abs(ubar) + cbar
    return Fh, Fhu, smax, regular


@compiled(forceinline=True, **JIT)
def roe_dry(L, R, gK, h_dry):
    """The flux the Roe solver takes where a side is dry: HLLE with Roe's averages.

    Returns (Fh, Fhu, smax), as :func:`shallow.riemann.hlle.hlle_flux_cells`.
    """
    ubar, cbar, _, _ = roe_waves(L, R, gK)
    return hlle_from_averages(L, R, ubar, cbar, gK, h_dry)


@compiled(forceinline=True, **JIT)
def is_dry_face(hL, hR, h_dry):
    """A face with a side at or below the dry tolerance (Roe takes HLLE there)."""
    return (hL <= h_dry) | (hR <= h_dry)


@compiled(forceinline=True, **JIT)
def roe_regular(L, R, gK, h_dry, efix):
    """Roe flux at any face in the regular case, without branches.

    :func:`roe_wet` where both sides are wet, :func:`roe_dry` (HLLE, the
    routine choice there, not counted as a fallback) where a side is dry;
    both are computed and one is selected, so loops over faces vectorise.

    Returns
    -------
    Fh, Fhu, smax : float
        Valid only where ``regular``.
    regular : bool
        False where :func:`roe_flux_cells` must take its special path.
    """
    Fh, Fhu, smax, regular = roe_wet(L, R, gK, efix)
    hFh, hFhu, hsmax = roe_dry(L, R, gK, h_dry)
    dry = is_dry_face(L[0], R[0], h_dry)
    return ((hFh if dry else Fh), (hFhu if dry else Fhu), (hsmax if dry else smax),
            dry | regular)


@compiled(forceinline=True, **JIT)
def roe_flux_cells(L, R, gK, h_dry, efix):
    """Roe flux from two cell states with their derived quantities.

    Parameters as :func:`shallow.riemann.hlle.hlle_flux_cells` (L, R: the
    cell-state tuples (h, hu, u, sqrt h, c)); ``efix`` switches the
    Harten-Hyman fix on.

    Returns
    -------
    Fh, Fhu, smax : float
        As HLLE.
    fallback : int
        1 when Roe's middle depth was not positive and the face fell back to
        HLLE, else 0 (dry sides use HLLE uncounted).
    """
    Fh, Fhu, smax, regular = roe_regular(L, R, gK, h_dry, efix)
    if regular:
        return Fh, Fhu, smax, 0
    return roe_special(L, R, gK, h_dry, efix)


@compiled(**JIT)
def roe_special(L, R, gK, h_dry, efix):
    """Roe flux between two wet cells where :func:`roe_regular` does not
    apply: non-positive middle depths (HLLE), transonic rarefactions (the fix)."""
    hL, huL, uL, sqL, cL = L
    hR, huR, uR, sqR, cR = R
    ubar, cbar, a1, a2 = roe_waves(L, R, gK)
    s1 = ubar - cbar
    s2 = ubar + cbar
    hm = hL + a1
    if not hm > 0.0:
        Fh, Fhu, smax = hlle_flux_cells(L, R, gK, h_dry)
        return Fh, Fhu, smax, 1
    smax = abs(ubar) + cbar                  # = max(|s1|, |s2|), bit for bit
    fhuL = huL * uL + 0.5 * gK * hL * hL
    if not efix:
        f1 = s1 if s1 < 0.0 else 0.0
        f2 = s2 if s2 < 0.0 else 0.0
        return huL + (f1 * a1 + f2 * a2), fhuL + (f1 * a1 * s1 + f2 * a2 * s2), smax, 0
    # 1-wave: characteristic speed u - c on its left (cell L) and right (middle state)
    sl = uL - cL
    if sl >= 0.0 and s1 > 0.0:
        return huL, fhuL, smax, 0            # everything moves right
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
    sr = uR + cR
    hm2 = hR - a2
    if not hm2 > 0.0:
        Fh, Fhu, smax = hlle_flux_cells(L, R, gK, h_dry)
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


@njit(**JIT)  # an entry: the pure-function interface Python calls
def roe_flux(hL, huL, hR, huR, gK, h_dry, efix):
    """Roe flux at a face from the left and right cell states.

    Parameters and returns as :func:`roe_flux_cells`, without the derived
    quantities (computed here).
    """
    s = sqrt(gK)
    uL, sqL, cL = cell_state(hL, huL, h_dry, s)
    uR, sqR, cR = cell_state(hR, huR, h_dry, s)
    return roe_flux_cells((hL, huL, uL, sqL, cL), (hR, huR, uR, sqR, cR), gK, h_dry, efix)
