"""The start protocol's measurement: the slope at which a layer at rest starts to flow.

A layer rained at rest between the chute's two walls is tilted to theta and its
slope raised at a constant rate (``InclineParams.protocol == "start"``, the run
loop in :mod:`grains.incline.runner`). Its start angle is the slope at which the
window (the middle 0.3 of the chute, 52 d from either wall on 150 d) has moved a
given distance D down the slope, the window's mass-weighted speed integrated
over time (:func:`window_displacement`):

    X(t) = integral_0^t u(t') dt',      theta_start(D) = theta(t_D),   X(t_D) = D,

with ``theta(t) = theta0 + rate t``. Read at several D (:data:`THRESHOLDS`, in d):
below a tenth of a grain X is the creep and settling of a layer at rest; a layer
that has started runs through every D within a few sqrt(d/g), so the angles at
0.25-2 d agree when the onset is sharp, and their spread is stated with the result.
The layer's thickness h is the window's mean h_top before X first reaches the
smallest threshold (the layer at rest): (h, theta_start) is one point of
h_start(theta), the thickness above which a layer at rest on a slope theta flows
(Pouliquen & Forterre 2002).
"""

import math

import numpy as np

#: Displacements of the window at which the start angle is read [d].
THRESHOLDS = (0.1, 0.25, 0.5, 1.0, 2.0)
#: The threshold of the headline start angle ``theta_start`` [d]: a grain diameter.
MAIN_THRESHOLD = 1.0


def window_displacement(t, u) -> np.ndarray:
    """X(t) from the first monitor [d]: each interval at the speed measured at its end.

    The rule the run's own stop test accumulates (``InclineState.displacement``), so the
    run stops where this reaches ``start_displacement``.
    """
    t, u = np.asarray(t, float), np.asarray(u, float)
    if len(t) < 2:
        return np.zeros(len(t))
    return np.concatenate([[0.0], np.cumsum(u[1:] * np.diff(t))])


def crossing_time(t, x, level: float):
    """First time X reaches ``level`` (linear between monitors), or None."""
    t, x = np.asarray(t, float), np.asarray(x, float)
    above = np.flatnonzero(x >= level)
    if not len(above):
        return None
    k = int(above[0])
    if k == 0:
        return float(t[0])
    x0, x1 = x[k - 1], x[k]
    return float(t[k - 1] + (level - x0) / (x1 - x0) * (t[k] - t[k - 1]))


def start_summary(t, u, h_top, slope_at) -> dict:
    """The start angles of one run's window series (see the module docstring).

    Parameters
    ----------
    t, u, h_top : ndarray (m,)
        Monitor times [sqrt(d/g)], window speed [sqrt(g d)] and thickness [d] of the ramp.
    slope_at : callable
        Slope [degrees] at a flow time (``InclineParams.slope_at``).

    Returns
    -------
    dict
        ``theta_start`` (at :data:`MAIN_THRESHOLD`, None if never reached),
        ``theta_start_at`` {threshold: angle or None}, ``start_spread`` (largest minus
        smallest angle over the thresholds 0.25-2 d, None unless all reached), ``h_layer``
        (the layer at rest, d) and ``h_layer_std``.
    """
    t, u, h_top = (np.asarray(a, float) for a in (t, u, h_top))
    x = window_displacement(t, u)
    at = {}
    for level in THRESHOLDS:
        tc = crossing_time(t, x, level)
        at[f"{level:g}"] = None if tc is None else float(slope_at(tc))
    t_rest = crossing_time(t, x, THRESHOLDS[0])
    rest = t <= (t_rest if t_rest is not None else math.inf)
    h = h_top[rest] if rest.any() else h_top[:1]
    sharp = [at[f"{v:g}"] for v in THRESHOLDS if v >= 0.25]
    spread = (max(sharp) - min(sharp)) if all(v is not None for v in sharp) else None
    return {"theta_start": at[f"{MAIN_THRESHOLD:g}"], "theta_start_at": at,
            "start_spread": spread, "h_layer": float(np.mean(h)),
            "h_layer_std": float(np.std(h)), "displacement_final": float(x[-1])}
