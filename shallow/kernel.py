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

Layout of a step: :func:`fluxes` computes every face flux from the cell
states (u, sqrt(h) and c carried per cell, so each is computed once per step,
not at both faces; Roe's wet faces skip the HLLE formulas it needs only at
dry ones), then :func:`update` applies them with the sources and refreshes
the cell states for the next step. With friction, :func:`_settle` applies
the momentum update while it decides which cells stay at rest, and
:func:`_mass` then only moves mass. Every pass is a branch-free loop that
the compiler vectorises (the few irregular faces are redone by the full
Riemann solver; sums use interleaved accumulators), and the Courant number
is known before the update, so no step is ever computed twice. The loop runs
entirely in compiled code; Python only sets it up.

Caching: numba's on-disk cache (``cache=True``) is keyed by each function's
own source file, while a cached caller embeds its callees; ``shallow.jitcache``
clears the package's caches whenever any of its sources changes, so an edit
to ``shallow/riemann/*.py`` alone cannot leave the kernel running old fluxes.
"""
import numpy as np
from numba import njit

from . import ledger as L
from .riemann.faces import fluxes, largest
from .riemann.states import cell_state

# status codes returned by advance
REACHED_T_STOP = 0
AT_REST = 1
FRONT_AT_BOUNDARY = 2
NON_FINITE = 3
MAX_STEPS = 4
SAMPLES_FULL = 5
CONTINUE = -1   # internal: after_step found nothing to stop for

CFL_MAX = 1.0   # a step whose face Courant number would exceed this is shortened

JIT = dict(cache=True, error_model="numpy")


@njit(**JIT)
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


@njit(**JIT)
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


@njit(**JIT)
def face_inverse_widths(cfl_width):
    """1 / (narrower adjacent cell width) at each of the N+1 faces."""
    n = cfl_width.size
    out = np.empty(n + 1)
    out[0] = 1.0 / cfl_width[0]
    out[n] = 1.0 / cfl_width[n - 1]
    for j in range(1, n):
        out[j] = 1.0 / min(cfl_width[j - 1], cfl_width[j])
    return out


@njit(**JIT)
def cell_states(h, hu, h_dry, sqrt_gK, u, sq):
    """Fill u and sqrt(h) of every cell (see shallow.riemann.states.cell_state)."""
    for i in range(h.size):
        ui, sqi, _ = cell_state(h[i], hu[i], h_dry, sqrt_gK)
        u[i] = ui
        sq[i] = sqi


@njit(**JIT)
def _settle(h, hu, area, inv_volume, dt, dt_cap, gK, mu_g, Fh, Fhu, held, rain_depth,
            rain_weight, stays, apply_momentum):
    """With friction: no mass crosses a face whose two cells are at rest and stay so.

    A cell at rest whose explicit momentum increment over dt (the first-order
    metric form, as in :func:`_hyperbolic`) is within the friction it can
    mobilise over ``dt_cap`` (mu g h dt_cap, h including this step's rain)
    stays at rest (``stays``). Where both cells of a face stay, the upwind
    mass flux -- a pure numerical diffusion between still cells -- is set to
    zero, so nothing creeps where nothing moves (a face steeper than mu/K
    whose push is shared by two cells may be such a face). A cell that stays
    and then has no mass flux at either face is *static*: it does no friction
    work (see :func:`_friction_and_states`).

    ``apply_momentum``: also add that increment to hu (the first-order
    update, which then needs only :func:`_mass`); MUSCL-Hancock passes False
    and makes its own update.
    """
    n = h.size
    # two branch-free passes (each vectorises): who stays, then the no-flux faces
    if apply_momentum:
        for i in range(n):
            hi = h[i]
            hui = hu[i]
            increment = _momentum_increment(hi, dt * inv_volume[i], gK, area[i], area[i + 1],
                                            Fhu[i], Fhu[i + 1], held[i], held[i + 1])
            stays[i] = _stays(hui, increment, hi, rain_weight[i] * rain_depth, mu_g, dt_cap)
            hu[i] = hui - increment
    else:
        for i in range(n):
            hi = h[i]
            increment = _momentum_increment(hi, dt * inv_volume[i], gK, area[i], area[i + 1],
                                            Fhu[i], Fhu[i + 1], held[i], held[i + 1])
            stays[i] = _stays(hu[i], increment, hi, rain_weight[i] * rain_depth, mu_g, dt_cap)
    for j in range(1, n):
        Fh[j] = 0.0 if (stays[j - 1] & stays[j]) else Fh[j]


@njit(inline="always", **JIT)
def _momentum_increment(hi, lam, gK, a_l, a_r, Fhu_l, Fhu_r, held_l, held_r):
    """lam [A (F^hu - P)] across a cell of depth hi, lam = dt/V (P = K g hi^2/2;
    held faces push nothing). Scalars only, so that loops calling it vectorise."""
    p = 0.5 * gK * hi * hi
    push_r = 0.0 if held_r else a_r * (Fhu_r - p)
    push_l = 0.0 if held_l else a_l * (Fhu_l - p)
    return lam * (push_r - push_l)


@njit(inline="always", **JIT)
def _stays(hu, increment, h, rained, mu_g, dt_cap):
    """A cell at rest that friction holds at rest over dt_cap."""
    return (hu == 0.0) & (abs(increment) <= mu_g * (h + rained) * dt_cap)


@njit(**JIT)
def _hyperbolic(h, hu, area, inv_volume, dt, gK, Fh, Fhu, held, external, src_h, src_hu):
    """h, hu += the flux divergence (metric form) and any external source, in
    place; returns (changed, negative): some h changed, some h < 0."""
    n = h.size
    changed = False
    negative = False
    for i in range(n):
        hi = h[i]
        lam = dt * inv_volume[i]
        hn = hi - lam * (area[i + 1] * Fh[i + 1] - area[i] * Fh[i])
        hun = hu[i] - _momentum_increment(hi, lam, gK, area[i], area[i + 1], Fhu[i], Fhu[i + 1],
                                          held[i], held[i + 1])
        if external:
            hn += dt * src_h[i]
            hun += dt * src_hu[i]
        changed |= hn != hi
        negative |= hn < 0.0
        h[i] = hn
        hu[i] = hun
    return changed, negative


@njit(**JIT)
def _mass(h, area, inv_volume, dt, Fh):
    """h += the mass flux divergence, in place (after :func:`_settle` has
    updated hu); returns (changed, negative) as :func:`_hyperbolic`."""
    changed = False
    negative = False
    for i in range(h.size):
        hi = h[i]
        hn = hi - dt * inv_volume[i] * (area[i + 1] * Fh[i + 1] - area[i] * Fh[i])
        changed |= hn != hi
        negative |= hn < 0.0
        h[i] = hn
    return changed, negative


@njit(**JIT)
def _clip(h, volume):
    """Raise negative depths to 0; returns the volume added (ledgered)."""
    added = 0.0
    for i in range(h.size):
        if h[i] < 0.0:
            added -= volume[i] * h[i]
            h[i] = 0.0
    return added


@njit(**JIT)
def _rain(h, hu, volume, gK, h_dry, rain_depth, rain_weight, lo, hi, out):
    """Add the rained depth with zero momentum on cells lo..hi-1; book E_q, D_q.

    Returns True if any depth changed."""
    e_rain = 0.0
    d_rain = 0.0
    rain_volume = 0.0
    for i in range(lo, hi):
        dh = rain_weight[i] * rain_depth
        if dh > 0.0:
            hn = h[i]
            hun = hu[i]
            vol = volume[i]
            e_rain += vol * gK * (hn * dh + 0.5 * dh * dh)
            if hn > h_dry and hun != 0.0:
                d_rain += vol * 0.5 * hun * hun * (1.0 / hn - 1.0 / (hn + dh))
            rain_volume += vol * dh
            h[i] = hn + dh
    out[L.E_RAIN] += e_rain
    out[L.D_RAIN] += d_rain
    out[L.RAIN_VOLUME] += rain_volume
    return rain_volume > 0.0


@njit(**JIT)
def _friction_and_states(h, hu, u, sq, volume, inv_width, dt, g, sqrt_gK, h_dry, friction, mu,
                         front_threshold, energy, speed, stays, Fh):
    """Dry cells lose their momentum, the Coulomb projection (if ``friction``),
    then the cell states u, sqrt(h) for the next step.

    ``energy[i]`` receives the kinetic energy the projection removed from cell
    i, ``speed[i]`` its (|u| + c) / w. A static cell (it ``stays`` at rest
    and no mass crosses either face, ``Fh`` = 0 there; see :func:`_settle`)
    that the projection keeps at rest has not moved: static friction does no
    work, so nothing is booked for it.
    Returns (moving, finite, i_front).
    """
    n = h.size
    moving = False
    finite = True
    i_front = -1
    mu_g = mu * g
    for i in range(n):
        hn = h[i]
        hun = hu[i]
        wet = hn > h_dry
        inv_h = 1.0 / hn
        lost = 0.0
        if friction:
            cap = mu_g * hn * dt
            slowed = hun - cap if hun > 0.0 else hun + cap
            slowed = 0.0 if abs(hun) <= cap else slowed
            lost = 0.5 * (hun * hun - slowed * slowed) * inv_h
            static = stays[i] & (Fh[i] == 0.0) & (Fh[i + 1] == 0.0)
            lost = 0.0 if (static & (slowed == 0.0)) else lost
            hun = slowed
        hun = hun if wet else 0.0
        energy[i] = volume[i] * lost if wet else 0.0
        ui = hun * inv_h if wet else 0.0
        sqi = np.sqrt(hn)
        speed[i] = (abs(ui) + sqrt_gK * sqi) * inv_width[i]
        moving |= hun != 0.0
        finite &= (hn < np.inf) & (abs(hun) < np.inf)
        i_front = i if hn > front_threshold else i_front
        hu[i] = hun
        u[i] = ui
        sq[i] = sqi
    return moving, finite, i_front


@njit(**JIT)
def total(values):
    """Sum with four interleaved accumulators (so the loop vectorises)."""
    n = values.size
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    s3 = 0.0
    m = n - n % 4
    for i in range(0, m, 4):
        s0 += values[i]
        s1 += values[i + 1]
        s2 += values[i + 2]
        s3 += values[i + 3]
    for i in range(m, n):
        s0 += values[i]
    return (s0 + s1) + (s2 + s3)


@njit(**JIT)
def update(h, hu, u, sq, area, volume, inv_volume, inv_width, dt, gK, g, sqrt_gK, h_dry,
           Fh, Fhu, held, friction, mu, rain_depth, rain_weight, rain_lo, rain_hi,
           external, src_h, src_hu, front_threshold, out, scratch_a, scratch_b, stays):
    """Apply the fluxes and the sources over dt; refresh u and sqrt(h).

    Per cell, in this order: flux divergence, external source, clipping of a
    negative depth (ledgered; should never happen), rain on cells
    rain_lo..rain_hi-1, zero momentum where dry, the Coulomb projection.
    ``scratch_a``, ``scratch_b`` are work arrays of N values, ``stays`` a
    boolean work array of N (see :func:`_settle`).

    Returns
    -------
    moving : bool           anything changed (h) or moves (hu != 0)
    i_front : int           last cell with h > front_threshold
    ratio : float           max (|u| + c) / w of the new state (next dt = cfl / ratio)
    finite : bool
    """
    if friction and not external:
        _settle(h, hu, area, inv_volume, dt, dt, gK, mu * g, Fh, Fhu, held, rain_depth,
                rain_weight, stays, True)
        changed, negative = _mass(h, area, inv_volume, dt, Fh)
    else:
        stays[:] = False
        changed, negative = _hyperbolic(h, hu, area, inv_volume, dt, gK, Fh, Fhu, held,
                                        external, src_h, src_hu)
    if external:
        for i in range(h.size):
            scratch_a[i] = volume[i] * dt * src_h[i]
        out[L.SOURCE_VOLUME] += total(scratch_a)
    if negative:
        out[L.CLIPPED] += _clip(h, volume)
    if rain_depth > 0.0:
        changed |= _rain(h, hu, volume, gK, h_dry, rain_depth, rain_weight, rain_lo, rain_hi,
                         out)
    moving, finite, i_front = _friction_and_states(
        h, hu, u, sq, volume, inv_width, dt, g, sqrt_gK, h_dry, friction, mu,
        front_threshold, scratch_a, scratch_b, stays, Fh)
    if friction:
        out[L.D_FRICTION] += total(scratch_a)
    return moving or changed, i_front, largest(scratch_b), finite


@njit(**JIT)
def rain_cells(rain_weight):
    """(lo, hi): the cells lo..hi-1 span all those with rain_weight > 0."""
    lo = 0
    hi = 0
    for i in range(rain_weight.size):
        if rain_weight[i] > 0.0:
            if hi == 0:
                lo = i
            hi = i + 1
    return lo, hi


@njit(**JIT)
def outflow(h, hu, area, dt, gK, h_dry, left_open, right_open, Fh, out):
    """Ledger the mass and energy crossing open boundaries (out counted positive).

    The energy flux is estimated upwind-style as F_h (u^2/2 + K g h) from the
    boundary cell's new state, at either open end and in either direction.
    """
    n = h.size
    if left_open:
        out[L.MASS_OUT] -= dt * area[0] * Fh[0]
        hb = h[0]
        if hb > h_dry:
            ub = hu[0] / hb
            out[L.ENERGY_OUT] -= dt * area[0] * Fh[0] * (0.5 * ub * ub + gK * hb)
    if right_open:
        out[L.MASS_OUT] += dt * area[n] * Fh[n]
        hb = h[n - 1]
        if hb > h_dry:
            ub = hu[n - 1] / hb
            out[L.ENERGY_OUT] += dt * area[n] * Fh[n] * (0.5 * ub * ub + gK * hb)


@njit(**JIT)
def largest_speed_ratio(u, sq, inv_width, sqrt_gK):
    """max_i (|u_i| + c_i) / w_i (0 if everything is still and dry)."""
    ratio = 0.0
    for i in range(u.size):
        s = (abs(u[i]) + sqrt_gK * sq[i]) * inv_width[i]
        if s > ratio:
            ratio = s
    return ratio


@njit(**JIT)
def step(h, hu, area, volume, cfl_width, dx, dt, gK, g, solver_id, h_dry,
         left_open, right_open, friction, mu, rain_depth, rain_weight,
         external, src_h, src_hu, front_threshold, out):
    """Advance (h, hu) in place by one step of length dt (a stand-alone step).

    :func:`advance` runs the same passes (:func:`fluxes`, :func:`update`,
    :func:`outflow`) without the set-up done here on every call.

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
    sqrt_gK = np.sqrt(gK)
    u = np.empty(n)
    sq = np.empty(n)
    cell_states(h, hu, h_dry, sqrt_gK, u, sq)
    Fh = np.empty(n + 1)
    Fhu = np.empty(n + 1)
    held = np.empty(n + 1, dtype=np.bool_)
    ratio_scratch = np.empty(n + 1)
    irregular = np.empty(n + 1, dtype=np.bool_)
    hold_slope = mu * dx / (gK / g) if friction else -1.0
    ratio, fb = fluxes(h, hu, u, sq, face_inverse_widths(cfl_width), solver_id, gK, sqrt_gK,
                       h_dry, left_open, right_open, hold_slope, Fh, Fhu, held,
                       ratio_scratch, irregular)
    out[L.FALLBACKS] += fb
    lo, hi = rain_cells(rain_weight)
    moving, i_front, cratio, finite = update(
        h, hu, u, sq, area, volume, 1.0 / volume, 1.0 / cfl_width, dt, gK, g, sqrt_gK, h_dry,
        Fh, Fhu, held, friction, mu, rain_depth, rain_weight, lo, hi, external, src_h, src_hu,
        front_threshold, out, np.empty(n), np.empty(n), np.empty(n, dtype=np.bool_))
    outflow(h, hu, area, dt, gK, h_dry, left_open, right_open, Fh, out)
    return moving, ratio * dt, i_front, 1.0 / cratio, finite


@njit(**JIT)
def after_step(h, centres, dx, t, t_start, i_front, finite, active, front_threshold,
               check_front, stop_at_rest, sample_every, next_sample, sample_t, sample_front,
               n_samples, counters, front_state):
    """Bookkeeping after an accepted step (shared by every scheme's loop).

    Counts the step, follows the front (``front_state``: last front, time it
    last changed, rest time), records it at each crossing of ``next_sample``,
    and decides whether to stop: non-finite state, material at the outer
    boundary (``check_front``), or rest -- a step in which nothing was
    ``active`` (no depth changed, nothing moves, no rain fell, no source).

    Returns (status or CONTINUE, n_samples, next_sample).
    """
    counters[0] += 1
    counters[3] = i_front
    if not finite:
        return NON_FINITE, n_samples, next_sample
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
    if check_front and i_front >= h.size - 2:
        return FRONT_AT_BOUNDARY, n_samples, next_sample
    if stop_at_rest and not active:
        front_state[2] = t_start
        return AT_REST, n_samples, next_sample
    return CONTINUE, n_samples, next_sample


@njit(**JIT)
def advance(h, hu, area, volume, cfl_width, centres, dx, t, t_stop, cfl, dt_fixed,
            gK, g, solver_id, h_dry, left_open, right_open, friction, mu,
            rain_on, rain_radius_weight, rain_t_end, external, src_h, src_hu,
            front_threshold, check_front, stop_at_rest, max_steps,
            sample_every, next_sample, sample_t, sample_front, n_samples,
            ledger, counters, front_state):
    """Run steps until t_stop, rest, a problem, or max_steps.

    Each step computes all face fluxes first (they depend on the state only),
    so the face Courant number is known before anything is updated: a step
    that would exceed CFL_MAX is shortened up front, and no copy of the state
    is ever needed to retake it.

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
    counters : int64 ndarray (4,)      steps, dt reductions, shortened steps, last i_front
    front_state : float ndarray (3,)   last front, time it last changed, rest time

    Returns
    -------
    status : int, t : float, n_samples : int, next_sample : float
    """
    n = h.size
    sqrt_gK = np.sqrt(gK)
    u = np.empty(n)
    sq = np.empty(n)
    cell_states(h, hu, h_dry, sqrt_gK, u, sq)
    Fh = np.empty(n + 1)
    Fhu = np.empty(n + 1)
    held = np.empty(n + 1, dtype=np.bool_)
    ratio_scratch = np.empty(n + 1)
    irregular = np.empty(n + 1, dtype=np.bool_)
    inv_face_width = face_inverse_widths(cfl_width)
    inv_width = 1.0 / cfl_width
    inv_volume = 1.0 / volume
    scratch_a = np.empty(n)
    scratch_b = np.empty(n)
    stays = np.empty(n, dtype=np.bool_)
    rain_lo, rain_hi = rain_cells(rain_radius_weight)
    hold_slope = mu * dx / (gK / g) if friction else -1.0
    cratio = largest_speed_ratio(u, sq, inv_width, sqrt_gK)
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
        ratio, fb = fluxes(h, hu, u, sq, inv_face_width, solver_id, gK, sqrt_gK, h_dry,
                           left_open, right_open, hold_slope, Fh, Fhu, held,
                           ratio_scratch, irregular)
        dt = cfl / cratio
        if dt_fixed > 0.0:
            if dt_fixed <= dt:
                dt = dt_fixed
            else:
                counters[1] += 1
        if dt > t_stop - t:
            dt = t_stop - t
        courant = ratio * dt
        if courant > CFL_MAX * (1.0 + 1e-12):
            dt = dt * cfl / courant
            counters[2] += 1
        rain_depth = 0.0
        if rain_on and t < rain_t_end:
            a = t
            b = min(t + dt, rain_t_end)
            rain_depth = 0.5 * g * (b * b - a * a)
        ledger[L.FALLBACKS] += fb
        moving, i_front, cratio, finite = update(
            h, hu, u, sq, area, volume, inv_volume, inv_width, dt, gK, g, sqrt_gK, h_dry,
            Fh, Fhu, held, friction, mu, rain_depth, rain_radius_weight, rain_lo, rain_hi,
            external, src_h, src_hu, front_threshold, ledger, scratch_a, scratch_b, stays)
        outflow(h, hu, area, dt, gK, h_dry, left_open, right_open, Fh, ledger)
        t_start = t
        t = t + dt
        taken += 1
        status, n_samples, next_sample = after_step(
            h, centres, dx, t, t_start, i_front, finite, moving or rain_depth > 0.0 or external,
            front_threshold, check_front, stop_at_rest, sample_every, next_sample,
            sample_t, sample_front, n_samples, counters, front_state)
        if status != CONTINUE:
            break
    return status, t, n_samples, next_sample
