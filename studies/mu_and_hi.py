"""Runout prefactor against mu (the paper: ~ 1/mu) and runout against h_i
(the paper: unaffected for h_i <= r0, fails beyond 1.5 r0).

Run: ``python studies/mu_and_hi.py [--cells 1000]``; writes studies/results/mu_sweep.csv, hi_sweep.csv.
"""
import argparse
import os

import numpy as np
import pandas as pd

from infra.fits import fit_power_law
from shallow.sweep import column_points, run_sweep

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")
ASPECTS = (2, 3, 4, 6, 7.7, 10)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cells", type=int, default=1000)
    p.add_argument("--workers", type=int, default=1)
    args = p.parse_args(argv)
    geoms = ["planar", "axisymmetric"]
    mu = run_sweep(column_points(geometries=geoms, aspects=ASPECTS, mus=(0.3, 0.45, 0.6, 0.9),
                                 cells=[args.cells]), workers=args.workers,
                   out=os.path.join(RESULTS, "mu_sweep.csv"), progress=False)
    rows = []
    for (g, m), sub in mu.groupby(["geometry", "mu"]):
        fit = fit_power_law(sub.aspect, sub.runout, 2, 10)
        rows.append({"geometry": g, "mu": m, "prefactor": fit.prefactor, "exponent": fit.exponent,
                     "prefactor_times_mu": fit.prefactor * m})
    print(pd.DataFrame(rows).round(3).to_string(index=False))
    hi = run_sweep(column_points(geometries=geoms, aspects=(2, 4, 7.7, 10, 20),
                                 h_is=(0.05, 0.1, 0.25, 0.5, 1.0, 1.5), cells=[args.cells]),
                   workers=args.workers, out=os.path.join(RESULTS, "hi_sweep.csv"), progress=False)
    table = hi.pivot_table(index=["geometry", "aspect"], columns="h_i", values="runout")
    print("runout against h_i:")
    print(table.round(3).to_string())
    rel = table.div(table[0.1], axis=0) - 1
    print("relative to h_i = 0.1:")
    print((100 * rel).round(1).to_string())
    for g in geoms:
        for h_i in sorted(hi.h_i.unique()):
            sub = hi[(hi.geometry == g) & (hi.h_i == h_i)]
            fit = fit_power_law(sub.aspect, sub.runout, 2, 10)
            print(f"{g:13s} h_i={h_i:<5} runout ~ {fit.prefactor:.2f} a^{fit.exponent:.3f} (2<=a<=10)")


if __name__ == "__main__":
    main()
