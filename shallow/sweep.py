"""Sweeps over column parameters, one pandas row per run, parallel over processes."""
from __future__ import annotations

import itertools
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pandas as pd

from .numerics import Numerics
from .problems.column import solve_column
from .storage import atomic_write_bytes

PARAMETER_COLUMNS = ("geometry", "aspect", "mu", "K", "h_i", "eps", "cells", "rain")


def column_points(geometries=("planar",), aspects=(7.7,), mus=(0.45,), cells=(1000,),
                  h_is=(0.1,), K=1.0, eps=1e-7, rain=True, length=None):
    """The cartesian product of parameters, as dicts for :func:`column_scene`."""
    return [dict(geometry=g, aspect=float(a), mu=float(m), K=float(K), h_i=float(hi),
                 eps=float(eps), cells=int(c), rain=bool(rain), length=length)
            for g, a, m, c, hi in itertools.product(geometries, aspects, mus, cells, h_is)]


def run_point(args):
    """Run one point; returns (row dict, r, final h). Top-level for pickling."""
    params, numerics = args
    result = solve_column(params, numerics)
    s = result.summary()
    row = {k: params[k] for k in PARAMETER_COLUMNS}
    row["dt"] = numerics.dt if numerics.dt is not None else np.nan
    row["solver"] = numerics.solver
    energy = s.pop("energy")
    for key in ("scene", "geometry", "aspect", "cells", "solver"):
        s.pop(key, None)
    row.update({k: (np.nan if v is None else v) for k, v in s.items()})
    row.update({f"energy_{k}": v for k, v in energy.items()})
    return row, result.r.copy(), result.h.copy()


def run_sweep(points, numerics: Numerics | None = None, workers: int = 1, out: str | None = None,
              progress: bool = True) -> pd.DataFrame:
    """Run every point (in ``workers`` processes) and return one row per run.

    With ``out``, the table is written atomically as CSV and the final
    deposits (r, h per run) beside it as ``<out>.deposits.npz``.
    """
    numerics = numerics or Numerics()
    tasks = [(p, numerics) for p in points]
    try:
        from tqdm import tqdm
    except ImportError:
        tqdm = None
    if workers > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            it = pool.map(run_point, tasks)
            results = list(tqdm(it, total=len(tasks), disable=None, leave=False) if tqdm and progress else it)
    else:
        it = map(run_point, tasks)
        results = list(tqdm(it, total=len(tasks), disable=None, leave=False) if tqdm and progress else it)
    table = pd.DataFrame([r[0] for r in results])
    if out:
        atomic_write_bytes(out, table.to_csv(index=False).encode())
        from .storage import save_npz
        arrays = {}
        for i, (_, r, h) in enumerate(results):
            arrays[f"r_{i}"] = r
            arrays[f"h_{i}"] = h
        save_npz(out + ".deposits.npz", arrays, {"rows": len(results)}, "shallow-deposits")
    return table
