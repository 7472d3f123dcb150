"""Every law of the paper at three settings: the paper's (1000 cells, dt = 1e-3),
1000 cells at CFL 0.9, and converged (runout changes < 0.5% on the next
refinement), with the runout change from each refinement.

Run: ``python studies/resolution_laws.py [--workers 2] [--cells 1000,2000,4000,8000,16000]``.
Writes studies/results/sweep_<setting>.csv and laws_by_resolution.csv, and prints tables.
"""
from __future__ import annotations

import argparse
import os

import numpy as np
import pandas as pd

from shallow import Numerics
from compare.laws import fit_laws
from infra.paper import ASPECTS
from shallow.sweep import column_points, run_sweep

HERE = os.path.dirname(os.path.abspath(__file__))
RESULTS = os.path.join(HERE, "results")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--cells", default="1000,2000,4000,8000,16000")
    p.add_argument("--cache", default=os.path.join(RESULTS, "cache"))
    p.add_argument("--converged", type=int, default=None,
                   help="cells of the setting verified converged by studies/refine_check.py "
                        "(its laws are tabulated too)")
    args = p.parse_args(argv)
    os.makedirs(RESULTS, exist_ok=True)
    cells = [int(c) for c in args.cells.split(",")]
    geoms = ["planar", "axisymmetric"]
    sweeps = {}
    paper = run_sweep(column_points(geometries=geoms, aspects=ASPECTS, cells=[1000]),
                      Numerics(dt=1e-3), workers=args.workers, cache_dir=args.cache,
                      out=os.path.join(RESULTS, "sweep_paper_setting.csv"))
    sweeps["paper setting (1000 cells, dt=1e-3)"] = paper
    for n in cells:
        sweeps[f"{n} cells, CFL 0.9"] = run_sweep(
            column_points(geometries=geoms, aspects=ASPECTS, cells=[n]), Numerics(),
            workers=args.workers, cache_dir=args.cache,
            out=os.path.join(RESULTS, f"sweep_cells{n}.csv"))
    # refinement table: runout change from n to 2n, per run
    keys = ["geometry", "aspect"]
    base = None
    changes = []
    for n in cells:
        t = sweeps[f"{n} cells, CFL 0.9"].set_index(keys)
        if base is not None:
            rel = (t.runout - base.runout) / base.runout
            changes.append(rel.rename(f"{prev}->{n}"))
        base, prev = t, n
    change = pd.concat(changes, axis=1)
    print("runout change on refinement (relative):")
    print((100 * change).round(2).to_string())
    converged = None
    for col in change.columns:
        if (change[col].abs() < 0.005).all():
            converged = int(col.split("->")[0])
            break
    print("converged setting (every runout changes < 0.5% on the next refinement):",
          f"{converged} cells" if converged else "none of these")
    if args.converged:
        converged = args.converged
        print(f"tabulating {converged} cells as converged (checked by studies/refine_check.py)")
    tables = []
    for label, sweep in sweeps.items():
        n = int(sweep.cells.iloc[0])
        if label.startswith("paper") or n in (1000, converged):
            tables.append(fit_laws(sweep).assign(setting=label))
    laws = pd.concat(tables, ignore_index=True)
    laws.to_csv(os.path.join(RESULTS, "laws_by_resolution.csv"), index=False)
    cols = ["setting", "quantity", "geometry", "a_min", "a_max", "paper_prefactor", "paper_exponent",
            "prefactor", "exponent", "exponent_lo", "exponent_hi", "value_rel_diff_mid"]
    with pd.option_context("display.width", 250):
        print(laws[cols].round(3).to_string(index=False))
    pick = lambda s: s[(s.geometry == "planar") & np.isclose(s.aspect, 7.7)].iloc[0]
    for label, sweep in sweeps.items():
        r = pick(sweep)
        print(f"a = 7.7 planar, {label}: runout {r.runout:.3f} (paper 16.6), t_inf {r.duration:.3f} (paper 9.4)")
    for label, sweep in sweeps.items():
        s = sweep[sweep.geometry == "planar"]
        a30 = s[np.isclose(s.aspect, 30)].iloc[0]
        print(f"{label}: Eq/E0 at a=30 {a30.energy_Eq / a30.energy_E0:.4f}; max Dq/E0 "
              f"{(s.energy_Dq / s.energy_E0).max():.4f}; max |mass error| "
              f"{sweep.mass_error.abs().max():.2e}; min residual/E0 "
              f"{(sweep.energy_residual / sweep.energy_E0).min():.2e}")


if __name__ == "__main__":
    main()
