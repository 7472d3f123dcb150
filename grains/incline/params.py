"""Frozen, validated parameters of one inclined-layer run (``python -m grains incline``).

Lengths in mean grain diameters ``d``, times in ``sqrt(d/g)``, angles in degrees.
The material is the collapse's own (:mod:`grains.materials`, :mod:`grains.params`):
the same disks, polydispersity, contact friction and restitution, solver iterations
and layered rain, so that what the incline measures is the friction of the
grains the collapses are made of.
"""

import math
from dataclasses import asdict, dataclass, fields

from ..params import (DT_STABLE_PER_SQRT_DMIN, MAX_GRAINS, PACKING_GUESS, VELOCITY_DTYPES,
                      _finite)

#: The two beds: the collapse's own flat floor, and a row of fixed touching disks.
BEDS = ("floor", "rough")
#: What the upstream end does in the drain phase: ``"wall"`` keeps the chute's upstream wall
#: (the protocol of the first runs: the deposit near it is a heap the wall holds), ``"open"``
#: removes it when the feed stops, so the layer's tail drains away as in Pouliquen's (1999)
#: chute when its supply is closed, and what stays behind the tail is h_stop.
DRAINS = ("wall", "open")
#: The two protocols: ``"stop"`` (rain, tilt to theta, recirculating feed, drain: the steady
#: flow and the deposit h_stop, Pouliquen 1999) and ``"start"`` (rain, tilt to theta, then
#: raise the slope at ``tilt_rate`` between both walls until the layer in the window moves:
#: the start angle of a layer of that thickness, h_start(theta), as Pouliquen & Forterre
#: 2002 and Daerr & Douady 1999 measured it by tilting a layer at rest slowly).
PROTOCOLS = ("stop", "start")
#: The parameters only the stop protocol uses.
STOP_ONLY = ("feed_time", "max_time", "drain", "steady_span")
#: The reference material of the collapses (``grains.continuum.REFERENCE_*``):
#: 30 contact-solver iterations and the layered rain.
REFERENCE_ITERATIONS = 30



