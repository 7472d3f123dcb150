"""Declarative initial states.

Each state returns exact cell averages of depth ``h`` and momentum ``hu`` on
a :class:`~shallow.grid.Grid` (step functions are averaged with exact volume
weights, so a column's initial volume is exact in both geometries). The
scene then raises every depth to at least the prelayer ``eps``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .errors import ParameterError, require_finite
from .grid import Grid


@dataclass(frozen=True)
class Uniform:
    """A uniform layer of depth ``h`` moving at velocity ``u``."""

    h: float
    u: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "h", require_finite("h", self.h, nonnegative=True))
        object.__setattr__(self, "u", require_finite("u", self.u))

    def cell_averages(self, grid: Grid):
        h = np.full(grid.cells, self.h)
        return h, h * self.u

    def far_field_depth(self) -> float:
        return self.h


@dataclass(frozen=True)
class Step:
    """Depth ``h_left`` for x < ``at`` and ``h_right`` beyond (a dam break)."""

    at: float
    h_left: float
    h_right: float
    u_left: float = 0.0
    u_right: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "at", require_finite("dam_at", self.at))
        object.__setattr__(self, "h_left", require_finite("h_left", self.h_left, nonnegative=True))
        object.__setattr__(self, "h_right", require_finite("h_right", self.h_right, nonnegative=True))
        object.__setattr__(self, "u_left", require_finite("u_left", self.u_left))
        object.__setattr__(self, "u_right", require_finite("u_right", self.u_right))

    def cell_averages(self, grid: Grid):
        if not grid.edges[0] < self.at < grid.edges[-1]:
            raise ParameterError("dam_at", f"the dam at {self.at} is outside the domain "
                                 f"[{grid.edges[0]}, {grid.edges[-1]}]")
        left = grid.overlap_fraction(grid.edges[0], self.at)
        h = left * self.h_left + (1 - left) * self.h_right
        hu = left * self.h_left * self.u_left + (1 - left) * self.h_right * self.u_right
        return h, hu

    def far_field_depth(self) -> float:
        return self.h_right


@dataclass(frozen=True)
class Column:
    """Depth ``height`` on r <= ``radius`` at rest, ``base`` beyond."""

    radius: float
    height: float
    base: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "radius", require_finite("radius", self.radius, positive=True))
        object.__setattr__(self, "height", require_finite("height", self.height, nonnegative=True))
        object.__setattr__(self, "base", require_finite("base", self.base, nonnegative=True))

    def cell_averages(self, grid: Grid):
        if self.radius >= grid.edges[-1]:
            raise ParameterError("length", f"the domain (to {grid.edges[-1]}) must extend beyond "
                                 f"the column radius {self.radius}")
        inside = grid.overlap_fraction(grid.edges[0], self.radius)
        h = inside * self.height + (1 - inside) * self.base
        return h, np.zeros(grid.cells)

    def far_field_depth(self) -> float:
        return self.base


@dataclass(frozen=True)
class CellValues:
    """Explicit cell averages (random piles in property tests)."""

    h: tuple
    hu: tuple | None = None

    def __post_init__(self):
        h = _float_array("h", self.h)
        if h.ndim != 1 or not np.all(np.isfinite(h)) or np.any(h < 0):
            raise ParameterError("h", "cell depths must be a 1-d sequence of finite values >= 0")
        object.__setattr__(self, "h", tuple(h.tolist()))
        if self.hu is not None:
            hu = _float_array("hu", self.hu)
            if hu.shape != h.shape or not np.all(np.isfinite(hu)):
                raise ParameterError("hu", "momenta must be finite and match h in length")
            object.__setattr__(self, "hu", tuple(hu.tolist()))

    def cell_averages(self, grid: Grid):
        if len(self.h) != grid.cells:
            raise ParameterError("h", f"{len(self.h)} values for {grid.cells} cells")
        h = np.array(self.h)
        hu = np.zeros_like(h) if self.hu is None else np.array(self.hu)
        return h, hu

    def far_field_depth(self) -> float:
        return self.h[-1]


@dataclass(frozen=True)
class Profile:
    """Point values ``func(x) -> (h, hu)`` at cell centres (smooth data)."""

    func: Callable[[np.ndarray], tuple]

    def __post_init__(self):
        if not callable(self.func):
            raise ParameterError("func", "Profile needs a callable func(x) -> (h, hu)")

    def cell_averages(self, grid: Grid):
        h, hu = self.func(grid.centres)
        h = np.broadcast_to(np.asarray(h, dtype=float), (grid.cells,)).copy()
        hu = np.broadcast_to(np.asarray(hu, dtype=float), (grid.cells,)).copy()
        if not (np.all(np.isfinite(h)) and np.all(np.isfinite(hu)) and np.all(h >= 0)):
            raise ParameterError("initial", "profile must give finite h >= 0 and finite hu")
        return h, hu

    def far_field_depth(self) -> float:
        return float("nan")


def _float_array(name, values):
    if isinstance(values, (str, bytes)):
        raise ParameterError(name, f"expected a sequence of numbers, got {values!r}")
    try:
        return np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, "expected a sequence of numbers") from None


INITIAL_TYPES = (Uniform, Step, Column, CellValues, Profile)
