"""Frozen, validated parameters of one grain-column collapse run.

All lengths are in mean grain diameters ``d``, times in ``sqrt(d/g)`` unless a
field says ``t0`` (the paper's ``sqrt(2 r0 / g)``).
"""

import math
from dataclasses import asdict, dataclass, fields

#: Largest stable step, in units of sqrt(d_min / g) where d_min is the smallest
#: grain diameter: measured with pymunk 7.4 (dt 0.05 stable, 0.1 compacts the pile
#: to an unphysical packing and leaks grains through walls, 0.2 blows up).
DT_STABLE_PER_SQRT_DMIN = 0.05
#: Smallest allowed box width [d] (the issue's lower bound).
MIN_WIDTH = 5.0
#: Largest number of grains a run may ask for (guards against absurd aspects).
MAX_GRAINS = 200_000
#: Solid fraction assumed to size N before the column is measured (notes: 0.80-0.81).
PACKING_GUESS = 0.805
VELOCITY_DTYPES = ("float32", "float16")
#: Column preparations (see :mod:`grains.prepare`).
PREPARATIONS = ("cloud", "layers")
#: The preparation of every run stored before the field existed: a parameter dict
#: without ``preparation`` is read as this, whatever :class:`RunParams` defaults to.
PREPARATION_BEFORE_FIELD = "cloud"
#: What every run stored (or checkpointed) before a field existed had: a parameter
#: dict or pickle without the field is read with this value, whatever the default.
BEFORE_FIELD = {"preparation": PREPARATION_BEFORE_FIELD, "rebuild_steps": 0}


def _finite(value) -> bool:
    try:
        return math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


