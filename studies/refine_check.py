"""Check a resolution is converged: runout change on one more refinement.

Run: ``python studies/refine_check.py --cells 16000 [--cases planar:2,planar:7.7,...]``
The cached sweeps of studies/resolution_laws.py are reused.
"""
import argparse
import os

from shallow import Numerics
from shallow.sweep import run_sweep

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")
CASES = "planar:2,planar:7.7,planar:30,axisymmetric:2,axisymmetric:7.7,axisymmetric:15"


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cells", type=int, default=16000)
    p.add_argument("--cases", default=CASES)
    args = p.parse_args(argv)
    cache = os.path.join(RESULTS, "cache")
    for case in args.cases.split(","):
        geometry, a = case.split(":")
        runs = {}
        for n in (args.cells // 2, args.cells, 2 * args.cells):
            point = dict(geometry=geometry, aspect=float(a), mu=0.45, K=1.0, h_i=0.1, eps=1e-7,
                         cells=n, rain=True, length=None)
            runs[n] = run_sweep([point], Numerics(), cache_dir=cache, progress=False).iloc[0]
        r1, r2, r3 = (runs[n].runout for n in sorted(runs))
        ratio = (r3 - r2) / (r2 - r1)
        richardson = r3 + (r3 - r2) * ratio / (1 - ratio)
        print(f"{geometry:13s} a={a:5s} runout {r1:.4f} {r2:.4f} {r3:.4f}  change "
              f"{100 * (r2 - r1) / r1:.2f}% then {100 * (r3 - r2) / r2:.2f}%  "
              f"Richardson {richardson:.4f} ({100 * (richardson / r2 - 1):+.2f}% from {args.cells})  "
              f"t_inf {runs[args.cells].duration:.3f} -> {runs[2 * args.cells].duration:.3f}", flush=True)


if __name__ == "__main__":
    main()
