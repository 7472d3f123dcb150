"""Calibration of the shallow-water friction mu against grain runs.

Objective
    The mean squared log-misfit of the final runout over every grain run i
    (all aspect ratios and seeds, planar):

        J(mu) = (1/n) sum_i [ln R_sw(a_i, mu) - ln R_i]^2,

    with R = (r_inf - r0)/r0 and R_sw the shallow-water runout (the paper's
    model: rain, K = 1, h_i = 0.1) at the run's *measured* aspect ratio a_i
    (:func:`compare.grainruns.column_aspect`), on the report's accurate setting
    (:mod:`compare.accuracy`: MUSCL-Hancock MC, 1600 cells). The log makes every
    aspect count by its relative misfit.
Surrogate
    ln R_sw is tabulated on a mu grid (:data:`MU_GRID`, 0.1 to 2) at one
    aspect per nominal aspect (the mean measured aspect of its runs) and
    interpolated by cubic splines in ln a (four nominal aspects or more) and
    ln mu; with fewer nominal aspects the grid is run at
    every measured aspect directly. J is minimised on the surrogate over
    mu in [0.1, 2] (:func:`scipy.optimize.minimize_scalar`, bounded), then
    the solver is run at the fitted mu at every measured aspect:
    ``spline_error`` is the largest relative difference there, and the
    reported J, misfits and per-aspect values use those solver runs.
Interval
    Bootstrap over the seed scatter: the runs of each nominal aspect are
    resampled with replacement (``n_boot`` times) and J minimised again; the
    interval is the 2.5 and 97.5 percentiles. It includes the seed scatter
    only (``interval_includes``/``interval_excludes`` say so): not the misfit of
    one mu across aspects (``rms_log_misfit``, per-aspect ``mu_alone``), not
    the shallow-water discretisation (``mu_discretisation_error``: the fit
    repeated on half the cells at first order in ln mu, Richardson with p = 1),
    not the grains' own numerical error nor their box-width (finite-N) effect.
    With one seed per aspect the interval collapses to a point: ``degenerate``.
"""
from __future__ import annotations

import numpy as np

from infra.paper import MU as PAPER_MU
from shallow.problems.column import solve_column

from .accuracy import ACCURATE, resolution, richardson_error, scheme_name
from .grainruns import ASPECT_USED, column_aspect

MU_BOUNDS = (0.1, 2.0)
#: Nodes of the mu surrogate (include the mu sweep's values, so the cache is shared).
MU_GRID = (0.1, 0.15, 0.2, 0.3, 0.45, 0.6, 0.9, 1.35, 2.0)
#: Fewest nominal aspects for the surrogate's spline across aspects.
MIN_ASPECT_NODES = 4

INTERVAL_INCLUDES = "the seed scatter of the grain runouts (bootstrap over seeds within each aspect)"
INTERVAL_EXCLUDES = ("the misfit of one mu across aspects (see rms_log_misfit and mu_alone)",
                     "the shallow-water discretisation error (see mu_discretisation_error)",
                     "the grains' own numerical error (time step, contact parameters)",
                     "the box-width (finite number of grains) effect on the grain runouts")


def column_point(aspect, mu, cells, h_i=0.1, K=1.0) -> dict:
    """A planar raining column at the paper's parameters (``shallow.sweep`` point format).

    ``cells``: a :class:`compare.accuracy.Resolution` (cells from the point's domain
    length) or an int (that many). ``K``: the earth-pressure coefficient (the paper's
    1.0, the same point and cache key as before K was a parameter here).
    """
    from shallow.sweep import column_points
    point = column_points(geometries=("planar",), aspects=(float(aspect),), mus=(float(mu),),
                          h_is=(float(h_i),), K=float(K))[0]
    return resolution(cells).point(point)


