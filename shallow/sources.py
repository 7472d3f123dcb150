r"""The compiled effects: rain, the friction laws (with held faces), clipping, external source.

Each effect a scene lists (:mod:`shallow.effects`) is one small compiled piece
with this contract: it reads the records of :mod:`shallow.records`, changes
(h, hu) in place over a time interval it is given, books what it adds or
removes in the ledger (:mod:`shallow.ledger`, named slots), and returns
whether it changed anything. The schemes call them; an effect the scene does
not list is never called (its switch in :class:`~shallow.records.EffectParams`
is off).

* Rain, :func:`rained_depth` and :func:`rain`: over :math:`[t_0, t_1]` the
  exact depth :math:`\int q\,dt = \tfrac12 g (t_1^2 - t_0^2)` (t_1 cut at
  t_f) times each cell's fraction under the rain, with zero momentum;
  books :math:`E_q` (potential energy brought) and :math:`D_q` (kinetic
  energy lost mixing still rain into the flow).
* Coulomb friction on a flat bed (the paper's), :func:`friction_and_states`:
  the exact stopping projection over dt (:func:`projected`): if
  :math:`|hu| \le \mu g_n h\,\Delta t` then :math:`hu = 0`, else :math:`hu`
  moves toward 0 by :math:`\mu g_n h \Delta t`; books :math:`D_\mu`. Dry cells
  (h <= h_dry) lose their momentum. A branch-free loop.
* A slope or another law, :func:`driven_and_states` (the same per-cell pieces,
  :func:`projected`, :func:`friction_loss`, :func:`store_cell`): the slope's
  pull :math:`g_t h \Delta t` first (its work booked as :math:`W_g`), then a
  static cap -- :math:`\mu` (Coulomb), :math:`\mu_s` (:math:`\mu(I)`),
  :math:`\mu_{start}(h)` (:math:`\mu(h, Fr)`, :func:`pouliquen_cap`) -- and
  above it the implicit solve of :math:`|q| + \mu(\cdot)\, g_n h \Delta t = |q^*|`
  by one safeguarded Newton (:func:`implicit_momentum`; the laws' brackets in
  :func:`inertial_momentum`, :func:`pouliquen_momentum`).
* Static deposits, :func:`settle`: a cell at rest whose explicit momentum
  increment (with the slope's pull) is within the friction it can mobilise
  (:math:`\mu_{start}(h)` per cell for :math:`\mu(h, Fr)`) stays at rest, and no
  mass crosses a face between two such cells (see the held faces of
  :mod:`shallow.riemann.faces`). A static cell does no friction work.
* :func:`clip`: negative depths (should never happen) raised to 0, the
  volume added booked.
* External source: :func:`source_volume` books the volume a prescribed
  source adds; the schemes add :math:`\Delta t\,(s_h, s_{hu})` themselves
  (first order inside its update loop, MUSCL after the update).
"""
import numpy as np

from . import ledger as L
from .compiled import JIT, PASS, compiled
from .passes import total
from .records import COULOMB, INERTIAL, POULIQUEN


@compiled(forceinline=True, **JIT)
def momentum_increment(hi, lam, gK, areas, fluxes, held):
    """lam [A (F^hu - P)] across a cell of depth hi, lam = dt/V (P = K g hi^2/2;
    held faces push nothing). ``areas``, ``fluxes``, ``held``: (left, right) face
    values. Scalars only, so that loops calling it vectorise."""
    a_l, a_r = areas
    Fhu_l, Fhu_r = fluxes
    held_l, held_r = held
    p = 0.5 * gK * hi * hi
    push_r = 0.0 if held_r else a_r * (Fhu_r - p)
    push_l = 0.0 if held_l else a_l * (Fhu_l - p)
    return lam * (push_r - push_l)


@compiled(forceinline=True, **JIT)
def stays_at_rest(hu, increment, h, rained, mu_g, dt_cap):
    """A cell at rest that friction holds at rest over dt_cap."""
    return (hu == 0.0) & (abs(increment) <= mu_g * (h + rained) * dt_cap)


