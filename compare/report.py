"""The main job: every comparison of the paper, from our solver and our grain data.

``build_report(out_dir, ...)`` runs in two stages:

1. compute (:func:`compute`): the grain runs in ``data/grains`` are listed
   (``grains_runs.csv``); mu is calibrated to them (``calibration.json``);
   the shallow-water sweeps run through :func:`shallow.sweep.run_sweep`
   with a parameter-hash cache (``sweep_*.csv`` + deposits); the laws are
   fitted (``laws.csv``, ``extra_fits.csv``); the dynamics at a = 7.7 and 9.1
   are computed (``dynamics_a*.npz``) and compared (``comparison.csv``).
2. draw (:func:`draw`): every figure is drawn from those files only, then
   ``report.md`` is written from them (:mod:`compare.reportmd`).

Without grain data the report still runs: the grain columns are NaN, the
calibration is absent, and ``report.md`` says so.
"""
from __future__ import annotations

import json
import os
import time

import numpy as np
import pandas as pd

from infra.paper import GRAINS_A77, SHALLOW_A77
from shallow.storage import atomic_write_bytes, save_npz

from .calibrate import calibrate
from .dynamics import GRAIN_T_INF, COMPARISON_COLUMNS, comparison_rows, dynamics, pick_width
from .extrafits import extra_fits
from .figures import FIGURES
from .figures.saved import DYNAMICS_KIND, dynamics_path
from .grainruns import default_data_dir, find_runs, reference_width
from .widths import width_study
from .laws import fit_laws
from .sweeps import run_sweeps, sweep_specs

#: Aspect ratios of the dynamics comparisons (figures 3, 5, 6).
DYNAMICS_ASPECTS = (7.7, 9.1)


def write_csv(path, table: pd.DataFrame) -> None:
    atomic_write_bytes(path, table.to_csv(index=False).encode())


def write_json(path, obj) -> None:
    atomic_write_bytes(path, (json.dumps(obj, indent=2, default=float) + "\n").encode())


def _stages(progress, total):
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        return None
    # on a terminal only (disable=None), never when progress is off
    return tqdm(total=total, disable=None if progress else True, desc="report", unit="stage")


