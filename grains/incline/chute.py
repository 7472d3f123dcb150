"""The chute: a layer of the collapse's grains on a bed inclined at theta.

The bed stays horizontal in the simulation and gravity is tilted instead:
``g = (sin theta, -cos theta)`` with ``|g| = 1``, so x runs down the slope and
y normal to the bed, both in mean diameters d. The chute spans
``-L/2 <= x <= L/2`` with a fixed wall at the upstream end ``x = -L/2``; its
downstream end ``x = L/2`` is open: a grain whose centre passes
``L/2 + EXIT_MARGIN`` has left the chute. (The collapse's floor segment runs
on beyond, so the last grains before the end still meet the same bed; only
what happens far from both ends is measured.)

Preparation: the collapse's layered rain (:mod:`grains.prepare`) into a box
of width L between two walls, under vertical gravity, until settled: the same
radii, lattice, batches and settle test as the collapses' columns. Then
gravity is tilted and the downstream wall removed.

Removed grains (the drain phase) leave the pymunk space and the scene's
arrays; ``index`` keeps each remaining grain's index in creation order, so
frames keep one column per grain (NaN once it has gone).
"""

import math

import numpy as np

from ..params import RunParams
from ..prepare import PrepareState, _release_batch, grain_radii, rain_positions
from ..scene import ROUGH_FLOOR_LEVEL, Scene
from ..units import GRAVITY
from .params import InclineParams

#: A grain whose centre is this far past the downstream end has left [d].
EXIT_MARGIN = 1.0
#: Vertical step of the search for a free place for a recirculated grain [d].
FEED_SEARCH_STEP = 0.25
#: Highest a recirculated grain is put above where it left [d].
FEED_SEARCH_HEIGHT = 40.0


def bed_level(bed: str) -> float:
    """Height of the bed surface [d]: 0 on the flat floor, 0.5 on the rough bed."""
    return ROUGH_FLOOR_LEVEL if bed == "rough" else 0.0


def rain_params(p: InclineParams) -> RunParams:
    """The collapse parameters whose layered rain fills the chute's box (L x thickness).

    Only their preparation is used: the radii (same count formula), the
    lattice, the batches and the settle test of the collapses.
    """
    return RunParams(aspect=p.thickness / (0.5 * p.length), width=p.length, seed=p.seed,
                     dt=p.dt, iterations=p.iterations, collision_slop=p.collision_slop,
                     polydispersity=p.polydispersity, settle_energy=p.settle_energy,
                     rough_floor=p.bed == "rough", preparation="layers", snapshots=False)


