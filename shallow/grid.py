r"""Uniform finite-volume grids in planar or axisymmetric geometry.

All geometry lives here: the solver only ever sees face areas and cell
volumes, so there is no ``if planar`` anywhere else.

For the metric exponent :math:`k` (0 planar, 1 axisymmetric) a face at
:math:`r` has area :math:`A = r^k` and the cell :math:`[r_-, r_+]` has
volume :math:`V = (r_+^{k+1} - r_-^{k+1})/(k+1)` (per unit width in the
planar case, per radian in the axisymmetric one). At the axis ``r = 0`` the
face area is exactly zero, so no flux crosses it and no ``1/r`` is ever
evaluated.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .errors import ParameterError, require_choice, require_finite

GEOMETRIES = {"planar": 0, "axisymmetric": 1}
MIN_CELLS = 10
MAX_CELLS = 50_000_000      # 800 MB per field: beyond this a run cannot fit in memory


@dataclass(frozen=True)
class Grid:
    """A uniform grid of ``cells`` cells on ``[origin, origin + length]``.

    Parameters
    ----------
    geometry : {'planar', 'axisymmetric'}
    length : float
        Domain length (units of r0 in the paper's scaling).
    cells : int
        Number of cells, at least 10.
    origin : float
        Left end. Must be >= 0 in axisymmetric geometry (the radius);
        a planar grid may start at a negative x (a full, unmirrored domain).
    """

    geometry: str
    length: float
    cells: int
    origin: float = 0.0

    def __post_init__(self):
        require_choice("geometry", self.geometry, GEOMETRIES)
        object.__setattr__(self, "length", require_finite("length", self.length, positive=True))
        cells = require_finite("cells", self.cells, integer=True)
        if cells < MIN_CELLS:
            raise ParameterError("cells", f"must be >= {MIN_CELLS}, got {cells}")
        if cells > MAX_CELLS:
            raise ParameterError("cells", f"must be <= {MAX_CELLS}, got {cells}")
        object.__setattr__(self, "cells", cells)
        object.__setattr__(self, "origin", require_finite("origin", self.origin))
        if self.k == 1 and self.origin < 0:
            raise ParameterError("origin", "an axisymmetric grid cannot start at r < 0")

    @property
    def k(self) -> int:
        """Metric exponent: 0 planar, 1 axisymmetric."""
        return GEOMETRIES[self.geometry]

    @property
    def dx(self) -> float:
        return self.length / self.cells

    @cached_property
    def edges(self) -> np.ndarray:
        """Face positions, shape (cells + 1,)."""
        return self.origin + self.dx * np.arange(self.cells + 1)

    @cached_property
    def centres(self) -> np.ndarray:
        """Cell-centre positions, shape (cells,)."""
        return self.origin + self.dx * (np.arange(self.cells) + 0.5)

    @cached_property
    def face_area(self) -> np.ndarray:
        """Face areas r^k, shape (cells + 1,)."""
        return self.edges ** self.k if self.k else np.ones(self.cells + 1)

    @cached_property
    def volume(self) -> np.ndarray:
        """Cell volumes, shape (cells,)."""
        return self.volume_between(self.edges[:-1], self.edges[1:])

    @cached_property
    def cfl_width(self) -> np.ndarray:
        """Width of each cell as seen by its larger face, V / max(A-, A+).

        A wave entering through the larger face sweeps volume A s dt; keeping
        it below V is the CFL condition in the metric. Planar: dx; the axis
        cell of an axisymmetric grid: dx / 2.
        """
        return self.volume / np.maximum(self.face_area[:-1], self.face_area[1:])

    def volume_between(self, a, b):
        """Exact volume of the shell a <= r <= b (elementwise, a <= b)."""
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        kp1 = self.k + 1
        if self.k == 0:
            return b - a
        return (b ** kp1 - a ** kp1) / kp1

    def overlap_fraction(self, a: float, b: float) -> np.ndarray:
        """Fraction of each cell's volume inside [a, b], exact, shape (cells,)."""
        lo = np.clip(self.edges[:-1], a, b)
        hi = np.clip(self.edges[1:], a, b)
        return self.volume_between(lo, hi) / self.volume

    def integrate(self, values: np.ndarray) -> float:
        """Volume integral of a cell-averaged field."""
        return float(np.dot(self.volume, values))
