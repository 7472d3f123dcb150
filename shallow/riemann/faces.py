"""All face fluxes of one step, from the cell states (or reconstructed face states).

The interior faces run through the branch-free regular formulas
(:func:`~shallow.riemann.roe.roe_regular`, HLLE), loops the compiler
vectorises. For Roe they run in blocks: the faces with a dry side usually
form one run (the prelayer ahead of the front), so the faces before and
after it are wet and skip the HLLE formulas (:func:`~shallow.riemann.roe.roe_wet`),
a run dry throughout skips Roe's (:func:`~shallow.riemann.roe.roe_dry`), and
any other pattern takes both, selected per face; each gives roe_regular's
flux bit for bit. The few irregular faces (non-positive middle depths,
possibly transonic waves) and the two boundary faces are then redone with the
full solver, :func:`~shallow.riemann.roe.roe_flux_cells`. Each cell's u,
sqrt(h) and c = sqrt(K g) sqrt(h) are computed once per step, by the caller.
"""
import numpy as np
from numba import njit

from .hlle import hlle_flux_cells
from .roe import is_dry_face, roe_dry, roe_flux_cells, roe_regular, roe_wet
from .states import JIT

ABS_BITS = 0x7FFFFFFFFFFFFFFF
WET, DRY, ANY = 0, 1, 2   # kinds of face blocks (see _roe_faces)


@njit(inline="always", **JIT)
def face_flux(solver_id, hL, huL, uL, sqL, cL, hR, huR, uR, sqR, cR, gK, h_dry):
    """The registered solver ``solver_id`` (see shallow.riemann.SOLVERS) at one face."""
    if solver_id == 0:
        return roe_flux_cells(hL, huL, uL, sqL, cL, hR, huR, uR, sqR, cR, gK, h_dry, True)
    if solver_id == 1:
        return roe_flux_cells(hL, huL, uL, sqL, cL, hR, huR, uR, sqR, cR, gK, h_dry, False)
    Fh, Fhu, smax = hlle_flux_cells(hL, huL, uL, sqL, cL, hR, huR, uR, sqR, cR, gK, h_dry)
    return Fh, Fhu, smax, 0


@njit(inline="always", **JIT)
def _store(j, f_h, f_hu, smax, huL, huR, hL, hR, hold_slope, inv_face_width,
           Fh, Fhu, held, ratio):
    hold = (huL == 0.0) & (huR == 0.0) & (abs(hR - hL) <= hold_slope)
    Fh[j] = 0.0 if hold else f_h
    Fhu[j] = f_hu
    held[j] = hold
    ratio[j] = smax * inv_face_width[j]


@njit(**JIT)
def dry_extent(hp, hm, h_dry):
    """(first, last, count) of the interior faces j = 1..n-1 with a dry side.

    Face j has sides hp[j-1] and hm[j]; with no dry face, first = n, last = 0.
    """
    n = hm.size
    first = n
    last = 0
    count = 0
    for j in range(1, n):
        dry = is_dry_face(hp[j - 1], hm[j], h_dry)
        first = min(first, j if dry else n)
        last = max(last, j if dry else 0)
        count += dry
    return first, last, count


