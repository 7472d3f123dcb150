"""Calibration of the shallow-water friction mu against grain runs.

Objective
    The mean squared log-misfit of the final runout over every grain run i
    (all aspect ratios and seeds, planar):

        J(mu) = (1/n) sum_i [ln R_sw(a_i, mu) - ln R_i]^2,

    with R = (r_inf - r0)/r0 and R_sw the shallow-water runout at the run's
    nominal aspect ratio (the paper's model: rain, K = 1, h_i = 0.1). The log
    makes every aspect count by its relative misfit. J is minimised over
    mu in [0.1, 2] with :func:`scipy.optimize.minimize_scalar` (bounded).
Interval
    Bootstrap over the seed scatter: the runs of each aspect are resampled
    with replacement (``n_boot`` times) and J minimised again; the interval is
    the 2.5 and 97.5 percentiles. For speed the bootstrap minimises J on a
    cubic spline of ln R_sw in ln mu per aspect (``grid`` points, checked
    against the solver at the fitted mu: ``spline_error``). With one seed per
    aspect the bootstrap cannot see any scatter and the interval collapses
    to a point: ``degenerate`` is then True. The interval reflects the seed
    scatter only, not the model's misfit across aspects: if one mu cannot fit
    every aspect, ``rms_log_misfit`` and the per-aspect ``mu_alone`` show it.
"""
from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize_scalar

from shallow.problems.column import solve_column

MU_BOUNDS = (0.1, 2.0)
PAPER_MU = 0.45


class RunoutModel:
    """Shallow-water runout R_sw(a, mu), memoised (planar, the paper's model).

    Parameters
    ----------
    cells : int
    numerics : shallow.Numerics, optional
    """

    def __init__(self, cells=1000, numerics=None, h_i=0.1):
        self.cells = int(cells)
        self.numerics = numerics
        self.h_i = float(h_i)
        self._cache = {}
        self.evaluations = 0

    def __call__(self, aspect, mu) -> float:
        key = (float(aspect), float(mu))
        if key not in self._cache:
            res = solve_column(dict(aspect=key[0], mu=key[1], cells=self.cells, h_i=self.h_i,
                                    geometry="planar"), self.numerics)
            self._cache[key] = float(res.summary()["runout"])
            self.evaluations += 1
        return self._cache[key]


def _targets(runs):
    aspect = np.asarray(runs["aspect"], float)
    runout = np.asarray(runs["runout"], float)
    ok = np.isfinite(aspect) & np.isfinite(runout) & (runout > 0)
    if not np.any(ok):
        raise ValueError("runs: no grain run with a finite positive runout")
    return aspect[ok], runout[ok]


def objective(mu, aspect, runout, model) -> float:
    """J(mu): mean squared log-runout misfit (dimensionless)."""
    pred = np.array([model(a, mu) for a in aspect])
    return float(np.mean((np.log(pred) - np.log(runout)) ** 2))


def _minimise(fun, bounds=MU_BOUNDS, xatol=1e-4) -> float:
    res = minimize_scalar(fun, bounds=bounds, method="bounded", options={"xatol": xatol})
    return float(res.x)


def calibrate(runs, cells=1000, n_boot=400, grid=25, seed=0, numerics=None, model=None) -> dict:
    """Fit mu to grain runouts with a bootstrap interval (see module docstring).

    Parameters
    ----------
    runs : pandas.DataFrame
        Columns ``aspect`` and ``runout`` ((r_inf - r0)/r0), one row per run.
    cells : int
        Shallow-water cells.
    n_boot : int
        Bootstrap resamples.
    grid : int
        Points of the mu grid for the spline used by the bootstrap.
    seed : int
        Random seed of the bootstrap.

    Returns
    -------
    dict
        ``mu``, ``interval`` [low, high], ``objective`` (J at mu),
        ``rms_log_misfit`` (sqrt J), ``n_runs``, ``aspects``,
        ``seeds_per_aspect``, ``degenerate``, ``spline_error`` (relative, at
        mu), ``per_aspect`` (geometric-mean grain runout, shallow water at mu
        and their relative difference per aspect, and ``mu_alone``: the mu
        fitting that aspect alone, on the spline), ``at_bound`` (the fit hit the search bounds ``bounds``: not a
        minimum), ``paper_mu``, ``evaluations`` (solver runs).
    """
    if int(n_boot) < 1:
        raise ValueError(f"n_boot: must be >= 1, got {n_boot!r}")
    if int(grid) < 4:
        raise ValueError(f"grid: must be >= 4, got {grid!r}")
    aspect, runout = _targets(runs)
    model = model or RunoutModel(cells, numerics)
    mu = _minimise(lambda m: objective(m, aspect, runout, model))
    unique = np.unique(aspect)
    mus = np.geomspace(MU_BOUNDS[0], MU_BOUNDS[1], int(grid))
    splines = {a: CubicSpline(np.log(mus), np.log([model(a, m) for m in mus])) for a in unique}
    spline_error = max(abs(np.exp(splines[a](np.log(mu))) / model(a, mu) - 1.0) for a in unique)
    rng = np.random.default_rng(seed)
    groups = [np.nonzero(aspect == a)[0] for a in unique]
    boots = []
    for _ in range(int(n_boot)):
        idx = np.concatenate([rng.choice(g, size=g.size, replace=True) for g in groups])
        a_b, r_b = aspect[idx], np.log(runout[idx])

        def j(m, a_b=a_b, r_b=r_b):
            lm = np.log(m)
            pred = np.array([splines[a](lm) for a in a_b])
            return float(np.mean((pred - r_b) ** 2))
        boots.append(_minimise(j))
    low, high = np.percentile(boots, [2.5, 97.5])
    per_aspect = [{"aspect": float(a), "grains_mean": float(np.exp(np.mean(np.log(runout[g])))),
                   "shallow_water": model(a, mu),
                   "relative_difference": float(model(a, mu) / np.exp(np.mean(np.log(runout[g]))) - 1),
                   "mu_alone": _minimise(lambda m, a=a, g=g: float(
                       np.mean((splines[a](np.log(m)) - np.log(runout[g])) ** 2)))}
                  for a, g in zip(unique, groups)]
    counts = [int(g.size) for g in groups]
    J = objective(mu, aspect, runout, model)
    return {"mu": mu, "interval": [float(low), float(high)], "objective": J,
            "rms_log_misfit": float(np.sqrt(J)), "n_runs": int(aspect.size),
            "aspects": [float(a) for a in unique], "seeds_per_aspect": counts,
            "degenerate": bool(max(counts) < 2), "spline_error": float(spline_error),
            "at_bound": bool(min(mu - MU_BOUNDS[0], MU_BOUNDS[1] - mu) < 1e-3),
            "bounds": list(MU_BOUNDS),
            "per_aspect": per_aspect, "n_boot": int(n_boot), "cells": int(model.cells) if hasattr(model, "cells") else None,
            "paper_mu": PAPER_MU, "evaluations": getattr(model, "evaluations", None)}