@dataclass(frozen=True)
class InclineParams:
    """Parameters of one run; invalid values raise ``ValueError`` naming the field.

    Attributes
    ----------
    theta : float
        Inclination of the bed [degrees], in (0, 60).
    thickness : float
        Thickness of the layer rained onto the bed before it is tilted [d] (>= 2).
    length : float
        Length of the chute [d] (>= 40). The layer spans the whole chute, between a
        fixed upstream wall and the open downstream end, where the bed stops.
    bed : str
        ``"floor"`` (the collapse's flat frictional floor) or ``"rough"`` (a row of
        fixed touching disks of 1 d on it, as the collapse's ``rough_floor``).
    seed : int
        Seed of the radii and the rain.
    feed_time : float
        Duration of the recirculating phase [sqrt(d/g)] (>= 0): grains that leave by
        the downstream end are put back, at rest, a little above the layer at the
        upstream end, so that the middle of the chute can reach a steady uniform flow
        (pymunk has no periodic boundary). Then the feed stops (the drain phase):
        leaving grains are removed, the layer thins and stops, and what it leaves in
        the middle of the chute is h_stop (Pouliquen 1999's protocol).
    max_time : float
        Longest drain phase [sqrt(d/g)].
    drain : str
        ``"wall"`` (the upstream wall stays in the drain) or ``"open"`` (removed when the
        feed stops; grains past the upstream end fall off and are removed): :data:`DRAINS`.
    window : float
        Length of the measuring window, centred in the chute, as a fraction of
        ``length`` (in (0, 0.6]).
    steady_span : float
        Span at the end of the feed phase over which the steady flow is measured
        [sqrt(d/g)] (>= 20, <= feed_time when there is a feed).
    dt, iterations, collision_slop, polydispersity, settle_energy
        As :class:`grains.params.RunParams` (the reference: 0.02, 30, 0.01, 0.2, 1e-4).
    monitor_interval : float
        Interval of the window measurements and the stop test [sqrt(d/g)].
    frame_interval : float
        Interval of stored frames [sqrt(d/g)] (the first and last are always stored).
    rest_speed : float
        A grain is at rest below this speed [sqrt(g d)].
    rest_hold : float
        Every grain of the window must stay at rest this long for the layer to have
        stopped [sqrt(d/g)].
    velocity_dtype : str
        dtype of stored velocities.
    protocol : str
        ``"stop"`` (the default: feed and drain) or ``"start"`` (:data:`PROTOCOLS`). With
        ``"start"`` theta is the angle the layer is first tilted to, both walls stay (a
        closed box: no exit whose collapse would reach the window), and the slope is raised
        at ``tilt_rate`` until one uninterrupted motion of the window has moved it
        ``start_displacement`` down the slope or the slope reaches ``theta_max``;
        feed_time, max_time, drain and steady_span are then not used and must keep their
        defaults.
    tilt_rate : float
        ``"start"``: rate of the slope's rise [degrees per sqrt(d/g)], in (0, 1].
    theta_max : float
        ``"start"``: the largest slope [degrees], in (theta, 60).
    start_displacement : float
        ``"start"``: the down-slope displacement of one motion of the window (between two
        monitors at rest, ``rest_speed``) that is a start and ends the run [d] (> 0); the
        slips before it and the angle at smaller displacements are read from the series
        (:mod:`grains.incline.start`).
    """

    theta: float
    thickness: float = 16.0
    length: float = 150.0
    bed: str = "rough"
    seed: int = 0
    feed_time: float = 200.0
    max_time: float = 800.0
    drain: str = "wall"
    window: float = 0.3
    steady_span: float = 40.0
    dt: float = 0.02
    iterations: int = REFERENCE_ITERATIONS
    collision_slop: float = 0.01
    polydispersity: float = 0.2
    settle_energy: float = 1e-4
    monitor_interval: float = 0.5
    frame_interval: float = 100.0
    rest_speed: float = 0.05
    rest_hold: float = 20.0
    velocity_dtype: str = "float16"
    protocol: str = "stop"
    tilt_rate: float = 0.02
    theta_max: float = 40.0
    start_displacement: float = 2.0

    def __post_init__(self):
        def bad(name, what):
            raise ValueError(f"{name} {what}, got {getattr(self, name)!r}")

        for name in ("theta", "thickness", "length", "feed_time", "max_time", "window",
                     "steady_span", "dt", "collision_slop", "polydispersity", "settle_energy",
                     "monitor_interval", "frame_interval", "rest_speed", "rest_hold",
                     "tilt_rate", "theta_max", "start_displacement"):
            value = getattr(self, name)
            if isinstance(value, bool) or not _finite(value):
                bad(name, "must be a finite number")
            object.__setattr__(self, name, float(value))
        for name in ("seed", "iterations"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int):
                bad(name, "must be an integer")
        if not 0 < self.theta < 60:
            bad("theta", "must be in (0, 60) degrees")
        if self.thickness < 2:
            bad("thickness", "must be at least 2 d")
        if self.length < 40:
            bad("length", "must be at least 40 d")
        if self.bed not in BEDS:
            bad("bed", f"must be one of {BEDS}")
        if self.drain not in DRAINS:
            bad("drain", f"must be one of {DRAINS}")
        if self.protocol not in PROTOCOLS:
            bad("protocol", f"must be one of {PROTOCOLS}")
        if self.protocol == "start":
            if not 0 < self.tilt_rate <= 1:
                bad("tilt_rate", "must be in (0, 1] degrees per sqrt(d/g)")
            if not self.theta < self.theta_max < 60:
                bad("theta_max", "must lie between theta and 60 degrees")
            if self.start_displacement <= 0:
                bad("start_displacement", "must be positive")
            defaults = {f.name: f.default for f in fields(self)}
            for name in STOP_ONLY:
                if getattr(self, name) != defaults[name]:
                    bad(name, "is not used by the start protocol (leave its default)")
        if self.seed < 0:
            bad("seed", "must be >= 0")
        if self.feed_time < 0:
            bad("feed_time", "must be >= 0")
        if self.max_time <= 0:
            bad("max_time", "must be positive")
        if not 0 < self.window <= 0.6:
            bad("window", "must be in (0, 0.6] (a fraction of the chute, away from its ends)")
        if self.steady_span < 20:
            bad("steady_span", "must be at least 20 sqrt(d/g)")
        if self.feed_time > 0 and self.steady_span > self.feed_time:
            bad("steady_span", "must not exceed feed_time")
        if not 1 <= self.iterations <= 1000:
            bad("iterations", "must be in 1..1000")
        if not 0 <= self.polydispersity < 0.5:
            bad("polydispersity", "must be in [0, 0.5)")
        if self.dt <= 0 or self.dt > DT_STABLE_PER_SQRT_DMIN * math.sqrt(1 - self.polydispersity):
            bad("dt", "must be positive and stable (<= 0.05 sqrt(d_min/g))")
        if not 0 < self.collision_slop <= 0.1:
            bad("collision_slop", "must be in (0, 0.1] d")
        for name in ("settle_energy", "monitor_interval", "frame_interval", "rest_speed"):
            if getattr(self, name) <= 0:
                bad(name, "must be positive")
        if self.rest_hold < 0:
            bad("rest_hold", "must be >= 0")
        if self.velocity_dtype not in VELOCITY_DTYPES:
            bad("velocity_dtype", f"must be one of {VELOCITY_DTYPES}")
        if self.expected_grains > MAX_GRAINS:
            bad("thickness", f"with length {self.length:g} needs more than {MAX_GRAINS} grains")

    @property
    def tan_theta(self) -> float:
        return math.tan(math.radians(self.theta))

    @property
    def gravity(self) -> tuple:
        """Gravity (along the bed, normal to it) with |g| = 1: (sin theta, -cos theta)."""
        t = math.radians(self.theta)
        return (math.sin(t), -math.cos(t))

    @property
    def mean_grain_area(self) -> float:
        half_range = 0.5 * self.polydispersity
        return math.pi * (0.25 + half_range ** 2 / 3.0)

    @property
    def expected_grains(self) -> int:
        """Grains rained in: fill length x thickness at the packing guess."""
        return max(1, round(PACKING_GUESS * self.length * self.thickness / self.mean_grain_area))

    def slope_at(self, t: float) -> float:
        """The bed's slope at flow time t [degrees]: theta, raised at tilt_rate by ``"start"``."""
        if self.protocol != "start":
            return self.theta
        return min(self.theta + self.tilt_rate * t, self.theta_max)

    @property
    def ramp_time(self) -> float:
        """``"start"``: flow time at which the slope reaches theta_max [sqrt(d/g)]."""
        return (self.theta_max - self.theta) / self.tilt_rate

    @property
    def steps_per_monitor(self) -> int:
        return max(1, round(self.monitor_interval / self.dt))

    @property
    def monitors_per_frame(self) -> int:
        return max(1, round(self.frame_interval / (self.steps_per_monitor * self.dt)))

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "InclineParams":
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in names})
