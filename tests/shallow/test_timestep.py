"""Time step: CFL by default; a fixed dt is reduced, and counted, when it
would break CFL; never silently unstable."""
import numpy as np

from shallow import Numerics, run
from shallow.problems import column_scene, dambreak_scene


def test_fixed_dt_too_large_is_reduced_and_reported():
    scene = dambreak_scene(cells=400, t_end=0.5)
    r = run(scene, Numerics(dt=0.5))
    assert r.dt_reductions > 0
    assert np.all(np.isfinite(r.h)) and np.all(r.h >= 0)
    cfl_run = run(scene, Numerics(cfl=0.9))
    assert np.allclose(r.h, cfl_run.h, atol=1e-12)


def test_small_fixed_dt_is_kept():
    r = run(dambreak_scene(cells=200, t_end=0.1), Numerics(dt=1e-3))
    assert r.dt_reductions == 0
    assert abs(r.steps - 100) <= 1


def test_paper_setting_runs_and_reports_reductions():
    r = run(column_scene(7.7, cells=1000), Numerics(dt=1e-3))
    s = r.summary()
    assert s["stopped"] and s["dt_reductions"] == 0
    assert abs(s["mass_error"]) < 1e-12
