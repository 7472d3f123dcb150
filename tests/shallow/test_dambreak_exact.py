"""Dam breaks against their exact solutions (Ritter dry, Stoker wet)."""
import numpy as np
import pytest

from shallow import Numerics, Step, run
from shallow.exact import ritter, stoker_plateau
from shallow.problems import dambreak_scene

from .conftest import bore_position

GK = 2.0   # K g in the paper's units


def ritter_errors(cells, solver="roe", t=1.0):
    scene = dambreak_scene(cells=cells, t_end=t)
    r = run(scene, Numerics(solver=solver))
    he, ue = ritter(r.r, t, 1.0, 20.0, GK)
    dx = scene.grid.dx
    return r, np.sum(np.abs(r.h - he)) * dx, np.sum(np.abs(r.hu - he * ue)) * dx


@pytest.mark.parametrize("solver", ["roe", "hlle"])
def test_ritter_profile_matches_exact(solver):
    r, e_h, e_hu = ritter_errors(2000, solver)
    assert e_h < 0.03 and e_hu < 0.035
    assert r.mass_error < 1e-13
    assert r.energy_budget()["residual"] > 0


@pytest.mark.parametrize("solver", ["roe", "roe-nofix", "hlle"])
def test_ritter_error_falls_with_refinement(solver):
    errors = [ritter_errors(n, solver)[1] for n in (500, 1000, 2000)]
    assert errors[0] > errors[1] > errors[2]
    assert errors[0] / errors[2] > 2.0      # observed order > 0.5


def _at_dam(r):
    return np.interp(20.0, r.r, r.h), np.interp(20.0, r.r, r.hu)


def test_transonic_point_with_entropy_fix():
    """In Ritter's fan u = c at the dam: h = 4 h0/9, hu = (8/27) h0 sqrt(K g h0)."""
    errs = []
    for cells in (1000, 4000):
        r, _, _ = ritter_errors(cells, "roe")
        h, hu = _at_dam(r)
        errs.append(abs(h - 4 / 9))
        assert abs(hu - 8 / 27 * np.sqrt(GK)) < 0.005
    assert errs[1] < 0.01 * 4 / 9            # within 1% at 4000 cells
    assert errs[0] / errs[1] > 3.0           # and converging at first order


def test_transonic_point_fails_without_entropy_fix():
    """Without the fix an entropy glitch stays at the dam: the error stalls."""
    errs = []
    for cells in (1000, 4000):
        r, _, _ = ritter_errors(cells, "roe-nofix")
        errs.append(abs(_at_dam(r)[0] - 4 / 9))
    assert errs[1] > 0.02 * 4 / 9
    assert errs[0] / errs[1] < 2.0


@pytest.mark.parametrize("hr", [0.5, 0.05])
def test_stoker_plateau_and_bore(hr):
    scene = dambreak_scene(Step(at=20.0, h_left=1.0, h_right=hr), cells=2000)
    r = run(scene)
    hm, um, sbore, cm = stoker_plateau(1.0, hr, GK)
    x, h = r.r, r.h
    plateau = h[(x > 20 + (um - cm) + 0.3) & (x < 20 + sbore - 0.3)]
    assert plateau.size > 10
    assert abs(plateau.mean() - hm) / hm < 0.01
    xb = bore_position(x, h, 0.5 * (hm + hr))
    assert abs((xb - 20) - sbore) / sbore < 0.01
    assert abs(r.mass_error) < 1e-13


@pytest.mark.slow
@pytest.mark.parametrize("solver", ["roe", "hlle"])
def test_ritter_convergence_order(solver, capsys):
    cells = [250, 500, 1000, 2000, 4000, 8000]
    errs = np.array([ritter_errors(n, solver)[1:] for n in cells])
    orders = np.log2(errs[:-1] / errs[1:])
    with capsys.disabled():
        print(f"\nRitter {solver}: cells {cells}")
        print("  L1(h)  ", " ".join(f"{e:.3e}" for e in errs[:, 0]), " orders", np.round(orders[:, 0], 3))
        print("  L1(hu) ", " ".join(f"{e:.3e}" for e in errs[:, 1]), " orders", np.round(orders[:, 1], 3))
    assert np.all(orders > 0.5)


@pytest.mark.parametrize("t_end", [0.995, 1.0, 1.2345])
@pytest.mark.parametrize("order", [1, 2])
def test_front_series_ends_at_the_final_state(t_end, order):
    """The last front sample is the final state's front at t_end, not the last sampling
    time before it (a moving front would be up to ``sample_every`` stale)."""
    from shallow.passes import front_position
    scene = dambreak_scene(cells=800, t_end=t_end)
    r = run(scene, Numerics(order=order, sample_every=0.05))
    assert r.t == pytest.approx(t_end) and r.t_front[-1] == r.t
    thr = scene.eps + scene.front_threshold
    wet = np.flatnonzero(r.h > thr)
    assert r.front[-1] == front_position(r.h, r.r, scene.grid.dx, int(wet[-1]), thr)
    assert np.all(np.diff(r.t_front) > 0)