class RunoutModel:
    """Shallow-water runout R_sw(a, mu), memoised (planar, the paper's model).

    Parameters
    ----------
    cells : int
    numerics : shallow.Numerics, optional
        Default: the accurate setting's.
    h_i : float
        Initial layer [r0].
    """

    def __init__(self, cells=ACCURATE.sweep, numerics=None, h_i=0.1):
        self.cells = resolution(cells)
        self.numerics = ACCURATE.numerics if numerics is None else numerics
        self.h_i = float(h_i)
        self._cache = {}
        self.evaluations = 0

    def __call__(self, aspect, mu) -> float:
        key = (float(aspect), float(mu))
        if key not in self._cache:
            res = solve_column(column_point(key[0], key[1], self.cells, self.h_i), self.numerics)
            self._cache[key] = float(res.summary()["runout"])
            self.evaluations += 1
        return self._cache[key]

    def many(self, pairs) -> np.ndarray:
        """Runouts at a list of (aspect, mu) pairs."""
        return np.array([self(a, m) for a, m in pairs], float)

    def half(self) -> "RunoutModel":
        """The same model on half the cells (for the error estimate)."""
        return RunoutModel(self.cells.scaled(0.5), self.numerics, self.h_i)


def _cells_info(cells) -> dict:
    """``cells`` (fewest) and ``dx_max`` [r0] of a model's resolution (None if it has none)."""
    if cells is None:
        return {"cells": None, "dx_max": None}
    return resolution(cells).as_dict()


def _targets(runs):
    nominal = np.asarray(runs["aspect"], float)
    used = column_aspect(runs)
    runout = np.asarray(runs["runout"], float)
    ok = np.isfinite(nominal) & np.isfinite(used) & np.isfinite(runout) & (runout > 0)
    if not np.any(ok):
        raise ValueError("runs: no grain run with a finite positive runout")
    return nominal[ok], used[ok], runout[ok]


def objective(mu, aspect, runout, model) -> float:
    """J(mu): mean squared log-runout misfit (dimensionless), on the solver."""
    pred = model.many([(a, mu) for a in aspect]) if hasattr(model, "many") else \
        np.array([model(a, mu) for a in aspect])
    return float(np.mean((np.log(pred) - np.log(runout)) ** 2))


def _minimise(fun, bounds=MU_BOUNDS, xatol=1e-4) -> float:
    from scipy.optimize import minimize_scalar      # here: a warm report never fits
    res = minimize_scalar(fun, bounds=bounds, method="bounded", options={"xatol": xatol})
    return float(res.x)


def _surrogate(nominal, used, model, mus):
    """ln R_sw on the mu grid at every run's used aspect: array (runs, len(mus))."""
    from scipy.interpolate import CubicSpline     # here: a warm report never fits
    # one node per nominal aspect, at its runs' mean measured aspect: every run is then
    # within its seeds' scatter of a node (about 1 %), where the spline is exact to 1e-4
    nodes = np.unique([np.mean(used[nominal == a]) for a in np.unique(nominal)])
    lm = np.log(mus)
    if nodes.size >= MIN_ASPECT_NODES:
        table = np.log(model.many([(a, m) for a in nodes for m in mus])).reshape(nodes.size, mus.size)
        across = CubicSpline(np.log(nodes), table, axis=0)
        grid = across(np.log(used))
    else:
        distinct = np.unique(used)
        table = np.log(model.many([(a, m) for a in distinct for m in mus])).reshape(distinct.size,
                                                                                   mus.size)
        grid = table[np.searchsorted(distinct, used)]
    return [CubicSpline(lm, row) for row in grid]