@compiled(**PASS)
def settle(h, hu, geom, phys, eff, faces, stays, steps, rain_depth, apply_momentum):
    """With friction: no mass crosses a face whose two cells are at rest and stay so.

    A cell at rest whose explicit momentum increment over dt (the first-order
    metric form) is within the friction it can mobilise over dt_cap
    (mu g h dt_cap, h including this step's rain, ``rain_depth`` per unit
    area; mu_start(h) for :class:`~shallow.effects.PouliquenFriction`) stays at
    rest (``stays``). Where both cells of a face stay, the
    upwind mass flux ``faces.Fh`` -- a pure numerical diffusion between still
    cells -- is set to zero, so nothing creeps where nothing moves (a face
    steeper than mu/K whose push is shared by two cells may be such a face).
    A cell that stays and then has no mass flux at either face is *static*:
    it does no friction work (see :func:`friction_and_states`).

    ``steps`` = (dt, dt_cap). ``apply_momentum``: also add that increment to
    hu (the first-order update, which then moves only mass); MUSCL-Hancock
    passes False and makes its own update.
    """
    dt, dt_cap = steps
    n = h.size
    area = geom.area
    inv_volume = geom.inv_volume
    rain_weight = eff.rain_weight
    gK = phys.gK
    mu_g = eff.mu * phys.g_n
    # the slope's pull, per unit depth (0 if flat), over the friction's last interval dt_cap:
    # the whole step at first order, its second half in MUSCL-Hancock (whose first half
    # pulls and holds on its own)
    drive_dt = eff.drive * dt_cap
    Fh = faces.Fh
    Fhu = faces.Fhu
    held = faces.held
    # two branch-free passes (each vectorises): who stays, then the no-flux faces
    if eff.law == POULIQUEN:
        # mu(h, Fr): the friction at rest depends on the depth, mu_start(h) per cell
        g_n = phys.g_n
        pf = eff.pf
        for i in range(n):
            hi = h[i]
            increment = momentum_increment(hi, dt * inv_volume[i], gK, (area[i], area[i + 1]),
                                           (Fhu[i], Fhu[i + 1]), (held[i], held[i + 1]))
            rained = rain_weight[i] * rain_depth
            stays[i] = stays_at_rest(hu[i], increment - drive_dt * hi, hi, rained,
                                     pouliquen_start(hi + rained, pf) * g_n, dt_cap)
            if apply_momentum:
                hu[i] = hu[i] - increment
    elif apply_momentum:
        for i in range(n):
            hi = h[i]
            hui = hu[i]
            increment = momentum_increment(hi, dt * inv_volume[i], gK, (area[i], area[i + 1]),
                                           (Fhu[i], Fhu[i + 1]), (held[i], held[i + 1]))
            stays[i] = stays_at_rest(hui, increment - drive_dt * hi, hi,
                                     rain_weight[i] * rain_depth, mu_g, dt_cap)
            hu[i] = hui - increment
    else:
        for i in range(n):
            hi = h[i]
            increment = momentum_increment(hi, dt * inv_volume[i], gK, (area[i], area[i + 1]),
                                           (Fhu[i], Fhu[i + 1]), (held[i], held[i + 1]))
            stays[i] = stays_at_rest(hu[i], increment - drive_dt * hi, hi,
                                     rain_weight[i] * rain_depth, mu_g, dt_cap)
    for j in range(1, n):
        Fh[j] = 0.0 if (stays[j - 1] & stays[j]) else Fh[j]


@compiled(**PASS)
def clip(h, volume):
    """Raise negative depths to 0; returns the volume added (ledgered)."""
    added = 0.0
    for i in range(h.size):
        if h[i] < 0.0:
            added -= volume[i] * h[i]
            h[i] = 0.0
    return added


@compiled(**PASS)
def rained_depth(eff, g, t0, t1):
    """Depth per unit area rained over [t0, t1]: g (b^2 - t0^2)/2 with b = min(t1, t_f)."""
    if eff.rain_on and t0 < eff.rain_t_end:
        b = min(t1, eff.rain_t_end)
        return 0.5 * g * (b * b - t0 * t0)
    return 0.0


