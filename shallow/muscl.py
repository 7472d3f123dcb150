r"""Second order: MUSCL-Hancock in the metric form, sources Strang-split.

One step of length dt:

1. half the sources over [t, t + dt/2]: the rain (exact in time), then the
   Coulomb projection with dt/2 (both from :mod:`shallow.sources`, as at
   first order);
2. reconstruction: limited slopes of h and u in every cell (minmod or MC,
   ghost cells mirrored at walls, copied at open ends; u has zero slope in a
   cell that is dry or next to a dry one). A limited slope keeps each face
   depth between the neighbouring cell depths, so face depths are >= 0;
3. Hancock predictor: both face states of cell i move by the same half-step
   increment, the metric-form flux difference of the two face states,

   .. math::

       \delta q_i = -\frac{\Delta t}{2 V_i}\left[A (f(q^\pm_i) - P_i)\right]^{+}_{-},

   (P only in the momentum). Where a predicted face depth would be negative
   the cell falls back to its cell average (first order there);
4. the registered Riemann solver at every face between the predicted states
   (held faces as in the first-order kernel: a static deposit stays
   bit-identical), then the conservative update, with the hoop pressure
   taken at the half step, :math:`P_i = K g (h_i + \delta h_i)^2/2`;
5. the other half of the sources over [t + dt/2, t + dt].

Positivity: with face depths >= 0 and the positive first-order solvers,
the update keeps h >= 0 for face Courant numbers <= 1/2, the limit enforced
here (``CFL_MAX``; steps that would exceed it are retaken shorter, from a
copy of the state); any clipping that remains is ledgered, as in first order.

:func:`muscl_step` is one step with the same contract as
:func:`shallow.kernel.first_order_step`; the time loop is :mod:`shallow.loop`.
"""
import numpy as np

from . import ledger as L
from .compiled import JIT, PASS, compiled
from .passes import cell_states, copy_into, face_rule, fill, outflow
from .records import RETAKES
from .riemann.faces import face_fluxes, largest
from .riemann.states import cell_state
from .sources import clip, friction_and_states, rain, rained_depth, settle, source_volume

CFL_MAX = 0.5
LIMITERS = {"minmod": 0, "mc": 1}


@compiled(forceinline=True, **JIT)
def limited_slope(d_minus, d_plus, limiter):
    """Limited cell slope (times dx) from the one-sided differences."""
    s = 1.0 if d_plus > 0.0 else -1.0
    a = abs(d_minus)
    b = abs(d_plus)
    if limiter == 0:                                   # minmod
        slope = min(a, b)
    else:                                              # monotonised central
        slope = min(0.5 * (a + b), min(2.0 * a, 2.0 * b))
    return s * slope if d_minus * d_plus > 0.0 else 0.0


@compiled(**PASS)
def predicted_faces(h, hu, u, geom, phys, ctl, mw, dt):
    """Face states at t + dt/2 of every cell: minus (left) side ``mw.minus`` =
    (hm, hum, um, sqm) and plus (right) side ``mw.plus``; ``mw.h_half``: the
    predicted cell average depth (written as selections so the loop vectorises).
    Uses the cell velocities ``u`` and the limiter ``ctl.limiter``."""
    n = h.size
    area = geom.area
    inv_volume = geom.inv_volume
    gK = phys.gK
    sqrt_gK = phys.sqrt_gK
    h_dry = phys.h_dry
    limiter = ctl.limiter
    left_open = ctl.left_open
    right_open = ctl.right_open
    hm, hum, um, sqm = mw.minus
    hp, hup, up, sqp = mw.plus
    h_half = mw.h_half
    for i in range(n):
        hi = h[i]
        ui = u[i]
        h_l = h[i - 1] if i > 0 else hi
        u_l = u[i - 1] if i > 0 else (ui if left_open else -ui)
        h_r = h[i + 1] if i < n - 1 else hi
        u_r = u[i + 1] if i < n - 1 else (ui if right_open else -ui)
        sh = limited_slope(hi - h_l, h_r - hi, limiter)
        wet = (hi > h_dry) & (h_l > h_dry) & (h_r > h_dry)
        su = limited_slope(ui - u_l, u_r - ui, limiter)
        su = su if wet else 0.0
        h_minus = hi - 0.5 * sh
        h_plus = hi + 0.5 * sh
        u_minus = ui - 0.5 * su
        u_plus = ui + 0.5 * su
        q_minus = h_minus * u_minus
        q_plus = h_plus * u_plus
        p = 0.5 * gK * hi * hi
        f_minus = q_minus * u_minus + 0.5 * gK * h_minus * h_minus
        f_plus = q_plus * u_plus + 0.5 * gK * h_plus * h_plus
        lam = 0.5 * dt * inv_volume[i]
        a_l = area[i]
        a_r = area[i + 1]
        dh = -lam * (a_r * q_plus - a_l * q_minus)
        dq = -lam * (a_r * (f_plus - p) - a_l * (f_minus - p))
        # first order in a cell that is dry or whose predicted face depth would be < 0
        keep = (h_minus + dh >= 0.0) & (h_plus + dh >= 0.0) & (hi > h_dry)
        h_m = h_minus + dh if keep else hi
        h_p = h_plus + dh if keep else hi
        q_m = q_minus + dq if keep else hu[i]
        q_p = q_plus + dq if keep else hu[i]
        h_half[i] = hi + dh if keep else hi
        u_m, sq_m, _ = cell_state(h_m, q_m, h_dry, sqrt_gK)
        u_p, sq_p, _ = cell_state(h_p, q_p, h_dry, sqrt_gK)
        hm[i] = h_m
        hum[i] = q_m
        um[i] = u_m
        sqm[i] = sq_m
        hp[i] = h_p
        hup[i] = q_p
        up[i] = u_p
        sqp[i] = sq_p


