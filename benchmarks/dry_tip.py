"""The dry front's tip on an incline: how far it lags, and what the prelayer does to it.

The dam break on an incline with Coulomb friction (Mangeney et al. 2000; the
test is ``tests/shallow/test_slope_exact.py``): 30 degrees, mu = tan 20
degrees, g = 2, h0 = 1, t = 1.5. The numerical front (h > eps + threshold) is
compared with the exact point where h equals the threshold,
x = t (2 c0 + m t/2 - 3 sqrt(g_n threshold)), and the lag is given in % of
that distance, for the first-order and MUSCL-MC schemes, at the contours
1e-3 and 1e-2 h0, over 500-8000 cells and three prelayers eps.

Why the prelayer matters: on a wet bed of depth eps the exact solution is
Stoker's, whose bore stands at a shelf of depth h_m (``shallow.exact.
stoker_plateau``); at fine grids the 1e-3 h0 contour sits on that shelf for
eps = 1e-7 (h_m about 8.7e-4 h0), so the finest rows measure the shelf, not
the dry tip. eps = 1e-10 and 0 show the dry tip alone.

Run: ``python benchmarks/dry_tip.py [--cells 500,1000,2000,4000,8000]``;
printed and appended to ``benchmarks/results/dry_tip.txt``.
"""
from __future__ import annotations

import argparse
import datetime
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import RESULTS, machine_load, table  # noqa: E402

from shallow import CoulombFriction, EarthPressure, Grid, Numerics, Scene, Step, run  # noqa: E402
from shallow.effects import Slope  # noqa: E402
from shallow.exact import stoker_plateau  # noqa: E402

G, THETA, H0, T = 2.0, 30.0, 1.0, 1.5
MU = float(np.tan(np.deg2rad(20.0)))
G_N = G * np.cos(np.deg2rad(THETA))
M = G * np.sin(np.deg2rad(THETA)) - MU * G_N
C0 = np.sqrt(G_N * H0)
SCHEMES = {"first order": Numerics(), "MUSCL-MC": Numerics(order=2, limiter="mc")}


def exact_contour(threshold: float) -> float:
    """Where the exact (dry-bed) solution has depth ``threshold`` at t = T."""
    return T * (2.0 * C0 + 0.5 * M * T - 3.0 * np.sqrt(G_N * threshold))


def lag_percent(cells: int, numerics: Numerics, threshold: float, eps: float) -> float:
    scene = Scene(grid=Grid("planar", 20.0, cells, origin=-10.0),
                  initial=Step(at=0.0, h_left=H0, h_right=0.0),
                  effects=(EarthPressure(1.0), CoulombFriction(MU), Slope(THETA)), t_end=T, g=G,
                  left="open", right="wall", front_threshold=threshold, eps=eps, name="incline")
    exact = exact_contour(threshold)
    return 100.0 * (exact - run(scene, numerics).front[-1]) / exact


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cells", default="500,1000,2000,4000,8000")
    ap.add_argument("--no-save", action="store_true", help="print only")
    args = ap.parse_args(argv)
    cells = [int(c) for c in args.cells.split(",")]
    rows = []
    for eps in (1e-7, 1e-10, 0.0):
        shelf = stoker_plateau(H0, eps, G_N)[0] if eps > 0 else 0.0
        for name, numerics in SCHEMES.items():
            for threshold in (1e-3, 1e-2):
                rows.append((f"{eps:g}", f"{shelf:.2e}", name, f"{threshold:g}",
                             *[f"{lag_percent(n, numerics, threshold, eps):.2f}" for n in cells]))
                print(table(rows[-1:], HEAD + [str(n) for n in cells]), flush=True)
    text = "\n".join([f"## {datetime.datetime.now():%Y-%m-%d %H:%M}  (load {machine_load():.2f})",
                      "", "Lag of the front behind the exact contour, % of its distance "
                      "(Stoker shelf h_m of the prelayer eps, in h0):", "",
                      table(rows, HEAD + [f"{n} cells" for n in cells])])
    print("\n" + text)
    if not args.no_save:
        with open(os.path.join(RESULTS, "dry_tip.txt"), "a", encoding="utf-8") as fh:
            fh.write(text + "\n\n")
    return 0


HEAD = ["eps", "shelf h_m", "scheme", "contour [h0]"]

if __name__ == "__main__":
    raise SystemExit(main())
