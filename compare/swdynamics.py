"""Shallow-water runs for the dynamics figures: front history and profiles at t/t_inf.

Profiles at fractions of t_inf need t_inf first, so a point is run twice:
once to find t_inf (``duration``), then again with the profile times
``f t_inf`` requested. Paper units throughout: lengths r0, times t0, g = 2.
"""
from __future__ import annotations

import numpy as np

from shallow.problems.column import solve_column

#: The paper's profile times t/t_inf = 0.3 (0.1) 1.0 (figures 5 and 6).
FRACTIONS = tuple(round(0.3 + 0.1 * i, 1) for i in range(8))
#: g in the paper's units (r0 = 1, t0 = sqrt(2 r0/g) = 1).
G = 2.0


def run_dynamics(aspect, mu=0.45, geometry="planar", cells=1000, h_i=0.1,
                 fractions=FRACTIONS, numerics=None, friction=None) -> dict:
    """Front history and h, u profiles of one column at ``fractions`` of its t_inf.

    Parameters
    ----------
    aspect : float
        a = h0/r0.
    mu : float
        Basal friction coefficient.
    geometry : {'planar', 'axisymmetric'}
    cells : int
    h_i : float
        Initial squat layer [r0].
    fractions : sequence of float
        Profile times as fractions of t_inf (each in (0, 1]).
    numerics : shallow.Numerics, optional
    friction : shallow.effects.InertialFriction, optional
        A friction law in place of Coulomb's (``mu`` then gives its static
        coefficient, which sets the automatic domain length).

    Returns
    -------
    dict of ndarrays
        ``edges``, ``r`` [r0]; ``t_front`` [t0] and ``front`` (r - r0)/r0;
        ``fractions``; ``times`` [t0]; ``h`` (nf, n) [r0]; ``hu`` (nf, n)
        [r0^2/t0]; ``u`` (nf, n) [sqrt(g r0)]; scalars ``runout``,
        ``duration`` [t0], ``fall_time`` [t0], ``front_stop_time`` [t0],
        ``final_height`` [r0], ``aspect``, ``mu``.
    """
    fractions = np.asarray(fractions, float)
    if fractions.size == 0 or np.any(~(fractions > 0)) or np.any(fractions > 1.0 + 1e-12):
        raise ValueError("fractions: profile times must be fractions of t_inf in (0, 1]")
    params = dict(aspect=float(aspect), geometry=geometry, mu=float(mu), h_i=float(h_i),
                  cells=int(cells))
    if friction is not None:
        params["friction"] = friction
    first = solve_column(params, numerics)
    s = first.summary()
    if not first.stopped or s["duration"] is None:
        raise ValueError(f"aspect: the column a = {aspect} did not come to rest")
    t_inf = float(s["duration"])
    # the same domain for both runs, so the grids agree
    params["length"] = float(s["length"])
    times = [float(f) * t_inf for f in fractions]
    second = solve_column(params, numerics, times=times)
    s2 = second.summary()
    keys = sorted(second.profiles)
    h = np.array([second.profiles[t][0] for t in keys])
    hu = np.array([second.profiles[t][1] for t in keys])
    dry = second.h_dry
    u = np.divide(hu, h, out=np.zeros_like(h), where=h > dry)
    return {
        "edges": np.asarray(second.scene.grid.edges, float),
        "r": np.asarray(second.r, float),
        "t_front": np.asarray(second.t_front, float),
        "front": np.asarray(second.front, float) - 1.0,
        "fractions": fractions,
        "times": np.asarray(keys, float),
        "h": h, "hu": hu, "u": u / np.sqrt(G),
        "runout": float(s2["runout"]), "duration": float(s2["duration"]),
        "duration_first": t_inf,
        "fall_time": float(s2["fall_time"]), "front_stop_time": float(s2["front_stop_time"]),
        "final_height": float(s2["final_height"]), "aspect": float(aspect), "mu": float(mu),
    }


def rebin(edges, h, hu, factor):
    """Average planar cell values onto bins of ``factor`` cells.

    Parameters
    ----------
    edges : ndarray (n+1,)
        Uniform cell edges [r0].
    h, hu : ndarray (..., n)
        Cell averages of depth [r0] and discharge.
    factor : int
        Cells per bin (trailing cells that do not fill a bin are dropped).

    Returns
    -------
    (edges, h, u) : the coarse edges, the mean depth per bin and the
        mass-weighted velocity ``sum hu / sum h`` (same units as hu/h).
    """
    factor = int(factor)
    if factor < 1:
        raise ValueError(f"factor: must be >= 1, got {factor!r}")
    n = (np.shape(h)[-1] // factor) * factor
    shape = np.shape(h)[:-1] + (n // factor, factor)
    hs = np.asarray(h)[..., :n].reshape(shape).sum(-1)
    hus = np.asarray(hu)[..., :n].reshape(shape).sum(-1)
    u = np.divide(hus, hs, out=np.zeros_like(hs), where=hs > 0)
    return np.asarray(edges)[: n + 1: factor], hs / factor, u
