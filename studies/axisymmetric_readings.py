"""Which reading of the paper's axisymmetric equations gives its runout law?

The solver implements equations (2.1)-(2.2) as printed. Its axisymmetric
runout falls short of the paper's 3.2 a^0.52. This study re-runs the column
under alternative readings of the geometric terms and of the rain, with a
small numpy stepper that shares the project's Riemann fluxes
(:func:`shallow.reference.face_fluxes`) and changes only the term studied:

``printed``            the equations as printed (metric form; = the solver)
``planar-momentum``    r-metric in the mass equation only: the hu^2/r term dropped
``planar-mass``        r-metric in the momentum equation only
``pressure-in-div``    (1/r) d(r (hu^2 + K g h^2/2))/dr: the hoop term of the wrong sign
``hoop-doubled``       hoop source K g h^2/r instead of K g h^2/(2r) (a slip in the conservative form)
``rain-per-length``    rain volume per unit radius, not per unit area (q r0/r)
``planar``             no metric at all (the planar model)

Run: ``python studies/axisymmetric_readings.py [--cells N] [--out FILE.csv]``.
It prints one row per (reading, a) and the fitted exponent over 2 <= a <= 10.
"""
from __future__ import annotations

import argparse
import sys

import numpy as np
import pandas as pd

from infra.fits import fit_power_law
from shallow.grid import Grid
from shallow.reference import face_fluxes

READINGS = ("printed", "planar-momentum", "planar-mass", "pressure-in-div", "hoop-doubled",
            "rain-per-length", "planar")
G, K, MU, H_I, EPS = 2.0, 1.0, 0.45, 0.1, 1e-7


def run_reading(reading: str, aspect: float, cells: int, length: float, cfl: float = 0.9,
                t_max: float = 60.0):
    """Front runout (r_inf - r0)/r0, h_inf/r0, t_inf/t0 and rained volume of one run."""
    geometry = "planar" if reading == "planar" else "axisymmetric"
    grid = Grid(geometry, length, cells)
    planar = Grid("planar", length, cells)
    mass_grid = planar if reading == "planar-mass" else grid
    mom_grid = planar if reading == "planar-momentum" else grid
    gK, h_dry = K * G, 2 * EPS
    h = np.maximum(H_I * grid.overlap_fraction(0.0, 1.0), EPS)
    hu = np.zeros(cells)
    weight = grid.overlap_fraction(0.0, 1.0)
    if reading == "rain-per-length":
        # the same volume as the printed rain, laid per unit radius (depth ~ 1/r)
        weight = weight * (0.5 / np.maximum(grid.centres, 0.5 * grid.dx))
        weight *= grid.integrate(grid.overlap_fraction(0.0, 1.0)) / grid.integrate(weight)
    t_f = np.sqrt(2 * (aspect - H_I) / G)
    t, rained = 0.0, 0.0
    hold = MU * grid.dx / K
    while t < t_max:
        u = np.where(h > h_dry, hu / np.maximum(h, 1e-300), 0.0)
        dt = cfl * np.min(grid.cfl_width / (np.abs(u) + np.sqrt(gK * h)))
        hL = np.concatenate([[h[0]], h]); huL = np.concatenate([[-hu[0]], hu])
        hR = np.concatenate([h, [h[-1]]]); huR = np.concatenate([hu, [-hu[-1]]])
        Fh, Fhu = face_fluxes("roe", hL, huL, hR, huR, gK, h_dry)
        frozen = (huL == 0) & (huR == 0) & (np.abs(hR - hL) <= hold)
        Fh = np.where(frozen, 0.0, Fh)
        p = 0.5 * gK * h * h
        A, V = mass_grid.face_area, mass_grid.volume
        hn = h - dt / V * (A[1:] * Fh[1:] - A[:-1] * Fh[:-1])
        A, V = mom_grid.face_area, mom_grid.volume
        sub = {"pressure-in-div": 0.0, "hoop-doubled": 2.0 * p}.get(reading, p)
        push_r = np.where(frozen[1:], 0.0, A[1:] * (Fhu[1:] - sub))
        push_l = np.where(frozen[:-1], 0.0, A[:-1] * (Fhu[:-1] - sub))
        hun = hu - dt / V * (push_r - push_l)
        hn = np.maximum(hn, 0.0)
        depth = 0.5 * G * (min(t + dt, t_f) ** 2 - min(t, t_f) ** 2)
        if depth > 0:
            hn = hn + weight * depth
            rained += depth * grid.integrate(weight)
        hun = np.where(hn <= h_dry, 0.0, hun)
        cap = MU * G * hn * dt
        hun = np.where(np.abs(hun) <= cap, 0.0, hun - np.sign(hun) * cap)
        moving = np.any(hun != 0) or np.any(hn != h)
        h, hu = hn, hun
        t += dt
        above = np.flatnonzero(h > EPS + 1e-3)
        if above[-1] >= cells - 2:
            raise RuntimeError(f"{reading} a={aspect}: front reached the boundary; raise length")
        if not moving and depth == 0:
            break
    i = above[-1]
    x = grid.centres
    front = x[i] + grid.dx * (h[i] - EPS - 1e-3) / (h[i] - h[i + 1])
    return {"reading": reading, "aspect": aspect, "cells": cells, "runout": front - 1.0,
            "final_height": h[0], "duration": t, "rained_volume": rained,
            "column_volume": (aspect - H_I) * float(grid.volume_between(0.0, 1.0))}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cells", type=int, default=1000)
    p.add_argument("--aspects", default="2,4,7.7,10,20")
    p.add_argument("--readings", default=",".join(READINGS))
    p.add_argument("--out", default=None)
    args = p.parse_args(argv)
    aspects = [float(a) for a in args.aspects.split(",")]
    rows = []
    for reading in args.readings.split(","):
        for a in aspects:
            length = 60.0 if reading in ("planar", "planar-momentum") else 30.0
            try:
                rows.append(run_reading(reading, a, args.cells, length))
            except RuntimeError as e:      # runaway: the front left the domain
                rows.append({"reading": reading, "aspect": a, "cells": args.cells,
                             "runout": np.inf, "note": str(e)})
            print(rows[-1], file=sys.stderr, flush=True)
    table = pd.DataFrame(rows)
    print(table.to_string(index=False))
    for reading, sub in table.groupby("reading", sort=False):
        if not np.all(np.isfinite(sub.runout)):
            print(f"{reading:18s} runaway: the front left the domain for some a")
            continue
        fit = fit_power_law(sub.aspect, sub.runout, 2.0, 10.0)
        print(f"{reading:18s} runout ~ {fit.prefactor:.2f} a^{fit.exponent:.3f} over 2 <= a <= 10")
    if args.out:
        table.to_csv(args.out, index=False)


if __name__ == "__main__":
    main()
