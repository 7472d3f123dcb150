r"""The compiled time loop: first-order Godunov in the metric form.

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

The loop runs entirely in compiled code; Python only sets it up.
"""
import numpy as np
from numba import njit

from . import ledger as L
from .riemann.hlle import hlle_flux
from .riemann.roe import roe_flux

# status codes returned by advance
REACHED_T_STOP = 0
AT_REST = 1
FRONT_AT_BOUNDARY = 2
NON_FINITE = 3
MAX_STEPS = 4
SAMPLES_FULL = 5

CFL_MAX = 1.0   # a step whose face Courant number exceeds this is retaken


@njit(cache=True, inline="always")
def face_flux(solver_id, hL, huL, hR, huR, gK, h_dry):
    """Dispatch to the registered Riemann solver (see shallow.riemann)."""
    if solver_id == 0:
        return roe_flux(hL, huL, hR, huR, gK, h_dry, True)
    if solver_id == 1:
        return roe_flux(hL, huL, hR, huR, gK, h_dry, False)
    Fh, Fhu, smax = hlle_flux(hL, huL, hR, huR, gK, h_dry)
    return Fh, Fhu, smax, 0


@njit(cache=True, inline="always")
def ghost(h, hu, is_open):
    """Ghost state beyond a boundary: copied (open) or mirrored (wall/symmetry)."""
    if is_open:
        return h, hu
    return h, -hu


@njit(cache=True)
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


@njit(cache=True)
def front_position(h, centres, dx, i_front, threshold):
    """Outermost point where h exceeds ``threshold``, linearly interpolated.

    ``i_front`` is the last cell with h > threshold (-1 if none). The front
    lies between that cell's centre and the next one, where the linear
    interpolant of h crosses the threshold.
    """
    if i_front < 0:
        return centres[0] - 0.5 * dx
    if i_front >= h.size - 1:
        return centres[h.size - 1] + 0.5 * dx
    hi = h[i_front]
    hn = h[i_front + 1]
    return centres[i_front] + dx * (hi - threshold) / (hi - hn)


@njit(cache=True)
def step(h, hu, area, volume, cfl_width, dx, dt, gK, g, solver_id, h_dry,
         left_open, right_open, friction, mu, rain_depth, rain_weight,
         external, src_h, src_hu, front_threshold, out):
    """Advance (h, hu) in place by one step of length dt.

    Parameters
    ----------
    h, hu : ndarray (N,)
        Cell averages, overwritten.
    area : ndarray (N+1,)   face areas r^k
    volume, cfl_width : ndarray (N,)
    dx : float              cell width (uniform grid)
    dt, gK, g : float       step, K g, gravity
    solver_id : int         see shallow.riemann.SOLVERS
    h_dry : float           dry tolerance
    left_open, right_open : bool
    friction : bool, mu : float
    rain_depth : float      rained depth per unit area during this step
    rain_weight : ndarray (N,) fraction of each cell under the rain
    external : bool, src_h, src_hu : ndarray (N,) external source rates
    front_threshold : float
    out : ndarray (ledger.SIZE,) increments of the ledger for this step (zeroed here)

    Returns
    -------
    moving : bool           anything changed (h) or moves (hu != 0)
    courant : float         largest face Courant number s dt / w
    i_front : int           last cell with h > front_threshold
    next_width_speed : float  min w/(|u|+c) of the new state
    finite : bool
    """
    n = h.size
    for k in range(out.size):
        out[k] = 0.0
    hold_slope = mu * dx / (gK / g) if friction else -1.0   # |dh| a face may hold
    moving = False
    finite = True
    courant = 0.0
    i_front = -1
    best = np.inf

    # face 0 (left boundary)
    hg, hug = ghost(h[0], hu[0], left_open)
    Fh_l, Fhu_l, smax, fb = face_flux(solver_id, hg, hug, h[0], hu[0], gK, h_dry)
    frozen_l = friction and hug == 0.0 and hu[0] == 0.0 and abs(h[0] - hg) <= hold_slope
    if frozen_l:
        Fh_l = 0.0
    c = smax * dt / cfl_width[0]
    if c > courant:
        courant = c
    out[L.FALLBACKS] += fb
    if left_open:
        out[L.MASS_OUT] -= dt * area[0] * Fh_l

    for i in range(n):
        hi = h[i]
        hui = hu[i]
        if i + 1 < n:
            hr = h[i + 1]
            hur = hu[i + 1]
            wr = cfl_width[i + 1]
        else:
            hr, hur = ghost(hi, hui, right_open)
            wr = cfl_width[i]
        Fh_r, Fhu_r, smax, fb = face_flux(solver_id, hi, hui, hr, hur, gK, h_dry)
        frozen_r = friction and hui == 0.0 and hur == 0.0 and abs(hr - hi) <= hold_slope
        if frozen_r:
            Fh_r = 0.0
        c = smax * dt / min(cfl_width[i], wr)
        if c > courant:
            courant = c
        out[L.FALLBACKS] += fb

        vol = volume[i]
        lam = dt / vol
        p = 0.5 * gK * hi * hi
        hn = hi - lam * (area[i + 1] * Fh_r - area[i] * Fh_l)
        push_r = 0.0 if frozen_r else area[i + 1] * (Fhu_r - p)
        push_l = 0.0 if frozen_l else area[i] * (Fhu_l - p)
        hun = hui - lam * (push_r - push_l)

        if external:
            hn += dt * src_h[i]
            hun += dt * src_hu[i]
            out[L.SOURCE_VOLUME] += vol * dt * src_h[i]
        if hn < 0.0:
            out[L.CLIPPED] -= vol * hn
            hn = 0.0
        if rain_depth > 0.0:
            dh = rain_weight[i] * rain_depth
            if dh > 0.0:
                out[L.E_RAIN] += vol * gK * (hn * dh + 0.5 * dh * dh)
                if hn > h_dry and hun != 0.0:
                    out[L.D_RAIN] += vol * 0.5 * hun * hun * (1.0 / hn - 1.0 / (hn + dh))
                out[L.RAIN_VOLUME] += vol * dh
                hn += dh
        if hn <= h_dry:
            hun = 0.0
        elif friction:
            cap = mu * g * hn * dt
            if abs(hun) <= cap:
                out[L.D_FRICTION] += vol * 0.5 * hun * hun / hn
                hun = 0.0
            else:
                slowed = hun - cap if hun > 0.0 else hun + cap
                out[L.D_FRICTION] += vol * 0.5 * (hun * hun - slowed * slowed) / hn
                hun = slowed

        if hun != 0.0 or hn != hi:
            moving = True
        if not (hn < np.inf and abs(hun) < np.inf):
            finite = False
        if hn > front_threshold:
            i_front = i
        if hn > 0.0:
            u = hun / hn if hn > h_dry else 0.0
            s = abs(u) + np.sqrt(gK * hn)
            w = cfl_width[i] / s
            if w < best:
                best = w
        h[i] = hn
        hu[i] = hun
        Fh_l = Fh_r
        Fhu_l = Fhu_r
        frozen_l = frozen_r

    if right_open:
        out[L.MASS_OUT] += dt * area[n] * Fh_l
        # energy leaving by the last face, upwind estimate from the last cell
        hb = h[n - 1]
        if hb > h_dry and Fh_l > 0.0:
            ub = hu[n - 1] / hb
            out[L.ENERGY_OUT] += dt * area[n] * Fh_l * (0.5 * ub * ub + gK * hb)
    return moving, courant, i_front, best, finite


