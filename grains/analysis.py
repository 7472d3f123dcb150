"""Power-law fits of ensemble results: y = k a^n by log-log least squares."""

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy import stats

#: Confidence level of the reported intervals.
CONFIDENCE = 0.95


@dataclass(frozen=True)
class PowerLawFit:
    """Fit of ``y = prefactor * a ** exponent``; intervals are 95 % (t distribution).

    Attributes
    ----------
    prefactor, exponent : float
    prefactor_ci, exponent_ci : tuple of float
        95 % confidence intervals.
    points : int
        Number of (a, y) points fitted.
    residual_std : float
        Standard deviation of the log residuals.
    """

    prefactor: float
    exponent: float
    prefactor_ci: tuple
    exponent_ci: tuple
    points: int
    residual_std: float

    def to_dict(self) -> dict:
        return asdict(self)

    def __str__(self):
        return (f"y = {self.prefactor:.3g} a^{self.exponent:.3f}  "
                f"(prefactor 95% [{self.prefactor_ci[0]:.3g}, {self.prefactor_ci[1]:.3g}], "
                f"exponent 95% [{self.exponent_ci[0]:.3f}, {self.exponent_ci[1]:.3f}], "
                f"{self.points} points)")


def fit_power_law(a, y) -> PowerLawFit:
    """Fit ``log y = log k + n log a`` by least squares.

    Parameters
    ----------
    a, y : array_like
        Positive abscissae and ordinates (each run is one point).
    """
    a = np.asarray(a, float)
    y = np.asarray(y, float)
    if a.shape != y.shape or a.ndim != 1:
        raise ValueError("a and y must be 1-d arrays of the same length")
    if len(a) < 3:
        raise ValueError(f"need at least 3 points to fit, got {len(a)}")
    if np.any(a <= 0) or np.any(y <= 0) or not np.all(np.isfinite(a * y)):
        raise ValueError("a and y must be positive and finite")
    if np.ptp(np.log(a)) == 0:
        raise ValueError("a must take at least two different values")
    res = stats.linregress(np.log(a), np.log(y))
    dof = len(a) - 2
    tq = stats.t.ppf(0.5 + CONFIDENCE / 2, dof)
    resid = np.log(y) - (res.intercept + res.slope * np.log(a))
    k = math.exp(res.intercept)
    return PowerLawFit(
        prefactor=k, exponent=res.slope,
        prefactor_ci=(math.exp(res.intercept - tq * res.intercept_stderr),
                      math.exp(res.intercept + tq * res.intercept_stderr)),
        exponent_ci=(res.slope - tq * res.stderr, res.slope + tq * res.stderr),
        points=len(a), residual_std=float(np.std(resid, ddof=2)))


def fit_csv(paths, column="runout", min_aspect=0.0, max_aspect=math.inf) -> PowerLawFit:
    """Fit ``column`` against ``aspect_measured`` over the rows of ensemble CSV files."""
    import pandas as pd

    frames = []
    for path in paths:
        try:
            frames.append(pd.read_csv(path))
        except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
            raise ValueError(f"cannot read ensemble CSV {path}: {exc}") from None
    df = pd.concat(frames, ignore_index=True)
    for name in ("aspect_measured", column):
        if name not in df.columns:
            raise ValueError(f"column {name!r} not in {', '.join(map(str, paths))}")
    df = df[(df["aspect_measured"] >= min_aspect) & (df["aspect_measured"] <= max_aspect)]
    df = df.dropna(subset=["aspect_measured", column])
    return fit_power_law(df["aspect_measured"].to_numpy(), df[column].to_numpy())


#: Fraction of the final front advance defining the front stop time.
FRONT_STOP_FRACTION = 0.99


def front_stop_time(t, runout, fraction=FRONT_STOP_FRACTION) -> float:
    """Return the time after which the front stays at or beyond ``fraction`` of its final advance.

    Parameters
    ----------
    t : array_like
        Increasing monitor times [t0].
    runout : array_like
        Front (r - r0)/r0 at those times (e.g. ``Run.front.r_thick``).
    fraction : float
        Fraction of the final value ``runout[-1]``.

    Returns
    -------
    float
        The first monitor time from which ``runout >= fraction * runout[-1]``
        holds to the end [t0].
    """
    t = np.asarray(t, float)
    r = np.asarray(runout, float)
    if t.shape != r.shape or t.ndim != 1 or len(t) == 0:
        raise ValueError("t and runout must be 1-d arrays of the same non-zero length")
    if not 0 < fraction <= 1:
        raise ValueError(f"fraction must be in (0, 1], got {fraction!r}")
    below = np.nonzero(r < fraction * r[-1])[0]
    return float(t[0] if len(below) == 0 else t[min(below[-1] + 1, len(t) - 1)])
