"""Shallow water against the many-grain limit of the grains.

The grain runout at a fixed aspect ratio depends on the box width W in grain
diameters (:mod:`grains.measure.continuum`); shallow water has no grain size. This
module sets the two side by side:

* per aspect with three widths or more, the grain value per width (seed mean
  and scatter) and its W -> inf limit with the bootstrap interval of
  :func:`grains.measure.continuum.limit` (seed scatter and the choice of fit form),
  for the runout (gap rule), the front thicker than 0.1 r0, t_inf (99 %) and
  h_inf;
* planar shallow water (the paper's model, mu = 0.45) at the aspect the grain
  columns actually have (per width: the seed mean of the measured aspect;
  for the limit: the measured aspect's own W -> inf limit), on the report's
  accurate setting (:mod:`compare.accuracy`), with the discretisation error
  estimated from the same run on half the cells;
* mu calibrated against the limits (least squares in log runout over the
  aspects; the interval is the central 95 % of the fit repeated on every
  bootstrap sample of the limits, so it carries the extrapolation's
  uncertainty) and against each width's means (bootstrap over seeds), to show
  how the fitted friction drifts with the number of grains; jointly over the
  aspects (``scope = joint``) and per aspect alone (``scope = aspect``), so
  the drift is not confused with a width run at fewer aspects.

:func:`save_continuum` writes the report's ``continuum.csv``,
``continuum_mu.csv``, ``continuum_runs.csv`` and ``continuum_fits.json``
(read back by :func:`compare.saved.read_continuum`). With a
:class:`compare.sweeps.Runner`, every shallow-water point is solved in one
batch on its processes and cache.

Shallow water's front is where h falls to the dry threshold; the grains'
gap-rule front is a layer one or two grains thick, i.e. a thickness that
shrinks in r0 as W grows. ``runout_thick_r0`` (the grain front thicker than
0.1 r0) is the grain definition fixed in the paper's units, and shallow water
is also measured there (``sw_runout_thick``: the farthest point where
h >= 0.1 r0).
"""
from __future__ import annotations

import json
import os

import numpy as np
import pandas as pd
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize_scalar

from grains.measure.continuum import (REFERENCE_ITERATIONS, REFERENCE_PREPARATION, THICK_R0,
                                      continuum, width_runs)
from infra.fits import CONFIDENCE
from shallow.problems.column import solve_column

from ..accuracy import ACCURATE, get_setting, resolution, richardson_error, scheme_name
from ..calibrate import MU_BOUNDS, MU_GRID, PAPER_MU, column_point
from ..saved import CONTINUUM_FITS, CONTINUUM_MU, CONTINUUM_RUNS, CONTINUUM_TABLE

#: Grain quantities set beside shallow water: grain column -> shallow-water key.
PAIRS = {"runout": "runout", "runout_thick_r0": "runout_thick", "duration_99": "duration",
         "final_height": "final_height"}
#: Bootstrap resamples of the grain limits and of the per-width calibrations.
BOOTSTRAP = 400
#: Columns of the mu table: ``scope`` is ``joint`` (one mu over the width's aspects) or
#: ``aspect`` (one aspect alone, so the drift with W is not mixed with a change of aspects).
MU_COLUMNS = ("width", "scope", "aspects", "mu", "low", "high", "interval_includes", "degenerate",
              "limit_fixed")
#: Per-run columns kept for the figure (the seeds as points).
RUN_COLUMNS = ("aspect", "width", "seed", "grains", "aspect_measured", "runout", "runout_thick_r0",
               "duration_99", "final_height", "directory", "file")


def thick_front(result, thickness=THICK_R0) -> float:
    """Shallow-water runout (r - r0)/r0 of the final layer's front thicker than ``thickness`` r0."""
    return thick_front_of(result.r, result.h, thickness)


def thick_front_of(r, h, thickness=THICK_R0) -> float:
    """:func:`thick_front` from the final profile: cell centres ``r`` [r0], heights ``h`` [r0]."""
    thick = np.nonzero(np.asarray(h) >= thickness)[0]
    return float(r[thick[-1]] - 1.0) if len(thick) else float("nan")


def _summary(summary, r, h) -> dict:
    return {"runout": float(summary["runout"]), "runout_thick": thick_front_of(r, h),
            "duration": float(summary["duration"]),
            "final_height": float(summary["final_height"])}


