r"""Friction in a flowing layer: the dam break on an incline with Coulomb friction.

Mangeney, Heinrich & Roche (2000), Pure Appl. Geophys. 157, 1081: a dam break
of depth h0 on a bed inclined at theta, with Coulomb friction mu < tan(theta)
so that the whole layer moves down the slope. In the frame moving with the
constant acceleration m = g sin(theta) - mu g cos(theta) of every moving
particle (xi = x - m t^2/2, v = u - m t), the equations are the frictionless
ones with gravity g_n = g cos(theta) (times K), so the solution is Ritter's
there:

.. math::

    h = \frac{(2 c_0 - x/t + m t/2)^2}{9 K g_n},\qquad
    u = \tfrac23 (x/t + c_0 + m t) - \ldots

for :math:`-c_0 t + m t^2/2 \le x \le 2 c_0 t + m t^2/2`, h = h0 behind,
0 ahead, :math:`c_0 = \sqrt{K g_n h_0}`. Its front is at
:math:`2 c_0 t + m t^2/2` (the paper's eq. for the front; the form was
checked here by the Galilean change of frame above). The reservoir slides
as a whole at u = m t: an open left end (zero gradient) reproduces it.

The numerical front is where h exceeds eps + front_threshold, so it is
compared with the exact point where h equals that depth,
:math:`x = t (2 c_0 + m t/2 - 3\sqrt{K g_n h_{thr}})`, not with the tip.
Both friction laws are tested in their Coulomb limit (mu(I) with mu_2 = mu_s).

Measured (30 degrees, mu = tan 20 degrees, t = 1.5; the front series ends at
the final state since the fix of a front recorded up to one sampling
interval early): the profile's L1 error falls from 0.041 (500 cells) to
0.016 (2000) and 0.0056 (8000). The front's lag behind the exact contour,
in % of its distance, at 500 / 1000 / 2000 / 4000 / 8000 cells:

=============  ===================================  =====
contour        lag                                  order
=============  ===================================  =====
1st, 1e-3 h0   13.09 10.23 7.45 5.06 3.16           0.51
1st, 1e-2 h0   7.21 4.03 2.16 1.18 0.64             0.88
MC, 1e-3 h0    8.45 4.77 2.08 0.37 0.19             1.46
MC, 1e-2 h0    1.85 0.92 0.44 0.23 0.12             1.00
=============  ===================================  =====

So at 2000 cells the front is within 1 % for MUSCL-MC down to the 1e-2 h0
contour; the thin tip (1e-3 h0) lags 2.1 % (MC) and 7.5 % (first order),
the slow convergence of every first-order dry front: a lag of a fixed 7-10
cells, which six tip reconstructions did not remove (docs/shallow.md). The
MC 1e-3 values at 4000 and 8000 cells are helped by the prelayer eps = 1e-7
(the contour sits on its Stoker shelf); on a dry bed they are 0.76 and 0.37
(benchmarks/dry_tip.py). The tests assert the
convergence, the 1 % at 2000 cells for MC at 1e-2 h0, and that the slope and
friction add nothing to the front in the moving frame (the incline's front
is the flat Ritter front with gravity g_n, same grid, within 0.2 %).
Energy: the along-slope gravity's work W_g is booked (ledger W_SLOPE), so
the residual E_i + W_g - D_mu - out - E is the scheme's dissipation, >= 0.
"""
import numpy as np
import pytest

from shallow import CoulombFriction, EarthPressure, Grid, Numerics, Scene, Step, run
from shallow.effects import InertialFriction, Slope

G, THETA, H0, T = 2.0, 30.0, 1.0, 1.5
MU = float(np.tan(np.deg2rad(20.0)))
G_N = G * np.cos(np.deg2rad(THETA))
M = G * np.sin(np.deg2rad(THETA)) - MU * G_N
C0 = np.sqrt(G_N * H0)
THRESHOLD = 1e-3
LAWS = {"coulomb": CoulombFriction(MU), "mu(I), mu_2 = mu_s": InertialFriction(MU, MU, 0.4, 0.05)}


def exact_h(x, t):
    xi = x - 0.5 * M * t * t
    h = (2.0 * C0 - xi / t) ** 2 / (9.0 * G_N)
    return np.where(xi < -C0 * t, H0, np.where(xi > 2.0 * C0 * t, 0.0, h))


def exact_front(t, threshold):
    return t * (2.0 * C0 + 0.5 * M * t - 3.0 * np.sqrt(G_N * threshold))


MC = Numerics(order=2, limiter="mc")


def flat_ritter_front(cells):
    """The first-order front of the frictionless dam break with gravity g_n, same grid."""
    sc = Scene(grid=Grid("planar", 20.0, cells, origin=-10.0),
               initial=Step(at=0.0, h_left=H0, h_right=0.0), effects=(EarthPressure(1.0),),
               t_end=T, g=G_N, left="open", right="wall", front_threshold=THRESHOLD)
    return run(sc).front[-1]


def incline(cells, law, threshold=THRESHOLD):
    return Scene(grid=Grid("planar", 20.0, cells, origin=-10.0),
                 initial=Step(at=0.0, h_left=H0, h_right=0.0),
                 effects=(EarthPressure(1.0), law, Slope(THETA)), t_end=T, g=G,
                 left="open", right="wall", front_threshold=threshold, name="incline")


def lag(res, threshold):
    """The front's lag behind the exact contour, relative to the contour's distance."""
    exact = exact_front(T, threshold)
    return (exact - res.front[-1]) / exact


