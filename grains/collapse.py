"""The collapse: both walls removed at t = 0, grains spread on the flat floor.

Every ``monitor_interval`` the collapse is monitored: stability, the deposit
measures (:class:`grains.deposit.DepositMeasure`) and the rest condition.

Stop rule: once the contiguous mass has moved (some grain of it faster than
``MOVING_FACTOR * rest_speed``), the run stops when every grain of the contiguous
mass has been slower than ``rest_speed`` for ``rest_hold`` t0, or at
``max_time``. ``duration`` (t_inf) is the start of that final rest period;
``duration_99`` is the start of the final period in which at least 99 % of the
contiguous mass is at rest.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from .deposit import DepositMeasure, stop_time
from .params import RunParams
from .scene import FLOOR_HALF_LENGTH, Scene
from .stability import check_stability
from .units import free_fall_time

#: The mass has started to move once a grain is faster than this many rest speeds.
MOVING_FACTOR = 10.0
#: Fraction of the contiguous mass at rest for ``duration_99``.
REST_FRACTION = 0.99
#: Sleep time threshold when sleeping is on [sqrt(d/g)].
SLEEP_TIME = 1.0


@dataclass
class CollapseState:
    """Monitor history of the collapse (picklable). Times in t0, fronts in d."""

    r0: float
    t0: float
    initial_energy: float
    times: list = field(default_factory=list)
    front: list = field(default_factory=list)
    front_thick: list = field(default_factory=list)
    all_rest: list = field(default_factory=list)
    rest_99: list = field(default_factory=list)
    moving_started: bool = False
    stopped_by: str = ""
    last: DepositMeasure = None

    @property
    def done(self) -> bool:
        return bool(self.stopped_by)


def begin_collapse(scene: Scene, params: RunParams) -> CollapseState:
    """Remove the walls, restart the clock and return the monitor state."""
    scene.remove_walls()
    scene.reset_clock()
    if params.sleeping:
        scene.space.sleep_time_threshold = SLEEP_TIME
    kinetic, potential = scene.energies()
    return CollapseState(r0=params.r0, t0=free_fall_time(params.r0),
                         initial_energy=kinetic + potential)


def steps_per_monitor(params: RunParams) -> int:
    """Steps between monitor times (monitor_interval t0, rounded)."""
    return max(1, round(params.monitor_interval * free_fall_time(params.r0) / params.dt))


def monitor(scene: Scene, state: CollapseState, params: RunParams):
    """Record the current state; update the stop decision; return the arrays.

    Raises :class:`grains.errors.InstabilityError` if the state is unphysical.
    """
    arrays = scene.state_arrays()
    x, y, vx, vy, _ = arrays
    kinetic, potential = scene.energies(arrays)
    check_stability(x, y, vx, vy, scene.radius, kinetic + potential, state.initial_energy,
                    FLOOR_HALF_LENGTH)
    measure = DepositMeasure(x, y, scene.radius, params.front_gap, params.thick_threshold)
    speed = np.hypot(vx, vy)[measure.mask]
    t = scene.time / state.t0
    state.times.append(t)
    state.front.append(measure.front)
    state.front_thick.append(measure.thick_front)
    if not state.moving_started and speed.max() > MOVING_FACTOR * params.rest_speed:
        state.moving_started = True
    at_rest = speed < params.rest_speed
    state.all_rest.append(bool(state.moving_started and at_rest.all()))
    state.rest_99.append(bool(state.moving_started and at_rest.mean() >= REST_FRACTION))
    state.last = measure
    if not math.isnan(stop_time(state.times, state.all_rest, params.rest_hold)):
        state.stopped_by = "rest"
    elif t >= params.max_time - 1e-9:
        state.stopped_by = "max_time"
    return arrays


def summarise(state: CollapseState, params: RunParams) -> dict:
    """Return the dimensionless results of a finished collapse (lengths in r0, times in t0)."""
    m = state.last
    r0 = state.r0
    duration = stop_time(state.times, state.all_rest, params.rest_hold)
    duration_99 = stop_time(state.times, state.rest_99, 0.0)
    return {
        "runout": (m.front - r0) / r0,
        "runout_thick": (m.thick_front - r0) / r0,
        "runout_left": (-m.left - r0) / r0,
        "runout_right": (m.right - r0) / r0,
        "runout_max": (max(state.front) - r0) / r0,
        "final_height": m.central_height / r0,
        "duration": None if math.isnan(duration) else duration,
        "duration_99": None if math.isnan(duration_99) else duration_99,
        "stopped_by": state.stopped_by,
        "end_time": state.times[-1],
        "stray_grains": m.strays,
    }