class ShallowWater:
    """Planar raining column values at (aspect, mu), memoised, with half-grid errors.

    The memo keeps every solved point's summary and its final profile (cell
    centres r [r0], heights h [r0]), so the deposit profile
    (:mod:`compare.studies.profiles`) reads its fronts at any thickness from the same
    solutions (:meth:`profile`, :meth:`fronts`): one instance shared by the
    report's continuum and profile stages solves each point once. The
    earth-pressure coefficient K is the paper's 1 unless a point names another
    (:meth:`prefetch`, :meth:`front`; the diagnostic of :mod:`compare.studies.shape`).

    Parameters
    ----------
    setting : str or compare.accuracy.Setting
        Numerical setting; the dynamics' ``cells`` are used.
    runner : compare.sweeps.Runner, optional
        Runs batches of points on its processes and cache (:meth:`prefetch`);
        its numerics must be the setting's. Without it every point is solved
        here, one at a time.
    """

    def __init__(self, setting=ACCURATE, runner=None):
        self.setting = get_setting(setting)
        self.runner = runner
        if runner is not None and runner.numerics != self.setting.numerics:
            raise ValueError("runner: its numerics are not the setting's")
        self._cache = {}
        self._profiles = {}

    @staticmethod
    def _key(aspect, mu, cells, K=1.0) -> tuple:
        # cells: a fixed count or a Resolution (hashable), normalised so both spell one key
        return (round(float(aspect), 12), round(float(mu), 12), resolution(cells),
                round(float(K), 12))

    def prefetch(self, triples, desc="continuum") -> None:
        """Solve every (aspect, mu, cells) or (aspect, mu, cells, K) not yet known in one
        batch on the runner (``desc`` names its progress bar; K defaults to the paper's 1)."""
        todo = sorted({self._key(*t) for t in triples} - set(self._cache),
                      key=lambda k: (k[0], k[1], k[2].cells, k[2].dx or 0.0, k[3]))
        if not todo:
            return
        if self.runner is None:
            for key in todo:
                self._solve(*key)
            return
        results = self.runner.results([column_point(a, m, n, K=k) for a, m, n, k in todo],
                                      desc=f"{desc} ({len(todo)} runs)")
        for key, (row, r, h) in zip(todo, results):
            self._keep(key, row, r, h)

    def _keep(self, key, summary, r, h) -> None:
        self._cache[key] = _summary(summary, r, h)
        self._profiles[key] = (np.asarray(r, float), np.asarray(h, float))

    def _solve(self, aspect, mu, cells, K=1.0) -> dict:
        key = self._key(aspect, mu, cells, K)
        if key not in self._cache:
            if self.runner is not None:
                self.prefetch([key])
            else:
                res = solve_column(column_point(aspect, mu, cells, K=K), self.setting.numerics)
                self._keep(key, res.summary(), res.r, res.h)
        return self._cache[key]

    def profile(self, aspect, mu=PAPER_MU, cells=None) -> tuple:
        """Final profile ``(r, h)`` [r0] at (aspect, mu) on ``cells`` (default the setting's)."""
        key = self._key(aspect, mu, int(cells or self.setting.cells))
        self._solve(*key)
        return self._profiles[key]

    def fronts(self, aspect, thicknesses, mu=PAPER_MU, cells=None) -> tuple:
        """Runouts [r0] of the final layer's front thicker than each of ``thicknesses`` [r0].

        Returns ``(fronts, errors)``, arrays like ``thicknesses``: the front on
        ``cells`` (default the setting's) and its half-grid estimate
        (:func:`compare.accuracy.richardson_error` against ``cells // 2``). NaN
        where no cell is that thick.
        """
        cells = int(cells or self.setting.cells)
        fine = np.array([thick_front_of(*self.profile(aspect, mu, cells), t)
                         for t in thicknesses], float)
        coarse = np.array([thick_front_of(*self.profile(aspect, mu, cells // 2), t)
                           for t in thicknesses], float)
        return fine, np.asarray(richardson_error(fine, coarse), float)

    def needs(self, aspects) -> list:
        """The (aspect, mu, cells) that :meth:`values` and the calibration ask for at ``aspects``."""
        cells, sweep = int(self.setting.cells), self.setting.sweep
        return [t for a in aspects for t in
                [(a, PAPER_MU, cells), (a, PAPER_MU, cells // 2)] + [(a, m, sweep) for m in MU_GRID]]

    def values(self, aspect, mu=PAPER_MU, cells=None) -> dict:
        """``{q: value}`` and ``{q_error: half-grid estimate}`` at (aspect, mu)."""
        cells = int(cells or self.setting.cells)
        fine = self._solve(aspect, mu, cells)
        coarse = self._solve(aspect, mu, cells // 2)
        out = dict(fine)
        for q in fine:
            out[q + "_error"] = float(richardson_error(fine[q], coarse[q]))
        return out

    def runout(self, aspect, mu, cells=None) -> float:
        return self._solve(aspect, mu, cells or self.setting.sweep)["runout"]

    def front(self, aspect, mu, thickness, cells=None, K=1.0) -> float:
        """Runout [r0] of the final layer's front thicker than ``thickness`` [r0], on
        ``cells`` (default the calibration resolution, like :meth:`runout`), with the
        earth-pressure coefficient ``K`` (default the paper's 1)."""
        key = self._key(aspect, mu, cells or self.setting.sweep, K)
        self._solve(*key)
        return thick_front_of(*self._profiles[key], thickness)

    def describe(self) -> dict:
        return {"setting": self.setting.name, "scheme": scheme_name(self.setting.numerics),
                "cells": int(self.setting.cells), "calibration_cells": int(self.setting.sweep_cells),
                "calibration_dx_max": self.setting.sweep_dx}


def shared_model(model, setting, runner=None) -> ShallowWater:
    """``model`` if given (ValueError unless it is on ``setting``), else a new :class:`ShallowWater`."""
    if model is None:
        return ShallowWater(setting, runner)
    if model.setting != get_setting(setting):
        raise ValueError(f"model: its setting {model.setting.name!r} is not "
                         f"{get_setting(setting).name!r}")
    return model


def fit_mu(aspects, targets, model: ShallowWater, splines=None):
    """mu minimising the mean squared log-runout misfit over (aspect, target) pairs.

    Returns (mu, splines): ln R_sw(ln mu) is a cubic spline over
    :data:`compare.calibrate.MU_GRID` at each aspect (built once; pass it back
    to refit other targets at the same aspects).
    """
    if splines is None:
        lm = np.log(MU_GRID)
        splines = [CubicSpline(lm, np.log([model.runout(a, m) for m in MU_GRID])) for a in aspects]
    ln_t = np.log(np.asarray(targets, float))

    def j(mu):
        return float(np.mean([(s(np.log(mu)) - t) ** 2 for s, t in zip(splines, ln_t)]))

    res = minimize_scalar(j, bounds=MU_BOUNDS, method="bounded", options={"xatol": 1e-5})
    return float(res.x), splines


def _interval(values):
    tail = 0.5 * (1.0 - CONFIDENCE)
    lo, hi = np.quantile(values, [tail, 1.0 - tail])
    return [float(lo), float(hi)]


def compare_continuum(data_dir, setting=ACCURATE, bootstrap=BOOTSTRAP, seed=0,
                      runner=None, model=None, iterations=REFERENCE_ITERATIONS,
                      preparation=REFERENCE_PREPARATION) -> dict:
    """Grains per width and in the limit, shallow water beside them, mu per width and at the limit.

    ``runner`` (a :class:`compare.sweeps.Runner` on the setting's numerics)
    runs the shallow-water points in parallel and through its cache.
    ``model`` (a :class:`ShallowWater` on ``setting``, e.g. shared with the
    deposit profile of :mod:`compare.studies.profiles`) is used instead of a new one.
    ``iterations`` and ``preparation`` choose the width series (default the
    reference, :data:`grains.measure.continuum.REFERENCE_ITERATIONS` / ``REFERENCE_PREPARATION``).

    Returns
    -------
    dict
        ``table`` (DataFrame: one row per aspect and width, plus ``width =
        inf`` for the limit; grain mean / scatter or limit / interval and
        shallow water with its error for every quantity of :data:`PAIRS`),
        ``mu`` (DataFrame: mu fitted per width and at the limit, with
        intervals; :data:`MU_COLUMNS`), ``runs`` (one row per grain run,
        :data:`RUN_COLUMNS`), ``grains`` (the :func:`grains.measure.continuum.continuum`
        result without bootstrap samples), ``numerics``, ``paper_mu``.

    Raises
    ------
    ValueError
        No stored run, or no aspect with runs at three widths or more.
    """
    runs = width_runs(data_dir, iterations, preparation)
    result = continuum(runs, bootstrap=bootstrap, keep_samples=True)
    if not result["aspects"]:
        raise ValueError(f"grains: no aspect ratio has runs at three box widths or more in "
                         f"{data_dir} (widths per aspect: "
                         + ", ".join(f"a = {a:g}: {w}" for a, w in result["too_few_widths"].items())
                         + ")")
    model = shared_model(model, setting, runner)
    # every shallow-water point at once: parallel on the runner, cached with the sweeps
    model.prefetch(model.needs(
        [s["aspect_measured"]["mean"] for res in result["aspects"].values()
         for s in res["per_width"].values()]
        + [res["limits"]["aspect_measured"]["limit"] for res in result["aspects"].values()]))
    rows, limits = [], {}
    for aspect, res in result["aspects"].items():
        for width, s in res["per_width"].items():
            a_used = s["aspect_measured"]["mean"]
            sw = model.values(a_used)
            row = {"aspect": aspect, "width": width, "seeds": s["seeds"], "grains": s["grains"],
                   "aspect_used": a_used}
            for q, swq in PAIRS.items():
                row[q] = s[q]["mean"]
                row[q + "_scatter"] = s[q]["std"]
                row["sw_" + swq] = sw[swq]
                row["sw_" + swq + "_error"] = sw[swq + "_error"]
            rows.append(row)
        lim = res["limits"]
        a_lim = lim["aspect_measured"]["limit"]
        sw = model.values(a_lim)
        row = {"aspect": aspect, "width": float("inf"), "seeds": None, "grains": None,
               "aspect_used": a_lim, "form": lim["runout"]["form"]}
        for q, swq in PAIRS.items():
            row[q] = lim[q]["limit"]
            row[q + "_low"], row[q + "_high"] = lim[q]["interval"]
            # False when the exponent sits at its bound or c + b ln W predicts better
            row[q + "_limit_fixed"] = bool(lim[q]["limit_fixed"])
            row["sw_" + swq] = sw[swq]
            row["sw_" + swq + "_error"] = sw[swq + "_error"]
        rows.append(row)
        limits[aspect] = lim
    table = pd.DataFrame(rows)
    for q, swq in PAIRS.items():
        table["difference_" + q] = (table["sw_" + swq] - table[q]) / table[q]
    aspects = sorted(limits)
    mu_rows = _mu_limit(limits, aspects, model) + _mu_widths(runs, aspects, model, bootstrap, seed)
    for lim in limits.values():
        for q in lim.values():
            q.pop("samples", None)
    return {"table": table, "mu": pd.DataFrame(mu_rows, columns=list(MU_COLUMNS)),
            "runs": runs[[c for c in RUN_COLUMNS if c in runs]].copy(), "grains": result,
            "numerics": model.describe(), "paper_mu": PAPER_MU}


def _mu_row(width, aspects, scope, mu, samples, includes, degenerate=False,
            limit_fixed=True) -> dict:
    # limit_fixed: the widths fix every grain limit the row is fitted to
    # (grains.measure.continuum.limit); True for a width's own runs
    lo, hi = _interval(samples)
    return {"width": float(width), "scope": scope, "aspects": [float(a) for a in aspects],
            "mu": mu, "low": lo, "high": hi, "interval_includes": includes,
            "degenerate": bool(degenerate), "limit_fixed": bool(limit_fixed)}


def _mu_limit(limits, aspects, model) -> list:
    """mu at the limit: jointly over the aspects, then each aspect alone (the drift's own terms)."""
    if not aspects:
        return []
    a_lim = [limits[a]["aspect_measured"]["limit"] for a in aspects]
    samples = np.array([limits[a]["runout"]["samples"] for a in aspects])   # aspect x resample
    mu, splines = fit_mu(a_lim, [limits[a]["runout"]["limit"] for a in aspects], model)
    # the aspect moves with each sample too, but by 0.3-0.5 %: kept at its limit
    joint = [fit_mu(a_lim, samples[:, b], model, splines)[0] for b in range(samples.shape[1])]
    includes = ("seed scatter and the extrapolation to W -> inf (form re-chosen per bootstrap "
                "sample)")
    fixed = [bool(limits[a]["runout"]["limit_fixed"]) for a in aspects]
    rows = [_mu_row(np.inf, aspects, "joint", mu, joint, includes, limit_fixed=all(fixed))]
    for i, a in enumerate(aspects):
        alone = fit_mu([a_lim[i]], [limits[a]["runout"]["limit"]], model, [splines[i]])[0]
        boot = [fit_mu([a_lim[i]], [t], model, [splines[i]])[0] for t in samples[i]]
        rows.append(_mu_row(np.inf, [a], "aspect", alone, boot, includes,
                            limit_fixed=fixed[i]))
    return rows


def _width_fits(a_used, means, splines, draws) -> tuple:
    """The bootstrap fits of one box width (top-level: it runs on the report's pool).

    Returns (joint, per_aspect): the joint mu of every draw, and per aspect (its mu
    alone, the mu of every draw of it), with :func:`fit_mu` on the width's splines."""
    # A bootstrap over two or three seeds draws the same mean again and again: each
    # distinct draw (the same floats, bit for bit) is fitted once, so the result is the
    # one every draw fitted alone would give.
    memo = {}

    def fit(idx, targets):
        key = (idx, tuple(float(t) for t in targets))
        if key not in memo:
            memo[key] = fit_mu([a_used[i] for i in idx], list(targets), None,
                               [splines[i] for i in idx])[0]
        return memo[key]

    every = tuple(range(len(a_used)))
    joint = [fit(every, d) for d in draws]
    per_aspect = [(fit((i,), [means[i]]), [fit((i,), [t]) for t in draws[:, i]])
                  for i in range(len(a_used))]
    return joint, per_aspect


def _mu_widths(runs, aspects, model, bootstrap, seed) -> list:
    """mu per box width (joint over the width's aspects, then per aspect), bootstrap over seeds.

    The draws and each width's splines are made here, in order (so the seed fixes them);
    the widths' bootstrap fits, ten thousand one-dimensional minimisations, run on the
    model's runner (its pool in a report), the rows then made here in the same order."""
    rng = np.random.default_rng(seed)
    includes = "seed scatter (bootstrap over seeds)"
    widths = []
    for width, at in runs.groupby("width"):
        at = at[at["aspect"].isin(aspects)]
        if at["aspect"].nunique() < 1:
            continue
        groups = [g for _, g in at.groupby("aspect")]
        names = [float(g["aspect"].iloc[0]) for g in groups]
        a_used = [float(g["aspect_measured"].mean()) for g in groups]
        means = [float(g["runout"].mean()) for g in groups]
        mu, splines = fit_mu(a_used, means, model)
        draws = np.array([[float(rng.choice(g["runout"].to_numpy(float), len(g)).mean())
                           for g in groups] for _ in range(bootstrap)])     # resample x aspect
        # one seed at an aspect: nothing to resample there, its interval says nothing
        single = [len(g) < 2 for g in groups]
        widths.append((width, names, mu, single, (a_used, means, splines, draws)))
    calls = [(_width_fits, w[4], {}) for w in widths]
    runner = getattr(model, "runner", None)
    fits = (runner.call_all(calls, desc="mu per width") if runner is not None
            else [f(*a, **k) for f, a, k in calls])
    rows = []
    for (width, names, mu, single, _), (joint, per_aspect) in zip(widths, fits):
        rows.append(_mu_row(width, names, "joint", mu, joint, includes, any(single)))
        # per aspect too (also where the width has one aspect): the drift of each aspect's mu
        for i, a in enumerate(names):
            alone, boot = per_aspect[i]
            rows.append(_mu_row(width, [a], "aspect", alone, boot, includes, single[i]))
    return rows


def save_continuum(out_dir, res) -> None:
    """Write :func:`compare_continuum`'s result as the report's continuum files.

    ``continuum.csv`` (the table), ``continuum_mu.csv`` (aspects joined by
    ``;``), ``continuum_runs.csv`` (one row per grain run) and
    ``continuum_fits.json`` (per aspect: widths, per-width statistics, every
    quantity's limit, interval, chosen form and every candidate form's
    coefficients; the rule; the numerics). ``res = None`` (no aspect with
    three widths) writes the files empty, with their columns.
    """
    from infra.files import atomic_write_bytes
    res = res or {"table": pd.DataFrame(columns=["aspect", "width"]),
                  "mu": pd.DataFrame(columns=list(MU_COLUMNS)),
                  "runs": pd.DataFrame(columns=list(RUN_COLUMNS)),
                  "grains": {"aspects": {}, "too_few_widths": {}, "rule": None},
                  "numerics": None, "paper_mu": PAPER_MU}
    mu = res["mu"].copy()
    mu["aspects"] = [";".join(f"{a:g}" for a in asp) for asp in mu["aspects"]]
    for name, table in ((CONTINUUM_TABLE, res["table"]), (CONTINUUM_MU, mu),
                        (CONTINUUM_RUNS, res["runs"])):
        atomic_write_bytes(os.path.join(out_dir, name), table.to_csv(index=False).encode())
    grains = res["grains"]
    fits = {"aspects": {f"{a:g}": {"widths": r["widths"],
                                   "per_width": {f"{w:g}": s for w, s in r["per_width"].items()},
                                   "limits": r["limits"]}
                        for a, r in grains["aspects"].items()},
            "too_few_widths": {f"{a:g}": w for a, w in grains["too_few_widths"].items()},
            "rule": grains["rule"], "numerics": res["numerics"], "paper_mu": res["paper_mu"],
            "thick_r0": THICK_R0}
    atomic_write_bytes(os.path.join(out_dir, CONTINUUM_FITS),
                       (json.dumps(fits, indent=1, default=float) + "\n").encode())
