"""The shallow-water numerical settings of the report and their discretisation error.

Settings (:data:`SETTINGS`, chosen with ``--setting``)
    ``accurate`` (default)  MUSCL-Hancock, MC limiter, CFL 0.45
        (``Numerics(order=2, limiter="mc")``): the cheapest scheme to a given
        runout error in ``benchmarks/results/work_precision.txt`` (1 % at 800
        cells, 12 times cheaper than first order). The headline dynamics
        (a = 7.7, 9.1: runout, t_inf, h_inf, figures 3, 5, 6) run on
        ``cells`` = 3200; the sweeps, the calibration and the box-width study
        on ``sweep_cells`` = 1600 (2 cores, the report's time budget).
    ``fine``  the same scheme on twice the cells (6400 / 3200), for sweeps whose
        error must also stay within 0.5 % at the largest aspects (4 times the time).
    ``paper``  first-order Roe, 1000 cells, fixed dt = 1e-3 t0 (the paper's own
        setting, 8.7 % short of the converged runout at a = 7.7); the report
        always shows it once, as a row at a = 7.7.

Error estimate
    A quantity Q computed on N cells is computed again on N/2 (same scheme,
    same domain); its discretisation error is estimated Richardson-style as

        err(Q_N) = |Q_N - Q_{N/2}| / (2^p - 1),   p = 1,

    i.e. the whole difference. p = 1 is the conservative choice: the observed
    orders of the MC runout at a = 7.7 between 800 and 6400 cells are 1.9-2.4
    (``work_precision.txt``), which would give an estimate three times smaller,
    but at discontinuities (Ritter, Stoker fronts) MC converges at order 1.
The sweep check
    The sweeps' error is estimated on a few check aspects
    (:data:`CHECK_ASPECTS`, both geometries, mu = 0.45) by running them on
    twice the sweep's cells: err(Q_N) = |Q_N - Q_{2N}| (1 + 1/(2^p - 1)) = 2 |Q_N - Q_{2N}|
    at p = 1, tabled per aspect in ``accuracy.csv``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from shallow import Numerics

#: Assumed order of convergence of the error estimate (see the module docstring).
ORDER = 1.0
#: Aspect ratios of the sweep check (both geometries).
CHECK_ASPECTS = (2.0, 10.0, 30.0)
#: Quantities whose error is estimated, with their units.
QUANTITIES = {"runout": "r0", "duration": "t0", "final_height": "r0"}


@dataclass(frozen=True)
class Setting:
    """A named numerical setting of the report.

    Parameters
    ----------
    name : str
    numerics : shallow.Numerics
    cells : int
        Cells of the headline dynamics (a = 7.7, 9.1).
    sweep_cells : int
        Cells of the sweeps, the calibration and the width study.
    description : str
    """

    name: str
    numerics: Numerics = field(default_factory=Numerics)
    cells: int = 1000
    sweep_cells: int = 1000
    description: str = ""

    def as_dict(self) -> dict:
        n = self.numerics
        return {"setting": self.name, "description": self.description,
                "scheme": scheme_name(n), "order": n.order,
                "limiter": n.limiter if n.order == 2 else None, "solver": n.solver,
                "cfl": n.cfl, "dt": n.dt, "cells": int(self.cells),
                "sweep_cells": int(self.sweep_cells)}


def scheme_name(numerics: Numerics) -> str:
    """'MUSCL-Hancock MC' or 'first-order Roe' and the like."""
    if numerics.order == 2:
        return f"MUSCL-Hancock {numerics.limiter.upper() if numerics.limiter == 'mc' else numerics.limiter}"
    return f"first-order {numerics.solver.upper() if numerics.solver == 'hlle' else numerics.solver.capitalize()}"


ACCURATE = Setting("accurate", Numerics(order=2, limiter="mc"), cells=3200, sweep_cells=1600,
                   description="dynamics on 3200 cells, sweeps on 1600")
FINE = Setting("fine", Numerics(order=2, limiter="mc"), cells=6400, sweep_cells=3200,
               description="dynamics on 6400 cells, sweeps on 3200 (about 4 times the "
                           "accurate setting's time)")
PAPER = Setting("paper", Numerics(dt=1e-3), cells=1000, sweep_cells=1000,
                description="the paper's own: 1000 cells, fixed dt = 1e-3 t0")
SETTINGS = {s.name: s for s in (ACCURATE, FINE, PAPER)}


def get_setting(name) -> Setting:
    """The setting called ``name`` (ValueError naming the choices otherwise)."""
    if isinstance(name, Setting):
        return name
    if name not in SETTINGS:
        raise ValueError(f"setting: unknown setting {name!r}; choose one of {sorted(SETTINGS)}")
    return SETTINGS[name]


def richardson_error(fine, coarse, order=ORDER):
    """Estimated error of ``fine`` from the same quantity on a grid half as fine.

    Parameters
    ----------
    fine, coarse : float or ndarray
        Q_N and Q_{N/2} (same units).
    order : float
        Assumed order of convergence p > 0.

    Returns
    -------
    float or ndarray
        |Q_N - Q_{N/2}| / (2^p - 1), in the units of Q.
    """
    if not order > 0:
        raise ValueError(f"order: must be > 0, got {order!r}")
    return np.abs(np.asarray(fine, float) - np.asarray(coarse, float)) / (2.0 ** order - 1.0)


def check_table(sweep: pd.DataFrame, finer: pd.DataFrame, order=ORDER) -> pd.DataFrame:
    """Error of the sweep values at the check points from the same points on twice the cells.

    Parameters
    ----------
    sweep : DataFrame
        The sweep (N cells): geometry, aspect, mu, runout, duration, final_height.
    finer : DataFrame
        The check points on 2N cells.

    Returns
    -------
    DataFrame
        One row per (geometry, aspect, quantity): ``value`` (N cells),
        ``finer`` (2N), ``error`` = |value - finer| (1 + 1/(2^p - 1)) [units of
        the quantity] and ``error_relative`` = error / value.
    """
    rows = []
    factor = 1.0 + 1.0 / (2.0 ** order - 1.0)
    for _, f in finer.iterrows():
        m = sweep[(sweep["geometry"] == f["geometry"]) & np.isclose(sweep["aspect"], f["aspect"])
                  & np.isclose(sweep["mu"], f["mu"]) & np.isclose(sweep["h_i"], f["h_i"])]
        if m.empty:
            continue
        m = m.iloc[0]
        for q, unit in QUANTITIES.items():
            err = factor * abs(float(m[q]) - float(f[q]))
            rows.append({"geometry": f["geometry"], "aspect": float(f["aspect"]), "quantity": q,
                         "unit": unit, "cells": int(m["cells"]), "value": float(m[q]),
                         "finer_cells": int(f["cells"]), "finer": float(f[q]), "error": err,
                         "error_relative": err / abs(float(m[q]))})
    return pd.DataFrame(rows, columns=["geometry", "aspect", "quantity", "unit", "cells", "value",
                                       "finer_cells", "finer", "error", "error_relative"])
