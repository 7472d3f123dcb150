r"""The physical effects a scene may call for.

The equations solved are, with metric exponent :math:`k` (0 planar,
1 axisymmetric),

.. math::

    \partial_t h + r^{-k}\partial_r (r^k h u) = q,

    \partial_t (hu) + r^{-k}\partial_r (r^k h u^2)
        = -\tfrac12 K g\, \partial_r h^2 - \mu g h\, \mathrm{sgn}(u),

Each term beyond the transport is an *effect*:

* :class:`EarthPressure` -- the pressure :math:`K g h^2/2` (always needed:
  it is what makes the system hyperbolic),
* :class:`CoulombFriction` -- basal friction :math:`\mu g h`, applied as the
  exact stopping projection,
* :class:`Rain` -- the paper's volume flux :math:`q = g t` on
  :math:`r \le r_0` for :math:`t \le t_f`, with zero horizontal momentum,
* :class:`ExternalSource` -- a prescribed source (manufactured solutions).

A scene lists the effects it needs and the solver computes only those.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .errors import ParameterError, require_finite


@dataclass(frozen=True)
class EarthPressure:
    """Earth-pressure coefficient K (ratio of horizontal to vertical stress)."""

    K: float = 1.0

    def __post_init__(self):
        # K is a ratio of stresses, O(1); above 1e3 the energies overflow nothing useful
        object.__setattr__(self, "K", require_finite("K", self.K, positive=True, upper=1e3))


@dataclass(frozen=True)
class CoulombFriction:
    """Constant Coulomb basal friction coefficient mu (>= 0)."""

    mu: float = 0.45

    def __post_init__(self):
        object.__setattr__(self, "mu", require_finite("mu", self.mu, nonnegative=True))


@dataclass(frozen=True)
class Rain:
    r"""The falling column as a rain of zero horizontal momentum.

    Volume flux per unit area :math:`q = g t` on ``|r| <= radius`` while
    :math:`t \le t_f = \sqrt{2\,\mathrm{fall\_height}/g}`, so the total rained
    depth is ``fall_height`` (= h0 - h_i for the paper's column).

    Parameters
    ----------
    radius : float
        Radius r0 of the raining zone (lengths in r0).
    fall_height : float
        Depth of material that rains down, h0 - h_i.
    """

    radius: float
    fall_height: float

    def __post_init__(self):
        object.__setattr__(self, "radius", require_finite("radius", self.radius, positive=True))
        object.__setattr__(self, "fall_height",
                           require_finite("fall_height", self.fall_height, nonnegative=True))

    def fall_time(self, g: float) -> float:
        """t_f = sqrt(2 fall_height / g)."""
        return float(np.sqrt(2.0 * self.fall_height / g))

    def depth_between(self, t0: float, t1: float, g: float) -> float:
        """Exact rained depth per unit area over [t0, t1]: int q dt."""
        tf = self.fall_time(g)
        a = min(max(t0, 0.0), tf)
        b = min(max(t1, 0.0), tf)
        return 0.5 * g * (b * b - a * a)


@dataclass(frozen=True)
class ExternalSource:
    """A prescribed source ``func(r, t) -> (s_h, s_hu)`` at cell centres.

    Used for manufactured solutions; evaluated in Python once per step, so it
    is a verification tool, not a fast path.
    """

    func: Callable[[np.ndarray, float], tuple]

    def __post_init__(self):
        if not callable(self.func):
            raise ParameterError("func", "ExternalSource needs a callable func(r, t)")


EFFECT_TYPES = (EarthPressure, CoulombFriction, Rain, ExternalSource)
