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
"""
from numba import njit

from .kernel import first_order_step
from .muscl import muscl_step
from .passes import cell_states, front_position, largest_speed_ratio, muscl_workspace, workspace
from .records import (AT_REST, CONTINUE, DT_REDUCTIONS, FIRST_ORDER, FRONT, FRONT_AT_BOUNDARY,
                      FRONT_CELL, FRONT_MOVED_AT, MAX_STEPS, N_SAMPLES, NEXT_SAMPLE, NON_FINITE,
                      REACHED_T_STOP, REST_TIME, SAMPLES_FULL, STEPS)
from .riemann.states import JIT, PASS


@njit(**PASS)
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


@njit(**PASS)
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


@njit(**JIT)
def advance(h, hu, geom, phys, ctl, eff, ledger, track, t, t_stop):
    """Run steps of the scheme ``ctl.order`` until t_stop, rest, a problem, or max_steps.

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
    work = workspace(h.size)
    mw = muscl_workspace(h.size, ledger.size, ctl.order)
    cell_states(h, hu, phys, work.u, work.sq)
    ratio = largest_speed_ratio(work.u, work.sq, geom.inv_width, phys.sqrt_gK)
    counters = track.counters
    taken = 0
    status = REACHED_T_STOP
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
        if ctl.order == FIRST_ORDER:
            dt, active, finite, i_front, ratio = first_order_step(
                h, hu, geom, phys, ctl, eff, work, ledger, counters, t, dt)
        else:
            dt, active, finite, i_front, ratio = muscl_step(
                h, hu, geom, phys, ctl, eff, work, mw, ledger, counters, t, dt)
        t_start = t
        t = t + dt
        taken += 1
        status = after_step(h, geom, ctl, track, (t_start, t), (i_front, finite, active))
        if status != CONTINUE:
            break
    return status, t
