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

Grouped arguments: ``cells = (h, hu)`` the cell averages, ``plus`` and
``minus`` the (h, hu, u, sqrt h) arrays of every cell's right and left face
states (first order passes the cell states for both), a :class:`FaceRule`
(solver, K g, dry tolerance, holding slope, open ends) and the outputs in a
:class:`FaceArrays`.
"""
from collections import namedtuple

import numpy as np

from ..compiled import JIT, PASS, compiled
from .hlle import hlle_flux_cells
from .roe import is_dry_face, roe_dry, roe_flux_cells, roe_regular, roe_wet

ABS_BITS = 0x7FFFFFFFFFFFFFFF
WET, DRY, ANY = 0, 1, 2   # kinds of face blocks (see _roe_faces)

FaceRule = namedtuple("FaceRule", "solver_id gK sqrt_gK h_dry hold_slope left_open right_open")
FaceRule.__doc__ = """How faces are computed: solver id (shallow.riemann.SOLVERS), K g,
sqrt(K g), dry tolerance, holding slope (a face between two cells at rest with
|depth difference| <= this is held; < 0: friction off), open left/right end."""

FaceArrays = namedtuple("FaceArrays", "Fh Fhu held ratio irregular")
FaceArrays.__doc__ = """Outputs and scratch at the N+1 faces: mass and momentum fluxes,
held faces, s_max / w, and the faces the regular formulas could not decide."""


@compiled(forceinline=True, **JIT)
def face_flux(solver_id, L, R, gK, h_dry):
    """The registered solver ``solver_id`` (see shallow.riemann.SOLVERS) at one face,
    between the cell states L, R = (h, hu, u, sqrt h, c): (Fh, Fhu, smax, fallback)."""
    if solver_id == 0 or solver_id == 1:
        # one inlined Roe for both ids: the fix is a runtime switch (a literal True and
        # False would inline and compile Roe twice)
        return roe_flux_cells(L, R, gK, h_dry, solver_id == 0)
    Fh, Fhu, smax = hlle_flux_cells(L, R, gK, h_dry)
    return Fh, Fhu, smax, 0


@compiled(forceinline=True, **JIT)
def _store(j, flux, averages_l, averages_r, hold_slope, inv_face_width, Fh, Fhu, held, ratio):
    """Face j's flux (Fh, Fhu, smax), held if both cell averages (h, hu) are at rest
    and differ by at most ``hold_slope`` in depth. Plain arrays (not the
    FaceArrays record), so that the loops calling it vectorise."""
    f_h, f_hu, smax = flux
    hL, huL = averages_l
    hR, huR = averages_r
    hold = (huL == 0.0) & (huR == 0.0) & (abs(hR - hL) <= hold_slope)
    Fh[j] = 0.0 if hold else f_h
    Fhu[j] = f_hu
    held[j] = hold
    ratio[j] = smax * inv_face_width[j]


@compiled(**PASS)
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


@compiled(**PASS)
def _roe_faces(block, cells, plus, minus, inv_face_width, rule, out):
    """Roe at faces lo..hi-1 of ``block = (lo, hi, kind)``, branch-free. ``kind``:
    WET (both sides wet: :func:`roe_wet`, no HLLE computed), DRY (a side dry at
    every face: :func:`roe_dry` only) or ANY (:func:`roe_regular`: both, one
    selected per face). All three give roe_regular's flux bit for bit."""
    lo, hi, kind = block
    h, hu = cells
    hp, hup, up, sqp = plus
    hm, hum, um, sqm = minus
    Fh, Fhu, held, ratio, irregular = out
    gK = rule.gK
    sqrt_gK = rule.sqrt_gK
    h_dry = rule.h_dry
    hold_slope = rule.hold_slope
    efix = rule.solver_id == 0
    # j = lo + k with k from 0 and lo >= 1: the compiler then knows j - 1 >= 0
    # (no negative-index wraparound test), so each loop vectorises
    lo = max(lo, 1)
    hi = min(hi, h.size)
    if kind == WET:
        for k in range(hi - lo):
            j = lo + k
            f_h, f_hu, smax, regular = roe_wet(
                (hp[j - 1], hup[j - 1], up[j - 1], sqp[j - 1], sqrt_gK * sqp[j - 1]),
                (hm[j], hum[j], um[j], sqm[j], sqrt_gK * sqm[j]), gK, efix)
            _store(j, (f_h, f_hu, smax), (h[j - 1], hu[j - 1]), (h[j], hu[j]), hold_slope,
                   inv_face_width, Fh, Fhu, held, ratio)
            irregular[j] = not regular
    elif kind == DRY:
        for k in range(hi - lo):
            j = lo + k
            flux = roe_dry((hp[j - 1], hup[j - 1], up[j - 1], sqp[j - 1], sqrt_gK * sqp[j - 1]),
                           (hm[j], hum[j], um[j], sqm[j], sqrt_gK * sqm[j]), gK, h_dry)
            _store(j, flux, (h[j - 1], hu[j - 1]), (h[j], hu[j]), hold_slope,
                   inv_face_width, Fh, Fhu, held, ratio)
            irregular[j] = False
    else:
        for k in range(hi - lo):
            j = lo + k
            f_h, f_hu, smax, regular = roe_regular(
                (hp[j - 1], hup[j - 1], up[j - 1], sqp[j - 1], sqrt_gK * sqp[j - 1]),
                (hm[j], hum[j], um[j], sqm[j], sqrt_gK * sqm[j]), gK, h_dry, efix)
            _store(j, (f_h, f_hu, smax), (h[j - 1], hu[j - 1]), (h[j], hu[j]), hold_slope,
                   inv_face_width, Fh, Fhu, held, ratio)
            irregular[j] = not regular


