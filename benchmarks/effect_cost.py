"""Time per step for each combination of effects: a scene pays only for what it calls for.

A column of height 2 and half-width (radius) 1 collapsing on a 1000-cell
grid of length 20, planar and axisymmetric, fixed dt = 1e-3, for
``--steps`` steps; effects: none (earth pressure only), Coulomb friction
(mu = 0.45), rain (on r <= 1, falling throughout the run), both, mu(I)
friction (mu_s = 0.45, mu_2 = 0.6, I0 = 0.4, d = 0.05: an implicit solve per
moving cell), mu(I) with rain, and Coulomb friction on a 10 degree slope. Medians of
``--repeats`` runs, all in one session, interleaved; the ratio is to the same geometry
with no effects.

Run: ``python benchmarks/effect_cost.py [--steps 3000] [--repeats 5]``
"""
from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import machine_load, table, timed_interleaved  # noqa: E402

from shallow import (Column, CoulombFriction, EarthPressure, Grid, Numerics, Rain,  # noqa: E402
                     Scene, run)
from shallow.effects import InertialFriction, Slope  # noqa: E402

CELLS, LENGTH, DT = 1000, 20.0, 1e-3
EFFECTS = ("none", "friction", "rain", "friction+rain", "mu(I)", "mu(I)+rain",
           "slope+friction")


def scene(geometry, effects, steps):
    extra = []
    if "friction" in effects:
        extra.append(CoulombFriction(0.45))
    if "mu(I)" in effects:
        extra.append(InertialFriction(0.45, 0.6, 0.4, 0.05))
    if "slope" in effects:
        extra.append(Slope(10.0))
    if "rain" in effects:
        extra.append(Rain(radius=1.0, fall_height=(steps * DT) ** 2))   # t_f = steps * dt
    return Scene(grid=Grid(geometry, LENGTH, CELLS), initial=Column(1.0, 2.0),
                 effects=(EarthPressure(1.0),) + tuple(extra), t_end=1.5 * steps * DT,
                 contain_front=False)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=3000)
    p.add_argument("--repeats", type=int, default=5)
    args = p.parse_args(argv)
    numerics = Numerics(dt=DT, stop_at_rest=False, max_steps=args.steps)
    print(f"{CELLS} cells, dt = {DT}, {args.steps} steps, medians of {args.repeats} runs; "
          f"load average {machine_load():.2f}")
    fns = {}
    for geometry in ("planar", "axisymmetric"):
        for effects in EFFECTS:
            sc = scene(geometry, effects, args.steps)
            run(sc, Numerics(dt=DT, stop_at_rest=False, max_steps=5))
            fns[geometry, effects] = (lambda sc=sc: run(sc, numerics))
    timings = timed_interleaved(fns, args.repeats)
    rows = []
    for (geometry, effects), (r, wall, cpu) in timings.items():
        assert r.steps == args.steps and r.dt_reductions == 0
        base = timings[geometry, "none"][2]
        rows.append((geometry, effects, wall / r.steps * 1e6, cpu / r.steps * 1e6,
                     r.steps * CELLS / cpu / 1e6, cpu / base))
    print(table(rows, ["geometry", "effects", "us/step (wall)", "us/step (CPU)",
                       "M cell-updates/s (CPU)", "CPU time / no effects"]))


if __name__ == "__main__":
    main()
