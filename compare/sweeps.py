"""The shallow-water sweeps the report needs, run through :func:`shallow.sweep.run_sweep`.

Each sweep is written as ``<name>.csv`` (+ ``<name>.csv.deposits.npz``) in
the results directory; points are cached by a hash of their parameters and
numerics in ``cache_dir``, so a second report is fast. Every sweep runs on
the report's setting (:mod:`compare.accuracy`) at its sweep resolution
(``Setting.sweep``: at least ``sweep_cells``, cell size at most ``sweep_dx``,
so the cells grow with each point's domain).

Sweeps
    ``main``    both geometries, the paper's aspects, mu = 0.45 (figures 1, 2, 4, 7, laws)
    ``norain``  the classical collapse without rain (figure 1 contrast)
    ``mu``      planar, 2 <= a <= 10, mu in {0.3, 0.45, 0.6, 0.9} (prefactor vs mu)
    ``h_i``     planar, h_i in {0.05, 0.1, 0.25, 0.5, 1.0, 1.5} (runout vs h_i)
    ``fit``     planar at the calibrated mu (the runout law it implies)
    ``check``   the ``main`` points (or those at :data:`compare.accuracy.CHECK_ASPECTS`)
                on twice the cells and half the cell size: the sweeps'
                discretisation error (``accuracy.csv``)
"""
from __future__ import annotations

import os

import numpy as np

from infra.paper import ASPECTS
from shallow.sweep import column_points, run_sweep

from .accuracy import CHECK_ASPECTS, resolution

GEOMETRIES = ("planar", "axisymmetric")
MUS = (0.3, 0.45, 0.6, 0.9)
H_IS = (0.05, 0.1, 0.25, 0.5, 1.0, 1.5)
QUICK_ASPECTS = (2.0, 4.0, 7.7, 9.1, 10.0, 15.0, 30.0)
QUICK_H_IS = (0.05, 0.1, 1.0, 1.5)


def sweep_specs(quick=False, cells=1000, mu_fit=None, check=True) -> dict:
    """{name: list of points} of every sweep (see the module docstring).

    ``cells`` is a :class:`compare.accuracy.Resolution` (or an int, a fixed count);
    each point's cells come from it and the point's own domain length.
    """
    res = resolution(cells)
    aspects = QUICK_ASPECTS if quick else tuple(float(a) for a in ASPECTS)
    low = tuple(a for a in aspects if a <= 10.0)
    specs = {
        "main": column_points(geometries=GEOMETRIES, aspects=aspects),
        "norain": column_points(geometries=GEOMETRIES, aspects=aspects, rain=False),
        "mu": column_points(geometries=("planar",), aspects=low, mus=MUS),
        "h_i": column_points(geometries=("planar",), aspects=aspects,
                             h_is=QUICK_H_IS if quick else H_IS),
    }
    if mu_fit is not None:
        specs["fit"] = column_points(geometries=("planar",), aspects=aspects, mus=(float(mu_fit),))
    specs = {name: [res.point(p) for p in points] for name, points in specs.items()}
    if check:
        checked = aspects if CHECK_ASPECTS is None else CHECK_ASPECTS
        specs["check"] = [res.scaled(2).point(p)
                          for p in column_points(geometries=GEOMETRIES, aspects=checked)]
    return specs


