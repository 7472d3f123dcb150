r"""The one compiled time loop, for every scheme and every scene.

:func:`advance` runs steps from t until t_stop, rest, a problem, or
``ctl.max_steps``. Each step:

1. step control (:func:`proposed_step`):
   :math:`\Delta t = \mathrm{cfl} / \max_i (|u_i| + c_i)/w_i` of the current
   state, the fixed ``dt_fixed`` instead when it is smaller (a fixed dt that
   would break the limit is reduced and counted), cut to end at t_stop;
2. the spatial scheme, ``ctl.order``: first-order Godunov
   (:func:`shallow.kernel.first_order_step`) or MUSCL-Hancock
   (:func:`shallow.muscl.muscl_step`). A scheme takes the proposed dt, may
   shorten it to keep its own Courant limit (counted in ``RETAKES``),
   applies the scene's effects (:mod:`shallow.sources`) and returns the dt
   taken, whether anything was active, whether the state is finite, the
   front cell and the next step's speed ratio;
3. the bookkeeping (:func:`after_step`): count the step, follow the front,
   sample it, and decide whether to stop.

The counters and the front are kept in a :class:`~shallow.records.Track`
under named indices, so that a run can be resumed call after call (the
solver calls :func:`advance` once per profile time, or once per step when a
Python-evaluated source must be refreshed).

The active window. The scheme steps only cells lo..m-1 (views of the
records, :func:`window`); the cells outside come out of a step bit for bit as
they went in, because with friction on (a holding slope >= 0) a face between
two cells at rest whose depths differ by at most the holding slope is *held*:
no mass crosses it and it pushes neither cell (:mod:`shallow.riemann.faces`).

* Ahead of the front the cells hold the prelayer at rest, all at one depth
  with hu = 0: every face between them is held, and so is the wall at the
  domain's end. m is the first cell k of that uniform resting suffix plus one
  (cell k may be reached by the flow in this step), rounded up to a multiple
  of ``WINDOW_BLOCK``; the face at m is then the views' wall, held as the
  face it stands for.
* Behind the front, once the rain has stopped, the deposit comes to rest
  from the axis outward: if faces 0..P-1 are held, cells 0..P-2 are static.
  lo is P - 1 - ``MARGIN`` (one cell more at second order, whose
  reconstruction looks two cells out), rounded down to a multiple of
  ``WINDOW_BLOCK``, so that the views' mirror face at lo and the faces next
  to it are held in both computations.

What the scheme returns is the same to the bit: the front, activity and
finiteness come from cells inside the window, and the resting cells at both
ends are accounted for beside it (:func:`resting_part`, recomputed when an
end moves): their last cell above the front threshold, and their largest
speed ratio (constant while they rest), taken with the window's. (The
suffix is not always the thin prelayer: a flat pile against the far wall
rests too, deeper than every cell the window steps once its edge drains.) A
retaken step is set by a moving face (a held face's ratio never exceeds its
cells'), and the four-lane sums of :func:`shallow.passes.total` add the same
numbers in the same lanes (lo and m are multiples of 4; the cells left out
contribute exact zeros). The window is the whole grid without friction,
with an external source, a slope's drive, an open end, or
``Numerics(active_window=False)``. The bitwise regression digests
(tests/shallow/test_bitwise_regression.py) hold with it, and random piles
give the same bits with and without it (tests/shallow/test_active_window.py).
"""
import numpy as np
from numba import njit

from .compiled import JIT, PASS, compiled, function_copy
from .kernel import first_order_step
from .muscl import muscl_step
from .passes import cell_states, front_position, largest_speed_ratio, muscl_workspace, workspace
from .records import (AT_REST, CONTINUE, DT_REDUCTIONS, FIRST_ORDER, FRONT, FRONT_AT_BOUNDARY,
                      FRONT_CELL, FRONT_MOVED_AT, MAX_STEPS, MUSCL_HANCOCK, N_SAMPLES,
                      NEXT_SAMPLE, NON_FINITE, REACHED_T_STOP, REST_TIME, SAMPLES_FULL, STEPS,
                      STEPPED, EffectParams,
                      Geometry, MusclWork, Work)
from .riemann.faces import FaceArrays

