"""The shallow-water sweeps the report needs, run through :func:`shallow.sweep.run_sweep`.

Each sweep is written as ``<name>.csv`` (+ ``<name>.csv.deposits.npz``) in
the results directory; points are cached by a hash of their parameters in
``cache_dir``, so a second report is fast.

Sweeps
    ``main``    both geometries, the paper's aspects, mu = 0.45 (figures 1, 2, 4, 7, laws)
    ``norain``  the classical collapse without rain (figure 1 contrast)
    ``mu``      planar, 2 <= a <= 10, mu in {0.3, 0.45, 0.6, 0.9} (prefactor vs mu)
    ``h_i``     planar, h_i in {0.05, 0.1, 0.25, 0.5, 1.0, 1.5} (runout vs h_i)
    ``fit``     planar at the calibrated mu (the runout law it implies)
"""
from __future__ import annotations

import os

from infra.paper import ASPECTS
from shallow.sweep import column_points, run_sweep

GEOMETRIES = ("planar", "axisymmetric")
MUS = (0.3, 0.45, 0.6, 0.9)
H_IS = (0.05, 0.1, 0.25, 0.5, 1.0, 1.5)
QUICK_ASPECTS = (2.0, 4.0, 7.7, 9.1, 10.0, 15.0, 30.0)
QUICK_H_IS = (0.05, 0.1, 1.0, 1.5)


def sweep_specs(quick=False, cells=1000, mu_fit=None) -> dict:
    """{name: list of points} of every sweep (see the module docstring)."""
    aspects = QUICK_ASPECTS if quick else tuple(float(a) for a in ASPECTS)
    low = tuple(a for a in aspects if a <= 10.0)
    specs = {
        "main": column_points(geometries=GEOMETRIES, aspects=aspects, cells=(cells,)),
        "norain": column_points(geometries=GEOMETRIES, aspects=aspects, cells=(cells,), rain=False),
        "mu": column_points(geometries=("planar",), aspects=low, mus=MUS, cells=(cells,)),
        "h_i": column_points(geometries=("planar",), aspects=aspects, cells=(cells,),
                             h_is=QUICK_H_IS if quick else H_IS),
    }
    if mu_fit is not None:
        specs["fit"] = column_points(geometries=("planar",), aspects=aspects, mus=(float(mu_fit),),
                                     cells=(cells,))
    return specs


def run_sweeps(specs: dict, results_dir, cache_dir, workers=1, progress=True) -> dict:
    """Run each sweep into ``results_dir/<name>.csv``; returns {name: DataFrame}."""
    os.makedirs(results_dir, exist_ok=True)
    tables = {}
    for name, points in specs.items():
        out = os.path.join(results_dir, f"sweep_{name}.csv")
        tables[name] = run_sweep(points, workers=workers, out=out, cache_dir=cache_dir,
                                 progress=progress)
    return tables
