r"""The first-order scheme: Godunov in the metric form (one step; the loop is :mod:`shallow.loop`).

One step from :math:`t^n` to :math:`t^n + \Delta t`, for every cell i
(volume :math:`V_i`, faces of area :math:`A_{i\mp1/2}`):

1. hyperbolic update with numerical fluxes :math:`F` from the selected
   Riemann solver,

   .. math::

       h_i^* = h_i - \frac{\Delta t}{V_i}\left[A F^h\right]_{i-1/2}^{i+1/2},\qquad
       (hu)_i^* = (hu)_i - \frac{\Delta t}{V_i}\left[A (F^{hu} - P_i)\right]_{i-1/2}^{i+1/2},

   with :math:`P_i = K g h_i^2/2`. Subtracting the cell's own pressure at
   both faces is the hoop source :math:`P_i (A_+ - A_-)/V_i \approx K g h^2/(2r)`
   and keeps a flat layer at rest exactly at rest, the axis included;
2. an external (manufactured) source, if the scene has one;
3. the rain :math:`\Delta h_i = w_i \int q\, dt` (exact in time; ``w_i`` the
   exact fraction of the cell under the raining zone), with zero momentum;
4. the Coulomb projection: if :math:`|hu^*| \le \mu g h \Delta t` then
   :math:`hu = 0`, else :math:`hu^*` moves toward 0 by :math:`\mu g h \Delta t`.

Static deposits. At rest the upwind part of a Roe or HLLE flux is a pure
mass diffusion :math:`-\bar c \Delta h/2` that would make a stopped pile
creep for ever. With friction on, a face between two cells at rest whose
slope friction can hold, :math:`K|\Delta h|/\Delta x \le \mu` (the pressure
difference across it, :math:`K g \bar h |\Delta h|`, is at most the friction
:math:`\mu g \bar h \Delta x` of the material between the two centres), is
*held*: no mass crosses it and it pushes neither cell, because basal friction
balances the pressure difference there. A pile whose slopes are all below
mu/K is therefore exactly static, while one steeper anywhere flows.

Layout of a step (:func:`first_order_step`): :func:`~shallow.riemann.faces.fluxes`
computes every face flux from the cell states (u, sqrt(h) and c carried per
cell, so each is computed once per step, not at both faces; Roe's wet faces
skip the HLLE formulas it needs only at dry ones); the face Courant number is
then known before anything is updated, so a step that would exceed CFL_MAX
is shortened up front and never computed twice. :func:`update` applies the
fluxes with the sources (the effects of :mod:`shallow.sources`) and
refreshes the cell states for the next step. With friction,
:func:`shallow.sources.settle` applies the momentum update while it decides
which cells stay at rest, and :func:`mass` then only moves mass. Every pass
is a branch-free loop that the compiler vectorises (the few irregular faces
are redone by the full Riemann solver; sums use interleaved accumulators).

Caching: numba's on-disk cache (``cache=True``) is keyed by each function's
own source file, while a cached caller embeds its callees; ``shallow.jitcache``
clears the package's caches whenever any of its sources changes, so an edit
to ``shallow/riemann/*.py`` alone cannot leave the kernel running old fluxes.
"""
import numpy as np
from numba import njit

from . import ledger as L
from .compiled import JIT, PASS, compiled, entry
from .passes import cell_states, face_rule, fill, outflow, workspace
from .records import RETAKES, Controls, effect_params, geometry
from .riemann.faces import fluxes, largest
from .sources import (clip, friction_and_states, momentum_increment, rain, rained_depth, settle,
                      source_volume)

CFL_MAX = 1.0   # a step whose face Courant number would exceed this is shortened


@njit(**JIT)  # an entry: tests and benchmarks call it
def stable_width_over_speed(h, hu, cfl_width, gK, h_dry):
    """min_i w_i / (|u_i| + c_i): dt = cfl times this (inf if all is still and dry)."""
    best = np.inf
    for i in range(h.size):
        hi = h[i]
        if hi <= 0.0:
            continue
        u = hu[i] / hi if hi > h_dry else 0.0
        s = abs(u) + np.sqrt(gK * hi)
        if s > 0.0:
            w = cfl_width[i] / s
            if w < best:
                best = w
    return best


@compiled(**PASS)
def hyperbolic(h, hu, geom, phys, eff, faces, dt):
    """h, hu += the flux divergence (metric form) and any external source, in
    place; returns (changed, negative): some h changed, some h < 0."""
    n = h.size
    changed = False
    negative = False
    area = geom.area
    inv_volume = geom.inv_volume
    gK = phys.gK
    Fh = faces.Fh
    Fhu = faces.Fhu
    held = faces.held
    external = eff.external
    src_h = eff.src_h
    src_hu = eff.src_hu
    for i in range(n):
        hi = h[i]
        lam = dt * inv_volume[i]
        hn = hi - lam * (area[i + 1] * Fh[i + 1] - area[i] * Fh[i])
        hun = hu[i] - momentum_increment(hi, lam, gK, (area[i], area[i + 1]),
                                         (Fhu[i], Fhu[i + 1]), (held[i], held[i + 1]))
        if external:
            hn += dt * src_h[i]
            hun += dt * src_hu[i]
        changed |= hn != hi
        negative |= hn < 0.0
        h[i] = hn
        hu[i] = hun
    return changed, negative


