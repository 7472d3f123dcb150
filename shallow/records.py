"""The grouped arguments of the compiled time loop, and their named slots.

The loop (:mod:`shallow.loop`), the schemes (:mod:`shallow.kernel`,
:mod:`shallow.muscl`) and the effects (:mod:`shallow.sources`) take a handful
of records instead of dozens of positional scalars, so that a swapped
argument is a type error, not a silent wrong result:

* the state arrays ``h``, ``hu`` (N,), overwritten in place;
* :class:`Geometry` -- what the grid gives the scheme (face areas, volumes,
  CFL widths), with the reciprocals each step multiplies by;
* :class:`Physics` -- g, K g, sqrt(K g) and the dry tolerance;
* :class:`Controls` -- the numerics: scheme, solver, step control, stop rules;
* :class:`EffectParams` -- which effects the scene lists and their parameters;
* the ledger (``shallow.ledger``, named slots) and a :class:`Track` (step
  counters and the front, addressed by the named indices below, and the
  front samples).

All are plain namedtuples of numbers and float64/int64/bool arrays, built
once per run in Python (:func:`shallow.solver.run`) and passed by value to
compiled code.
"""
from collections import namedtuple

import numpy as np

# -- Track.counters (int64): -------------------------------------------------
STEPS = 0            # steps taken
DT_REDUCTIONS = 1    # steps where the fixed dt broke the CFL limit and was reduced
RETAKES = 2          # steps shortened (first order) or retaken shorter (MUSCL)
FRONT_CELL = 3       # last cell with h > the front threshold
N_SAMPLES = 4        # front samples recorded so far
STEPPED = 5          # cell-steps computed (cells in the active window, summed over steps)
N_COUNTERS = 6

# -- Track.front (float64): ---------------------------------------------------
FRONT = 0            # the front's last position
FRONT_MOVED_AT = 1   # time it last changed
REST_TIME = 2        # start of the step in which everything came to rest (nan before)
NEXT_SAMPLE = 3      # time of the next front sample
N_FRONT = 4

# -- status codes returned by shallow.loop.advance (the scheme loops) ------------
REACHED_T_STOP = 0
AT_REST = 1
FRONT_AT_BOUNDARY = 2
NON_FINITE = 3
MAX_STEPS = 4
SAMPLES_FULL = 5
CONTINUE = -1        # internal: the bookkeeping found nothing to stop for

# -- EffectParams.law ---------------------------------------------------------------
COULOMB = 1          # mu constant (shallow.effects.CoulombFriction)
INERTIAL = 2         # mu(I) (shallow.effects.InertialFriction)
POULIQUEN = 3        # mu(h, Fr) (shallow.effects.PouliquenFriction)

# -- Controls.order -------------------------------------------------------------
FIRST_ORDER = 1
MUSCL_HANCOCK = 2

Geometry = namedtuple("Geometry", "area volume inv_volume cfl_width inv_width inv_face_width "
                                  "centres dx")
Geometry.__doc__ = """The grid as the scheme sees it (shallow.grid owns the geometry).

area (N+1,) face areas r^k; volume, inv_volume (N,) cell volumes and 1/V;
cfl_width, inv_width (N,) V / max(A-, A+) and its reciprocal;
inv_face_width (N+1,) 1 / (narrower adjacent cfl_width); centres (N,); dx float."""

Physics = namedtuple("Physics", "g g_n gK sqrt_gK h_dry")
Physics.__doc__ = """g (the rain falls with it), g_n = g cos(slope) (normal to the bed: in the
pressure and the friction; g on a flat bed), K g_n, sqrt(K g_n) (floats) and
the dry tolerance h_dry: cells with h <= h_dry carry no velocity."""

Controls = namedtuple("Controls", "order solver_id limiter cfl dt_fixed left_open right_open "
                                  "front_threshold check_front stop_at_rest max_steps "
                                  "sample_every active_window")
Controls.__doc__ = """The numerics of a run.

order int (FIRST_ORDER or MUSCL_HANCOCK); solver_id int (shallow.riemann.SOLVERS);
limiter int (shallow.muscl.LIMITERS); cfl float target Courant number;
dt_fixed float fixed step (<= 0: none); left_open, right_open bool;
front_threshold float; check_front bool stop with FRONT_AT_BOUNDARY if material
nears the outer end; stop_at_rest bool; max_steps int steps this call may take;
sample_every float interval of the front samples; active_window bool step only the
cells that can change (shallow.loop; False: every cell, for verification)."""

Pouliquen = namedtuple("Pouliquen", "mu1 d_mu mu3 ell beta gamma beta_star kappa exponential")
Pouliquen.__doc__ = """The Pouliquen-Forterre law as compiled code sees it (floats):
mu1 = tan(theta1), d_mu = tan(theta2) - tan(theta1), mu3 = tan(theta3) (start friction
of a deep layer; mu1 without hysteresis), ell = L d (the law's length, in r0), beta,
gamma (flow rule Fr = beta h/h_stop - gamma), beta_star (the Froude number where the
dynamic branch begins) and kappa (the intermediate branch's exponent); exponential
(bool) exp(-x) in place of 1/(1 + x) (the h_stop form)."""
NO_POULIQUEN = Pouliquen(0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0, False)

EffectParams = namedtuple("EffectParams", "friction mu hold_slope rain_on rain_weight "
                                          "rain_t_end rain_lo rain_hi external src_h src_hu "
                                          "law mu_2 I0 grain_size drive pf")
