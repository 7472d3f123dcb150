"""A plain-numpy version of one step of the scheme in :mod:`shallow.kernel`.

Same operators, vectorised over faces and cells: it exists to check the
compiled kernel (tests require agreement to round-off) and to show, in the
benchmarks, what compilation buys. It is not used by :func:`shallow.run`.
"""
from __future__ import annotations

import numpy as np

from .riemann import SOLVERS


def _hlle(hL, huL, hR, huR, gK, h_dry):
    huL = np.where(hL > h_dry, huL, 0.0)
    huR = np.where(hR > h_dry, huR, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        uL = np.where(huL != 0.0, huL / hL, 0.0)
        uR = np.where(huR != 0.0, huR / hR, 0.0)
        sqL, sqR = np.sqrt(hL), np.sqrt(hR)
        cL, cR = np.sqrt(gK * hL), np.sqrt(gK * hR)
        ubar = (sqL * uL + sqR * uR) / (sqL + sqR)
        cbar = np.sqrt(0.5 * gK * (hL + hR))
        sL = np.minimum(uL - cL, ubar - cbar)
        sR = np.maximum(uR + cR, ubar + cbar)
        fhuL = huL * uL + 0.5 * gK * hL * hL
        fhuR = huR * uR + 0.5 * gK * hR * hR
        inv = 1.0 / (sR - sL)
        Fh = (sR * huL - sL * huR + sL * sR * (hR - hL)) * inv
        Fhu = (sR * fhuL - sL * fhuR + sL * sR * (huR - huL)) * inv
    Fh = np.where(sL >= 0, huL, np.where(sR <= 0, huR, Fh))
    Fhu = np.where(sL >= 0, fhuL, np.where(sR <= 0, fhuR, Fhu))
    both_empty = (hL <= 0) & (hR <= 0)
    return np.where(both_empty, 0.0, Fh), np.where(both_empty, 0.0, Fhu)


def _roe(hL, huL, hR, huR, gK, h_dry, efix):
    with np.errstate(divide="ignore", invalid="ignore"):
        uL, uR = huL / hL, huR / hR
        sqL, sqR = np.sqrt(hL), np.sqrt(hR)
        ubar = (sqL * uL + sqR * uR) / (sqL + sqR)
        cbar = np.sqrt(0.5 * gK * (hL + hR))
        dh, dhu = hR - hL, huR - huL
        a1 = 0.5 * ((ubar + cbar) * dh - dhu) / cbar
        a2 = 0.5 * (dhu - (ubar - cbar) * dh) / cbar
        s1, s2 = ubar - cbar, ubar + cbar
        hm = hL + a1
        hm2 = hR - a2
        fhuL = huL * uL + 0.5 * gK * hL * hL
        if efix:
            sl = uL - np.sqrt(gK * hL)
            sr = (huL + a1 * s1) / hm - np.sqrt(gK * hm)
            frac1 = np.where((sl < 0) & (sr > 0), sl * (sr - s1) / (sr - sl), np.where(s1 < 0, s1, 0.0))
            sr2 = uR + np.sqrt(gK * hR)
            sl2 = (huR - a2 * s2) / hm2 + np.sqrt(gK * hm2)
            frac2 = np.where((sl2 < 0) & (sr2 > 0), sl2 * (sr2 - s2) / (sr2 - sl2),
                             np.where(s2 < 0, s2, 0.0))
            right_all = (sl >= 0) & (s1 > 0)
            frac1 = np.where(right_all, 0.0, frac1)
            frac2 = np.where(right_all, 0.0, frac2)
        else:
            frac1 = np.where(s1 < 0, s1, 0.0)
            frac2 = np.where(s2 < 0, s2, 0.0)
            hm2 = np.ones_like(hm)
        Fh = huL + frac1 * a1 + frac2 * a2
        Fhu = fhuL + frac1 * a1 * s1 + frac2 * a2 * s2
    bad = (hL <= h_dry) | (hR <= h_dry) | ~(hm > 0) | ~(hm2 > 0)
    if np.any(bad):
        Fh_h, Fhu_h = _hlle(hL, huL, hR, huR, gK, h_dry)
        Fh = np.where(bad, Fh_h, Fh)
        Fhu = np.where(bad, Fhu_h, Fhu)
    return Fh, Fhu


def face_fluxes(solver, hL, huL, hR, huR, gK, h_dry):
    """Vectorised numerical fluxes for the registered solver ``solver``."""
    sid = SOLVERS[solver].id
    if sid == 2:
        return _hlle(hL, huL, hR, huR, gK, h_dry)
    return _roe(hL, huL, hR, huR, gK, h_dry, efix=(sid == 0))


def step(h, hu, grid, dt, gK, g, solver, h_dry, open_ends=(False, False), mu=None,
         rain_depth=0.0, rain_weight=None):
    """One step, returning new (h, hu) arrays (inputs untouched).

    ``open_ends`` = (left_open, right_open); walls by default."""
    left_open, right_open = open_ends
    hg_l, hug_l = h[0], (hu[0] if left_open else -hu[0])
    hg_r, hug_r = h[-1], (hu[-1] if right_open else -hu[-1])
    hL = np.concatenate([[hg_l], h])
    huL = np.concatenate([[hug_l], hu])
    hR = np.concatenate([h, [hg_r]])
    huR = np.concatenate([hu, [hug_r]])
    Fh, Fhu = face_fluxes(solver, hL, huL, hR, huR, gK, h_dry)
    friction = mu is not None
    if friction:
        frozen = (huL == 0) & (huR == 0) & (np.abs(hR - hL) <= mu * grid.dx / (gK / g))
        Fh = np.where(frozen, 0.0, Fh)
    else:
        frozen = np.zeros(Fh.shape, dtype=bool)
    A, V = grid.face_area, grid.volume
    lam = dt / V
    p = 0.5 * gK * h * h
    push_r = np.where(frozen[1:], 0.0, A[1:] * (Fhu[1:] - p))
    push_l = np.where(frozen[:-1], 0.0, A[:-1] * (Fhu[:-1] - p))
    if friction:
        # cells at rest that stay at rest exchange no mass (kernel._settle)
        rained = 0.0 if rain_weight is None else rain_weight * rain_depth
        stays = (hu == 0) & (np.abs(lam * (push_r - push_l)) <= mu * g * (h + rained) * dt)
        still = np.zeros(Fh.shape, dtype=bool)
        still[1:-1] = stays[:-1] & stays[1:]
        Fh = np.where(still, 0.0, Fh)
    hn = h - lam * (A[1:] * Fh[1:] - A[:-1] * Fh[:-1])
    hun = hu - lam * (push_r - push_l)
    hn = np.maximum(hn, 0.0)
    if rain_depth > 0 and rain_weight is not None:
        hn = hn + rain_weight * rain_depth
    hun = np.where(hn <= h_dry, 0.0, hun)
    if friction:
        cap = mu * g * hn * dt
        hun = np.where(np.abs(hun) <= cap, 0.0, hun - np.sign(hun) * cap)
    return hn, hun