@compiled(**PASS)
def _interior(cells, plus, minus, inv_face_width, rule, out):
    """All interior faces through the branch-free formulas.

    For Roe, the dry faces usually form one block (the prelayer beyond the
    front): the faces before and after the block are wet, so they skip the
    HLLE formulas, and a block that is dry throughout skips Roe's; faces
    mixed otherwise take both, selected per face.
    """
    h, hu = cells
    n = h.size
    if rule.solver_id == 2:
        hp, hup, up, sqp = plus
        hm, hum, um, sqm = minus
        Fh, Fhu, held, ratio, irregular = out
        sqrt_gK = rule.sqrt_gK
        gK = rule.gK
        h_dry = rule.h_dry
        hold_slope = rule.hold_slope
        for j in range(1, n):
            flux = hlle_flux_cells(
                (hp[j - 1], hup[j - 1], up[j - 1], sqp[j - 1], sqrt_gK * sqp[j - 1]),
                (hm[j], hum[j], um[j], sqm[j], sqrt_gK * sqm[j]), gK, h_dry)
            _store(j, flux, (h[j - 1], hu[j - 1]), (h[j], hu[j]), hold_slope, inv_face_width,
                   Fh, Fhu, held, ratio)
            irregular[j] = False
        return
    first, last, count = dry_extent(plus[0], minus[0], rule.h_dry)
    if count == 0:
        first = n
        last = n - 1
    block = DRY if count == last - first + 1 else ANY
    for lo, hi, kind in ((1, first, WET), (first, last + 1, block), (last + 1, n, WET)):
        _roe_faces((lo, hi, kind), cells, plus, minus, inv_face_width, rule, out)


@compiled(**PASS)
def _face(j, L, R, averages_l, averages_r, inv_face_width, rule, out):
    """Face j by the full solver between the cell states L and R; the holding rule
    sees the cell averages ``averages_l``, ``averages_r`` = (h, hu). Returns the
    fallback count."""
    f_h, f_hu, smax, fb = face_flux(rule.solver_id, L, R, rule.gK, rule.h_dry)
    _store(j, (f_h, f_hu, smax), averages_l, averages_r, rule.hold_slope, inv_face_width,
           out.Fh, out.Fhu, out.held, out.ratio)
    return fb


