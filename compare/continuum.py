"""Shallow water against the many-grain limit of the grains.

The grain runout at a fixed aspect ratio depends on the box width W in grain
diameters (:mod:`grains.continuum`); shallow water has no grain size. This
module sets the two side by side:

* per aspect with three widths or more, the grain value per width (seed mean
  and scatter) and its W -> inf limit with the bootstrap interval of
  :func:`grains.continuum.limit` (seed scatter and the choice of fit form),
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
  how the fitted friction drifts with the number of grains.

Shallow water's front is where h falls to the dry threshold; the grains'
gap-rule front is a layer one or two grains thick, i.e. a thickness that
shrinks in r0 as W grows. ``runout_thick_r0`` (the grain front thicker than
0.1 r0) is the grain definition fixed in the paper's units, and shallow water
is also measured there (``sw_runout_thick``: the farthest point where
h >= 0.1 r0).
"""
from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize_scalar

from grains.continuum import THICK_R0, continuum, width_runs
from shallow.problems.column import solve_column

from .accuracy import ACCURATE, get_setting, richardson_error, scheme_name
from .calibrate import MU_BOUNDS, MU_GRID, PAPER_MU, column_point

#: Grain quantities set beside shallow water: grain column -> shallow-water key.
PAIRS = {"runout": "runout", "runout_thick_r0": "runout_thick", "duration_99": "duration",
         "final_height": "final_height"}
#: Bootstrap resamples of the grain limits and of the per-width calibrations.
BOOTSTRAP = 400
CONFIDENCE = 0.95


def thick_front(result, thickness=THICK_R0) -> float:
    """Shallow-water runout (r - r0)/r0 of the final layer's front thicker than ``thickness`` r0."""
    x, h = result.r, result.h
    thick = np.nonzero(h >= thickness)[0]
    return float(x[thick[-1]] - 1.0) if len(thick) else float("nan")


class ShallowWater:
    """Planar raining column values at (aspect, mu), memoised, with half-grid errors.

    Parameters
    ----------
    setting : str or compare.accuracy.Setting
        Numerical setting; the dynamics' ``cells`` are used.
    """

    def __init__(self, setting=ACCURATE):
        self.setting = get_setting(setting)
        self._cache = {}

    def _solve(self, aspect, mu, cells) -> dict:
        key = (round(float(aspect), 12), round(float(mu), 12), int(cells))
        if key not in self._cache:
            res = solve_column(column_point(aspect, mu, cells), self.setting.numerics)
            summary = res.summary()
            self._cache[key] = {"runout": float(summary["runout"]),
                                "runout_thick": thick_front(res),
                                "duration": float(summary["duration"]),
                                "final_height": float(summary["final_height"])}
        return self._cache[key]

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
        return self._solve(aspect, mu, int(cells or self.setting.sweep_cells))["runout"]

    def describe(self) -> dict:
        return {"setting": self.setting.name, "scheme": scheme_name(self.setting.numerics),
                "cells": int(self.setting.cells), "calibration_cells": int(self.setting.sweep_cells)}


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


def compare_continuum(data_dir, setting=ACCURATE, bootstrap=BOOTSTRAP, seed=0) -> dict:
    """Grains per width and in the limit, shallow water beside them, mu per width and at the limit.

    Returns
    -------
    dict
        ``table`` (DataFrame: one row per aspect and width, plus ``width =
        inf`` for the limit; grain mean / scatter or limit / interval and
        shallow water with its error for every quantity of :data:`PAIRS`),
        ``mu`` (DataFrame: mu fitted per width and at the limit, with
        intervals), ``grains`` (the :func:`grains.continuum.continuum` result
        without bootstrap samples), ``numerics``.
    """
    runs = width_runs(data_dir)
    result = continuum(runs, bootstrap=bootstrap, keep_samples=True)
    model = ShallowWater(setting)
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
            row["sw_" + swq] = sw[swq]
            row["sw_" + swq + "_error"] = sw[swq + "_error"]
        rows.append(row)
        limits[aspect] = lim
    table = pd.DataFrame(rows)
    for q, swq in PAIRS.items():
        table["difference_" + q] = (table["sw_" + swq] - table[q]) / table[q]
    mu_rows = []
    aspects = sorted(limits)
    if aspects:
        a_lim = [limits[a]["aspect_measured"]["limit"] for a in aspects]
        mu, splines = fit_mu(a_lim, [limits[a]["runout"]["limit"] for a in aspects], model)
        samples = []
        for b in range(len(limits[aspects[0]]["runout"]["samples"])):
            targets = [limits[a]["runout"]["samples"][b] for a in aspects]
            # the aspect moves with each sample too, but by 0.3-0.5 %: kept at its limit
            samples.append(fit_mu(a_lim, targets, model, splines)[0])
        mu_rows.append({"width": float("inf"), "aspects": aspects, "mu": mu,
                        "low": _interval(samples)[0], "high": _interval(samples)[1],
                        "interval_includes": "seed scatter and the extrapolation to W -> inf "
                                             "(form re-chosen per bootstrap sample)"})
    rng = np.random.default_rng(seed)
    for width, at in runs.groupby("width"):
        at = at[at["aspect"].isin(aspects)]
        if at["aspect"].nunique() < 1:
            continue
        groups = [g for _, g in at.groupby("aspect")]
        a_used = [float(g["aspect_measured"].mean()) for g in groups]
        mu, splines = fit_mu(a_used, [float(g["runout"].mean()) for g in groups], model)
        samples = []
        for _ in range(bootstrap):
            targets = [float(rng.choice(g["runout"].to_numpy(float), len(g)).mean()) for g in groups]
            samples.append(fit_mu(a_used, targets, model, splines)[0])
        lo, hi = _interval(samples)
        mu_rows.append({"width": float(width), "aspects": [float(g["aspect"].iloc[0]) for g in groups],
                        "mu": mu, "low": lo, "high": hi,
                        "interval_includes": "seed scatter (bootstrap over seeds)"})
    for lim in limits.values():
        for q in lim.values():
            q.pop("samples", None)
    return {"table": table, "mu": pd.DataFrame(mu_rows), "grains": result,
            "numerics": model.describe(), "paper_mu": PAPER_MU}
