"""The hard-case matrix of the shallow-water solver (issue 7, item 1).

Each cell is the paper's column (a = 7.7, eps = 1e-7, 1000 cells, mu = 0.45,
K = 1, h_i = 0.1, CFL 0.9) with one axis changed, in both geometries, plus
the hardest combinations (tall axisymmetric columns a = 30 and 50, eps = 0,
fine grids, the paper's fixed dt = 1e-3 at fine grids, no rain).

Every cell is checked for

* finite h and hu, h >= 0 everywhere;
* the mass ledger, ``|Result.mass_error| <= 1e-12``;
* the energy residual (numerical dissipation), ``residual >= -1e-12 E0``;
* no clipping of negative depths (``clipped_volume == 0``);
* its ending: ``stop`` cells must come to rest (``Result.stopped``, a finite
  duration); ``run`` cells (mu = 0) must report that they did not stop by
  t_end (``stopped`` False, ``duration`` None, ``t`` = t_end);
* the fixed-dt cell must report its reductions (``summary()['dt_reductions'] > 0``).

Run the whole matrix and print the table::

    cd /work/main && python -m tests.robustness.matrix          # every cell
    cd /work/main && python -m tests.robustness.matrix --fast   # the default-tier subset

The tests in ``test_matrix.py`` run the same cells through :func:`check_cell`.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

PAPER = dict(aspect=7.7, eps=1e-7, cells=1000, mu=0.45, K=1.0, h_i=0.1)
PAPER_CFL = 0.9
MASS_TOL = 1e-12
ENERGY_TOL = 1e-12
GEOMETRIES = ("planar", "axisymmetric")
PROFILE_TIMES = (0.25, 1.0, 2.0)   # t0: profiles checked too (during the rain of every cell)


@dataclass(frozen=True)
class Cell:
    """One case: column_scene keyword changes, numerics, expected ending."""

    name: str
    geometry: str
    params: dict = field(default_factory=dict)     # changes to PAPER
    cfl: float = PAPER_CFL
    dt: float | None = None
    solver: str = "roe"
    expect: str = "stop"        # 'stop' (comes to rest) or 'run' (must not stop by t_end)
    slow: bool = False
    reduced: bool = False       # the fixed dt breaks CFL: reductions must be reported

    @property
    def id(self) -> str:
        return f"{self.geometry[:4]}-{self.name}"

    def column_params(self) -> dict:
        p = dict(PAPER, geometry=self.geometry)
        p.update(self.params)
        return p


def _cells():
    out = []
    for g in GEOMETRIES:
        out.append(Cell("paper", g))
        for a in (0.5, 2.0, 30.0, 50.0):
            out.append(Cell(f"a={a:g}", g, {"aspect": a}))
        for eps in (0.0, 1e-12, 1e-6):   # 1e-6 = 1e-5 h_i, the largest accepted
            out.append(Cell(f"eps={eps:g}", g, {"eps": eps}))
        out.append(Cell("cells=50", g, {"cells": 50}))
        out.append(Cell("cells=16000", g, {"cells": 16000}, slow=True))
        # mu = 0 never stops: a time limit and a domain that holds the front
        out.append(Cell("mu=0", g, {"mu": 0.0, "t_end": 4.0, "length": 40.0}, expect="run"))
        for mu in (0.05, 2.0):
            out.append(Cell(f"mu={mu:g}", g, {"mu": mu}))
        for K in (0.5, 2.0):
            out.append(Cell(f"K={K:g}", g, {"K": K}))
        for hi in (0.01, 1.0):
            out.append(Cell(f"h_i={hi:g}", g, {"h_i": hi}))
        out.append(Cell("cfl=0.1", g, cfl=0.1))
        out.append(Cell("cfl=1.0", g, cfl=1.0))
        # a fixed dt far above what CFL allows (dt_CFL ~ 7e-3 here)
        out.append(Cell("dt=0.05", g, dt=0.05, reduced=True))
        out.append(Cell("hlle", g, solver="hlle"))
        # hardest combinations
        for a in (30.0, 50.0):
            out.append(Cell(f"a={a:g},eps=0", g, {"aspect": a, "eps": 0.0}))
            out.append(Cell(f"a={a:g},eps=0,cfl=1", g, {"aspect": a, "eps": 0.0}, cfl=1.0))
            out.append(Cell(f"a={a:g},eps=0,hlle", g, {"aspect": a, "eps": 0.0}, solver="hlle"))
            out.append(Cell(f"a={a:g},eps=1e-12,cells=50", g, {"aspect": a, "eps": 1e-12, "cells": 50}))
            out.append(Cell(f"a={a:g},no-rain", g, {"aspect": a, "rain": False}))
            out.append(Cell(f"a={a:g},cells=4000", g, {"aspect": a, "cells": 4000}, slow=True))
            out.append(Cell(f"a={a:g},eps=0,cells=16000", g, {"aspect": a, "eps": 0.0, "cells": 16000},
                            slow=True))
            # the paper's fixed dt = 1e-3 breaks CFL for tall columns at fine grids
            out.append(Cell(f"a={a:g},cells=16000,dt=1e-3", g, {"aspect": a, "cells": 16000},
                            dt=1e-3, slow=True, reduced=True))
        # mu = 0.05 at a = 50 runs beyond the default t_end = 60 t0 in the planar case
        out.append(Cell("a=50,mu=0.05", g, {"aspect": 50.0, "mu": 0.05, "t_end": 200.0}))
        out.append(Cell("a=50,mu=0,eps=0", g, {"aspect": 50.0, "mu": 0.0, "eps": 0.0, "t_end": 3.0,
                                                "length": 60.0}, expect="run"))
        out.append(Cell("a=50,K=2,h_i=0.01,eps=0", g, {"aspect": 50.0, "K": 2.0, "h_i": 0.01, "eps": 0.0}))
    return out


CELLS = _cells()


def run_cell(cell: Cell):
    """Run one cell; return the Result."""
    from shallow import Numerics
    from shallow.problems.column import solve_column
    return solve_column(cell.column_params(),
                        Numerics(solver=cell.solver, cfl=cell.cfl, dt=cell.dt),
                        times=PROFILE_TIMES)


def check_cell(cell: Cell) -> dict:
    """Run ``cell`` and evaluate every check; returns a row (``failures`` lists them)."""
    t0 = time.perf_counter()
    failures = []
    try:
        r = run_cell(cell)
    except Exception as e:          # an exception is a failed cell, reported as such
        return {"cell": cell, "ok": False, "failures": [f"{type(e).__name__}: {e}"],
                "mass": math.nan, "energy": math.nan, "ending": "error", "steps": 0,
                "cells_used": 0, "wall": time.perf_counter() - t0, "dt_reductions": 0,
                "runout": math.nan}
    s = r.summary()
    e = r.energy_budget()
    finite = bool(np.all(np.isfinite(r.h)) and np.all(np.isfinite(r.hu)))
    if not finite:
        failures.append("non-finite values")
    hmin = float(np.min(r.h)) if finite else math.nan
    if not hmin >= 0.0:
        failures.append(f"min h = {hmin:.3g} < 0")
    if sorted(r.profiles) != list(PROFILE_TIMES):
        failures.append(f"profiles at {sorted(r.profiles)}, asked {PROFILE_TIMES}")
    for t, (hp, hup) in r.profiles.items():
        if not (np.all(np.isfinite(hp)) and np.all(np.isfinite(hup)) and np.all(hp >= 0)):
            failures.append(f"bad profile at t = {t}")
    mass = float(r.mass_error)
    if not abs(mass) <= MASS_TOL:
        failures.append(f"mass error {mass:.3g}")
    energy = float(e["residual"] / e["E0"])
    if not energy >= -ENERGY_TOL:
        failures.append(f"energy residual/E0 {energy:.3g} < -{ENERGY_TOL:g}")
    if s["clipped_volume"] != 0.0:
        failures.append(f"clipped volume {s['clipped_volume']:.3g}")
    t_end = r.scene.t_end
    if cell.expect == "stop":
        ending = f"stop t={s['duration']:.3g}" if r.stopped else "NO STOP"
        if not (r.stopped and s["duration"] is not None and math.isfinite(s["duration"])
                and r.t < t_end):
            failures.append(f"did not come to rest by t = {s['t']:.4g} (status {r.status})")
    else:
        ending = "no stop (flag)" if not r.stopped else "STOPPED"
        if not (r.stopped is False and s["duration"] is None and r.t == t_end):
            failures.append(f"expected a 'did not stop by t_end' run, got stopped={r.stopped}, "
                            f"t={r.t}, status={r.status}")
    if cell.reduced:
        if not s["dt_reductions"] > 0:
            failures.append("a fixed dt above the CFL limit was not reported as reduced")
    return {"cell": cell, "ok": not failures, "failures": failures, "mass": mass, "energy": energy,
            "ending": ending, "steps": r.steps, "cells_used": r.scene.grid.cells,
            "wall": time.perf_counter() - t0, "dt_reductions": s["dt_reductions"],
            "runout": s["runout"]}


def table(rows) -> str:
    head = (f"| cell | geometry | tier | result | ending | steps | cells | dt red. | runout "
            f"| mass error | energy residual/E0 | wall s |\n"
            f"|---|---|---|---|---|---|---|---|---|---|---|---|")
    lines = [head]
    for row in rows:
        c = row["cell"]
        res = "PASS" if row["ok"] else "FAIL: " + "; ".join(row["failures"])
        lines.append(f"| {c.name} | {c.geometry} | {'slow' if c.slow else 'fast'} | {res} "
                     f"| {row['ending']} | {row['steps']} | {row['cells_used']} "
                     f"| {row['dt_reductions']} | {row['runout']:.4g} | {row['mass']:.2e} "
                     f"| {row['energy']:.3e} | {row['wall']:.2f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m tests.robustness.matrix")
    p.add_argument("--fast", action="store_true", help="only the default-tier cells")
    args = p.parse_args(argv)
    cells = [c for c in CELLS if not (args.fast and c.slow)]
    rows = []
    for c in cells:
        rows.append(check_cell(c))
        sys.stderr.write(f"{c.id}: {'PASS' if rows[-1]['ok'] else 'FAIL'} "
                         f"({rows[-1]['wall']:.2f} s)\n")
    print(table(rows))
    worst_mass = max(abs(r["mass"]) for r in rows if r["mass"] == r["mass"])
    worst_energy = min(r["energy"] for r in rows if r["energy"] == r["energy"])
    n_fail = sum(not r["ok"] for r in rows)
    print(f"\n{len(rows)} cells, {len(rows) - n_fail} pass, {n_fail} fail; "
          f"worst |mass error| {worst_mass:.2e}, smallest energy residual/E0 (must be >= -1e-12) {worst_energy:.3e}")
    return 0 if n_fail == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