class Runner:
    """Runs column points on one process pool for the whole report, with a progress bar.

    Parameters
    ----------
    numerics : shallow.Numerics
    cache_dir : str or None
        The sweep cache (:func:`shallow.sweep.run_point`).
    workers : int
        Processes (1: in this process).
    stages : compare.report.progress.Stages, optional
        Where the progress bars go (None: no bar).
    """

    def __init__(self, numerics, cache_dir=None, workers=1, stages=None, warm_up=None):
        self.numerics = numerics
        self.cache_dir = cache_dir
        self.workers = int(workers)
        self.stages = stages
        self._pool = None
        # called once, before the first solve or pool start (not at all when every point is
        # cached: a warm report loads no kernel)
        self._warm_up = warm_up
        if cache_dir:
            os.makedirs(cache_dir, exist_ok=True)

    def results(self, points, desc="shallow water"):
        """[(row, r, h)] of every point, in order (computed or read from the cache)."""
        from shallow.sweep import cached_point, point_key, point_path, run_point
        # one run per distinct point (two sweeps may ask for the same scene and cells: it
        # is computed once, in this batch, and read from the cache by later stages)
        keys = [point_key(p, self.numerics) for p in points]
        first = {}
        for p, k in zip(points, keys):
            first.setdefault(k, p)
        bar = self.stages.bar(len(first), desc) if self.stages is not None else None
        done = {}
        # cached points are read here: the pool (its start and its workers' imports) is
        # for the points that must be solved
        for k, p in first.items():
            hit = cached_point(point_path(self.cache_dir, p, self.numerics))
            if hit is not None:
                done[k] = hit
                if bar is not None:
                    bar.update()
        todo = [k for k in first if k not in done]
        if todo:
            self.warm()
        tasks = [(first[k], self.numerics, self.cache_dir) for k in todo]
        if self.workers > 1 and len(tasks) > 1:
            it = self._ensure_pool().map(run_point, tasks)
        else:
            it = map(run_point, tasks)
        for k, r in zip(todo, it):
            done[k] = r
            if bar is not None:
                bar.update()
        if bar is not None:
            bar.close()
        return [done[k] for k in keys]

    def warm(self):
        """Load (or compile) the kernels in this process once, before any fork."""
        if self._warm_up is not None:
            warm_up, self._warm_up = self._warm_up, None
            warm_up()

    def _ensure_pool(self):
        self.warm()
        if self._pool is None:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor
            # fork: the workers inherit the loaded kernels instead of loading them again
            methods = multiprocessing.get_all_start_methods()
            ctx = multiprocessing.get_context("fork" if "fork" in methods else None)
            self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx)
        return self._pool

    def call_all(self, calls, desc="tasks"):
        """Results of ``[(function, args, kwargs)]``, in order, on the pool (workers > 1).

        The functions and arguments must pickle (top-level functions, plain data).
        """
        if calls:
            self.warm()
        bar = self.stages.bar(len(calls), desc) if self.stages is not None else None
        if self.workers > 1 and len(calls) > 1:
            pool = self._ensure_pool()
            futures = [pool.submit(_call, f, a, k) for f, a, k in calls]
            out = []
            for fut in futures:
                out.append(fut.result())
                if bar is not None:
                    bar.update()
        else:
            out = []
            for f, a, k in calls:
                out.append(f(*a, **k))
                if bar is not None:
                    bar.update()
        if bar is not None:
            bar.close()
        return out

    def table(self, points, desc="shallow water"):
        """One row per point (a DataFrame), in order."""
        import pandas as pd
        return pd.DataFrame([r[0] for r in self.results(points, desc)])

    def close(self):
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None


def _call(function, args, kwargs):
    return function(*args, **kwargs)


def run_sweeps(specs: dict, results_dir, runner: Runner) -> dict:
    """Run each sweep into ``results_dir/sweep_<name>.csv``; returns {name: DataFrame}.

    All points of all sweeps go to the runner together (one progress bar),
    then each sweep's table is written from the cache.
    """
    os.makedirs(results_dir, exist_ok=True)
    everything = [p for points in specs.values() for p in points]
    runner.results(everything, desc=f"sweeps ({len(everything)} runs)")
    tables = {}
    for name, points in specs.items():
        out = os.path.join(results_dir, f"sweep_{name}.csv")
        # every point is in the cache now: this only reads and writes
        tables[name] = run_sweep(points, runner.numerics, workers=1, out=out,
                                 cache_dir=runner.cache_dir, progress=False)
    return tables


class SweepModel:
    """Planar runouts R_sw(a, mu) through a :class:`Runner`: parallel and cached.

    The calibration's model in the report (:func:`compare.calibrate.calibrate`):
    ``many`` runs a batch of points on the runner's processes; the cache
    shares them with the sweeps and with the next report.
    """

    def __init__(self, runner: Runner, cells, h_i=0.1, desc="calibration"):
        self.runner = runner
        self.numerics = runner.numerics
        self.cells = resolution(cells)
        self.h_i = float(h_i)
        self.desc = desc
        self.evaluations = 0
        self._memo = {}

    def many(self, pairs) -> np.ndarray:
        from .calibrate import column_point
        keys = [(float(a), float(m)) for a, m in pairs]
        todo = sorted(set(k for k in keys if k not in self._memo))
        if todo:
            points = [column_point(a, m, self.cells, self.h_i) for a, m in todo]
            table = self.runner.table(points, desc=f"{self.desc} ({len(points)} runs)")
            self._memo.update({k: float(r) for k, r in zip(todo, table["runout"])})
            self.evaluations += len(todo)
        return np.array([self._memo[k] for k in keys], float)

    def __call__(self, aspect, mu) -> float:
        return float(self.many([(aspect, mu)])[0])

    def half(self) -> "SweepModel":
        return SweepModel(self.runner, self.cells.scaled(0.5), self.h_i, self.desc)
