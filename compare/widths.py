"""The box-width study: how the grain runout and t_inf move with the column width in grains.

A grain column of aspect ratio a is fixed in units of r0, but its width W =
2 r0 in grain diameters d sets how many grains it holds (N ~ a W^2). At every
aspect where the grain runs cover two widths or more, this tables the grain
ensemble per width beside the shallow-water value at that aspect, so one can
see whether a difference between the two is a finite-N effect of the grains.

Columns of :func:`width_study` (lengths r0, times t0): ``aspect``, ``width``
[d], ``seeds``, ``grains`` (mean N), ``runout_mean``/``runout_std``,
``duration_99_mean``/``duration_99_std`` (99 % of the mass at rest),
``sw_runout``/``sw_duration`` (planar shallow water at mu = 0.45 and the
same aspect; NaN if the main sweep has no run there), and
``runout_difference`` = (SW - grains)/grains.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

COLUMNS = ("aspect", "width", "seeds", "grains", "runout_mean", "runout_std",
           "duration_99_mean", "duration_99_std", "sw_runout", "sw_duration",
           "runout_difference")


def width_study(runs: pd.DataFrame, sweep: pd.DataFrame) -> pd.DataFrame:
    """Per (aspect, width) grain statistics at the aspects run in two widths or more.

    Parameters
    ----------
    runs : DataFrame
        Usable grain runs (``compare.grainruns.find_runs``): aspect, width,
        grains, runout, duration_99.
    sweep : DataFrame
        The main shallow-water sweep (geometry, aspect, mu, runout, duration).
    """
    rows = []
    if len(runs) == 0:
        return pd.DataFrame(columns=list(COLUMNS))
    planar = sweep[(sweep["geometry"] == "planar") & np.isclose(sweep["mu"], 0.45)]
    for aspect, at_aspect in runs.groupby("aspect"):
        if at_aspect["width"].nunique() < 2:
            continue
        sw = planar[np.isclose(planar["aspect"], aspect)]
        sw_runout = float(sw["runout"].iloc[0]) if len(sw) else np.nan
        sw_duration = float(sw["duration"].iloc[0]) if len(sw) else np.nan
        for width, g in at_aspect.groupby("width"):
            n = len(g)
            mean = float(g["runout"].mean())
            rows.append({
                "aspect": float(aspect), "width": float(width), "seeds": n,
                "grains": float(g["grains"].mean()),
                "runout_mean": mean,
                "runout_std": float(g["runout"].std(ddof=1)) if n > 1 else np.nan,
                "duration_99_mean": float(g["duration_99"].mean()),
                "duration_99_std": float(g["duration_99"].std(ddof=1)) if n > 1 else np.nan,
                "sw_runout": sw_runout, "sw_duration": sw_duration,
                "runout_difference": (sw_runout - mean) / mean})
    return pd.DataFrame(rows, columns=list(COLUMNS))