@compiled(**PASS)
def largest(values):
    """max(|values|), NaN if any is NaN: compared on the bits (|x| orders as its
    bits with the sign cleared, NaN above inf), so the loop vectorises; no
    allocation, so it runs without reference counting."""
    bits = values.view(np.int64)
    top = 0
    at = -1
    for j in range(bits.size):
        b = bits[j] & ABS_BITS
        at = j if b > top else at
        top = b if b > top else top
    return abs(values[at]) if at >= 0 else 0.0


@compiled(**PASS)
def fluxes(states, inv_face_width, rule, out):
    """Numerical fluxes at all N+1 faces, from the cell states (first order).

    A face between two cells at rest whose depth difference is at most
    ``rule.hold_slope`` (< 0: friction off) is held: ``out.held[j] = True``,
    no mass crosses it and it pushes neither cell.

    Parameters
    ----------
    states : tuple of ndarray (N,)
        Cell states (h, hu, u, sq): depth, momentum, velocity (0 where dry), sqrt(h).
    inv_face_width : ndarray (N+1,)
        1 / (narrower adjacent cell width) at each face.
    rule : FaceRule
    out : FaceArrays of ndarray (N+1,)
        Outputs and scratch: fluxes, held faces, s_max / w per face.

    Returns
    -------
    courant_rate : float
        max over faces of s_max / w: the step's Courant number is this * dt.
    fallbacks : int
        Faces where Roe fell back to HLLE.
    """
    return face_fluxes((states[0], states[1]), states, states, inv_face_width, rule, out)


@compiled(**PASS)
def face_fluxes(cells, plus, minus, inv_face_width, rule, out):
    """Fluxes between reconstructed face states (as :func:`fluxes` otherwise).

    Face j lies between the plus (right) side of cell j-1, ``plus`` = (hp, hup,
    up, sqp), and the minus (left) side of cell j, ``minus`` = (hm, hum, um,
    sqm); first order passes the cell states for both. The holding rule looks
    at the cell averages ``cells`` = (h, hu). Ghost states mirror (walls) or
    copy (open ends) the boundary cell's outer face state.
    """
    h, hu = cells
    n = h.size
    sqrt_gK = rule.sqrt_gK
    _interior(cells, plus, minus, inv_face_width, rule, out)
    fallbacks = 0
    irregular = out.irregular
    hp, hup, up, sqp = plus
    hm, hum, um, sqm = minus
    for j in range(1, n):
        if irregular[j]:
            fallbacks += _face(j, (hp[j - 1], hup[j - 1], up[j - 1], sqp[j - 1],
                                   sqrt_gK * sqp[j - 1]),
                               (hm[j], hum[j], um[j], sqm[j], sqrt_gK * sqm[j]),
                               (h[j - 1], hu[j - 1]), (h[j], hu[j]), inv_face_width, rule, out)
    s = 1.0 if rule.left_open else -1.0
    inner = (hm[0], hum[0], um[0], sqm[0], sqrt_gK * sqm[0])
    ghost = (hm[0], s * hum[0], s * um[0], sqm[0], sqrt_gK * sqm[0])
    # face 0 as an int64, not the literal 0: a literal would compile _face a second time
    fallbacks += _face(np.int64(0), ghost, inner, (h[0], s * hu[0]), (h[0], hu[0]), inv_face_width,
                       rule, out)
    s = 1.0 if rule.right_open else -1.0
    m = n - 1
    inner = (hp[m], hup[m], up[m], sqp[m], sqrt_gK * sqp[m])
    ghost = (hp[m], s * hup[m], s * up[m], sqp[m], sqrt_gK * sqp[m])
    fallbacks += _face(n, inner, ghost, (h[m], hu[m]), (h[m], s * hu[m]), inv_face_width,
                       rule, out)
    return largest(out.ratio), fallbacks
