"""The pymunk scene: floor, box walls and disks, with array access.

Coordinates: x from the column's centre line (x = 0 at the middle of the box),
y up from the floor surface, both in mean diameters d. Disk density is 1 per
unit area, so the mass of a disk of radius r is pi r^2.
"""

import math
import time

import numpy as np
import pymunk
import pymunk.batch


from .materials import GRAIN_MATERIAL
from .units import GRAVITY

#: Thickness radius of the static floor and wall segments [d].
SEGMENT_RADIUS = 1.0
#: Half-length of the flat floor [d]; grains beyond it count as escaped.
FLOOR_HALF_LENGTH = 20_000.0
#: Diameter of the fixed disks of the optional rough floor [d].
ROUGH_DISK_DIAMETER = 1.0
#: Surface level of the rough floor (tops of its fixed disks) [d].
ROUGH_FLOOR_LEVEL = 0.5 * ROUGH_DISK_DIAMETER
#: Half-length of the optional rough floor, in units of r0.
ROUGH_FLOOR_HALF_LENGTH_R0 = 80.0
#: Body fields read in one batch call, packed in this order per body.
_STATE_FIELDS = (pymunk.batch.BodyFields.BODY_ID | pymunk.batch.BodyFields.POSITION
                 | pymunk.batch.BodyFields.VELOCITY | pymunk.batch.BodyFields.ANGULAR_VELOCITY)
#: Floats per body in a batch record: x, y, vx, vy, omega.
_STATE_STRIDE = 5