@dataclass(frozen=True)
class RunParams:
    """Parameters of one run; invalid values raise ``ValueError`` naming the field.

    Attributes
    ----------
    aspect : float
        Target aspect ratio ``a = h0 / r0`` of the column (> 0). The measured
        value is reported separately.
    width : float
        Box width ``2 r0`` [d], >= 5. Default 40.
    seed : int
        Seed of the random size distribution and rain (>= 0).
    dt : float
        Time step [sqrt(d/g)]; must not exceed ``max_stable_dt``.
    iterations : int
        pymunk solver iterations per step.
    collision_slop : float
        Allowed overlap [d] (pymunk default 0.1 is too large for d = 1).
    polydispersity : float
        Radii are uniform in ``0.5 (1 +- polydispersity)`` [d]; mean diameter 1.
    monitor_interval : float
        Interval of monitoring (front series, rest test, stability checks) [t0],
        rounded to a whole number of steps.
    snapshot_interval : float
        Interval of stored snapshots [t0]; rounded to a whole number of monitor
        intervals (at least one).
    snapshots : bool
        Store snapshots of positions and velocities (else only the front series).
    velocity_dtype : str
        ``"float32"`` or ``"float16"`` for stored velocities (positions are float32).
    max_time : float
        Longest collapse [t0]; a run stopped by it reports ``stopped_by = "max_time"``.
    rest_speed : float
        A grain is at rest when its speed is below this [sqrt(g d)].
    rest_hold : float
        The contiguous mass must stay at rest this long before the run stops [t0].
    front_gap : float
        Gap rule of the contiguous mass: grains closer than this (surface to
        surface) are connected [d].
    thick_threshold : float
        Thickness defining the thick front [d].
    settle_energy : float
        The rained column is settled when the mean kinetic energy per grain is
        below ``settle_energy * m_mean * g * d``.
    rough_floor : bool
        Optional effect: a row of fixed disks (diameter 1 d, touching) on the floor.
    rolling_resistance : float
        Optional effect: rolling-resistance coefficient (0 = off); each step the
        spin of every grain is reduced by ``2 mu_r g dt / r``.
    sleeping : bool
        Optional effect: pymunk sleeping of idle bodies during the collapse.
    preparation : str
        ``"cloud"`` (the reference: the whole rain cloud falls at once, so
        the top grains fall from about twice the column's height) or
        ``"layers"`` (rained in batches released a fixed small height above
        the current top of the pile, so every grain lands at about the same
        speed whatever the column's height); see :mod:`grains.prepare`.
    rebuild_steps : int
        Numerics: every this many steps the run replaces its pymunk space with
        one restored from its own checkpoint bytes (0 = never: every run stored
        before the field existed). A space that has stepped for long through a
        flowing collapse steps about twice as slowly as the same state restored
        (docs/grains.md, "A long-running process slows down too"); rebuilding
        keeps the cost at a fresh space's, and because a run with rebuilds
        checkpoints only where it rebuilds, a killed and resumed run steps
        exactly as an uninterrupted one. A restore changes the order in which
        chipmunk meets the contacts, so the realisation differs from the same
        seed's without rebuilds: a numerics setting, not a free speed-up.
    """

    aspect: float
    width: float = 40.0
    seed: int = 0
    dt: float = 0.02
    iterations: int = 10
    collision_slop: float = 0.01
    polydispersity: float = 0.2
    monitor_interval: float = 0.05
    snapshot_interval: float = 0.05
    snapshots: bool = True
    velocity_dtype: str = "float32"
    max_time: float = 40.0
    rest_speed: float = 0.05
    rest_hold: float = 1.0
    front_gap: float = 0.5
    thick_threshold: float = 1.5
    settle_energy: float = 1e-4
    rough_floor: bool = False
    rolling_resistance: float = 0.0
    sleeping: bool = False
    preparation: str = "cloud"
    rebuild_steps: int = 0

    def __post_init__(self):
        def bad(name, what):
            raise ValueError(f"{name} {what}, got {getattr(self, name)!r}")

        for name in ("aspect", "width", "dt", "collision_slop", "polydispersity",
                     "monitor_interval", "snapshot_interval", "max_time", "rest_speed", "rest_hold",
                     "front_gap", "thick_threshold", "settle_energy",
                     "rolling_resistance"):
            if isinstance(getattr(self, name), bool) or not _finite(getattr(self, name)):
                bad(name, "must be a finite number")
            object.__setattr__(self, name, float(getattr(self, name)))
        for name in ("seed", "iterations", "rebuild_steps"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int):
                bad(name, "must be an integer")
        for name in ("snapshots", "rough_floor", "sleeping"):
            if not isinstance(getattr(self, name), bool):
                bad(name, "must be a bool")
        if self.aspect <= 0:
            bad("aspect", "must be positive")
        if self.width < MIN_WIDTH:
            bad("width", f"must be at least {MIN_WIDTH:g} grain diameters")
        if self.seed < 0:
            bad("seed", "must be >= 0")
        if self.rebuild_steps < 0:
            bad("rebuild_steps", "must be >= 0 (0 = never)")
        if not 1 <= self.iterations <= 1000:
            bad("iterations", "must be in 1..1000")
        if not 0 <= self.polydispersity < 0.5:
            bad("polydispersity", "must be in [0, 0.5)")
        if self.dt <= 0:
            bad("dt", "must be positive")
        if self.dt > self.max_stable_dt:
            bad("dt", f"is too large for stability (max {self.max_stable_dt:.4g} sqrt(d/g))")
        if not 0 < self.collision_slop <= 0.1:
            bad("collision_slop", "must be in (0, 0.1] d")
        for name in ("monitor_interval", "snapshot_interval", "max_time", "rest_speed", "front_gap",
                     "thick_threshold", "settle_energy"):
            if getattr(self, name) <= 0:
                bad(name, "must be positive")
        if self.rest_hold < 0:
            bad("rest_hold", "must be >= 0")
        if self.rolling_resistance < 0:
            bad("rolling_resistance", "must be >= 0")
        if self.preparation not in PREPARATIONS:
            bad("preparation", f"must be one of {PREPARATIONS}")
        if self.velocity_dtype not in VELOCITY_DTYPES:
            bad("velocity_dtype", f"must be one of {VELOCITY_DTYPES}")
        if self.monitor_interval > self.max_time:
            bad("monitor_interval", "must not exceed max_time")
        if self.snapshot_interval < self.monitor_interval:
            bad("snapshot_interval", "must not be shorter than monitor_interval")
        if self.expected_grains > MAX_GRAINS:
            bad("aspect", f"with width {self.width:g} needs more than {MAX_GRAINS} grains")

    @property
    def r0(self) -> float:
        """Column half-width [d]."""
        return 0.5 * self.width

    @property
    def min_diameter(self) -> float:
        """Smallest grain diameter [d]."""
        return 1.0 - self.polydispersity

    @property
    def max_stable_dt(self) -> float:
        """Largest allowed dt [sqrt(d/g)]: 0.05 sqrt(d_min / g)."""
        return DT_STABLE_PER_SQRT_DMIN * math.sqrt(self.min_diameter)

    @property
    def mean_grain_area(self) -> float:
        """Mean disk area for radii uniform in 0.5 (1 +- p) [d^2]."""
        half_range = 0.5 * self.polydispersity
        return math.pi * (0.25 + half_range ** 2 / 3.0)

    @property
    def expected_grains(self) -> int:
        """Number of grains rained in: fills width x aspect*r0 at PACKING_GUESS."""
        return max(1, round(PACKING_GUESS * self.width * self.aspect * self.r0
                            / self.mean_grain_area))

    @property
    def monitors_per_snapshot(self) -> int:
        """Monitor intervals between stored snapshots."""
        return max(1, round(self.snapshot_interval / self.monitor_interval))

    def to_dict(self) -> dict:
        """Return the parameters as a JSON-ready dict."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "RunParams":
        """Build parameters from a dict, ignoring unknown keys.

        A dict without a field of :data:`BEFORE_FIELD` predates it and gets its value there.
        """
        names = {f.name for f in fields(cls)}
        data = {**BEFORE_FIELD, **data}
        return cls(**{k: v for k, v in data.items() if k in names})

    def __setstate__(self, state):
        # a checkpoint pickled before a field existed resumes with the value it ran with
        self.__dict__.update({**BEFORE_FIELD, **state})