@compiled(**PASS)
def mass(h, geom, dt, Fh):
    """h += the mass flux divergence, in place (after :func:`shallow.sources.settle`
    has updated hu); returns (changed, negative) as :func:`hyperbolic`."""
    changed = False
    negative = False
    area = geom.area
    inv_volume = geom.inv_volume
    for i in range(h.size):
        hi = h[i]
        hn = hi - dt * inv_volume[i] * (area[i + 1] * Fh[i + 1] - area[i] * Fh[i])
        changed |= hn != hi
        negative |= hn < 0.0
        h[i] = hn
    return changed, negative


@compiled(**PASS)
def update(h, hu, geom, phys, eff, work, ledger, dt, rain_depth, front_threshold):
    """Apply the fluxes in ``work.faces`` and the sources over dt; refresh u and sqrt(h).

    Per cell, in this order: flux divergence, external source, clipping of a
    negative depth (ledgered; should never happen), rain (``rain_depth`` per
    unit area) on the raining cells, zero momentum where dry, the Coulomb
    projection.

    Returns
    -------
    moving : bool           anything changed (h) or moves (hu != 0)
    i_front : int           last cell with h > front_threshold
    ratio : float           max (|u| + c) / w of the new state (next dt = cfl / ratio)
    finite : bool
    """
    faces = work.faces
    stays = work.stays
    if eff.friction and not eff.external:
        # np.bool_: a runtime flag, so that both schemes share one compiled settle (a
        # literal True or False compiles it once each)
        settle(h, hu, geom, phys, eff, faces, stays, (dt, dt), rain_depth, np.bool_(True))
        changed, negative = mass(h, geom, dt, faces.Fh)
    else:
        fill(stays, False)
        changed, negative = hyperbolic(h, hu, geom, phys, eff, faces, dt)
    if eff.external:
        source_volume(geom, eff, dt, work.energy, ledger)
    if negative:
        ledger[L.CLIPPED] += clip(h, geom.volume)
    if rain_depth > 0.0:
        changed |= rain(h, hu, geom, phys, eff, rain_depth, ledger)
    moving, finite, i_front = friction_and_states(h, hu, geom, phys, eff, work, dt, stays,
                                                  front_threshold, ledger)
    return moving or changed, i_front, largest(work.speed), finite


@compiled(**PASS)
def first_order_step(h, hu, geom, phys, ctl, eff, work, ledger, counters, t, dt):
    """One first-order step from t, of length dt or shorter (the scheme's contract
    with :func:`shallow.loop.advance`).

    The fluxes come first (they depend on the state only), so the face
    Courant number is known before anything is updated: a step that would
    exceed CFL_MAX is shortened to Courant number ``ctl.cfl`` (counted in
    ``counters[RETAKES]``). Then the update with the effects, and the
    outflow through open ends.

    Returns
    -------
    dt : float        the step taken
    active : bool     something changed or moves, rain fell, or a source acts
    finite : bool
    i_front : int     last cell with h > ctl.front_threshold
    ratio : float     max (|u| + c) / w of the new state
    """
    faces = work.faces
    ratio, fb = fluxes((h, hu, work.u, work.sq), geom.inv_face_width, face_rule(phys, ctl, eff),
                       faces)
    courant = ratio * dt
    if courant > CFL_MAX * (1.0 + 1e-12):
        dt = dt * ctl.cfl / courant
        counters[RETAKES] += 1
    rain_depth = rained_depth(eff, phys.g, t, t + dt)
    ledger[L.FALLBACKS] += fb
    moving, i_front, ratio, finite = update(h, hu, geom, phys, eff, work, ledger, dt, rain_depth,
                                            ctl.front_threshold)
    outflow(h, hu, geom, phys, ctl, dt, faces.Fh, ledger)
    return dt, moving or rain_depth > 0.0 or eff.external, finite, i_front, ratio


def step(h, hu, grid, dt, phys, solver_id, mu=None, rain=(0.0, None), ledger=None):
    """Advance (h, hu) in place by one first-order step of length dt (stand-alone,
    walls at both ends; for tests and benchmarks -- runs use :func:`shallow.solver.run`).

    Parameters
    ----------
    h, hu : ndarray (N,)    cell averages, overwritten
    grid : shallow.grid.Grid
    dt : float
    phys : shallow.records.Physics
    solver_id : int         see shallow.riemann.SOLVERS
    mu : float or None      Coulomb friction
    rain : (depth, weight)  depth rained per unit area this step, weight (N,) the
                            fraction of each cell under the rain (None: no rain)
    ledger : ndarray (ledger.SIZE,) or None   incremented by this step

    Returns
    -------
    courant : float         largest face Courant number s dt / w
    """
    depth, weight = rain
    ledger = np.zeros(L.SIZE) if ledger is None else ledger
    geom = geometry(grid)
    rain_arg = None if weight is None else (weight, np.inf)
    eff = effect_params(grid, phys, mu=mu, rain=rain_arg)
    ctl = Controls(1, int(solver_id), 0, 1.0, 0.0, False, False, np.inf, False, False, 1, 1.0,
                   True)
    # the compiled-only passes, called from Python through their entries
    work = entry(workspace)(h.size)
    entry(cell_states)(h, hu, phys, work.u, work.sq)
    ratio, fb = entry(fluxes)((h, hu, work.u, work.sq), geom.inv_face_width,
                              entry(face_rule)(phys, ctl, eff), work.faces)
    ledger[L.FALLBACKS] += fb
    entry(update)(h, hu, geom, phys, eff, work, ledger, dt, float(depth), ctl.front_threshold)
    return ratio * dt