@njit(**JIT)
def _roe_faces(lo, hi, kind, h, hu, hp, hup, up, sqp, hm, hum, um, sqm, inv_face_width, gK,
               sqrt_gK, h_dry, efix, hold_slope, Fh, Fhu, held, ratio, irregular):
    """Roe at faces lo..hi-1, branch-free. ``kind``: WET (both sides wet:
    :func:`roe_wet`, no HLLE computed), DRY (a side dry at every face:
    :func:`roe_dry` only) or ANY (:func:`roe_regular`: both, one selected per
    face). All three give roe_regular's flux bit for bit."""
    # j = lo + k with k from 0 and lo >= 1: the compiler then knows j - 1 >= 0
    # (no negative-index wraparound test), so each loop vectorises
    lo = max(lo, 1)
    hi = min(hi, h.size)
    if kind == WET:
        for k in range(hi - lo):
            j = lo + k
            f_h, f_hu, smax, regular = roe_wet(hp[j - 1], hup[j - 1], up[j - 1], sqp[j - 1],
                                               sqrt_gK * sqp[j - 1], hm[j], hum[j], um[j],
                                               sqm[j], sqrt_gK * sqm[j], gK, efix)
            _store(j, f_h, f_hu, smax, hu[j - 1], hu[j], h[j - 1], h[j], hold_slope,
                   inv_face_width, Fh, Fhu, held, ratio)
            irregular[j] = not regular
    elif kind == DRY:
        for k in range(hi - lo):
            j = lo + k
            f_h, f_hu, smax = roe_dry(hp[j - 1], hup[j - 1], up[j - 1], sqp[j - 1],
                                      sqrt_gK * sqp[j - 1], hm[j], hum[j], um[j], sqm[j],
                                      sqrt_gK * sqm[j], gK, h_dry)
            _store(j, f_h, f_hu, smax, hu[j - 1], hu[j], h[j - 1], h[j], hold_slope,
                   inv_face_width, Fh, Fhu, held, ratio)
            irregular[j] = False
    else:
        for k in range(hi - lo):
            j = lo + k
            f_h, f_hu, smax, regular = roe_regular(hp[j - 1], hup[j - 1], up[j - 1], sqp[j - 1],
                                                   sqrt_gK * sqp[j - 1], hm[j], hum[j], um[j],
                                                   sqm[j], sqrt_gK * sqm[j], gK, h_dry, efix)
            _store(j, f_h, f_hu, smax, hu[j - 1], hu[j], h[j - 1], h[j], hold_slope,
                   inv_face_width, Fh, Fhu, held, ratio)
            irregular[j] = not regular


@njit(**JIT)
def _interior(h, hu, hp, hup, up, sqp, hm, hum, um, sqm, inv_face_width, solver_id, gK,
              sqrt_gK, h_dry, hold_slope, Fh, Fhu, held, ratio, irregular):
    """All interior faces through the branch-free formulas.

    For Roe, the dry faces usually form one block (the prelayer beyond the
    front): the faces before and after the block are wet, so they skip the
    HLLE formulas, and a block that is dry throughout skips Roe's; faces
    mixed otherwise take both, selected per face.
    """
    n = h.size
    if solver_id == 2:
        for j in range(1, n):
            f_h, f_hu, smax = hlle_flux_cells(hp[j - 1], hup[j - 1], up[j - 1], sqp[j - 1],
                                              sqrt_gK * sqp[j - 1], hm[j], hum[j], um[j], sqm[j],
                                              sqrt_gK * sqm[j], gK, h_dry)
            _store(j, f_h, f_hu, smax, hu[j - 1], hu[j], h[j - 1], h[j], hold_slope,
                   inv_face_width, Fh, Fhu, held, ratio)
            irregular[j] = False
        return
    efix = solver_id == 0
    first, last, count = dry_extent(hp, hm, h_dry)
    if count == 0:
        first = n
        last = n - 1
    block = DRY if count == last - first + 1 else ANY
    for lo, hi, kind in ((1, first, WET), (first, last + 1, block), (last + 1, n, WET)):
        _roe_faces(lo, hi, kind, h, hu, hp, hup, up, sqp, hm, hum, um, sqm, inv_face_width,
                   gK, sqrt_gK, h_dry, efix, hold_slope, Fh, Fhu, held, ratio, irregular)


@njit(inline="always", **JIT)
def _face(j, hL, huL, uL, sqL, hR, huR, uR, sqR, hold_hL, hold_huL, hold_hR, hold_huR,
          solver_id, gK, sqrt_gK, h_dry, hold_slope, inv_face_width, Fh, Fhu, held, ratio):
    f_h, f_hu, smax, fb = face_flux(solver_id, hL, huL, uL, sqL, sqrt_gK * sqL, hR, huR, uR,
                                    sqR, sqrt_gK * sqR, gK, h_dry)
    _store(j, f_h, f_hu, smax, hold_huL, hold_huR, hold_hL, hold_hR, hold_slope,
           inv_face_width, Fh, Fhu, held, ratio)
    return fb


