r"""Second order: MUSCL-Hancock in the metric form, sources Strang-split.

One step of length dt:

1. half the sources over [t, t + dt/2]: the rain (exact in time), then the
   Coulomb projection with dt/2 (both as in :mod:`shallow.kernel`);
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
here (``CFL_MAX``; steps that would exceed it are retaken shorter); any
clipping that remains is ledgered, as in first order.
"""
import numpy as np
from numba import njit

from . import kernel as kn
from . import ledger as L
from .riemann.faces import face_fluxes, largest
from .riemann.states import cell_state

CFL_MAX = 0.5
LIMITERS = {"minmod": 0, "mc": 1}

JIT = dict(cache=True, error_model="numpy")


@njit(inline="always", **JIT)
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


@njit(**JIT)
def predicted_faces(h, hu, u, area, inv_volume, dt, gK, sqrt_gK, h_dry, limiter, left_open,
                    right_open, hm, hum, um, sqm, hp, hup, up, sqp, h_half):
    """Face states at t + dt/2 of every cell: minus (left) side hm, hum, um,
    sqm and plus (right) side hp, hup, up, sqp; h_half: the predicted cell
    average depth (written as selections so the loop vectorises)."""
    n = h.size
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


@njit(**JIT)
def conservative_update(h, hu, h_half, area, inv_volume, dt, gK, Fh, Fhu, held):
    """h, hu += flux divergence, hoop pressure at the half step; returns
    (changed, negative)."""
    changed = False
    negative = False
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


@njit(**JIT)
def _sources(h, hu, u, sq, volume, inv_width, dt, t0, t1, g, gK, sqrt_gK, h_dry, friction,
             mu, rain_on, rain_t_end, rain_weight, rain_lo, rain_hi, front_threshold, ledger,
             scratch_a, scratch_b, stays, Fh):
    """Rain over [t0, t1], dry rule, Coulomb projection over dt; refresh states
    (``stays``, ``Fh``: the static cells, as in kernel._friction_and_states)."""
    changed = False
    if rain_on and t0 < rain_t_end:
        b = min(t1, rain_t_end)
        depth = 0.5 * g * (b * b - t0 * t0)
        if depth > 0.0:
            changed = kn._rain(h, hu, volume, gK, h_dry, depth, rain_weight, rain_lo, rain_hi,
                               ledger)
    moving, finite, i_front = kn._friction_and_states(h, hu, u, sq, volume, inv_width, dt, g,
                                                      sqrt_gK, h_dry, friction, mu,
                                                      front_threshold, scratch_a, scratch_b,
                                                      stays, Fh)
    if friction:
        ledger[L.D_FRICTION] += kn.total(scratch_a)
    return moving or changed, finite, i_front, largest(scratch_b)