@compiled(**PASS)
def rain(h, hu, geom, phys, eff, depth, ledger):
    """Add the rained ``depth`` with zero momentum on cells rain_lo..rain_hi-1;
    book E_q, D_q and the rained volume. Returns True if any depth changed."""
    e_rain = 0.0
    d_rain = 0.0
    rain_volume = 0.0
    volume = geom.volume
    rain_weight = eff.rain_weight
    gK = phys.gK
    h_dry = phys.h_dry
    for i in range(eff.rain_lo, eff.rain_hi):
        dh = rain_weight[i] * depth
        if dh > 0.0:
            hn = h[i]
            hun = hu[i]
            vol = volume[i]
            e_rain += vol * gK * (hn * dh + 0.5 * dh * dh)
            if hn > h_dry and hun != 0.0:
                d_rain += vol * 0.5 * hun * hun * (1.0 / hn - 1.0 / (hn + dh))
            rain_volume += vol * dh
            h[i] = hn + dh
    ledger[L.E_RAIN] += e_rain
    ledger[L.D_RAIN] += d_rain
    ledger[L.RAIN_VOLUME] += rain_volume
    return rain_volume > 0.0


@compiled(forceinline=True, **JIT)
def projected(hun, cap):
    """hu after the exact Coulomb projection over dt: moved toward 0 by ``cap``
    (= mu g_n h dt), or 0 if |hu| <= cap."""
    slowed = hun - cap if hun > 0.0 else hun + cap
    return 0.0 if abs(hun) <= cap else slowed


@compiled(forceinline=True, **JIT)
def friction_loss(hun, slowed, inv_h, static):
    """The kinetic energy per unit volume friction removed taking hu from ``hun`` to
    ``slowed`` (0 for a ``static`` cell friction keeps at rest: static friction does no work)."""
    lost = 0.5 * (hun * hun - slowed * slowed) * inv_h
    return 0.0 if (static & (slowed == 0.0)) else lost


@compiled(forceinline=True, **JIT)
def store_cell(i, hn, hun, lost, phys, geom, work, hu):
    """The dry rule, the friction work and the state of cell i for the next step: hu, u,
    sqrt(h), (|u| + c)/w and ``work.energy[i]`` (volume times ``lost``). Returns hu."""
    wet = hn > phys.h_dry
    hun = hun if wet else 0.0
    work.energy[i] = geom.volume[i] * lost if wet else 0.0
    ui = hun * (1.0 / hn) if wet else 0.0
    sqi = np.sqrt(hn)
    work.speed[i] = (abs(ui) + phys.sqrt_gK * sqi) * geom.inv_width[i]
    hu[i] = hun
    work.u[i] = ui
    work.sq[i] = sqi
    return hun


@compiled(**PASS)
def friction_and_states(h, hu, geom, phys, eff, work, dt, stays, front_threshold, ledger):
    """Dry cells lose their momentum, the friction over dt (if ``eff.friction``),
    then the cell states ``work.u``, ``work.sq`` for the next step.

    The paper's scenes (Coulomb friction, flat bed) take the branch-free loop
    here: the exact projection (:func:`projected`). A slope or another law takes
    :func:`driven_and_states`; both share the per-cell pieces.

    ``work.energy[i]`` receives the kinetic energy the friction removed from
    cell i, ``work.speed[i]`` its (|u| + c) / w. A static cell (it ``stays``
    at rest and no mass crosses either face, ``work.faces.Fh`` = 0 there; see
    :func:`settle`) that friction keeps at rest has not moved: static friction
    does no work, so nothing is booked for it. The energy removed is booked as
    D_mu. Returns (moving, finite, i_front).
    """
    if eff.law > COULOMB or eff.drive != 0.0:
        return driven_and_states(h, hu, geom, phys, eff, work, dt, stays, front_threshold,
                                 ledger)
    n = h.size
    moving = False
    finite = True
    i_front = -1
    friction = eff.friction
    mu_g = eff.mu * phys.g_n
    Fh = work.faces.Fh
    for i in range(n):
        hn = h[i]
        hun = hu[i]
        lost = 0.0
        if friction:
            slowed = projected(hun, mu_g * hn * dt)
            lost = friction_loss(hun, slowed, 1.0 / hn,
                                 stays[i] & (Fh[i] == 0.0) & (Fh[i + 1] == 0.0))
            hun = slowed
        hun = store_cell(i, hn, hun, lost, phys, geom, work, hu)
        moving |= hun != 0.0
        finite &= (hn < np.inf) & (abs(hun) < np.inf)
        i_front = i if hn > front_threshold else i_front
    if friction:
        ledger[L.D_FRICTION] += total(work.energy)
    return moving, finite, i_front


