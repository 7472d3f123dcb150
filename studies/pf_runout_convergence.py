"""Does the runout of raining shallow water with the measured Pouliquen-Forterre law converge?

The prediction (``python -m compare predict``) estimates its discretisation error
from the same run on half the cells, assuming first-order convergence. This
study refines three boxes four times (1600 to 12800 cells, the ``fine``
setting's numerics) and prints, per quantity, the successive changes, their
ratio (0.5 for first order) and the observed order ``p = log2(d1/d2)``; with
an observed order below 1 the half-grid estimate understates the error, and
the Richardson error with the observed order, ``d_last * r/(1 - r)``, is given
(:func:`compare.studies.predict.core.observed_error`, the prediction's own estimate).

Run: ``python studies/pf_runout_convergence.py [--law data/grains/incline_hstop.json]``
(a few minutes of one core); the output is stored in
``studies/results/pf_runout_convergence.txt``.
"""
import argparse
import math

from compare.studies.predict.core import LAW_FILE, Model, friction_of, load_law, observed_error

CASES = ((7.7, 30.0), (4.0, 180.0), (2.0, 30.0))
CELLS = (1600, 3200, 6400, 12800)
QUANTITIES = ("runout", "runout_thick", "final_height", "duration")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--law", default=LAW_FILE)
    a = p.parse_args(argv)
    law = load_law(a.law)
    model = Model("fine")
    print(f"law: theta1 {law['theta1']:.3f}, theta2 {law['theta2']:.3f} deg, L {law['L']:.3g} d, "
          f"beta {law['beta']:.3g}, gamma {law['gamma']:.3g} ({a.law}); numerics of the fine "
          f"setting; cells {', '.join(map(str, CELLS))}")
    for aspect, width in CASES:
        fr = friction_of(law, width)
        vals = [model._solve(aspect, fr, n) for n in CELLS]
        print(f"\na = {aspect:g}, W = {width:g} d (d = {2 / width:.4g} r0)")
        print(f"{'quantity':>13} " + " ".join(f"{n:>9}" for n in CELLS)
              + f" {'last ratio':>10} {'order':>6} {'half-grid err':>13} {'observed-order err':>18}")
        for q in QUANTITIES:
            v = [x[q] for x in vals]
            d = [v[i + 1] - v[i] for i in range(len(v) - 1)]
            r = d[-1] / d[-2] if d[-2] else math.nan
            est = observed_error(v[-1], v[-2], v[-3], q)     # the prediction's own estimate
            order, obs = est[q + "_order"], est[q + "_error_observed"]
            half = abs(d[-1])                       # first order: |f - c| / (2 - 1)
            print(f"{q:>13} " + " ".join(f"{x:9.4f}" for x in v)
                  + f" {r:10.3f} {order:6.2f} {100 * half / abs(v[-1]):12.2f}% "
                  f"{100 * obs / abs(v[-1]):17.2f}%")


if __name__ == "__main__":
    main()
