"""Numerical options, kept apart from the physics of a scene."""
from __future__ import annotations

from dataclasses import dataclass

from .errors import ParameterError, require_finite
from .muscl import LIMITERS
from .riemann import SOLVERS


@dataclass(frozen=True)
class Numerics:
    """How a scene is solved.

    Parameters
    ----------
    solver : str
        Name of a registered Riemann solver (``shallow.riemann.SOLVERS``).
    cfl : float or None
        Target Courant number, 0 < cfl <= 1 (first order) or <= 0.5 (second
        order, where positivity needs it). Default: 0.9, or 0.45 at order 2.
    dt : float or None
        Fixed time step. Whenever it would break the CFL limit it is reduced
        for that step, and the number of reductions is reported.
    dry_tolerance : float or None
        Cells with h <= this carry no velocity. Default: 2 eps, floored at
        1e-14 so eps = 0 still works.
    stop_at_rest : bool
        End the run once everything is at rest (after any rain).
    sample_every : float
        Interval between recorded front positions (units of t0).
    max_steps : int
    order : int
        1: first-order Godunov (:mod:`shallow.kernel`, the default);
        2: MUSCL-Hancock with limited slopes (:mod:`shallow.muscl`).
    limiter : str
        Slope limiter at order 2: 'minmod' or 'mc' (monotonised central).
    active_window : bool
        Step only the cells that can change (:mod:`shallow.loop`; the results
        are the same to the bit). False steps every cell: for verification.
    """

    solver: str = "roe"
    cfl: float | None = None
    dt: float | None = None
    dry_tolerance: float | None = None
    stop_at_rest: bool = True
    sample_every: float = 0.01
    max_steps: int = 50_000_000
    order: int = 1
    limiter: str = "minmod"
    active_window: bool = True

    def __post_init__(self):
        if not isinstance(self.solver, str) or self.solver not in SOLVERS:
            raise ParameterError("solver", f"unknown solver {self.solver!r}; choose one of {sorted(SOLVERS)}")
        if self.order not in (1, 2) or isinstance(self.order, bool):
            raise ParameterError("order", f"must be 1 or 2, got {self.order!r}")
        if self.limiter not in LIMITERS:
            raise ParameterError("limiter", f"unknown limiter {self.limiter!r}; "
                                 f"choose one of {sorted(LIMITERS)}")
        if self.cfl is None:
            object.__setattr__(self, "cfl", 0.9 if self.order == 1 else 0.45)
        cfl = require_finite("cfl", self.cfl, positive=True)
        if cfl > 1:
            raise ParameterError("cfl", f"must be <= 1 for a first-order explicit scheme, got {cfl}")
        if self.order == 2 and cfl > 0.5:
            raise ParameterError("cfl", f"must be <= 0.5 at order 2 (positivity of MUSCL-Hancock), "
                                 f"got {cfl}")
        object.__setattr__(self, "cfl", cfl)
        if self.dt is not None:
            object.__setattr__(self, "dt", require_finite("dt", self.dt, positive=True))
        if self.dry_tolerance is not None:
            object.__setattr__(self, "dry_tolerance",
                               require_finite("dry_tolerance", self.dry_tolerance, positive=True))
        object.__setattr__(self, "sample_every",
                           require_finite("sample_every", self.sample_every, positive=True))
        object.__setattr__(self, "max_steps", require_finite("max_steps", self.max_steps,
                                                             integer=True, positive=True))
        if not isinstance(self.stop_at_rest, bool):
            raise ParameterError("stop_at_rest", "must be True or False")
        if not isinstance(self.active_window, bool):
            raise ParameterError("active_window", "must be True or False")

    def dry_depth(self, eps: float) -> float:
        if self.dry_tolerance is not None:
            return self.dry_tolerance
        return max(2.0 * eps, 1e-14)