def calibrate(runs, cells=None, n_boot=400, mu_grid=MU_GRID, seed=0, numerics=None,
              model=None) -> dict:
    """Fit mu to grain runouts with a bootstrap interval (see module docstring).

    Parameters
    ----------
    runs : pandas.DataFrame
        Columns ``aspect`` (nominal), ``runout`` ((r_inf - r0)/r0) and, where
        known, ``aspect_measured``; one row per run.
    cells : int, optional
        Shallow-water cells (default: the accurate setting's sweep cells).
    n_boot : int
        Bootstrap resamples.
    mu_grid : sequence of float
        Nodes of the surrogate in mu (at least 4, inside the bounds).
    seed : int
        Random seed of the bootstrap.
    numerics : shallow.Numerics, optional
    model : object, optional
        ``model(a, mu)`` and ``model.many(pairs)`` giving R_sw, and
        ``model.half()`` the same on half the cells (default :class:`RunoutModel`).

    Returns
    -------
    dict
        ``mu``, ``interval`` [low, high], ``interval_includes``,
        ``interval_excludes``, ``mu_discretisation_error``, ``objective`` (J at mu),
        ``rms_log_misfit``, ``n_runs``, ``aspects`` (nominal),
        ``aspects_used`` (per run), ``aspect_used`` ('measured'),
        ``seeds_per_aspect``, ``degenerate``, ``spline_error``, ``per_aspect``,
        ``at_bound``, ``bounds``, ``numerics`` (scheme and cells),
        ``paper_mu``, ``evaluations``.
    """
    if int(n_boot) < 1:
        raise ValueError(f"n_boot: must be >= 1, got {n_boot!r}")
    mus = np.asarray(mu_grid, float)
    if mus.size < 4 or np.any(np.diff(mus) <= 0) or mus[0] > MU_BOUNDS[0] or mus[-1] < MU_BOUNDS[1]:
        raise ValueError(f"mu_grid: need >= 4 increasing values covering {MU_BOUNDS}, got {mu_grid!r}")
    nominal, used, runout = _targets(runs)
    if model is None:
        model = RunoutModel(ACCURATE.sweep if cells is None else cells, numerics)
    splines = _surrogate(nominal, used, model, mus)
    ln_r = np.log(runout)

    def j_all(m, idx=None):
        lm = np.log(m)
        idx = np.arange(ln_r.size) if idx is None else idx
        pred = np.array([splines[i](lm) for i in idx])
        return float(np.mean((pred - ln_r[idx]) ** 2))

    mu = _minimise(j_all)
    exact = model.many([(a, mu) for a in used])
    spline_error = float(np.max(np.abs(np.exp([s(np.log(mu)) for s in splines]) / exact - 1.0)))
    unique = np.unique(nominal)
    groups = [np.nonzero(nominal == a)[0] for a in unique]
    rng = np.random.default_rng(seed)
    boots = []
    for _ in range(int(n_boot)):
        idx = np.concatenate([rng.choice(g, size=g.size, replace=True) for g in groups])
        boots.append(_minimise(lambda m, idx=idx: j_all(m, idx)))
    low, high = np.percentile(boots, [2.5, 97.5])
    per_aspect = []
    for a, g in zip(unique, groups):
        sw = float(np.exp(np.mean(np.log(exact[g]))))
        grains = float(np.exp(np.mean(ln_r[g])))
        per_aspect.append({"aspect": float(a), "aspect_used_mean": float(np.mean(used[g])),
                           "grains_mean": grains, "shallow_water": sw,
                           "relative_difference": sw / grains - 1.0,
                           "mu_alone": _minimise(lambda m, g=g: j_all(m, g))})
    # discretisation: the runouts on half the cells at mu, and the shift of mu that the
    # difference implies at first order (d ln R / d ln mu from the surrogate)
    half = model.half() if hasattr(model, "half") else None
    mu_err = None
    if half is not None:
        coarse = half.many([(a, mu) for a in used])
        shift = float(np.mean(np.log(exact) - np.log(coarse)))
        slope = float(np.mean([s(np.log(mu), 1) for s in splines]))
        mu_half = mu * float(np.exp(shift / slope)) if slope != 0 else np.nan
        mu_err = float(richardson_error(mu, mu_half))
    counts = [int(g.size) for g in groups]
    J = float(np.mean((np.log(exact) - ln_r) ** 2))
    num = getattr(model, "numerics", None)
    return {"mu": mu, "interval": [float(low), float(high)],
            "interval_includes": INTERVAL_INCLUDES, "interval_excludes": list(INTERVAL_EXCLUDES),
            "mu_discretisation_error": mu_err,
            "objective": J, "rms_log_misfit": float(np.sqrt(J)), "n_runs": int(ln_r.size),
            "aspects": [float(a) for a in unique], "aspect_used": ASPECT_USED,
            "aspects_used": [float(a) for a in used],
            "seeds_per_aspect": counts, "degenerate": bool(max(counts) < 2),
            "spline_error": spline_error,
            "at_bound": bool(min(mu - MU_BOUNDS[0], MU_BOUNDS[1] - mu) < 1e-3),
            "bounds": list(MU_BOUNDS), "mu_grid": [float(m) for m in mus],
            "per_aspect": per_aspect, "n_boot": int(n_boot),
            "numerics": ({"scheme": scheme_name(num), "order": num.order,
                          "limiter": num.limiter if num.order == 2 else None, "cfl": num.cfl,
                          "dt": num.dt, **_cells_info(getattr(model, "cells", None))}
                         if num is not None else None),
            "cells": _cells_info(getattr(model, "cells", None))["cells"],
            "paper_mu": PAPER_MU, "evaluations": getattr(model, "evaluations", None)}
