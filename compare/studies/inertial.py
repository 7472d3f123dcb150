"""Calibration of the mu(I) friction against the grain runouts of every box width.

Model
    Planar raining shallow water (the paper's model, K = 1, h_i = 0.1) with the
    basal friction of :class:`shallow.effects.InertialFriction`,

        mu(I) = mu_s + (mu_2 - mu_s) / (1 + I0 / I),   I = (5/2) d |u| / (h sqrt(g h)),

    with the grain size d = 2 / W r0 of a box W diameters wide (r0 = W/2 d).
    Every grain run is compared at its own d and its measured aspect ratio
    (:func:`compare.grainruns.column_aspect`).
Objective
    The mean squared log-runout misfit over every grain run i of every width
    and aspect (one weight per run):

        J(mu_s, mu_2) = (1/n) sum_i [ln R_sw(a_i, d_i; mu_s, mu_2, I0) - ln R_i]^2.

    I0 is fixed at :data:`I0_DEFAULT` = 0.279 (glass beads, Jop, Forterre &
    Pouliquen 2006, Nature 441, 727); whether the runouts identify it is shown
    by the profile min J(I0) over :data:`I0_PROFILE` (``i0_profile``): the set
    of I0 with n ln(J/J_min) <= 3.84 (a chi-square 1-dof likelihood-ratio bound,
    Gaussian log-misfits of unknown variance) is ``i0_consistent``; if it spans
    the whole profile the data do not identify I0.
Surrogate
    One node per (nominal aspect, width) group, at the group's mean measured
    aspect and d = 2/W; ln R_sw is tabulated there on a coarse grid in (mu_s,
    Delta = mu_2 - mu_s) (:data:`MU_S_GRID` x :data:`DELTA_GRID`), interpolated
    by bicubic splines and J minimised on it in the box :data:`MU_S_BOUNDS` x
    :data:`DELTA_BOUNDS` (L-BFGS-B from the best grid node). The coarse
    surrogate is good to a few per cent only, so the fit is repeated on a local
    4 x 4 grid (steps :data:`LOCAL_STEP`) about the coarse fit, the window moved
    and the fit repeated if it lands on the window's edge; the bootstrap runs on
    the local surrogate. The coarse table only says where the local window goes
    (and gives the I0 profile), so it runs on half the model's cells and twice its
    cell size (:meth:`InertialRunout.coarse`, :data:`COARSE_SCALE`): a quarter of
    the cost of its 400 runs, which on the full grid were half the solver time of
    the calibration. The solver is then run at the fit at every run's own
    measured aspect: ``surrogate_error`` is the largest relative difference at
    the group nodes, and the reported misfits use the solver's runs. Delta = 0 is
    Coulomb friction at mu_s and is run as Coulomb (identical to round-off,
    tests/shallow). The I0 profile uses the coarse surrogate at each I0.
Beside it (same objective, same solver)
    Coulomb friction with one mu for every run (``coulomb_single``), Coulomb
    with one mu per width (``coulomb_per_width``: fitted to that width's runs
    only, as ``python -m compare calibrate --width W`` does at the aspects with
    three widths), and the paper's mu = 0.45.
Intervals
    Bootstrap over the seeds: the runs of each (aspect, width) group are
    resampled with replacement and every fit repeated; 2.5 and 97.5
    percentiles. They include the seed scatter only, not the surrogate's or the
    solver's discretisation error nor the grains' own numerical error.
Verdict (:func:`verdict`)
    A group is *explained* when its mean log misfit is within 2 standard errors
    of the seed scatter (pooled within-group standard deviation of ln R over
    sqrt(runs)). mu(I) explains the width dependence when every group of the
    aspects with two widths or more is explained, and the small-a shortfall when
    every group with a <= :data:`SMALL_A` is; the cost elsewhere is the rms misfit
    of the other groups beside Coulomb's.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from infra.fits import CONFIDENCE

from ..accuracy import ACCURATE, resolution, scheme_name
from ..calibrate import MU_BOUNDS, MU_GRID, PAPER_MU, column_point
from ..grainruns import ASPECT_USED, column_aspect

#: I0 of glass beads (Jop, Forterre & Pouliquen 2006); the fit's fixed value.
I0_DEFAULT = 0.279
#: I0 values of the identifiability profile (the default among them).
I0_PROFILE = (0.1, 0.279, 0.7, 2.0)
#: Coarse surrogate nodes in mu_s and in Delta = mu_2 - mu_s (4 or more each, covering the bounds).
MU_S_GRID = (0.1, 0.2, 0.35, 0.55, 1.0)
DELTA_GRID = (0.0, 0.3, 0.7, 1.2, 2.0)
#: Local refinement: 4 x 4 nodes spaced by these steps around the coarse fit.
LOCAL_STEP = (0.03, 0.06)
LOCAL_OFFSETS = (-1.5, -0.5, 0.5, 1.5)
#: The coarse table's resolution, relative to the model's (cells times this, cell size over it).
COARSE_SCALE = 0.5
#: Refinements at most (a fit on the local window's edge moves the window).
MAX_REFINE = 3
MU_S_BOUNDS = (0.1, 1.0)
DELTA_BOUNDS = (0.0, 2.0)
#: Largest nominal aspect of the "small-a" groups.
SMALL_A = 4.0
#: Likelihood-ratio bound of the I0 profile (chi-square, 1 dof, at :data:`infra.fits.CONFIDENCE`
#: = 95 %: scipy.stats.chi2.ppf(0.95, 1) = 3.8415, as tabled).
CHI2_1 = 3.841


def grain_size(width):
    """d in r0 of a box ``width`` diameters wide (r0 = width/2 d)."""
    return 2.0 / np.asarray(width, float)


class InertialRunout:
    """Planar raining-column runout R_sw(a, mu_s, mu_2, I0, d), memoised.

    Parameters
    ----------
    cells : int
    numerics : shallow.Numerics, optional
        Default: the accurate setting's.
    runner : compare.sweeps.Runner, optional
        Runs the points on its processes and cache (default: in this process).
    h_i : float
        Initial layer [r0].
    """

    def __init__(self, cells=ACCURATE.sweep, numerics=None, runner=None, h_i=0.1):
        self.cells = resolution(cells)
        self.runner = runner
        self.numerics = (runner.numerics if runner is not None else
                         ACCURATE.numerics if numerics is None else numerics)
        self.h_i = float(h_i)
        self._memo = {}
        self.evaluations = 0

    def point(self, aspect, mu_s, mu_2, I0, d) -> dict:
        """The ``shallow.sweep`` point of one run (Coulomb at mu_s when mu_2 = mu_s)."""
        from shallow.effects import InertialFriction
        p = column_point(aspect, mu_s, self.cells, self.h_i)
        if mu_2 > mu_s:
            p["friction"] = InertialFriction(float(mu_s), float(mu_2), float(I0), float(d))
        return p

    @staticmethod
    def _key(aspect, mu_s, mu_2, I0, d):
        if mu_2 <= mu_s:            # Coulomb: I0 and d play no part
            return (round(float(aspect), 12), round(float(mu_s), 12), None, None, None)
        return tuple(round(float(v), 12) for v in (aspect, mu_s, mu_2, I0, d))

    def many(self, points) -> np.ndarray:
        """Runouts (r_inf - r0)/r0 at ``[(aspect, mu_s, mu_2, I0, d)]``."""
        keys = [self._key(*p) for p in points]
        todo = {}
        for k, p in zip(keys, points):
            if k not in self._memo:
                todo.setdefault(k, p)
        if todo:
            params = [self.point(*p) for p in todo.values()]
            if self.runner is not None:
                rows = [r[0] for r in self.runner.results(params, desc=f"mu(I) ({len(params)} runs)")]
                values = [float(r["runout"]) for r in rows]
            else:
                from shallow.problems.column import solve_column
                values = [float(solve_column(p, self.numerics).summary()["runout"]) for p in params]
            self._memo.update(zip(todo, values))
            self.evaluations += len(todo)
        return np.array([self._memo[k] for k in keys], float)

    def coarse(self, scale=COARSE_SCALE) -> "InertialRunout":
        """The same model on ``scale`` times the cells and 1/``scale`` the cell size (the
        coarse table's, :data:`COARSE_SCALE`), on the same runner; memoised apart."""
        return InertialRunout(self.cells.scaled(scale), self.numerics, self.runner, self.h_i)

    def describe(self) -> dict:
        n = self.numerics
        return {"scheme": scheme_name(n), "order": n.order,
                "limiter": n.limiter if n.order == 2 else None, "cfl": n.cfl, "dt": n.dt,
                **self.cells.as_dict()}


def groups_of(runs: pd.DataFrame) -> list:
    """The (nominal aspect, width) groups: dicts of ``aspect``, ``width``, ``d``,
    ``node`` (mean measured aspect), ``index`` (rows), ``used`` (measured aspects)."""
    nominal = np.asarray(runs["aspect"], float)
    width = np.asarray(runs["width"], float)
    used = column_aspect(runs)
    runout = np.asarray(runs["runout"], float)
    ok = np.isfinite(nominal) & np.isfinite(width) & (width > 2) & np.isfinite(used) \
        & np.isfinite(runout) & (runout > 0)
    if not np.any(ok):
        raise ValueError("runs: no grain run with a finite positive runout and a box width")
    out = []
    for a, w in sorted(set(zip(nominal[ok], width[ok]))):
        idx = np.nonzero(ok & (nominal == a) & (width == w))[0]
        out.append({"aspect": float(a), "width": float(w), "d": float(grain_size(w)),
                    "node": float(np.mean(used[idx])), "index": idx, "used": used[idx],
                    "ln_r": np.log(runout[idx])})
    return out


def _grid_check(mu_s_grid, delta_grid):
    ms, dl = np.asarray(mu_s_grid, float), np.asarray(delta_grid, float)
    for name, g, b in (("mu_s_grid", ms, MU_S_BOUNDS), ("delta_grid", dl, DELTA_BOUNDS)):
        if g.size < 4 or np.any(np.diff(g) <= 0) or g[0] > b[0] or g[-1] < b[1]:
            raise ValueError(f"{name}: need >= 4 increasing values covering {b}, got {list(g)}")
    return ms, dl


def inertial_tables(groups, model, I0, mu_s_grid=MU_S_GRID, delta_grid=DELTA_GRID, check=True):
    """ln R_sw on the (mu_s, Delta) grid at every group's node: array (groups, ms, deltas)."""
    ms, dl = _grid_check(mu_s_grid, delta_grid) if check else (np.asarray(mu_s_grid, float),
                                                                  np.asarray(delta_grid, float))
    pts = [(g["node"], m, m + dd, I0, g["d"]) for g in groups for m in ms for dd in dl]
    return np.log(model.many(pts)).reshape(len(groups), ms.size, dl.size)


def coulomb_tables(groups, model, mu_grid=MU_GRID):
    """ln R_sw on the Coulomb mu grid at every group's node: array (groups, mus)."""
    mus = np.asarray(mu_grid, float)
    pts = [(g["node"], m, m, I0_DEFAULT, g["d"]) for g in groups for m in mus]
    return np.log(model.many(pts)).reshape(len(groups), mus.size)


class _Data:
    """Group means and counts of ln R (``select``: the groups that count); resampled for the bootstrap."""

    def __init__(self, groups, select=None, samples=None):
        self.groups = groups
        self.select = np.ones(len(groups), bool) if select is None else np.asarray(select, bool)
        samples = [g["ln_r"] for g in groups] if samples is None else samples
        self.samples = samples
        self.n = np.array([len(s) for s in samples], float) * self.select
        self.mean = np.array([np.mean(s) for s in samples])
        # the within-group sum of squares: it does not move the fit, but makes J the runs' mean
        self.ss = float(sum(np.sum((np.asarray(s) - np.mean(s)) ** 2)
                            for s, w in zip(samples, self.select) if w))

    def j(self, pred) -> float:
        """J from group predictions of ln R (array over groups)."""
        return float((np.sum(self.n * (pred - self.mean) ** 2) + self.ss) / np.sum(self.n))

    def subset(self, select) -> "_Data":
        return _Data(self.groups, select, self.samples)

    def resample(self, rng) -> "_Data":
        return _Data(self.groups, self.select,
                     [rng.choice(s, size=len(s), replace=True) for s in self.samples])


def _fit_inertial(splines, data, ms, dl, bounds=None):
    """(mu_s, Delta) minimising J on the surrogate in ``bounds``, from the best grid node."""
    bounds = bounds or [MU_S_BOUNDS, DELTA_BOUNDS]
    def f(x):
        return data.j(np.array([s(x[0], x[1])[0, 0] for s in splines]))
    grid = np.array([[data.j(np.array([s(m, d)[0, 0] for s in splines])) for d in dl] for m in ms])
    i, k = np.unravel_index(np.argmin(grid), grid.shape)
    from scipy.optimize import minimize    # scipy here: the report imports this module to draw
    res = minimize(f, x0=[ms[i], dl[k]], method="L-BFGS-B", bounds=bounds,
                   options={"ftol": 1e-12, "gtol": 1e-9})
    return float(res.x[0]), float(res.x[1]), float(res.fun)


def _fit_coulomb(spline, data):
    """mu minimising J; ``spline`` is one CubicSpline in ln mu with a column per group
    (one call for every group: the bootstrap makes some 10^4 of these fits)."""
    def f(mu):
        return data.j(spline(np.log(mu)))
    from scipy.optimize import minimize_scalar
    res = minimize_scalar(f, bounds=MU_BOUNDS, method="bounded", options={"xatol": 1e-5})
    return float(res.x), float(res.fun)


def local_grid(centre, step, bounds):
    """4 nodes spaced by ``step`` about ``centre``, the window shifted inside ``bounds``."""
    nodes = centre + step * np.asarray(LOCAL_OFFSETS)
    nodes = nodes + max(0.0, bounds[0] - nodes[0]) - max(0.0, nodes[-1] - bounds[1])
    return nodes


def _interval(samples):
    tail = 0.5 * (1.0 - CONFIDENCE)
    lo, hi = np.quantile(np.asarray(samples, float), [tail, 1.0 - tail])
    return [float(lo), float(hi)]


def _inside(x, window, bounds, tol=1e-4):
    """x strictly inside the local window, or on a global bound (where the window cannot move)."""
    lo = window[0] + tol < x or x <= bounds[0] + tol
    hi = x < window[1] - tol or x >= bounds[1] - tol
    return bool(lo and hi)


def _at_bound(x, bounds):
    return bool(min(x - bounds[0], bounds[1] - x) < 1e-3)


def calibrate_inertial(runs, model=None, I0=I0_DEFAULT, i0_profile=I0_PROFILE, n_boot=400,
                       seed=0, mu_s_grid=MU_S_GRID, delta_grid=DELTA_GRID, mu_grid=MU_GRID,
                       coarse_model=None) -> dict:
    """Fit mu_s, mu_2 of mu(I) to grain runouts of every width (see the module docstring).

    Parameters
    ----------
    runs : pandas.DataFrame
        Columns ``aspect`` (nominal), ``width`` [d], ``runout`` ((r_inf - r0)/r0)
        and, where known, ``aspect_measured``; one row per run.
    model : object, optional
        ``model.many([(a, mu_s, mu_2, I0, d)])`` giving R_sw (default
        :class:`InertialRunout` on the accurate setting's sweep cells).
    I0 : float
        The fixed I0 of the fit.
    i0_profile : sequence of float
        I0 values of the identifiability profile (empty: none).
    n_boot : int
        Bootstrap resamples.
    seed : int
    mu_s_grid, delta_grid, mu_grid : sequences of float
        Surrogate nodes (mu(I); Coulomb).
    coarse_model : object, optional
        The model of the coarse table (the I0 profile and where the local window
        goes); default ``model.coarse()`` where the model has it (half the cells),
        else ``model``.

    Returns
    -------
    dict
        ``mu_s``, ``mu_2``, ``I0``, ``I0_source``, ``intervals`` ({mu_s, mu_2,
        delta: [low, high]}), ``interval_includes``, ``objective``,
        ``rms_log_misfit``, ``surrogate_error`` (local surrogate against the solver at
        the group nodes), ``surrogate_error_runs`` (the group node's surrogate
        against the solver at each run's own aspect: includes the within-group
        aspect spread), ``local_window``, ``local_steps``, ``bootstrap_on_window_edge``,
        ``width_trend`` (per aspect with two widths or more: ln R of the widest box
        over the narrowest, grains with its standard error, mu(I), Coulomb),
        ``seed_log_scatter``, ``at_bound``, ``coulomb_single``
        (mu, interval, rms_log_misfit), ``coulomb_per_width`` (list), ``per_group``
        (list: one row per width and aspect), ``per_width`` (rms log misfit of each
        model over each width's runs), ``i0_profile``, ``i0_consistent``,
        ``i0_identified``, ``verdict``, ``n_runs``, ``widths``, ``aspects``,
        ``numerics``, ``evaluations`` (solver runs of the model), ``coarse_numerics``,
        ``coarse_evaluations`` (those of the coarse table's model; 0 if it is the model).
    """
    if int(n_boot) < 1:
        raise ValueError(f"n_boot: must be >= 1, got {n_boot!r}")
    if not (np.isfinite(I0) and I0 > 0):
        raise ValueError(f"I0: must be > 0, got {I0!r}")
    ms, dl = _grid_check(mu_s_grid, delta_grid)
    mus = np.asarray(mu_grid, float)
    model = InertialRunout() if model is None else model
    if coarse_model is None:
        coarse_model = model.coarse() if hasattr(model, "coarse") else model
    groups = groups_of(runs)
    data = _Data(groups)
    n_runs = int(sum(len(g["index"]) for g in groups))

    from scipy.interpolate import CubicSpline, RectBivariateSpline

    def splines_at(i0, gm, gd, on=model):
        t = inertial_tables(groups, on, i0, gm, gd, check=False)
        return [RectBivariateSpline(gm, gd, t[k], kx=3, ky=3) for k in range(len(groups))]

    profile = []
    for i0 in sorted(set([float(I0)] + [float(v) for v in i0_profile])):
        m_s, dd, j = _fit_inertial(splines_at(i0, ms, dl, coarse_model), data, ms, dl)
        profile.append({"I0": i0, "mu_s": m_s, "mu_2": m_s + dd, "objective_surrogate": j,
                        "surrogate": "coarse"})
    coarse = next(p for p in profile if p["I0"] == float(I0))
    mu_s, delta = coarse["mu_s"], coarse["mu_2"] - coarse["mu_s"]
    # the local surrogate about the coarse fit (the coarse one is good to a few per cent)
    for refinement in range(MAX_REFINE):
        lm = local_grid(mu_s, LOCAL_STEP[0], MU_S_BOUNDS)
        ld = local_grid(delta, LOCAL_STEP[1], DELTA_BOUNDS)
        splines = splines_at(float(I0), lm, ld)
        window = [(lm[0], lm[-1]), (ld[0], ld[-1])]
        mu_s, delta, j_local = _fit_inertial(splines, data, lm, ld, window)
        inside = all(_inside(x, w, b) for x, w, b in ((mu_s, window[0], MU_S_BOUNDS),
                                                       (delta, window[1], DELTA_BOUNDS)))
        if inside:
            break
    coarse["objective_local"] = j_local
    j_min = min(p["objective_surrogate"] for p in profile)
    consistent = [p["I0"] for p in profile if n_runs * np.log(p["objective_surrogate"] / j_min) <= CHI2_1]
    identified = bool(len(profile) >= 3 and consistent and min(consistent) > profile[0]["I0"]
                      and max(consistent) < profile[-1]["I0"])

    coul = coulomb_tables(groups, model, mus)
    # the columns are splined independently: the same values as one spline per group
    c_splines = CubicSpline(np.log(mus), np.column_stack([coul[k] for k in range(len(groups))]))
    mu_single, _ = _fit_coulomb(c_splines, data)
    widths = sorted(set(g["width"] for g in groups))
    per_width = {}
    for w in widths:
        per_width[w] = _fit_coulomb(c_splines, data.subset([g["width"] == w for g in groups]))[0]

    def bootstrap(window):
        rng = np.random.default_rng(seed)
        boot = {"mu_s": [], "delta": [], "mu_single": [], **{w: [] for w in widths}}
        edge = 0
        for _ in range(int(n_boot)):
            b = data.resample(rng)
            m_s, dd, _ = _fit_inertial(splines, b, lm, ld, window)
            edge += not all(_inside(x, w, bd) for x, w, bd in ((m_s, window[0], MU_S_BOUNDS),
                                                              (dd, window[1], DELTA_BOUNDS)))
            boot["mu_s"].append(m_s)
            boot["delta"].append(dd)
            boot["mu_single"].append(_fit_coulomb(c_splines, b)[0])
            for w in widths:
                boot[w].append(_fit_coulomb(c_splines, b.subset([g["width"] == w for g in groups]))[0])
        return boot, edge

    # the bootstrap fits must not be stopped by the local window: widen it while more
    # than 2.5 % of them end on its edge
    steps = np.asarray(LOCAL_STEP, float)
    for widening in range(MAX_REFINE):
        boot, on_edge = bootstrap(window)
        if on_edge <= 0.025 * int(n_boot) or widening == MAX_REFINE - 1:
            break
        steps = 2.0 * steps
        lm = local_grid(mu_s, steps[0], MU_S_BOUNDS)
        ld = local_grid(delta, steps[1], DELTA_BOUNDS)
        splines = splines_at(float(I0), lm, ld)
        window = [(lm[0], lm[-1]), (ld[0], ld[-1])]
        mu_s, delta, j_local = _fit_inertial(splines, data, lm, ld, window)
    mu_2 = mu_s + delta
    mu2_boot = np.asarray(boot["mu_s"]) + np.asarray(boot["delta"])

    # the solver at every run's own measured aspect, at each fitted parameter set
    pts = [(a, g) for g in groups for a in g["used"]]
    exact = {
        "inertial": model.many([(a, mu_s, mu_2, I0, g["d"]) for a, g in pts]),
        "coulomb_single": model.many([(a, mu_single, mu_single, I0, g["d"]) for a, g in pts]),
        "coulomb_per_width": model.many([(a, per_width[g["width"]], per_width[g["width"]], I0,
                                          g["d"]) for a, g in pts]),
        "coulomb_paper": model.many([(a, PAPER_MU, PAPER_MU, I0, g["d"]) for a, g in pts]),
    }
    surrogate = np.exp(np.concatenate([np.full(len(g["used"]), s(mu_s, delta)[0, 0])
                                       for g, s in zip(groups, splines)]))
    node_exact = model.many([(g["node"], mu_s, mu_2, I0, g["d"]) for g in groups])
    surrogate_error = float(np.max(np.abs(np.exp([s(mu_s, delta)[0, 0] for s in splines])
                                          / node_exact - 1.0)))
    ln_r = np.concatenate([g["ln_r"] for g in groups])
    resid = {k: np.log(v) - ln_r for k, v in exact.items()}
    # the seed scatter: pooled within-group standard deviation of ln R
    dof = sum(len(g["ln_r"]) - 1 for g in groups)
    pooled = float(np.sqrt(sum(np.sum((g["ln_r"] - g["ln_r"].mean()) ** 2) for g in groups) / dof)) \
        if dof > 0 else float("nan")
    rows, start = [], 0
    for g in groups:
        n = len(g["ln_r"])
        sl = slice(start, start + n)
        start += n
        row = {"aspect": g["aspect"], "width": g["width"], "d": g["d"], "d_over_W": 1.0 / g["width"],
               "aspect_used_mean": g["node"], "runs": n,
               "grains_mean": float(np.exp(np.mean(g["ln_r"]))),
               "grains_log_scatter": float(np.std(g["ln_r"], ddof=1)) if n > 1 else float("nan"),
               "standard_error": pooled / np.sqrt(n)}
        for k in exact:
            row[f"{k}_runout"] = float(np.exp(np.mean(np.log(exact[k][sl]))))
            row[f"{k}_mean_log_misfit"] = float(np.mean(resid[k][sl]))
            row[f"{k}_rms_log_misfit"] = float(np.sqrt(np.mean(resid[k][sl] ** 2)))
            row[f"{k}_explained"] = bool(abs(row[f"{k}_mean_log_misfit"]) <= 2 * row["standard_error"])
        row["coulomb_per_width_mu"] = per_width[g["width"]]
        rows.append(row)
    table = pd.DataFrame(rows)
    run_width = np.concatenate([np.full(len(g["ln_r"]), g["width"]) for g in groups])
    per_width_misfit = [{"width": float(w), "runs": int(np.sum(run_width == w)),
                         "aspects": sorted(g["aspect"] for g in groups if g["width"] == w),
                         **{f"{k}_rms_log_misfit": float(np.sqrt(np.mean(r[run_width == w] ** 2)))
                            for k, r in resid.items()}} for w in widths]
    trend = []
    # the width trend: ln R of the widest box over the narrowest, per aspect with two widths or more
    for a, sub in table.groupby("aspect"):
        if sub["width"].nunique() < 2:
            continue
        lo, hi = sub.loc[sub["width"].idxmin()], sub.loc[sub["width"].idxmax()]
        grains = float(np.log(hi["grains_mean"] / lo["grains_mean"]))
        row = {"aspect": float(a), "from_width": float(lo["width"]), "to_width": float(hi["width"]),
               "grains": grains,
               "grains_standard_error": float(pooled * np.sqrt(1 / lo["runs"] + 1 / hi["runs"]))}
        for k in ("inertial", "coulomb_single"):
            row[k] = float(np.log(hi[f"{k}_runout"] / lo[f"{k}_runout"]))
            row[f"{k}_fraction"] = row[k] / grains if grains != 0 else float("nan")
        trend.append(row)
    rms = {k: float(np.sqrt(np.mean(v ** 2))) for k, v in resid.items()}
    out = {
        "mu_s": mu_s, "mu_2": mu_2, "I0": float(I0),
        "I0_source": "fixed: glass beads, Jop, Forterre & Pouliquen 2006 (Nature 441, 727)"
                     if np.isclose(I0, I0_DEFAULT) else "fixed by the caller",
        "intervals": {"mu_s": _interval(boot["mu_s"]), "mu_2": _interval(mu2_boot),
                      "delta": _interval(boot["delta"])},
        "interval_includes": "the seed scatter of the grain runouts (bootstrap over seeds within "
                             "each aspect and width)",
        "interval_excludes": ["the surrogate's interpolation error (see surrogate_error)",
                              "the shallow-water discretisation error",
                              "the grains' own numerical error",
                              "the choice of I0 (see i0_profile)"],
        "objective": rms["inertial"] ** 2, "rms_log_misfit": rms["inertial"],
        "surrogate_error": surrogate_error,
        "local_window": {"mu_s": [float(v) for v in window[0]], "delta": [float(v) for v in window[1]]},
        "refinements": refinement + 1,
        "bootstrap_on_window_edge": int(on_edge), "local_steps": [float(v) for v in steps],
        "surrogate_error_runs": float(np.max(np.abs(surrogate / exact["inertial"] - 1.0))),
        "at_bound": {"mu_s": _at_bound(mu_s, MU_S_BOUNDS), "delta": _at_bound(delta, DELTA_BOUNDS)},
        "bounds": {"mu_s": list(MU_S_BOUNDS), "delta": list(DELTA_BOUNDS)},
        "coulomb_single": {"mu": mu_single, "interval": _interval(boot["mu_single"]),
                           "rms_log_misfit": rms["coulomb_single"]},
        "coulomb_per_width": [{"width": w, "mu": per_width[w], "interval": _interval(boot[w]),
                               "aspects": sorted(g["aspect"] for g in groups if g["width"] == w)}
                              for w in widths],
        "coulomb_per_width_rms_log_misfit": rms["coulomb_per_width"],
        "coulomb_paper": {"mu": PAPER_MU, "rms_log_misfit": rms["coulomb_paper"]},
        "seed_log_scatter": pooled,
        "per_group": table.to_dict(orient="records"), "per_width": per_width_misfit,
        "width_trend": trend,
        "i0_profile": profile, "i0_consistent": consistent, "i0_identified": identified,
        "n_runs": n_runs, "n_boot": int(n_boot), "widths": widths,
        "aspects": sorted(set(g["aspect"] for g in groups)), "aspect_used": ASPECT_USED,
        "grid": {"mu_s": [float(v) for v in ms], "delta": [float(v) for v in dl],
                 "coulomb_mu": [float(v) for v in mus]},
        "numerics": model.describe() if hasattr(model, "describe") else None,
        "coarse_numerics": (coarse_model.describe() if hasattr(coarse_model, "describe")
                            else None),
        "evaluations": getattr(model, "evaluations", None),
        "coarse_evaluations": (getattr(coarse_model, "evaluations", None)
                               if coarse_model is not model else 0),
    }
    out["verdict"] = verdict(out)
    return out


def verdict(cal: dict) -> dict:
    """What the fit says, from its numbers (see the module docstring).

    Returns
    -------
    dict
        ``width_dependence`` / ``small_a`` ('explained', 'partly' or 'not
        explained', with the groups), ``explained_groups``, the rms log misfits
        of mu(I) and Coulomb over the other groups (``elsewhere``), and
        ``summary`` (one sentence).
    """
    t = pd.DataFrame(cal["per_group"])
    counts = t.groupby("aspect")["width"].nunique()
    multi = t[t["aspect"].isin(counts[counts >= 2].index)]
    small = t[t["aspect"] <= SMALL_A]

    def state(sub, key):
        if len(sub) == 0:
            return "no data"
        ok = sub[f"{key}_explained"]
        return "explained" if ok.all() else ("partly" if ok.any() else "not explained")

    rest = t[~t.index.isin(multi.index.union(small.index))]

    def rms(sub, key):
        if len(sub) == 0:
            return float("nan")
        return float(np.sqrt(np.average(sub[f"{key}_rms_log_misfit"] ** 2, weights=sub["runs"])))

    out = {"width_dependence": state(multi, "inertial"),
           "width_dependence_coulomb_single": state(multi, "coulomb_single"),
           "width_dependence_coulomb_per_width": state(multi, "coulomb_per_width"),
           "small_a": state(small, "inertial"),
           "small_a_coulomb_single": state(small, "coulomb_single"),
           "multi_width_aspects": sorted(float(a) for a in multi["aspect"].unique()),
           "small_a_aspects": sorted(float(a) for a in small["aspect"].unique()),
           "explained_groups": {k: int(t[f"{k}_explained"].sum())
                                for k in ("inertial", "coulomb_single", "coulomb_per_width",
                                          "coulomb_paper")},
           "groups": int(len(t)), "width_trend": cal.get("width_trend", []),
           "elsewhere": {k: rms(rest, k) for k in ("inertial", "coulomb_single",
                                                    "coulomb_per_width")},
           "elsewhere_aspects": sorted(float(a) for a in rest["aspect"].unique())}
    better = cal["rms_log_misfit"] < cal["coulomb_single"]["rms_log_misfit"]
    out["summary"] = (
        f"mu(I) with one parameter set (mu_s = {cal['mu_s']:.3f}, mu_2 = {cal['mu_2']:.3f}, "
        f"I0 = {cal['I0']:g}): width dependence {out['width_dependence']}, small-a shortfall "
        f"{out['small_a']}; {out['explained_groups']['inertial']} of {out['groups']} "
        f"(aspect, width) groups within 2 standard errors of the seed scatter "
        f"(Coulomb single mu: {out['explained_groups']['coulomb_single']}, Coulomb per width: "
        f"{out['explained_groups']['coulomb_per_width']}); rms log misfit "
        f"{cal['rms_log_misfit']:.3f} vs Coulomb's {cal['coulomb_single']['rms_log_misfit']:.3f} "
        f"({'better' if better else 'no better'}) and Coulomb per width "
        f"{cal['coulomb_per_width_rms_log_misfit']:.3f}.")
    return out
