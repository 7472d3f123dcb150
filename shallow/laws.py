"""Our power laws beside the paper's: one row per law of shallow.paper.LAWS."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .fits import fit_power_law
from .paper import LAW_COLUMNS, LAWS


def law_table(sweep: pd.DataFrame, label: str = "") -> pd.DataFrame:
    """Fit every law of the paper on a sweep table (rows from run_sweep).

    Each row gives the paper's prefactor and exponent, ours with 95%
    intervals, the relative difference of the prefactors and the difference
    of the exponents, and the value of both laws at the middle of the range.
    Laws with fewer than two aspect ratios in the sweep are left out.
    """
    rows = []
    for law in LAWS:
        paper = dict(zip(LAW_COLUMNS, law))
        sub = sweep[(sweep.geometry == paper["geometry"]) & sweep.stopped.astype(bool)]
        sub = sub[(sub.aspect >= paper["a_min"]) & (sub.aspect <= paper["a_max"])]
        if sub.aspect.nunique() < 2:
            continue
        fit = fit_power_law(sub.aspect, sub[paper["quantity"]], paper["a_min"], paper["a_max"])
        a_mid = float(np.sqrt(paper["a_min"] * paper["a_max"]))
        ours_mid, paper_mid = fit(a_mid), paper["prefactor"] * a_mid ** paper["exponent"]
        rows.append({**{f"paper_{k}" if k in ("prefactor", "exponent") else k: v
                        for k, v in paper.items()},
                     "setting": label, **fit.as_dict(), "exponent_difference":
                     fit.exponent - paper["exponent"], "a_mid": a_mid,
                     "value_at_a_mid": ours_mid, "paper_value_at_a_mid": paper_mid,
                     "relative_difference_at_a_mid": ours_mid / paper_mid - 1})
    return pd.DataFrame(rows)
