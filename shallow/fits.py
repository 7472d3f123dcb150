"""Power-law fits y = A a^n by log-log least squares, with 95% intervals."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats


@dataclass(frozen=True)
class PowerLaw:
    """y = prefactor * a**exponent fitted on ``n`` points over [a_min, a_max]."""

    prefactor: float
    exponent: float
    prefactor_ci: tuple
    exponent_ci: tuple
    n: int
    a_min: float
    a_max: float

    def __call__(self, a):
        return self.prefactor * np.asarray(a, dtype=float) ** self.exponent

    def as_dict(self, prefix=""):
        return {f"{prefix}prefactor": self.prefactor, f"{prefix}exponent": self.exponent,
                f"{prefix}prefactor_lo": self.prefactor_ci[0], f"{prefix}prefactor_hi": self.prefactor_ci[1],
                f"{prefix}exponent_lo": self.exponent_ci[0], f"{prefix}exponent_hi": self.exponent_ci[1],
                f"{prefix}n": self.n, f"{prefix}a_min": self.a_min, f"{prefix}a_max": self.a_max}


def fit_power_law(a, y, a_min=-np.inf, a_max=np.inf, confidence=0.95) -> PowerLaw:
    """Least squares of log y on log a over a_min <= a <= a_max.

    Intervals are Student-t intervals of the regression coefficients (the
    prefactor's from that of log A). With two points the intervals are
    infinite; with fewer it raises ValueError.
    """
    a = np.asarray(a, dtype=float)
    y = np.asarray(y, dtype=float)
    keep = (a >= a_min) & (a <= a_max) & np.isfinite(y) & (y > 0)
    a, y = a[keep], y[keep]
    if a.size < 2:
        raise ValueError(f"a power-law fit needs >= 2 points in [{a_min}, {a_max}], got {a.size}")
    x, z = np.log(a), np.log(y)
    res = stats.linregress(x, z)
    dof = a.size - 2
    if dof > 0:
        tq = stats.t.ppf(0.5 + confidence / 2, dof)
        n_lo, n_hi = res.slope - tq * res.stderr, res.slope + tq * res.stderr
        c_lo, c_hi = res.intercept - tq * res.intercept_stderr, res.intercept + tq * res.intercept_stderr
    else:
        n_lo, n_hi, c_lo, c_hi = -np.inf, np.inf, -np.inf, np.inf
    return PowerLaw(float(np.exp(res.intercept)), float(res.slope),
                    (float(np.exp(c_lo)), float(np.exp(c_hi))), (float(n_lo), float(n_hi)),
                    int(a.size), float(a.min()), float(a.max()))