class ChuteScene(Scene):
    """A :class:`grains.scene.Scene` whose grains can leave and be put back.

    Attributes
    ----------
    index : ndarray of int
        Creation-order index of each grain still in the chute.
    total : int
        Grains created.
    created_radius : ndarray
        Radii of every grain created, in creation order [d].
    """

    def __init__(self, iterations: int, collision_slop: float):
        super().__init__(iterations, collision_slop)
        self.index = np.zeros(0, dtype=np.int64)
        self.total = 0
        self.created_radius = np.zeros(0)

    def add_grains(self, x, y, radius, vx=None, vy=None) -> None:
        n = len(np.atleast_1d(x))
        super().add_grains(x, y, radius, vx, vy)
        self.index = np.concatenate([self.index, np.arange(self.total, self.total + n)])
        self.created_radius = np.concatenate([self.created_radius, np.asarray(radius, float)])
        self.total += n

    def remove_grains(self, which) -> None:
        """Remove the grains at positions ``which`` (a boolean mask over the current grains)."""
        which = np.asarray(which, bool)
        if not which.any():
            return
        for k in np.flatnonzero(which):
            body = self.bodies[k]
            self.space.remove(body, *body.shapes)
        keep = ~which
        self.bodies = [b for b, k in zip(self.bodies, keep) if k]
        self.radius, self.mass, self.moment, self.index = (
            a[keep] for a in (self.radius, self.mass, self.moment, self.index))
        self._batch = None

    def recirculate(self, which, x, y, length: float) -> int:
        """Put the grains at positions ``which`` back at the upstream end, keeping their velocity.

        Pseudo-periodic: a grain that left at (x, y) comes back at
        ``x - L - EXIT_MARGIN`` (just inside the upstream wall, never behind it)
        and the same height, or the first place above it, in steps of
        FEED_SEARCH_STEP, where it overlaps nothing; if there is none up to
        FEED_SEARCH_HEIGHT it is put back where it was found free highest
        (counted in the return value: should stay 0).

        Returns
        -------
        int
            Grains for which no free place was found.
        """
        import pymunk

        crowded = 0
        x0 = -0.5 * length
        for k, xi, yi in zip(which, x, y):
            body = self.bodies[int(k)]
            r = float(self.radius[int(k)])
            own = next(iter(body.shapes))
            xn = max(x0 + r + 0.05, float(xi) - length - EXIT_MARGIN)
            yn = max(float(yi), r + 0.6)
            for _ in range(int(FEED_SEARCH_HEIGHT / FEED_SEARCH_STEP)):
                hits = [h for h in self.space.point_query((xn, yn), r, pymunk.ShapeFilter())
                        if h.shape is not own]
                if not hits:
                    break
                yn += FEED_SEARCH_STEP
            else:
                crowded += 1
            body.position = (xn, yn)
            self.space.reindex_shapes_for_body(body)
        return crowded

    def tilt(self, theta_deg: float) -> None:
        """Tilt gravity to theta [degrees]: (g sin theta, -g cos theta)."""
        t = math.radians(theta_deg)
        self.space.gravity = (GRAVITY * math.sin(t), -GRAVITY * math.cos(t))

    def open_upstream(self) -> None:
        """Remove the upstream wall (x < 0): the drain of ``InclineParams.drain == "open"``."""
        upstream = [w for w in self.walls if w.a.x < 0]
        self.space.remove(*upstream)
        self.walls = [w for w in self.walls if w.a.x > 0]

    def open_downstream(self) -> None:
        """Remove the downstream wall (x > 0), keep the upstream one."""
        downstream = [w for w in self.walls if w.a.x > 0]
        self.space.remove(*downstream)
        self.walls = [w for w in self.walls if w.a.x < 0]

    def full_frame(self, arrays):
        """Return x, y, vx, vy over every grain created (NaN for grains gone)."""
        out = []
        for a in arrays[:4]:
            full = np.full(self.total, np.nan)
            full[self.index] = a
            out.append(full)
        return out


def start_chute(p: InclineParams):
    """Build the chute's box with the first batch of the layered rain.

    Returns
    -------
    scene : ChuteScene
    prep : grains.prepare.PrepareState
    rain : grains.params.RunParams
        The parameters :func:`grains.prepare.advance_preparation` settles it with.
    """
    from ..prepare import WALL_HEIGHT_FACTOR, WALL_HEIGHT_MARGIN

    rain = rain_params(p)
    rng = np.random.default_rng(p.seed)
    radius = grain_radii(rain, rng)
    x, y, vx, vy = rain_positions(radius, p.length, rng)
    scene = ChuteScene(p.iterations, p.collision_slop)
    if p.bed == "rough":
        # fixed disks under the whole chute and a little beyond its open end
        scene.add_rough_floor(0.5 * p.length + 2.0)
        y = y + ROUGH_FLOOR_LEVEL
    scene.add_walls(0.5 * p.length, WALL_HEIGHT_FACTOR * float(y.max()) + WALL_HEIGHT_MARGIN)
    prep = PrepareState(fall_time=0.0, initial_energy=0.0, pending=(x, y, vx, vy, radius))
    _release_batch(scene, prep, 0.0, float(y.min()))
    return scene, prep, rain


def leaving(x, y, p: InclineParams):
    """Mask of grains that have left the chute (past an open end, or fallen off it)."""
    return ((x > 0.5 * p.length + EXIT_MARGIN) | (x < -0.5 * p.length - EXIT_MARGIN)
            | (y < -2.0))