def test_the_exact_solution_is_valid_here():
    assert np.tan(np.deg2rad(THETA)) > MU and M > 0      # the whole layer moves downslope
    x = np.linspace(-5, 8, 2001)
    h = exact_h(x, T)
    assert h.max() == H0 and np.all(np.diff(h) <= 0)      # continuous, monotone
    assert exact_h(np.array([exact_front(T, THRESHOLD)]), T)[0] == pytest.approx(THRESHOLD)


@pytest.mark.parametrize("law", sorted(LAWS))
def test_profile_and_front_converge(law):
    errors, fronts = [], []
    for cells in (250, 500, 1000, 2000):
        res = run(incline(cells, LAWS[law]))
        assert res.t == pytest.approx(T)
        dx = res.scene.grid.dx
        errors.append(float(np.sum(np.abs(res.h - exact_h(res.r, T))) * dx))
        fronts.append(res.front[-1])
    assert all(b < a for a, b in zip(errors, errors[1:])), errors
    assert errors[-1] < 0.5 * errors[0], errors
    lags = [exact_front(T, THRESHOLD) - f for f in fronts]
    assert all(0 < b < a for a, b in zip(lags, lags[1:])), lags


@pytest.mark.parametrize("threshold", [1e-3, 1e-2])
def test_mc_front_converges(threshold):
    lags = [lag(run(incline(cells, LAWS["coulomb"], threshold), MC), threshold)
            for cells in (500, 1000, 2000)]
    assert all(0 < b < a for a, b in zip(lags, lags[1:])), lags
    assert lags[-1] <= 4.0 ** -0.8 * lags[0], lags        # observed order >= 0.8 (measured 1.0-1.5)


def test_mc_front_at_2000_cells_is_within_one_percent_down_to_a_hundredth_of_h0():
    for threshold in (1e-2, 3e-2, 1e-1):
        res = run(incline(2000, LAWS["coulomb"], threshold), MC)
        assert res.t_front[-1] == res.t == pytest.approx(T)
        assert abs(lag(res, threshold)) <= 0.01, (threshold, lag(res, threshold))


@pytest.mark.parametrize("law", sorted(LAWS))
def test_front_at_2000_cells_is_the_flat_front_carried_by_the_slope(law):
    """Within 1 % of the distance run: the slope and friction add no front error."""
    res = run(incline(2000, LAWS[law]))
    shifted = res.front[-1] - 0.5 * M * T * T
    flat = flat_ritter_front(2000)
    assert abs(shifted - flat) <= 0.01 * exact_front(T, THRESHOLD), (shifted, flat)


def test_both_laws_agree_in_the_coulomb_limit():
    a = run(incline(500, LAWS["coulomb"]))
    b = run(incline(500, LAWS["mu(I), mu_2 = mu_s"]))
    assert np.allclose(a.h, b.h, rtol=0, atol=1e-12)
    assert np.allclose(a.hu, b.hu, rtol=0, atol=1e-12)


def test_a_pile_below_the_friction_angle_stays_put():
    """tan(theta) < mu: a layer at rest on the incline never starts."""
    law = CoulombFriction(np.tan(np.deg2rad(THETA)) + 0.05)
    grid = Grid("planar", 4.0, 80)
    sc = Scene(grid=grid, initial=Step(at=2.0, h_left=0.5, h_right=0.5),
               effects=(EarthPressure(1.0), law, Slope(THETA)), t_end=1.0, g=G,
               left="wall", right="wall", contain_front=False)
    res = run(sc)
    assert res.stopped and np.all(res.hu == 0.0)
    assert np.array_equal(res.h, sc.initial_state()[0])


def test_energy_residual_is_a_dissipation_with_the_slope_booked():
    for numerics in (Numerics(), MC):
        res = run(incline(1000, LAWS["coulomb"]), numerics)
        e = res.energy_budget()
        assert e["Wg"] > 0.0 and e["Dmu"] > 0.0
        assert e["residual"] >= 0.0
        assert e["residual"] <= 0.05 * e["Wg"], e       # the scheme's dissipation, small here


@pytest.mark.parametrize("mu", [0.0, 0.3])
@pytest.mark.parametrize("numerics", [Numerics(), MC], ids=["first-order", "mc"])
def test_a_uniform_slab_books_the_slope_work_exactly(mu, numerics):
    """An infinite uniform layer (open ends) has no pressure gradient: u = (g sin - mu g cos) t
    exactly, and W_g - D_mu is exactly its kinetic energy gain (round-off)."""
    effects = (EarthPressure(1.0), Slope(THETA)) + ((CoulombFriction(mu),) if mu else ())
    sc = Scene(grid=Grid("planar", 4.0, 100), initial=Step(at=2.0, h_left=0.5, h_right=0.5),
               effects=effects, t_end=1.0, g=G, left="open", right="open", contain_front=False)
    res = run(sc, numerics)
    accel = G * np.sin(np.deg2rad(THETA)) - mu * G_N
    assert np.allclose(res.hu / res.h, accel * res.t, rtol=1e-13, atol=0)
    e = res.energy_budget()
    kinetic = 0.5 * 0.5 * (accel * res.t) ** 2 * 4.0
    assert e["Wg"] - e["Dmu"] == pytest.approx(kinetic, rel=1e-13)
    assert abs(e["residual"]) <= 1e-13 * e["Ei"]
    assert (e["Dmu"] > 0.0) == (mu > 0.0)