@njit(cache=True)
def advance(h, hu, area, volume, cfl_width, centres, dx, t, t_stop, cfl, dt_fixed,
            gK, g, solver_id, h_dry, left_open, right_open, friction, mu,
            rain_on, rain_radius_weight, rain_t_end, external, src_h, src_hu,
            front_threshold, check_front, stop_at_rest, max_steps,
            sample_every, next_sample, sample_t, sample_front, n_samples,
            ledger, counters, front_state):
    """Run steps until t_stop, rest, a problem, or max_steps.

    Parameters (beyond those of :func:`step`)
    ----------
    t, t_stop : float
    cfl, dt_fixed : float   target Courant number; fixed step (<= 0: none)
    rain_on : bool, rain_t_end : float   rain falls while t < rain_t_end
    check_front : bool      stop with FRONT_AT_BOUNDARY if material nears the end
    stop_at_rest : bool
    sample_every, next_sample : float ; sample_t, sample_front : ndarray ; n_samples : int
        front recorded at every crossing of next_sample
    ledger : ndarray (ledger.SIZE,)    accumulated
    counters : int64 ndarray (4,)      steps, dt reductions, retakes, last i_front
    front_state : float ndarray (3,)   last front, time it last changed, rest time

    Returns
    -------
    status : int, t : float, n_samples : int, next_sample : float
    """
    n = h.size
    out = np.zeros(ledger.size)
    h_old = np.empty(n)
    hu_old = np.empty(n)
    width_speed = stable_width_over_speed(h, hu, cfl_width, gK, h_dry)
    taken = 0
    status = REACHED_T_STOP
    while True:
        if t >= t_stop:
            status = REACHED_T_STOP
            break
        if taken >= max_steps:
            status = MAX_STEPS
            break
        if n_samples >= sample_t.size:
            status = SAMPLES_FULL
            break
        dt = cfl * width_speed
        if dt_fixed > 0.0:
            if dt_fixed <= dt:
                dt = dt_fixed
            else:
                counters[1] += 1
        if dt > t_stop - t:
            dt = t_stop - t
        for i in range(n):
            h_old[i] = h[i]
            hu_old[i] = hu[i]
        while True:
            rain_depth = 0.0
            if rain_on and t < rain_t_end:
                a = t
                b = min(t + dt, rain_t_end)
                rain_depth = 0.5 * g * (b * b - a * a)
            moving, courant, i_front, width_speed, finite = step(
                h, hu, area, volume, cfl_width, dx, dt, gK, g, solver_id, h_dry,
                left_open, right_open, friction, mu, rain_depth, rain_radius_weight,
                external, src_h, src_hu, front_threshold, out)
            if courant <= CFL_MAX * (1.0 + 1e-12) or not finite:
                break
            for i in range(n):
                h[i] = h_old[i]
                hu[i] = hu_old[i]
            dt = dt * cfl / courant
            counters[2] += 1
        for k in range(ledger.size):
            ledger[k] += out[k]
        t_start = t
        t = t + dt
        taken += 1
        counters[0] += 1
        counters[3] = i_front
        if not finite:
            status = NON_FINITE
            break
        front = front_position(h, centres, dx, i_front, front_threshold)
        if front != front_state[0]:
            front_state[0] = front
            front_state[1] = t
        if t >= next_sample:
            sample_t[n_samples] = t
            sample_front[n_samples] = front
            n_samples += 1
            while next_sample <= t:
                next_sample += sample_every
        if check_front and i_front >= n - 2:
            status = FRONT_AT_BOUNDARY
            break
        if stop_at_rest and not moving and rain_depth == 0.0 and not external:
            front_state[2] = t_start
            status = AT_REST
            break
    return status, t, n_samples, next_sample
