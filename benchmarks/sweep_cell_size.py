"""The sweeps' cell size: runout error against dx, every aspect, both geometries.

For each geometry and aspect of the paper's sweep (mu = 0.45, rain, h_i = 0.1)
the column runs on the automatic domain at cell size dx and dx/2 (MUSCL-MC,
the accurate setting's numerics); the error of the dx run is estimated as the
report does (``compare.accuracy.check_table``: 2 |Q_dx - Q_dx/2|, p = 1).
Then planar columns at mu = 0.1 ... 2 (a = 2, 10, 30) at the mu-scaled bound
dx = SWEEP_DX * 0.45 / mu, the rule of ``compare.accuracy.Resolution``.

With ``--inertial MU_S,MU_2,I0``: planar mu(I) columns at a = 2, 4, 7.7, 15 and
grain sizes d = 2/30, 2/60 r0 on the rule's cells and twice them (the rule takes
their mu_s, the friction at rest).

Prints the tables and writes benchmarks/results/sweep_cell_size.txt.
Run: ``python benchmarks/sweep_cell_size.py [--dx 0.015,0.0125] [--workers 2] [--cache-dir D]``
"""
from __future__ import annotations

import argparse
import math
import os
import sys
from concurrent.futures import ProcessPoolExecutor

import pandas as pd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import RESULTS, machine_load  # noqa: E402

from compare.accuracy import ACCURATE, MU_REF, SWEEP_DX, point_length  # noqa: E402
from infra.paper import ASPECTS  # noqa: E402
from shallow.sweep import column_points, run_point  # noqa: E402

MUS = (0.1, 0.2, 0.3, 0.6, 0.9, 2.0)


def pairs(dx_values):
    """[(label, point at dx, point at dx/2)]."""
    out = []
    for dx in dx_values:
        for g in ("planar", "axisymmetric"):
            for a in ASPECTS:
                p = column_points(geometries=(g,), aspects=(float(a),))[0]
                L = point_length(p)
                out.append(((f"dx={dx:g}", g, float(a), MU_REF),
                            dict(p, cells=math.ceil(L / dx)), dict(p, cells=math.ceil(2 * L / dx))))
    for a in (2.0, 10.0, 30.0):
        for mu in MUS:
            p = column_points(aspects=(a,), mus=(mu,))[0]
            L, dx = point_length(p), SWEEP_DX * MU_REF / mu
            out.append(((f"dx={SWEEP_DX:g}*0.45/mu", "planar", a, mu),
                        dict(p, cells=math.ceil(L / dx)), dict(p, cells=math.ceil(2 * L / dx))))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", default=f"0.015,{SWEEP_DX}")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--inertial", default=None, help="MU_S,MU_2,I0: also the mu(I) columns")
    ap.add_argument("--cache-dir", default=None, help="sweep point cache (shallow.sweep.run_point)")
    args = ap.parse_args(argv)
    todo = pairs([float(x) for x in args.dx.split(",")])
    if args.inertial:
        from shallow.effects import InertialFriction
        mu_s, mu_2, i0 = (float(x) for x in args.inertial.split(","))
        for a in (2.0, 4.0, 7.7, 15.0):
            for w in (30.0, 60.0):
                law = InertialFriction(mu_s, mu_2, i0, 2.0 / w)
                p = ACCURATE.sweep.point(column_points(aspects=(a,), frictions=(law,))[0])
                todo.append(((f"mu(I) {args.inertial}, d = 2/{w:g}", "planar", a, mu_s),
                             p, dict(p, cells=2 * p["cells"])))
    if args.cache_dir:
        os.makedirs(args.cache_dir, exist_ok=True)
    tasks = [(p, ACCURATE.numerics, args.cache_dir) for _, a, b in todo for p in (a, b)]
    with ProcessPoolExecutor(args.workers) as pool:
        rows = [r[0] for r in pool.map(run_point, tasks)]
    table = []
    for i, (label, _, _) in enumerate(todo):
        lo, hi = rows[2 * i], rows[2 * i + 1]
        err = {q: 2 * abs(lo[q] - hi[q]) / abs(lo[q]) for q in ("runout", "duration", "final_height")}
        table.append({"rule": label[0], "geometry": label[1], "aspect": label[2], "mu": label[3],
                      "cells": lo["cells"], "dx": lo["length"] / lo["cells"],
                      "runout": lo["runout"], "runout_err_%": 100 * err["runout"],
                      "t_inf_err_%": 100 * err["duration"], "h_inf_err_%": 100 * err["final_height"]})
    t = pd.DataFrame(table)
    text = [f"machine load: {machine_load()}", ""]
    for (rule, g), s in t.groupby(["rule", "geometry"], sort=False):
        text += [f"{rule}, {g}: largest runout error {s['runout_err_%'].max():.2f} % "
                 f"(a = {s.loc[s['runout_err_%'].idxmax(), 'aspect']:g}, "
                 f"mu = {s.loc[s['runout_err_%'].idxmax(), 'mu']:g})",
                 s.drop(columns=["rule", "geometry"]).to_string(index=False, float_format="%.4g"), ""]
    out = "\n".join(text)
    print(out)
    os.makedirs(RESULTS, exist_ok=True)
    with open(os.path.join(RESULTS, "sweep_cell_size.txt"), "w") as f:
        f.write(out + "\n")


if __name__ == "__main__":
    main()