EffectParams.__doc__ = """The scene's effects, as compiled code sees them.

friction bool, mu float (Coulomb), hold_slope float (mu dx / K; < 0 without
friction: the largest depth difference a face between cells at rest may hold);
rain_on bool, rain_weight (N,) fraction of each cell under the rain, rain_t_end
float (rain falls while t < rain_t_end), rain_lo, rain_hi int (cells lo..hi-1
span the raining ones); external bool, src_h, src_hu (N,) rates of the external
source (filled by the caller before each step); law int (0 none, COULOMB,
INERTIAL, POULIQUEN), mu_2, I0, grain_size float (mu(I); with Coulomb mu_2 = mu), drive
float g sin(slope) (0 on a flat bed), pf a :class:`Pouliquen` (NO_POULIQUEN unless
law is POULIQUEN; then mu is its smallest friction at rest, mu3)."""

Track = namedtuple("Track", "counters front sample_t sample_front")
Track.__doc__ = """Bookkeeping carried across calls: counters (N_COUNTERS,) int64 and
front (N_FRONT,) float64, by the named indices of this module; sample_t,
sample_front (capacity,) the recorded front series."""

Work = namedtuple("Work", "u sq energy speed stays faces")
Work.__doc__ = """Per-step scratch of the loop (allocated by shallow.passes.workspace).

u, sq (N,) cell velocity and sqrt(h); energy, speed (N,) per-cell friction
work and (|u| + c)/w; stays (N,) bool cells friction holds at rest; faces a
shallow.riemann.faces.FaceArrays. Kept small: it is passed to every pass of
a step."""

MusclWork = namedtuple("MusclWork", "minus plus h_half h_old hu_old ledger_old none_stay")
MusclWork.__doc__ = """The extra scratch of MUSCL-Hancock (size 0 at first order):
minus, plus tuples (h, hu, u, sq) of (N,) face states; h_half (N,) predicted
depth; h_old, hu_old (N,) and ledger_old the state a retaken step restarts
from; none_stay (N,) all False."""


# -- building the records (Python side) -------------------------------------------
def geometry(grid):
    """The :class:`Geometry` of a :class:`shallow.grid.Grid`."""
    area = np.ascontiguousarray(grid.face_area, dtype=np.float64)
    volume = np.ascontiguousarray(grid.volume, dtype=np.float64)
    cfl_width = np.ascontiguousarray(grid.cfl_width, dtype=np.float64)
    inv_face_width = np.empty(cfl_width.size + 1)
    inv_face_width[0] = 1.0 / cfl_width[0]
    inv_face_width[-1] = 1.0 / cfl_width[-1]
    inv_face_width[1:-1] = 1.0 / np.minimum(cfl_width[:-1], cfl_width[1:])
    return Geometry(area, volume, 1.0 / volume, cfl_width, 1.0 / cfl_width, inv_face_width,
                    np.ascontiguousarray(grid.centres, dtype=np.float64), float(grid.dx))


def physics(g, gK, h_dry, g_n=None):
    """The :class:`Physics` record: g, g_n (default g), K g_n, sqrt(K g_n), h_dry."""
    g_n = g if g_n is None else g_n
    return Physics(float(g), float(g_n), float(gK), float(np.sqrt(gK)), float(h_dry))


def effect_params(grid, phys, mu=None, rain=None, source=None, inertial=None, drive=0.0,
                  pouliquen=None):
    """The :class:`EffectParams` of a scene's effects.

    mu : float or None       Coulomb friction, mu_s of mu(I), or the smallest friction at
                             rest of mu(h, Fr) (None: no friction)
    rain : (weight (N,), t_end) or None
    source : (src_h (N,), src_hu (N,)) or None   arrays the caller refills each step
    inertial : (mu_2, I0, grain_size) or None     mu(I) instead of Coulomb
    drive : float            g sin(slope), along +r
    pouliquen : Pouliquen or None                 mu(h, Fr) instead of Coulomb
    """
    n = grid.cells
    friction = mu is not None
    mu = float(mu) if friction else 0.0
    # a face between cells at rest is held if friction can hold its surface slope
    # whichever way the bed tilts it: K |dh|/dx + tan(slope) <= mu
    holdable = mu - drive / phys.g_n if drive else mu
    if friction and holdable >= 0.0:
        hold_slope = holdable * grid.dx / (phys.gK / phys.g_n)
    else:
        hold_slope = -1.0
    if inertial is not None and pouliquen is not None:
        raise ValueError("one friction law: mu(I) or mu(h, Fr), not both")
    law = 0
    if friction:
        law = INERTIAL if inertial is not None else POULIQUEN if pouliquen is not None else COULOMB
    mu_2, I0, grain_size = inertial if inertial is not None else (mu, 1.0, 0.0)
    weight, t_end = rain if rain is not None else (np.zeros(n), 0.0)
    weight = np.ascontiguousarray(weight, dtype=np.float64)
    raining = np.flatnonzero(weight > 0.0)
    lo, hi = (int(raining[0]), int(raining[-1]) + 1) if raining.size else (0, 0)
    src_h, src_hu = source if source is not None else (np.zeros(n), np.zeros(n))
    return EffectParams(friction, mu, float(hold_slope), rain is not None, weight,
                        float(t_end), lo, hi, source is not None, src_h, src_hu, int(law),
                        float(mu_2), float(I0), float(grain_size), float(drive),
                        Pouliquen(*(float(v) for v in pouliquen[:8]), bool(pouliquen[8]))
                        if pouliquen is not None else NO_POULIQUEN)


def track(front0, capacity):
    """A fresh :class:`Track` with the front at ``front0`` recorded at t = 0."""
    counters = np.zeros(N_COUNTERS, dtype=np.int64)
    front = np.array([front0, 0.0, np.nan, 0.0])
    sample_t = np.empty(capacity)
    sample_front = np.empty(capacity)
    sample_t[0], sample_front[0] = 0.0, front0
    counters[N_SAMPLES] = 1
    return Track(counters, front, sample_t, sample_front)