@njit(**JIT)
def largest(values):
    """max(|values|), NaN if any is NaN: on the bits, so the loop vectorises."""
    bits = values.view(np.int64)
    top = 0
    for j in range(bits.size):
        b = bits[j] & ABS_BITS
        top = b if b > top else top
    out = np.empty(1, dtype=np.int64)
    out[0] = top
    return out.view(np.float64)[0]


@njit(**JIT)
def fluxes(h, hu, u, sq, inv_face_width, solver_id, gK, sqrt_gK, h_dry, left_open,
           right_open, hold_slope, Fh, Fhu, held, ratio, irregular):
    """Numerical fluxes at all N+1 faces, from the cell states (first order).

    A face between two cells at rest whose depth difference is at most
    ``hold_slope`` (< 0: friction off) is held: ``held[j] = True``, no mass
    crosses it and it pushes neither cell.

    Parameters
    ----------
    h, hu, u, sq : ndarray (N,)
        Cell states: depth, momentum, velocity (0 where dry), sqrt(h).
    inv_face_width : ndarray (N+1,)
        1 / (narrower adjacent cell width) at each face.
    Fh, Fhu, held, ratio, irregular : ndarray (N+1,)
        Outputs and scratch: fluxes, held faces, s_max / w per face.

    Returns
    -------
    courant_rate : float
        max over faces of s_max / w: the step's Courant number is this * dt.
    fallbacks : int
        Faces where Roe fell back to HLLE.
    """
    return face_fluxes(h, hu, h, hu, u, sq, h, hu, u, sq, inv_face_width, solver_id, gK,
                       sqrt_gK, h_dry, left_open, right_open, hold_slope, Fh, Fhu, held, ratio,
                       irregular)


@njit(**JIT)
def face_fluxes(h, hu, hp, hup, up, sqp, hm, hum, um, sqm, inv_face_width, solver_id, gK,
                sqrt_gK, h_dry, left_open, right_open, hold_slope, Fh, Fhu, held, ratio,
                irregular):
    """Fluxes between reconstructed face states (as :func:`fluxes` otherwise).

    Face j lies between the plus (right) side of cell j-1, (hp, hup, up, sqp),
    and the minus (left) side of cell j, (hm, hum, um, sqm); first order passes
    the cell states for both. The holding rule looks at the cell averages
    (h, hu). Ghost states mirror (walls) or copy (open ends) the boundary
    cell's outer face state.
    """
    n = h.size
    _interior(h, hu, hp, hup, up, sqp, hm, hum, um, sqm, inv_face_width, solver_id, gK,
              sqrt_gK, h_dry, hold_slope, Fh, Fhu, held, ratio, irregular)
    fallbacks = 0
    for j in range(1, n):
        if irregular[j]:
            fallbacks += _face(j, hp[j - 1], hup[j - 1], up[j - 1], sqp[j - 1], hm[j], hum[j],
                               um[j], sqm[j], h[j - 1], hu[j - 1], h[j], hu[j], solver_id, gK,
                               sqrt_gK, h_dry, hold_slope, inv_face_width, Fh, Fhu, held, ratio)
    s = 1.0 if left_open else -1.0
    fallbacks += _face(0, hm[0], s * hum[0], s * um[0], sqm[0], hm[0], hum[0], um[0], sqm[0],
                       h[0], s * hu[0], h[0], hu[0], solver_id, gK, sqrt_gK, h_dry, hold_slope,
                       inv_face_width, Fh, Fhu, held, ratio)
    s = 1.0 if right_open else -1.0
    m = n - 1
    fallbacks += _face(n, hp[m], hup[m], up[m], sqp[m], hp[m], s * hup[m], s * up[m], sqp[m],
                       h[m], hu[m], h[m], s * hu[m], solver_id, gK, sqrt_gK, h_dry, hold_slope,
                       inv_face_width, Fh, Fhu, held, ratio)
    return largest(ratio), fallbacks