@compiled(forceinline=True, **JIT)
def implicit_momentum(q_star, bracket, h, a, k, eff):
    """The root q of F(q) = q + a mu(q) - q* in ``bracket`` = (lo, hi), F(lo) <= 0 <= F(hi).

    a = g_n h dt; mu(q) the law at k q (its inertial or Froude number; see
    :func:`law_at`). Safeguarded Newton from hi (the Coulomb value at the law's
    smallest friction), kept inside the bracket by bisection; F has one root there
    (each law's docstring says why), so |u| only decreases and never reverses.
    """
    lo, hi = bracket
    q = hi
    tol = 4e-16 * q_star
    for _ in range(100):
        mu, a_slope = law_at(q, h, a, k, eff)
        f = q + a * mu - q_star
        if abs(f) <= tol:
            return q
        if f > 0.0:
            hi = q
        else:
            lo = q
        step = q - f / (1.0 + a_slope)
        q = step if (step > lo) & (step < hi) else 0.5 * (lo + hi)
        if hi - lo <= tol:
            return q
    return q


@compiled(forceinline=True, **JIT)
def law_at(q, h, a, k, eff):
    """(mu, a d mu/dq) of the scene's moving law at momentum q (depth h, a = g_n h dt):
    mu(I) at I = k q, or mu(h, Fr) at Fr = k q."""
    if eff.law == INERTIAL:
        mu_s = eff.mu
        d_mu = eff.mu_2 - mu_s
        I0 = eff.I0
        i_num = k * q
        return (mu_s + d_mu * i_num / (i_num + I0),
                a * d_mu * I0 * k / ((i_num + I0) * (i_num + I0)))
    return pouliquen_mu(h, k * q, eff.pf, a * k)


@compiled(forceinline=True, **JIT)
def inertial_momentum(q_star, h, dt, g_n, eff):
    """|q| after mu(I) friction over dt, from |q*| = ``q_star`` above the static cap.

    Solves F(q) = q + mu(I(q/h)) g_n h dt - q* = 0, F strictly increasing
    (mu(I) increases with I, I = k q with k = (5/2) d / (h^2 sqrt(g_n h))),
    by :func:`implicit_momentum` in the bracket
    [q* - mu_2 g_n h dt, q* - mu_s g_n h dt] (and >= 0).
    """
    a = g_n * h * dt
    hi = q_star - (eff.mu * g_n) * h * dt          # the Coulomb value at mu_s, as projected there
    lo = max(q_star - eff.mu_2 * a, 0.0)
    k = 2.5 * eff.grain_size / (h * h * np.sqrt(g_n * h))
    return implicit_momentum(q_star, (lo, hi), h, a, k, eff)


@compiled(forceinline=True, **JIT)
def pouliquen_start(h, pf):
    """mu_start(h) = mu3 + (mu2 - mu1)/(1 + h/ell) (or exp(-h/ell)): the friction of a layer
    of depth h at rest."""
    if pf.exponential:
        return pf.mu3 + pf.d_mu * np.exp(-h / pf.ell)
    return pf.mu3 + pf.d_mu / (1.0 + h / pf.ell)