class Scene:
    """A pymunk space with its grains in creation order (picklable).

    Attributes
    ----------
    space : pymunk.Space
    bodies : list of pymunk.Body
        The grains, in creation order (do not rely on pymunk ids).
    radius, mass, moment : ndarray
        Per-grain radius [d], mass [d^2] and moment of inertia [d^4].
    walls : list of pymunk.Shape
        The two box walls while they exist.
    time : float
        Simulated time of the current phase [sqrt(d/g)].
    steps : int
        Steps taken in the current phase.
    steps_total : int
        Steps taken in all phases.
    stepping_s : float
        Wall-clock seconds spent inside :meth:`step` over all phases (the
        engine's share of a run's wall time).
    """

    def __init__(self, iterations: int, collision_slop: float):
        self.space = pymunk.Space(threaded=False)
        self.space.gravity = (0.0, -GRAVITY)
        self.space.iterations = iterations
        self.space.collision_slop = collision_slop
        self.bodies = []
        self.radius = np.zeros(0)
        self.mass = np.zeros(0)
        self.moment = np.zeros(0)
        self.walls = []
        self.time = 0.0
        self.steps = 0
        self.steps_total = 0
        self.stepping_s = 0.0
        self._batch = None
        self._add_floor()

    def __getstate__(self):
        # The batch buffer is a C object, and the id map is made of pointers
        # that change when the space is unpickled: both are rebuilt on demand.
        state = self.__dict__.copy()
        state["_batch"] = None
        return state

    def _add_floor(self) -> None:
        body = self.space.static_body
        seg = pymunk.Segment(body, (-FLOOR_HALF_LENGTH, -SEGMENT_RADIUS),
                             (FLOOR_HALF_LENGTH, -SEGMENT_RADIUS), SEGMENT_RADIUS)
        GRAIN_MATERIAL.apply(seg)
        self.space.add(seg)

    def add_rough_floor(self, half_length: float) -> None:
        """Add a row of fixed touching disks (centres at y = 0) over |x| < half_length.

        The surface the grains meet is then bumpy with tops at y = 0.5 d.
        """
        body = self.space.static_body
        r = 0.5 * ROUGH_DISK_DIAMETER
        n = int(half_length / ROUGH_DISK_DIAMETER)
        shapes = []
        for i in range(-n, n + 1):
            c = pymunk.Circle(body, r, (i * ROUGH_DISK_DIAMETER, 0.0))
            GRAIN_MATERIAL.apply(c)
            shapes.append(c)
        self.space.add(*shapes)

    def add_walls(self, half_width: float, height: float) -> None:
        """Add vertical walls whose inner faces are at x = +-half_width."""
        body = self.space.static_body
        for side in (-1.0, 1.0):
            xw = side * (half_width + SEGMENT_RADIUS)
            seg = pymunk.Segment(body, (xw, -SEGMENT_RADIUS), (xw, height), SEGMENT_RADIUS)
            GRAIN_MATERIAL.apply(seg)
            self.walls.append(seg)
            self.space.add(seg)

    def remove_walls(self) -> None:
        """Remove both walls at once."""
        self.space.remove(*self.walls)
        self.walls = []

    def add_grains(self, x, y, radius, vx=None, vy=None) -> None:
        """Add disks at centres (x, y) [d] with radii [d] and initial velocities."""
        x = np.asarray(x, float)
        y = np.asarray(y, float)
        radius = np.asarray(radius, float)
        vx = np.zeros_like(x) if vx is None else np.asarray(vx, float)
        vy = np.zeros_like(x) if vy is None else np.asarray(vy, float)
        mass = math.pi * radius ** 2
        moment = 0.5 * mass * radius ** 2
        for i in range(len(x)):
            b = pymunk.Body(float(mass[i]), float(moment[i]))
            b.position = (float(x[i]), float(y[i]))
            b.velocity = (float(vx[i]), float(vy[i]))
            c = pymunk.Circle(b, float(radius[i]))
            GRAIN_MATERIAL.apply(c)
            self.space.add(b, c)
            self.bodies.append(b)
        self._batch = None
        self.radius = np.concatenate([self.radius, radius])
        self.mass = np.concatenate([self.mass, mass])
        self.moment = np.concatenate([self.moment, moment])

    def step(self, dt: float, n: int = 1, rolling_resistance: float = 0.0) -> None:
        """Advance n steps of dt, optionally applying rolling resistance."""
        start = time.perf_counter()
        step = self.space.step
        for _ in range(n):
            step(dt)
            if rolling_resistance > 0:
                self._apply_rolling_resistance(dt, rolling_resistance)
        self.steps += n
        self.steps_total += n
        self.time = self.steps * dt
        self.stepping_s += time.perf_counter() - start

    def _apply_rolling_resistance(self, dt: float, mu_r: float) -> None:
        # Torque mu_r m g r on a disk of moment m r^2 / 2 reduces its spin by
        # 2 mu_r g dt / r per step, never reversing it.
        for b, r in zip(self.bodies, self.radius):
            w = b.angular_velocity
            if w != 0.0:
                dw = 2.0 * mu_r * GRAVITY * dt / r
                b.angular_velocity = math.copysign(max(abs(w) - dw, 0.0), w)

    def reset_clock(self) -> None:
        """Start a new phase at time 0."""
        self.time = 0.0
        self.steps = 0

    def state_arrays(self):
        """Return x, y, vx, vy, omega of the grains as float64 arrays, in creation order.

        One batch read of the whole space (``pymunk.batch``), about 100 times
        faster than reading bodies attribute by attribute. The batch comes in
        the space's own body order, which is neither creation order nor fixed
        (sleeping moves bodies), so each record is placed by its body id; the
        static body, which the batch may include, is dropped.
        """
        if not self.bodies:
            return tuple(np.zeros(0) for _ in range(_STATE_STRIDE))
        if self._batch is None:
            ids = np.array([b.id for b in self.bodies], dtype=np.uintp)
            by_id = np.argsort(ids)
            self._batch = (pymunk.batch.Buffer(), ids[by_id], by_id)
        buffer, sorted_ids, by_id = self._batch
        buffer.clear()
        pymunk.batch.get_space_bodies(self.space, _STATE_FIELDS, buffer)
        ids = np.frombuffer(buffer.int_buf(), dtype=np.uintp)
        records = np.frombuffer(buffer.float_buf()).reshape(-1, _STATE_STRIDE)
        n = len(self.bodies)
        slot = np.minimum(np.searchsorted(sorted_ids, ids), n - 1)
        grain = sorted_ids[slot] == ids  # the static body may come too
        if np.count_nonzero(grain) != n:
            raise RuntimeError("the space's bodies are not the scene's grains")
        if not grain.all():
            slot, records = slot[grain], records[grain]
        out = np.empty((_STATE_STRIDE, n))
        out[:, by_id[slot]] = records.T
        return out[0], out[1], out[2], out[3], out[4]

    def energies(self, arrays=None):
        """Return (kinetic, potential) energy [m g d units, density 1]."""
        x, y, vx, vy, w = self.state_arrays() if arrays is None else arrays
        kinetic = 0.5 * np.sum(self.mass * (vx ** 2 + vy ** 2) + self.moment * w ** 2)
        potential = GRAVITY * np.sum(self.mass * y)
        return float(kinetic), float(potential)
