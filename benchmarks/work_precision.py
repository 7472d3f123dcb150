"""Work-precision: error against median wall time, one line per scheme.

Problems (paper's units, K = 1, g = 2):

* Ritter: dry dam break h0 = 1 at x = 20 in [0, 40], t = 1; L1 error of h
  against the exact solution;
* Stoker: wet dam break h0 = 1, h_r = 0.05, t = 1; L1 error of h against the
  exact solution;
* column: the paper's planar column a = 7.7 (rain, mu = 0.45, K = 1) run to
  rest; relative error of the runout against a reference: Richardson
  extrapolation of the MUSCL-MC runouts on the three finest grids (their
  observed order), or the finest MC runout if that order is not in (0.5, 3).

Schemes: first-order Godunov with Roe (entropy fix) and with HLLE, CFL 0.9;
MUSCL-Hancock (Roe at faces) with minmod and MC limiters, CFL 0.45. Cells
100, 200, ..., 6400 at fixed CFL; each point's time is the median wall time
of ``--repeats`` runs (this process's CPU time is written beside it).
Also timed: the paper's own setting (Roe, 1000 cells, fixed dt = 1e-3).

Writes benchmarks/results/work_precision_{ritter,stoker,column}.png and
work_precision.csv; prints the observed orders and the 1 % runout costs.

Run: ``python benchmarks/work_precision.py [--repeats 3] [--max-cells 6400]``
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import RESULTS, machine_load, table, timed  # noqa: E402

from shallow import Numerics, Step, run  # noqa: E402
from shallow.exact import ritter, stoker  # noqa: E402
from shallow.problems import column_scene, dambreak_scene  # noqa: E402

GK = 2.0
HR_STOKER = 0.05
SCHEMES = {
    "Roe": Numerics(solver="roe"),
    "HLLE": Numerics(solver="hlle"),
    "MUSCL minmod": Numerics(order=2, limiter="minmod"),
    "MUSCL MC": Numerics(order=2, limiter="mc"),
}


def ritter_error(n, numerics):
    r = run(dambreak_scene(cells=n, t_end=1.0), numerics)
    he, _ = ritter(r.r, 1.0, 1.0, 20.0, GK)
    return float(np.sum(np.abs(r.h - he)) * r.scene.grid.dx)


def stoker_error(n, numerics):
    r = run(dambreak_scene(Step(at=20.0, h_left=1.0, h_right=HR_STOKER), cells=n, t_end=1.0), numerics)
    he, _ = stoker(r.r, 1.0, 1.0, HR_STOKER, 20.0, GK)
    return float(np.sum(np.abs(r.h - he)) * r.scene.grid.dx)


def column_runout(n, numerics):
    r = run(column_scene(7.7, cells=n), numerics)
    assert r.stopped
    return float(r.summary()["runout"])


def measure(fn, cells, repeats):
    """[(cells, value, median wall s, median CPU s)] for fn(cells)."""
    out = []
    for n in cells:
        value, wall, cpu = timed(lambda: fn(n), repeats if n < 6400 else max(1, repeats - 1))
        out.append((n, value, wall, cpu))
        print(f"    {n:5d} cells  value {value:.6g}  wall {wall:.3f} s", flush=True)
    return out


def orders(values):
    """log2 of successive ratios (errors) or of successive differences (values)."""
    v = np.asarray(values, dtype=float)
    return np.log2(v[:-1] / v[1:])


def richardson(cells, runouts):
    """(reference, order used) from the three finest runouts."""
    r1, r2, r3 = runouts[-3:]
    d1, d2 = r1 - r2, r2 - r3
    p = np.log2(d1 / d2) if d1 * d2 > 0 else float("nan")
    if 0.5 < p < 3.0:
        return r3 - d2 / (2.0 ** p - 1.0), p
    return r3, p


def cost_at(errors, walls, target):
    """Wall time where the (log-log interpolated) error first reaches target."""
    e = np.asarray(errors)
    w = np.asarray(walls)
    hit = np.flatnonzero(e <= target)
    if hit.size == 0:
        return float("nan"), None
    k = hit[0]
    if k == 0:
        return float(w[0]), k
    le, lw = np.log(e[k - 1:k + 1]), np.log(w[k - 1:k + 1])
    return float(np.exp(np.interp(np.log(target), le[::-1], lw[::-1]))), k


def plot(name, data, xlabel_err):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for scheme, pts in data.items():
        w = [p[2] for p in pts]
        e = [p[1] for p in pts]
        ax.loglog(w, e, "o-", label=scheme)
        for p in (pts[0], pts[-1]):
            ax.annotate(str(p[0]), (p[2], p[1]), fontsize=7, xytext=(3, 3),
                        textcoords="offset points")
    ax.set_xlabel("median wall time per run (s)")
    ax.set_ylabel(xlabel_err)
    ax.set_title(f"work-precision: {name} (cells 100 ... 6400, labelled)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    path = os.path.join(RESULTS, f"work_precision_{name}.png")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--max-cells", type=int, default=6400)
    args = p.parse_args(argv)
    cells = [n for n in (100, 200, 400, 800, 1600, 3200, 6400) if n <= args.max_cells]
    os.makedirs(RESULTS, exist_ok=True)
    print(f"cells {cells}, medians of {args.repeats} runs; load average {machine_load():.2f}")
    for numerics in SCHEMES.values():          # compile / load every kernel first
        run(dambreak_scene(cells=100, t_end=0.05), numerics)

    results = {}
    for problem, fn in (("ritter", ritter_error), ("stoker", stoker_error),
                        ("column", column_runout)):
        results[problem] = {}
        for scheme, numerics in SCHEMES.items():
            print(f"  {problem} / {scheme}", flush=True)
            results[problem][scheme] = measure(lambda n: fn(n, numerics), cells, args.repeats)

    # the column: reference runout and relative errors
    mc = [p[1] for p in results["column"]["MUSCL MC"]]
    ref, p_ref = richardson(cells, mc)
    column_err = {s: [(n, abs(v - ref) / ref, w, c) for n, v, w, c in pts]
                  for s, pts in results["column"].items()}

    rows = []
    for problem in ("ritter", "stoker"):
        for scheme, pts in results[problem].items():
            rows.append((problem, scheme) + tuple(np.round(orders([q[1] for q in pts]), 2)))
    for scheme, pts in results["column"].items():
        v = np.array([q[1] for q in pts])
        rows.append(("column runout (differences)", scheme)
                    + tuple(np.round(orders(np.abs(np.diff(v))), 2)) + ("",))
    pairs = [f"{a}->{b}" for a, b in zip(cells[:-1], cells[1:])]
    print("\nobserved orders (log2 of successive error ratios; for the runout, of successive "
          "differences)")
    print(table(rows, ["problem", "scheme"] + pairs))

    print(f"\ncolumn reference runout {ref:.5f} (Richardson on MUSCL MC {cells[-3:]}, "
          f"observed order {p_ref:.2f}); finest runouts: "
          + ", ".join(f"{s} {pts[-1][1]:.5f}" for s, pts in results["column"].items()))
    rows = []
    for scheme, pts in column_err.items():
        for n, e, w, c in pts:
            rows.append((scheme, n, results["column"][scheme][cells.index(n)][1], e * 100, w, c))
    print(table(rows, ["scheme", "cells", "runout", "error %", "wall s", "CPU s"]))

    print("\nwhat 1 % runout accuracy costs (log-log interpolation between measured grids):")
    one_percent = {}
    for scheme, pts in column_err.items():
        wall, k = cost_at([q[1] for q in pts], [q[2] for q in pts], 0.01)
        one_percent[scheme] = (wall, None if k is None else pts[k][0])
        where = "not reached" if k is None else f"first reached at {pts[k][0]} cells"
        print(f"  {scheme:13s} {wall:.3g} s wall ({where})")

    paper = column_scene(7.7, cells=1000)
    pr, pw, pc = timed(lambda: run(paper, Numerics(dt=1e-3)), args.repeats)
    pe = abs(pr.summary()["runout"] - ref) / ref
    print(f"\npaper's setting (Roe, 1000 cells, dt = 1e-3): runout {pr.summary()['runout']:.4f}, "
          f"error {pe * 100:.2f} % of the reference, {pr.steps} steps, "
          f"{pr.dt_reductions} steps reduced for CFL, median wall {pw:.3f} s (CPU {pc:.3f} s)")

    with open(os.path.join(RESULTS, "work_precision.csv"), "w") as f:
        f.write("problem,scheme,cells,value,error,wall_s,cpu_s\n")
        for problem in ("ritter", "stoker"):
            for scheme, pts in results[problem].items():
                for n, v, w, c in pts:
                    f.write(f"{problem},{scheme},{n},{v!r},{v!r},{w!r},{c!r}\n")
        for scheme, pts in column_err.items():
            for (n, e, w, c), raw in zip(pts, results["column"][scheme]):
                f.write(f"column,{scheme},{n},{raw[1]!r},{e!r},{w!r},{c!r}\n")
        f.write(f"paper_setting,Roe dt=1e-3,1000,{pr.summary()['runout']!r},{pe!r},{pw!r},{pc!r}\n")
    paths = [plot("ritter", results["ritter"], "L1 error of h"),
             plot("stoker", results["stoker"], "L1 error of h"),
             plot("column", column_err, "relative runout error")]
    print("\nwrote", ", ".join(os.path.relpath(q) for q in paths))


if __name__ == "__main__":
    main()
