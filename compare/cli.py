"""Command line: ``python -m compare report|calibrate|figures ...``.

Lengths in r0, times in t0 = sqrt(2 r0/g). Bad input prints one line on
stderr and exits with status 2.
"""
from __future__ import annotations

import argparse
import json
import math
import sys

from shallow.cli import EXIT_BAD_INPUT, OneLineParser


def _positive_int(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def _floats(text):
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a comma-separated list of numbers: {text!r}") from None
    if not values or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"need finite numbers: {text!r}")
    return values


def build_parser() -> argparse.ArgumentParser:
    p = OneLineParser(prog="python -m compare",
                      description="Grains against shallow water: the paper's figures, laws, "
                                  "comparisons and the calibration of mu.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=OneLineParser)

    r = sub.add_parser("report", help="the main job: sweeps, comparisons, figures 1-7, report.md",
                       description="Run the shallow-water sweeps (cached), read the grain data, "
                                   "write figures 1-7 (PNG), laws.csv, comparison.csv and report.md.")
    r.add_argument("--out", required=True, help="output directory")
    r.add_argument("--quick", action="store_true", help="fewer aspect ratios and h_i values")
    r.add_argument("--cells", type=_positive_int, default=1000, help="shallow-water cells (default 1000)")
    r.add_argument("--workers", type=_positive_int, default=1, help="processes for the sweeps")
    r.add_argument("--grains", default=None, help="grain data directory (default: data/grains)")
    r.add_argument("--cache", default=None, help="sweep cache directory (default: OUT/cache)")
    r.add_argument("--bootstrap", type=_positive_int, default=400, help="bootstrap resamples")
    r.add_argument("--json", action="store_true", help="print a JSON summary on stdout")

    c = sub.add_parser("calibrate", help="fit the shallow-water mu to the grain runouts",
                       description="Fit mu (planar, the paper's model) to the grain runs' runouts "
                                   "by least squares in log runout, with a bootstrap interval "
                                   "over the seeds.")
    c.add_argument("--grains", default=None, help="grain data directory (default: data/grains)")
    c.add_argument("--aspects", type=_floats, default=None, help="use only these aspect ratios")
    c.add_argument("--cells", type=_positive_int, default=1000, help="shallow-water cells")
    c.add_argument("--bootstrap", type=_positive_int, default=400, help="bootstrap resamples")
    c.add_argument("--seed", type=int, default=0, help="random seed of the bootstrap")
    c.add_argument("--json", action="store_true", help="print JSON (keys mu, interval, ...)")

    f = sub.add_parser("figures", help="redraw every figure from the results in --out",
                       description="Redraw the figures from a report directory's saved results.")
    f.add_argument("--out", required=True, help="report directory")
    return p


def _calibrate(args):
    import numpy as np

    from .calibrate import calibrate
    from .grainruns import default_data_dir, find_runs, reference_width
    data = args.grains or default_data_dir()
    runs = reference_width(find_runs(data))
    if args.aspects:
        runs = runs[np.isin(np.round(runs["aspect"], 6), np.round(args.aspects, 6))]
    if len(runs) == 0:
        raise ValueError(f"grains: no grain runs found in {data}"
                         + (f" for aspects {args.aspects}" if args.aspects else ""))
    out = calibrate(runs, cells=args.cells, n_boot=args.bootstrap, seed=args.seed)
    if args.json:
        print(json.dumps(out))
    else:
        lo, hi = out["interval"]
        print(f"mu = {out['mu']:.4f}  95% bootstrap interval [{lo:.4f}, {hi:.4f}]  "
              f"({out['n_runs']} runs, aspects {out['aspects']}, seeds per aspect "
              f"{out['seeds_per_aspect']}; paper 0.45)"
              + ("  [degenerate: one seed per aspect]" if out["degenerate"] else ""))


def _report(args):
    from .report import build_report
    out = build_report(args.out, quick=args.quick, cells=args.cells, workers=args.workers,
                       grains_dir=args.grains, cache_dir=args.cache, n_boot=args.bootstrap,
                       progress=True)
    if args.json:
        print(json.dumps(out, default=float))
    else:
        print(f"{out['report']} ({len(out['figures'])} figures, {out['grain_runs']} grain runs, "
              f"{out['wall_s']:.1f} s)")


def _figures(args):
    from .report import draw
    for path in draw(args.out):
        print(path)


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        {"calibrate": _calibrate, "report": _report, "figures": _figures}[args.command](args)
    except ValueError as exc:
        sys.stderr.write(f"python -m compare {args.command}: error: {exc}\n")
        return EXIT_BAD_INPUT
    return 0