@njit(**JIT)
def advance(h, hu, area, volume, cfl_width, centres, dx, t, t_stop, cfl, dt_fixed,
            gK, g, solver_id, h_dry, left_open, right_open, friction, mu,
            rain_on, rain_radius_weight, rain_t_end, external, src_h, src_hu,
            front_threshold, check_front, stop_at_rest, max_steps,
            sample_every, next_sample, sample_t, sample_front, n_samples,
            ledger, counters, front_state, limiter):
    """Run MUSCL-Hancock steps; arguments and returns as :func:`shallow.kernel.advance`,
    plus ``limiter`` (see LIMITERS). An external (manufactured) source is
    added after the update with the rates the caller evaluated at the start
    of the step, so it is first order in time."""
    n = h.size
    sqrt_gK = np.sqrt(gK)
    u = np.empty(n)
    sq = np.empty(n)
    kn.cell_states(h, hu, h_dry, sqrt_gK, u, sq)
    Fh = np.empty(n + 1)
    Fhu = np.empty(n + 1)
    held = np.empty(n + 1, dtype=np.bool_)
    ratio_scratch = np.empty(n + 1)
    hm = np.empty(n)
    hum = np.empty(n)
    um = np.empty(n)
    sqm = np.empty(n)
    hp = np.empty(n)
    hup = np.empty(n)
    up = np.empty(n)
    sqp = np.empty(n)
    irregular = np.empty(n + 1, dtype=np.bool_)
    h_half = np.empty(n)
    h_old = np.empty(n)
    hu_old = np.empty(n)
    ledger_old = np.empty(ledger.size)
    scratch_a = np.empty(n)
    scratch_b = np.empty(n)
    stays = np.empty(n, dtype=np.bool_)
    none_stay = np.zeros(n, dtype=np.bool_)     # the first half step has no static cells
    inv_face_width = kn.face_inverse_widths(cfl_width)
    inv_width = 1.0 / cfl_width
    inv_volume = 1.0 / volume
    rain_lo, rain_hi = kn.rain_cells(rain_radius_weight)
    hold_slope = mu * dx / (gK / g) if friction else -1.0
    cratio = kn.largest_speed_ratio(u, sq, inv_width, sqrt_gK)
    taken = 0
    status = kn.REACHED_T_STOP
    while True:
        if t >= t_stop:
            status = kn.REACHED_T_STOP
            break
        if taken >= max_steps:
            status = kn.MAX_STEPS
            break
        if n_samples >= sample_t.size:
            status = kn.SAMPLES_FULL
            break
        dt = cfl / cratio
        if dt_fixed > 0.0:
            if dt_fixed <= dt:
                dt = dt_fixed
            else:
                counters[1] += 1
        if dt > t_stop - t:
            dt = t_stop - t
        h_old[:] = h
        hu_old[:] = hu
        ledger_old[:] = ledger
        while True:
            half = 0.5 * dt
            moving_a, finite, _, _ = _sources(
                h, hu, u, sq, volume, inv_width, half, t, t + half, g, gK, sqrt_gK, h_dry,
                friction, mu, rain_on, rain_t_end, rain_radius_weight, rain_lo, rain_hi,
                front_threshold, ledger, scratch_a, scratch_b, none_stay, Fh)
            predicted_faces(h, hu, u, area, inv_volume, dt, gK, sqrt_gK, h_dry, limiter,
                            left_open, right_open, hm, hum, um, sqm, hp, hup, up, sqp, h_half)
            ratio, fb = face_fluxes(h, hu, hp, hup, up, sqp, hm, hum, um, sqm, inv_face_width,
                                    solver_id, gK, sqrt_gK, h_dry, left_open, right_open,
                                    hold_slope, Fh, Fhu, held, ratio_scratch, irregular)
            courant = ratio * dt
            if courant <= CFL_MAX * (1.0 + 1e-12) or not (courant == courant):
                break
            h[:] = h_old
            hu[:] = hu_old
            ledger[:] = ledger_old
            kn.cell_states(h, hu, h_dry, sqrt_gK, u, sq)
            dt = dt * min(cfl, CFL_MAX) / courant
            counters[2] += 1
        ledger[L.FALLBACKS] += fb
        if friction and not external:
            kn._settle(h, hu, area, inv_volume, dt, half, gK, mu * g, Fh, Fhu, held, 0.0,
                       rain_radius_weight, stays, False)
        else:
            stays[:] = False
        changed, negative = conservative_update(h, hu, h_half, area, inv_volume, dt, gK,
                                                Fh, Fhu, held)
        if external:
            for i in range(n):
                h[i] += dt * src_h[i]
                hu[i] += dt * src_hu[i]
                scratch_a[i] = volume[i] * dt * src_h[i]
            ledger[L.SOURCE_VOLUME] += kn.total(scratch_a)
            changed = True
            negative = False
            for i in range(n):
                negative |= h[i] < 0.0
        if negative:
            ledger[L.CLIPPED] += kn._clip(h, volume)
        kn.outflow(h, hu, area, dt, gK, h_dry, left_open, right_open, Fh, ledger)
        moving_b, finite, i_front, cratio = _sources(
            h, hu, u, sq, volume, inv_width, half, t + half, t + dt, g, gK, sqrt_gK, h_dry,
            friction, mu, rain_on, rain_t_end, rain_radius_weight, rain_lo, rain_hi,
            front_threshold, ledger, scratch_a, scratch_b, stays, Fh)
        moving = moving_a or moving_b or changed
        raining = rain_on and t < rain_t_end
        t_start = t
        t = t + dt
        taken += 1
        status, n_samples, next_sample = kn.after_step(
            h, centres, dx, t, t_start, i_front, finite, moving or raining or external,
            front_threshold, check_front, stop_at_rest, sample_every, next_sample,
            sample_t, sample_front, n_samples, counters, front_state)
        if status != kn.CONTINUE:
            break
    return status, t, n_samples, next_sample
