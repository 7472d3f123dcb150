"""The h_stop law's form and its least-squares fit (one home for both fits that use it).

``h_stop(theta) = L d (tan theta2 - tan theta)/(tan theta - tan theta1)`` [d]: the stop
protocol's fit (:mod:`grains.incline.hstop`) and the start protocol's free form
(:mod:`grains.incline.hstart`) are both this form.
"""

import math

import numpy as np


def h_stop_law(theta_deg, theta1, theta2, L):
    """h_stop(theta) [d] of the law (inf at and below theta1, 0 at and above theta2)."""
    t = np.tan(np.radians(np.asarray(theta_deg, float)))
    t1, t2 = math.tan(math.radians(theta1)), math.tan(math.radians(theta2))
    with np.errstate(divide="ignore", invalid="ignore"):
        h = L * (t2 - t) / (t - t1)
    h = np.where(t <= t1, np.inf, h)
    return np.where(t >= t2, 0.0, h)


def _fit_law(theta, h):
    """Least-squares (theta1, theta2, L) of h_stop_law through (theta, h); None if it fails."""
    from scipy.optimize import least_squares

    theta, h = np.asarray(theta, float), np.asarray(h, float)
    lo, hi = float(theta.min()), float(theta.max())
    if len(np.unique(theta)) < 3:
        return None

    def unpack(q):
        # 0 < theta1 < every point's angle < theta2 < 90 degrees, L > 0
        s1 = 1.0 / (1.0 + math.exp(-q[0]))
        s2 = 1.0 / (1.0 + math.exp(-q[1]))
        return lo * s1, hi + (90.0 - hi) * s2, math.exp(q[2])

    def resid(q):
        t1, t2, L = unpack(q)
        return h_stop_law(theta, t1, t2, L) - h

    def logit(v):
        return math.log(v / (1.0 - v))

    best = None
    for g1 in (0.5, 2.0, 5.0):          # start theta1 this far below the lowest angle
        for g2 in (0.5, 2.0, 8.0):      # and theta2 this far above the highest
            for gl in (0.5, 2.0, 6.0):
                q0 = [logit(max(lo - g1, 0.1) / lo), logit(min(g2, 89.0 - hi) / (90.0 - hi)),
                      math.log(gl)]
                try:
                    r = least_squares(resid, q0, method="lm", max_nfev=2000)
                except (ValueError, FloatingPointError):
                    continue
                if np.all(np.isfinite(r.fun)) and (best is None or r.cost < best.cost):
                    best = r
    if best is None:
        return None
    return unpack(best.x)