#: The active window's ends move in steps of this many cells (a multiple of 4: see above).
WINDOW_BLOCK = 32
#: Held faces kept inside the window at its static end, per scheme (first order, MUSCL).
MARGIN = (1, 2)


@compiled(**PASS)
def resting_from(h, hu, rest, end):
    """The first cell k <= ``end`` such that cells k..end-1 are all at depth ``rest``
    with hu = 0 (k = end if cell end-1 is not)."""
    k = end
    while k > 0 and h[k - 1] == rest and hu[k - 1] == 0.0:
        k -= 1
    return k


@compiled(**PASS)
def window_end(k, n, eff):
    """Cells the scheme steps: the resting suffix's first cell k included, rounded up
    to ``WINDOW_BLOCK``, never cutting the raining cells, at most n."""
    m = max(k + 1, eff.rain_hi, 2)
    m = ((m + WINDOW_BLOCK - 1) // WINDOW_BLOCK) * WINDOW_BLOCK
    return min(m, n)


@compiled(**PASS)
def held_from(h, hu, hold_slope, j):
    """The first face P >= j that is not held, given faces below j are (face 0, on the
    axis or a wall, is held when cell 0 rests; face i between cells i-1 and i when
    both rest and their depths differ by at most ``hold_slope``)."""
    n = h.size
    if j == 0:
        if hu[0] != 0.0:
            return 0
        j = 1
    while j < n and hu[j - 1] == 0.0 and hu[j] == 0.0 and abs(h[j] - h[j - 1]) <= hold_slope:
        j += 1
    return j


@compiled(**PASS)
def window_start(held, margin):
    """First cell stepped when faces 0..held-1 are held: held - 1 - margin, rounded
    down to ``WINDOW_BLOCK`` (0 if negative)."""
    lo = held - 1 - margin
    return (lo // WINDOW_BLOCK) * WINDOW_BLOCK if lo > 0 else 0


@compiled(**PASS)
def resting_part(h, geom, phys, front_threshold, a, b):
    """(largest speed ratio, last cell above the front threshold or -1) of the resting
    cells a..b-1 outside the window, as the friction pass computes them for cells at rest."""
    ratio = 0.0
    i_front = -1
    sqrt_gK = phys.sqrt_gK
    inv_width = geom.inv_width
    for i in range(a, b):
        s = (abs(0.0) + sqrt_gK * np.sqrt(h[i])) * inv_width[i]
        ratio = s if s > ratio else ratio
        i_front = i if h[i] > front_threshold else i_front
    return ratio, i_front


@compiled(**JIT)
def window(lo, m, h, hu, geom, eff, work, mw):
    """Views of the state and of the records over cells lo..m-1 (faces lo..m)."""
    g = Geometry(geom.area[lo:m + 1], geom.volume[lo:m], geom.inv_volume[lo:m],
                 geom.cfl_width[lo:m], geom.inv_width[lo:m], geom.inv_face_width[lo:m + 1],
                 geom.centres[lo:m], geom.dx)
    # lo > 0 only once the rain has stopped: the shifted raining range is never used then
    e = EffectParams(eff.friction, eff.mu, eff.hold_slope, eff.rain_on, eff.rain_weight[lo:m],
                     eff.rain_t_end, max(eff.rain_lo - lo, 0), max(eff.rain_hi - lo, 0),
                     eff.external, eff.src_h[lo:m], eff.src_hu[lo:m], eff.law, eff.mu_2, eff.I0,
                     eff.grain_size, eff.drive, eff.pf)
    f = work.faces
    faces = FaceArrays(f.Fh[lo:m + 1], f.Fhu[lo:m + 1], f.held[lo:m + 1], f.ratio[lo:m + 1],
                       f.irregular[lo:m + 1])
    w = Work(work.u[lo:m], work.sq[lo:m], work.energy[lo:m], work.speed[lo:m],
             work.stays[lo:m], faces)
    k = min(m, mw.h_half.size)      # 0 at first order (its MUSCL scratch is empty)
    a = min(lo, k)
    minus = (mw.minus[0][a:k], mw.minus[1][a:k], mw.minus[2][a:k], mw.minus[3][a:k])
    plus = (mw.plus[0][a:k], mw.plus[1][a:k], mw.plus[2][a:k], mw.plus[3][a:k])
    mwv = MusclWork(minus, plus, mw.h_half[a:k], mw.h_old[a:k], mw.hu_old[a:k], mw.ledger_old,
                    mw.none_stay[a:k])
    return h[lo:m], hu[lo:m], g, e, w, mwv


@compiled(**PASS)
def proposed_step(ratio, ctl, t, t_stop, counters):
    """dt = cfl / ratio, or the fixed step if smaller (else counted as a
    reduction), cut so that the step ends at t_stop at the latest."""
    dt = ctl.cfl / ratio
    if ctl.dt_fixed > 0.0:
        if ctl.dt_fixed <= dt:
            dt = ctl.dt_fixed
        else:
            counters[DT_REDUCTIONS] += 1
    if dt > t_stop - t:
        dt = t_stop - t
    return dt


@compiled(**PASS)
def after_step(h, geom, ctl, track, span, outcome):
    """Bookkeeping after an accepted step over ``span`` = (t_start, t).

    ``outcome`` = (i_front, finite, active) as the scheme returned them.
    Counts the step, follows the front (``track.front``: last front, time it
    last changed, rest time), records it at each crossing of the next sample
    time, and decides whether to stop: non-finite state, material at the
    outer boundary (``ctl.check_front``), or rest -- a step in which nothing
    was ``active`` (no depth changed, nothing moves, no rain fell, no source).

    Returns a status or CONTINUE.
    """
    t_start, t = span
    i_front, finite, active = outcome
    counters = track.counters
    state = track.front
    counters[STEPS] += 1
    counters[FRONT_CELL] = i_front
    if not finite:
        return NON_FINITE
    front = front_position(h, geom.centres, geom.dx, i_front, ctl.front_threshold)
    if front != state[FRONT]:
        state[FRONT] = front
        state[FRONT_MOVED_AT] = t
    next_sample = state[NEXT_SAMPLE]
    if t >= next_sample:
        k = counters[N_SAMPLES]
        track.sample_t[k] = t
        track.sample_front[k] = front
        counters[N_SAMPLES] = k + 1
        while next_sample <= t:
            next_sample += ctl.sample_every
        state[NEXT_SAMPLE] = next_sample
    if ctl.check_front and i_front >= h.size - 2:
        return FRONT_AT_BOUNDARY
    if ctl.stop_at_rest and not active:
        state[REST_TIME] = t_start
        return AT_REST
    return CONTINUE


def scheme_loop(h, hu, geom, phys, ctl, eff, ledger, track, t, t_stop):
    """Run steps of the scheme ``SCHEME`` until t_stop, rest, a problem, or max_steps.

    The body of the loop; compiled once per scheme (:data:`LOOPS`, called by
    :func:`advance`), each copy with its own ``SCHEME``.

    Parameters
    ----------
    h, hu : ndarray (N,)            state, overwritten
    geom, phys, ctl, eff : records  see :mod:`shallow.records`
    ledger : ndarray (ledger.SIZE,) accumulated
    track : Track                   counters, front, samples; accumulated
    t, t_stop : float

    Returns
    -------
    status : int (shallow.records: REACHED_T_STOP, AT_REST, ...), t : float
    """
    n = h.size
    work = workspace(n)
    mw = muscl_workspace(n, ledger.size, ctl.order)
    cell_states(h, hu, phys, work.u, work.sq)
    ratio = largest_speed_ratio(work.u, work.sq, geom.inv_width, phys.sqrt_gK)
    counters = track.counters
    taken = 0
    status = REACHED_T_STOP
    # the active window (module docstring): cells m..N-1 rest and are not stepped
    windowed = (ctl.active_window and eff.friction and eff.hold_slope >= 0.0
                and not eff.external and eff.drive == 0.0 and not ctl.right_open)
    rest = h[n - 1]
    m = window_end(resting_from(h, hu, rest, n), n, eff) if windowed else n
    # the resting suffix m..n-1 (the prelayer, or any flat rest against the far wall)
    suffix_ratio, suffix_front = resting_part(h, geom, phys, ctl.front_threshold, m, n)
    # np.int64: not a literal, or each scheme's loop would compile its own window_start
    margin = np.int64(MARGIN[0] if SCHEME == FIRST_ORDER else MARGIN[1])
    lo = np.int64(0)               # not the literal 0: window would compile twice
    held = 0                       # faces 0..held-1 held at the last look
    static_ratio = 0.0
    static_front = -1
    hv, huv, gv, ev, wv, mwv = window(lo, m, h, hu, geom, eff, work, mw)
    while True:
        if t >= t_stop:
            status = REACHED_T_STOP
            break
        if taken >= ctl.max_steps:
            status = MAX_STEPS
            break
        if counters[N_SAMPLES] >= track.sample_t.size:
            status = SAMPLES_FULL
            break
        dt = proposed_step(ratio, ctl, t, t_stop, counters)
        if SCHEME == FIRST_ORDER:     # a constant of each compiled copy: one branch is compiled
            dt, active, finite, i_front, ratio = first_order_step(
                hv, huv, gv, phys, ctl, ev, wv, ledger, counters, t, dt)
        else:
            dt, active, finite, i_front, ratio = muscl_step(
                hv, huv, gv, phys, ctl, ev, wv, mwv, ledger, counters, t, dt)
        if lo > 0:
            i_front = i_front + lo if i_front >= 0 else static_front
            ratio = static_ratio if static_ratio > ratio else ratio
        if m < n:
            # the suffix lies beyond every stepped cell: its front, if any, is the last
            i_front = suffix_front if suffix_front >= 0 else i_front
            ratio = suffix_ratio if suffix_ratio > ratio else ratio
        t_start = t
        t = t + dt
        taken += 1
        counters[STEPPED] += m - lo
        status = after_step(h, geom, ctl, track, (t_start, t), (i_front, finite, active))
        if status != CONTINUE:
            break
        if windowed:
            m_next = window_end(resting_from(h, hu, rest, m), n, eff) if m < n else n
            lo_next = 0
            if not (eff.rain_on and t < eff.rain_t_end):
                # cells below lo did not change: their faces below lo stay held
                held = held_from(h, hu, eff.hold_slope, min(held, lo))
                # at least a block stepped: a smaller lo is always as exact
                lo_next = min(window_start(held, margin),
                              window_start(m_next - WINDOW_BLOCK + 1 + margin, margin))
            if m_next != m or lo_next != lo:
                if lo_next != lo:
                    static_ratio, static_front = resting_part(h, geom, phys, ctl.front_threshold,
                                                              np.int64(0), lo_next)
                if m_next != m:
                    suffix_ratio, suffix_front = resting_part(h, geom, phys, ctl.front_threshold,
                                                              m_next, n)
                m = m_next
                lo = lo_next
                hv, huv, gv, ev, wv, mwv = window(lo, m, h, hu, geom, eff, work, mw)
    return status, t


#: The scheme of a compiled copy of :func:`scheme_loop` (each copy has its own).
SCHEME = 0


def compile_scheme_loop(order):
    """:func:`scheme_loop` compiled for one scheme (``njit``, an entry: Python calls it).

    A copy of the function with its own globals, in which ``SCHEME = order``:
    numba takes a global as a compile-time constant and prunes the other
    scheme's branch, so a run of one scheme compiles only its own step, and
    the two schemes can compile side by side in two processes
    (:func:`shallow.jitcache.compile_side_by_side`). Each copy has its own name,
    hence its own cache file (:func:`shallow.compiled.function_copy`).
    """
    name = {FIRST_ORDER: "first_order_loop", MUSCL_HANCOCK: "muscl_loop"}[order]
    return njit(**JIT)(function_copy(scheme_loop, name, {"SCHEME": order}))


#: {Controls.order: the compiled loop of that scheme}.
LOOPS = {order: compile_scheme_loop(order) for order in (FIRST_ORDER, MUSCL_HANCOCK)}


def advance(h, hu, geom, phys, ctl, eff, ledger, track, t, t_stop):
    """Run steps of the scheme ``ctl.order`` until t_stop, rest, a problem, or max_steps
    (:func:`scheme_loop`, compiled for that scheme)."""
    return LOOPS[ctl.order](h, hu, geom, phys, ctl, eff, ledger, track, t, t_stop)