@compiled(forceinline=True, **JIT)
def pouliquen_dynamic(h, fr, pf):
    """mu_dyn(h, Fr) = mu1 + (mu2 - mu1)(Fr + gamma)/(Fr + gamma + beta h/ell) and its
    derivative in Fr, (mu2 - mu1)(beta h/ell)/(Fr + gamma + beta h/ell)^2; exponential:
    mu1 + (mu2 - mu1) e, e = exp(-(beta h/ell)/(Fr + gamma)), and (mu2 - mu1) e (beta
    h/ell)/(Fr + gamma)^2."""
    b = pf.beta * h / pf.ell
    s = fr + pf.gamma
    if pf.exponential:
        e = np.exp(-b / s)
        return pf.mu1 + pf.d_mu * e, pf.d_mu * e * b / (s * s)
    return pf.mu1 + pf.d_mu * s / (s + b), pf.d_mu * b / ((s + b) * (s + b))


@compiled(forceinline=True, **JIT)
def pouliquen_mu(h, fr, pf, scale):
    """(mu(h, Fr), ``scale`` d mu/d Fr) of :class:`shallow.effects.PouliquenFriction`: the
    dynamic branch for Fr >= beta_star, else the power law from mu_start(h) at Fr = 0
    to mu_dyn(h, beta_star) (its slope is infinite at Fr = 0: Newton's bisection copes)."""
    if fr >= pf.beta_star:
        mu, slope = pouliquen_dynamic(h, fr, pf)
        return mu, scale * slope
    start = pouliquen_start(h, pf)
    edge, _ = pouliquen_dynamic(h, pf.beta_star, pf)
    x = fr / pf.beta_star
    w = x ** pf.kappa
    slope = pf.kappa * w / fr * (edge - start) if fr > 0.0 else 0.0
    return start + w * (edge - start), scale * slope


@compiled(forceinline=True, **JIT)
def pouliquen_cap(h, dt, g_n, pf, sliding):
    """The static cap of mu(h, Fr) over dt: mu_start(h) g_n h dt for a cell at rest at the
    start of the step; for a ``sliding`` one the smaller of mu_start(h) and
    mu_dyn(h, beta_star) (with hysteresis a moving layer holds on to the moving law)."""
    start = pouliquen_start(h, pf)
    if sliding:
        edge, _ = pouliquen_dynamic(h, pf.beta_star, pf)
        start = min(start, edge)
    return (start * g_n) * h * dt


@compiled(forceinline=True, **JIT)
def pouliquen_momentum(q_star, h, dt, g_n, eff, sliding):
    """|q| after mu(h, Fr) friction over dt, from |q*| = ``q_star`` above the static cap
    (:func:`pouliquen_cap`).

    F(q) = q + mu(h, Fr(q)) g_n h dt - q*, Fr = k q with k = 1/(h sqrt(g_n h)),
    increases on the dynamic branch (mu_dyn increases with Fr) and, on the
    intermediate one, is increasing (mu_dyn(h, beta_star) >= mu_start) or convex
    (the power law with 0 < kappa <= 1 falls from mu_start). Above the cap
    mu_start(h) g_n h dt, F(0) < 0 and F has one root, found by
    :func:`implicit_momentum` in the bracket
    q* - g_n h dt [max(mu_start, mu2), min(mu_start, mu_dyn(h, beta_star))].
    A ``sliding`` cell on a falling (hysteretic) law may have F(0) > 0: it takes
    the largest root (:func:`sliding_momentum`), 0 if there is none.
    """
    pf = eff.pf
    a = g_n * h * dt
    start = pouliquen_start(h, pf)
    edge, _ = pouliquen_dynamic(h, pf.beta_star, pf)
    hi = q_star - (min(start, edge) * g_n) * h * dt
    k = 1.0 / (h * np.sqrt(g_n * h))
    if sliding and edge < start:
        return sliding_momentum(q_star, hi, h, a, k, eff)
    lo = max(q_star - max(start, pf.mu1 + pf.d_mu) * a, 0.0)
    return implicit_momentum(q_star, (lo, hi), h, a, k, eff)


