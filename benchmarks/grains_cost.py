"""Grains: accuracy against cost -- where does refining stop mattering?

Reads the stored grain studies (runs take minutes each, so they are made once
by the commands in data/README.md and read here): the dt / iterations study
and optional effects at a = 4 (data/grains/numerics_a4_w30.csv) and the width
study at a = 4 (30 d from sweep_w30, 40 d and 60 d from width_a4_w*). For
each setting it prints the mean runout, t_inf (99 % of the contiguous mass at
rest) and wall time per run with the seed scatter (standard deviation) beside
them, and the shift from the baseline in units of that scatter.

Run: ``python benchmarks/grains_cost.py [--data data/grains]``
"""
from __future__ import annotations

import argparse
import glob
import os
import sys

import pandas as pd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import table  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "grains")
HEAD = ["study", "setting", "seeds", "grains", "runout", "± seeds", "shift/scatter",
        "t_inf (99%)", "± seeds", "wall s/run"]


def summarise(label, groups, baseline):
    rows = []
    base = groups.get_group(baseline)
    scatter = base.runout.std(ddof=1)
    for name, g in groups:
        rows.append((label, name, len(g), int(g.grains.mean()), g.runout.mean(), g.runout.std(ddof=1),
                     (g.runout.mean() - base.runout.mean()) / scatter, g.duration_99.mean(),
                     g.duration_99.std(ddof=1), g.wall_s.mean()))
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--data", default=ROOT)
    args = p.parse_args(argv)
    numerics = pd.read_csv(os.path.join(args.data, "numerics_a4_w30.csv"))
    rows = summarise("dt / iterations / effects (a = 4, 30 d)", numerics.groupby("variant"),
                     "baseline")
    widths = []
    for csv in glob.glob(os.path.join(args.data, "**", "ensemble.csv"), recursive=True):
        t = pd.read_csv(csv)
        widths.append(t[abs(t.aspect - 4.0) < 1e-9])
    width = pd.concat(widths).drop_duplicates(subset=["width", "seed"])
    width["setting"] = width.width.map(lambda w: f"width {w:g} d")
    rows += summarise("box width (a = 4)", width.groupby("setting"), "width 30 d")
    print(table(rows, HEAD))
    print("(shift/scatter: change of the mean runout from the baseline over the baseline's "
          "seed standard deviation; |shift| < 1 means refining does not matter at this scatter)")


if __name__ == "__main__":
    main()