def compute(out_dir, quick=False, cells=1000, workers=1, grains_dir=None, cache_dir=None,
            n_boot=400, progress=True, calibrate_cells=None) -> dict:
    """Stage 1: compute and save every result the figures and report read.

    Parameters
    ----------
    out_dir : str
        Output directory (created).
    quick : bool
        Fewer aspect ratios and h_i values, 100 bootstrap resamples.
    cells : int
        Shallow-water cells (1000 = the paper's).
    workers : int
        Processes for the sweeps.
    grains_dir : str, optional
        Grain reference data (default: the repository's ``data/grains``).
    cache_dir : str, optional
        Sweep cache (default ``out_dir/cache``).
    n_boot : int
        Bootstrap resamples of the calibration.

    Returns
    -------
    dict
        Timings per stage [s] and the paths written.
    """
    cells = int(cells)
    if cells < 50:
        raise ValueError(f"cells: need at least 50, got {cells}")
    if int(workers) < 1:
        raise ValueError(f"workers: must be >= 1, got {workers}")
    os.makedirs(out_dir, exist_ok=True)
    cache_dir = cache_dir or os.path.join(out_dir, "cache")
    grains_dir = default_data_dir() if grains_dir is None else grains_dir
    timings = {}
    bar = _stages(progress, 5)

    def step(name, t):
        timings[name] = time.perf_counter() - t
        if bar is not None:
            bar.set_postfix_str(name)
            bar.update()

    t = time.perf_counter()
    runs = find_runs(grains_dir)
    # a run that never came to rest has no runout or t_inf: listed, not used
    runs["usable"] = np.isfinite(runs["runout"]) & np.isfinite(runs["duration_99"])
    write_csv(os.path.join(out_dir, "grains_runs.csv"), runs)
    runs = runs[runs["usable"]]
    step("grains", t)

    t = time.perf_counter()
    if len(runs):
        cal = calibrate(reference_width(runs), cells=calibrate_cells or cells,
                        n_boot=100 if quick else n_boot)
        cal["grains_dir"] = os.path.abspath(grains_dir)
    else:
        cal = {"mu": None, "interval": [None, None], "n_runs": 0,
               "note": f"no grain runs found in {os.path.abspath(grains_dir)}"}
    write_json(os.path.join(out_dir, "calibration.json"), cal)
    step("calibration", t)

    t = time.perf_counter()
    tables = run_sweeps(sweep_specs(quick, cells, cal["mu"]), out_dir, cache_dir, workers,
                        progress=progress)
    step("sweeps", t)

    t = time.perf_counter()
    write_csv(os.path.join(out_dir, "laws.csv"), fit_laws(tables["main"]))
    # the grain law over the reference box only: the width studies' wider boxes at a few
    # aspects would bend it
    write_csv(os.path.join(out_dir, "extra_fits.csv"),
              extra_fits(dict(tables, grains=reference_width(runs))))
    step("laws", t)

    t = time.perf_counter()
    rows = []
    for aspect in DYNAMICS_ASPECTS:
        # the dynamics need snapshots (runs made without them are for runouts only)
        sub = runs[np.isclose(runs["aspect"], aspect) & runs["snapshots"]] if len(runs) else runs
        sub = pick_width(sub)
        d = dynamics(aspect, sub, cells=cells, mu_fit=cal["mu"])
        meta = {"aspect": aspect, "grain_files": [os.path.abspath(p) for p in sub["path"]],
                "grain_t_inf": GRAIN_T_INF,
                "mu": 0.45, "mu_fit": cal["mu"], "cells": cells,
                "units": {"lengths": "r0", "times": "t0", "u": "sqrt(g r0)"}}
        save_npz(dynamics_path(out_dir, aspect), d, meta, DYNAMICS_KIND)
        paper = ({"runout": (SHALLOW_A77["runout"], GRAINS_A77["runout"]),
                  "duration": (SHALLOW_A77["duration"], GRAINS_A77["duration"])}
                 if np.isclose(aspect, 7.7) else {})
        rows.extend(comparison_rows(d, paper))
    write_csv(os.path.join(out_dir, "comparison.csv"),
              pd.DataFrame(rows, columns=list(COMPARISON_COLUMNS)))
    write_csv(os.path.join(out_dir, "width_study.csv"), width_study(runs, tables["main"]))
    step("dynamics", t)
    if bar is not None:
        bar.close()
    return {"timings": timings, "grain_runs": int(len(runs)), "mu": cal["mu"]}


def draw(out_dir, progress=True) -> list:
    """Stage 2: every figure from the saved results; returns the PNG paths."""
    if not os.path.exists(os.path.join(out_dir, "sweep_main.csv")):
        raise ValueError(f"out: {out_dir} holds no report results (run python -m compare report)")
    paths = []
    try:
        from tqdm import tqdm
        items = tqdm(FIGURES.items(), disable=None if progress else True, desc="figures",
                     leave=False)
    except ImportError:  # pragma: no cover
        items = FIGURES.items()
    for name, plot in items:
        paths.append(plot(out_dir, os.path.join(out_dir, name)))
    return paths


def build_report(out_dir, quick=False, cells=1000, workers=1, grains_dir=None, cache_dir=None,
                 n_boot=400, progress=True) -> dict:
    """Compute, draw and write ``report.md`` (see the module docstring).

    Returns
    -------
    dict
        ``report`` (path), ``figures``, ``tables``, ``wall_s``, ``timings``,
        ``grain_runs``, ``mu``.
    """
    from .reportmd import write_report
    start = time.perf_counter()
    info = compute(out_dir, quick, cells, workers, grains_dir, cache_dir, n_boot, progress)
    t = time.perf_counter()
    figures = draw(out_dir, progress)
    info["timings"]["figures"] = time.perf_counter() - t
    wall = time.perf_counter() - start
    report = write_report(out_dir, wall_s=wall, timings=info["timings"], quick=quick, cells=cells)
    return {"report": report, "figures": figures,
            "tables": [os.path.join(out_dir, n) for n in ("laws.csv", "comparison.csv")],
            "wall_s": time.perf_counter() - start, "timings": info["timings"],
            "grain_runs": info["grain_runs"], "mu": info["mu"]}
