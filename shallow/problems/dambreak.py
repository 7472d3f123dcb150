"""Dam breaks: Ritter (dry downstream) and Stoker (wet downstream).

No rain and no friction unless asked: a frictionless dam break pays for
neither.
"""
from __future__ import annotations

from ..effects import CoulombFriction, EarthPressure
from ..grid import Grid
from ..initial import Step
from ..scene import Scene


def dambreak_scene(h_left: float = 1.0, h_right: float = 0.0, dam_at: float = 20.0,
                   length: float = 40.0, cells: int = 2000, geometry: str = "planar",
                   t_end: float = 1.0, mu: float = 0.0, K: float = 1.0, eps: float = 1e-7,
                   g: float = 2.0, right: str = "wall", origin: float = 0.0,
                   left: str = "symmetry") -> Scene:
    """Build a dam break: depth h_left for x < dam_at, h_right beyond (>= eps)."""
    effects = [EarthPressure(K)]
    if mu:
        effects.append(CoulombFriction(mu))
    initial = Step(at=dam_at, h_left=h_left, h_right=h_right)
    return Scene(grid=Grid(geometry, length, cells, origin=origin), initial=initial,
                 effects=tuple(effects), t_end=t_end, eps=eps, g=g, left=left, right=right,
                 front_threshold=1e-3 * max(initial.h_left, 1e-300), name="dambreak")
