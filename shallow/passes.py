"""Per-cell passes every scheme shares: cell states, sums, speeds, boundary outflow.

Each is a branch-free loop over cells (so the compiler vectorises it):

* :func:`cell_states` -- u = hu/h (0 where h <= h_dry) and sqrt(h) per cell,
* :func:`total` -- a sum with interleaved accumulators,
* :func:`largest_speed_ratio` -- :math:`\\max_i (|u_i| + c_i)/w_i`, so that
  the next step is :math:`\\Delta t = \\mathrm{cfl} / \\max_i (|u_i| + c_i)/w_i`,
* :func:`outflow` -- mass and energy through open ends (ledgered),
* :func:`front_position` -- the front, interpolated between cell centres,
* :func:`face_inverse_widths` -- 1/w at the faces (w: the narrower cell),
* :func:`face_rule`, :func:`workspace`, :func:`muscl_workspace` -- the face rule
  and the scratch of a run.
"""
import numpy as np
from numba import njit

from . import ledger as L
from .compiled import JIT, PASS, compiled
from .records import MUSCL_HANCOCK, MusclWork, Work
from .riemann.faces import FaceArrays, FaceRule
from .riemann.states import cell_state


@compiled(**PASS)
def cell_states(h, hu, phys, u, sq):
    """Fill u and sqrt(h) of every cell (see shallow.riemann.states.cell_state)."""
    h_dry = phys.h_dry
    sqrt_gK = phys.sqrt_gK
    for i in range(h.size):
        ui, sqi, _ = cell_state(h[i], hu[i], h_dry, sqrt_gK)
        u[i] = ui
        sq[i] = sqi


@compiled(**PASS)
def copy_into(target, source):
    """target[:] = source, as a loop (slice assignment needs reference counting)."""
    for i in range(target.size):
        target[i] = source[i]


@compiled(**PASS)
def fill(target, value):
    """target[:] = value, as a loop."""
    for i in range(target.size):
        target[i] = value


@compiled(**PASS)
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


@compiled(**PASS)
def largest_speed_ratio(u, sq, inv_width, sqrt_gK):
    """max_i (|u_i| + c_i) / w_i (0 if everything is still and dry)."""
    ratio = 0.0
    for i in range(u.size):
        s = (abs(u[i]) + sqrt_gK * sq[i]) * inv_width[i]
        if s > ratio:
            ratio = s
    return ratio


@compiled(**JIT)
def face_inverse_widths(cfl_width):
    """1 / (narrower adjacent cell width) at each of the N+1 faces."""
    n = cfl_width.size
    out = np.empty(n + 1)
    out[0] = 1.0 / cfl_width[0]
    out[n] = 1.0 / cfl_width[n - 1]
    for j in range(1, n):
        out[j] = 1.0 / min(cfl_width[j - 1], cfl_width[j])
    return out


@njit(**PASS)  # an entry: the solver's first front, and the loop's (its wrapper is small)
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


@compiled(**PASS)
def outflow(h, hu, geom, phys, ctl, dt, Fh, ledger):
    """Ledger the mass and energy crossing open boundaries (out counted positive).

    The energy flux is estimated upwind-style as F_h (u^2/2 + K g h) from the
    boundary cell's new state, at either open end and in either direction.
    """
    n = h.size
    area = geom.area
    gK = phys.gK
    h_dry = phys.h_dry
    if ctl.left_open:
        ledger[L.MASS_OUT] -= dt * area[0] * Fh[0]
        hb = h[0]
        if hb > h_dry:
            ub = hu[0] / hb
            ledger[L.ENERGY_OUT] -= dt * area[0] * Fh[0] * (0.5 * ub * ub + gK * hb)
    if ctl.right_open:
        ledger[L.MASS_OUT] += dt * area[n] * Fh[n]
        hb = h[n - 1]
        if hb > h_dry:
            ub = hu[n - 1] / hb
            ledger[L.ENERGY_OUT] += dt * area[n] * Fh[n] * (0.5 * ub * ub + gK * hb)


@compiled(**PASS)
def face_rule(phys, ctl, eff):
    """The :class:`~shallow.riemann.faces.FaceRule` of a run's records."""
    return FaceRule(ctl.solver_id, phys.gK, phys.sqrt_gK, phys.h_dry, eff.hold_slope,
                    ctl.left_open, ctl.right_open)


@compiled(**JIT)
def workspace(n):
    """A :class:`~shallow.records.Work` for N = ``n`` cells."""
    faces = FaceArrays(np.empty(n + 1), np.empty(n + 1), np.empty(n + 1, dtype=np.bool_),
                       np.empty(n + 1), np.empty(n + 1, dtype=np.bool_))
    return Work(np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n, dtype=np.bool_),
                faces)


@compiled(**JIT)
def muscl_workspace(n, ledger_size, order):
    """A :class:`~shallow.records.MusclWork` for N = ``n`` cells (empty arrays
    unless ``order`` is MUSCL_HANCOCK)."""
    m = n if order == MUSCL_HANCOCK else 0
    minus = (np.empty(m), np.empty(m), np.empty(m), np.empty(m))
    plus = (np.empty(m), np.empty(m), np.empty(m), np.empty(m))
    return MusclWork(minus, plus, np.empty(m), np.empty(m), np.empty(m),
                     np.empty(ledger_size if m else 0), np.zeros(m, dtype=np.bool_))