@compiled(**PASS)
def conservative_update(h, hu, geom, phys, faces, h_half, dt):
    """h, hu += the flux divergence of ``faces``, hoop pressure at the half
    step (depth ``h_half``); returns (changed, negative)."""
    changed = False
    negative = False
    area = geom.area
    inv_volume = geom.inv_volume
    gK = phys.gK
    Fh = faces.Fh
    Fhu = faces.Fhu
    held = faces.held
    for i in range(h.size):
        hi = h[i]
        lam = dt * inv_volume[i]
        hh = h_half[i]
        p = 0.5 * gK * hh * hh
        a_l = area[i]
        a_r = area[i + 1]
        hn = hi - lam * (a_r * Fh[i + 1] - a_l * Fh[i])
        push_r = 0.0 if held[i + 1] else a_r * (Fhu[i + 1] - p)
        push_l = 0.0 if held[i] else a_l * (Fhu[i] - p)
        hu[i] = hu[i] - lam * (push_r - push_l)
        changed |= hn != hi
        negative |= hn < 0.0
        h[i] = hn
    return changed, negative


@compiled(**PASS)
def half_sources(h, hu, geom, phys, eff, work, span, stays, front_threshold, ledger):
    """Rain over ``span`` = (t0, t1), dry rule, Coulomb projection over t1 - t0
    (given as ``span[2]``); refresh the cell states (``stays``: the static cells,
    see :func:`shallow.sources.friction_and_states`).

    Returns (moving, finite, i_front, ratio) with ratio = max (|u| + c)/w."""
    t0, t1, half = span
    changed = False
    depth = rained_depth(eff, phys.g, t0, t1)
    if depth > 0.0:
        changed = rain(h, hu, geom, phys, eff, depth, ledger)
    moving, finite, i_front = friction_and_states(h, hu, geom, phys, eff, work, half, stays,
                                                  front_threshold, ledger)
    return moving or changed, finite, i_front, largest(work.speed)


@compiled(**PASS)
def muscl_step(h, hu, geom, phys, ctl, eff, work, mw, ledger, counters, t, dt):
    """One MUSCL-Hancock step from t, of length dt or shorter; contract and returns
    as :func:`shallow.kernel.first_order_step`, plus its own scratch ``mw``
    (a :class:`~shallow.records.MusclWork`).

    A step whose predicted face Courant number exceeds CFL_MAX is retaken
    from a copy of the state, shorter (counted in ``counters[RETAKES]``). An
    external (manufactured) source is added after the update with the rates
    the caller evaluated at the start of the step, so it is first order in
    time."""
    n = h.size
    faces = work.faces
    rule = face_rule(phys, ctl, eff)
    front_threshold = ctl.front_threshold
    copy_into(mw.h_old, h)
    copy_into(mw.hu_old, hu)
    copy_into(mw.ledger_old, ledger)
    while True:
        half = 0.5 * dt
        moving_a, finite, _, _ = half_sources(h, hu, geom, phys, eff, work, (t, t + half, half),
                                              mw.none_stay, front_threshold, ledger)
        predicted_faces(h, hu, work.u, geom, phys, ctl, mw, dt)
        ratio, fb = face_fluxes((h, hu), mw.plus, mw.minus, geom.inv_face_width, rule, faces)
        courant = ratio * dt
        if courant <= CFL_MAX * (1.0 + 1e-12) or not (courant == courant):
            break
        copy_into(h, mw.h_old)
        copy_into(hu, mw.hu_old)
        copy_into(ledger, mw.ledger_old)
        cell_states(h, hu, phys, work.u, work.sq)
        dt = dt * min(ctl.cfl, CFL_MAX) / courant
        counters[RETAKES] += 1
    ledger[L.FALLBACKS] += fb
    stays = work.stays
    if eff.friction and not eff.external:
        # np.bool_: a runtime flag, so that both schemes share one compiled settle (a
        # literal True or False compiles it once each)
        settle(h, hu, geom, phys, eff, faces, stays, (dt, half), 0.0, np.bool_(False))
    else:
        fill(stays, False)
    changed, negative = conservative_update(h, hu, geom, phys, faces, mw.h_half, dt)
    if eff.external:
        src_h = eff.src_h
        src_hu = eff.src_hu
        for i in range(n):
            h[i] += dt * src_h[i]
            hu[i] += dt * src_hu[i]
        source_volume(geom, eff, dt, work.energy, ledger)
        changed = True
        negative = False
        for i in range(n):
            negative |= h[i] < 0.0
    if negative:
        ledger[L.CLIPPED] += clip(h, geom.volume)
    outflow(h, hu, geom, phys, ctl, dt, faces.Fh, ledger)
    moving_b, finite, i_front, ratio = half_sources(h, hu, geom, phys, eff, work,
                                                    (t + half, t + dt, half), stays,
                                                    front_threshold, ledger)
    raining = eff.rain_on and t < eff.rain_t_end
    active = moving_a or moving_b or changed or raining or eff.external
    return dt, active, finite, i_front, ratio