@compiled(forceinline=True, **JIT)
def sliding_momentum(q_star, hi, h, a, k, eff):
    """The largest root of F (see :func:`pouliquen_momentum`) below hi = q* - mu_dyn(h,
    beta_star) g_n h dt, or 0 if F has none (the layer stops).

    Above hi F > 0. If hi lies beyond the edge of the dynamic branch (Fr = beta_star,
    q_edge = beta_star/k), F(q_edge) < 0 and the root is on that branch, where F
    increases. Otherwise F is convex on (0, hi] with F(hi) >= 0: Newton from hi falls
    monotonically to the largest root, and a step with F' <= 0 or to q <= 0 proves
    there is none.
    """
    if hi <= 0.0:
        return 0.0
    q_edge = eff.pf.beta_star / k
    if hi > q_edge:
        return implicit_momentum(q_star, (q_edge, hi), h, a, k, eff)
    q = hi
    tol = 4e-16 * q_star
    for _ in range(100):
        mu, a_slope = law_at(q, h, a, k, eff)
        f = q + a * mu - q_star
        if f <= tol:
            return q
        slope = 1.0 + a_slope
        if slope <= 0.0:
            return 0.0
        q = q - f / slope
        if q <= 0.0:
            return 0.0
    return q


@compiled(**PASS)
def driven_and_states(h, hu, geom, phys, eff, work, dt, stays, front_threshold, ledger):
    """As :func:`friction_and_states`, with the slope's drive (g sin(slope) h dt added
    before the friction, its work booked as W_g) and any friction law: Coulomb as
    there; mu(I) (:func:`inertial_momentum`) above the static cap mu_s g_n h dt;
    mu(h, Fr) (:func:`pouliquen_momentum`) above its static cap (:func:`pouliquen_cap`)."""
    n = h.size
    moving = False
    finite = True
    i_front = -1
    friction = eff.friction
    law = eff.law
    pouliquen = law == POULIQUEN
    g_n = phys.g_n
    mu_g = eff.mu * g_n
    drive_dt = eff.drive * dt
    h_dry = phys.h_dry
    volume = geom.volume
    Fh = work.faces.Fh
    pulled = 0.0
    for i in range(n):
        hn = h[i]
        hu_before = hu[i]
        hun = hu_before + drive_dt * hn
        wet = hn > h_dry
        inv_h = 1.0 / hn
        # the work of the along-slope gravity over dt: the kinetic energy its pull adds
        pulled += 0.5 * volume[i] * (hun * hun - hu_before * hu_before) * inv_h if wet else 0.0
        lost = 0.0
        if friction:
            # mu(h, Fr): a cell moving at the start of the step (u of the last states) slides
            sliding = pouliquen and work.u[i] != 0.0
            cap = pouliquen_cap(hn, dt, g_n, eff.pf, sliding) if pouliquen else mu_g * hn * dt
            slowed = projected(hun, cap)
            if law > COULOMB and wet and abs(hun) > cap:
                if pouliquen:
                    q = pouliquen_momentum(abs(hun), hn, dt, g_n, eff, sliding)
                    slowed = 0.0 if q == 0.0 else q if hun > 0.0 else -q
                else:
                    q = inertial_momentum(abs(hun), hn, dt, g_n, eff)
                    slowed = q if hun > 0.0 else -q
            lost = friction_loss(hun, slowed, inv_h,
                                 stays[i] & (Fh[i] == 0.0) & (Fh[i + 1] == 0.0))
            hun = slowed
        hun = store_cell(i, hn, hun, lost, phys, geom, work, hu)
        moving |= hun != 0.0
        finite &= (hn < np.inf) & (abs(hun) < np.inf)
        i_front = i if hn > front_threshold else i_front
    if friction:
        ledger[L.D_FRICTION] += total(work.energy)
    if drive_dt != 0.0:
        ledger[L.W_SLOPE] += pulled
    return moving, finite, i_front


@compiled(**PASS)
def source_volume(geom, eff, dt, scratch, ledger):
    """Book the volume the external source adds over dt (rates ``eff.src_h``)."""
    volume = geom.volume
    src_h = eff.src_h
    for i in range(volume.size):
        scratch[i] = volume[i] * dt * src_h[i]
    ledger[L.SOURCE_VOLUME] += total(scratch)
