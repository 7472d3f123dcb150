"""The Pouliquen-Forterre friction mu(h, Fr) (issue 37, item 4): its Coulomb limit, the
steady uniform flow's Froude number, the deposit a draining layer leaves, the start/stop
hysteresis, and the properties of the law and of its implicit update."""
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from shallow import (CellValues, CoulombFriction, EarthPressure, Grid, Numerics, PouliquenFriction,
                     Scene, Slope, Step, Uniform, run)
from shallow import records as R
from shallow import sources
from shallow.compiled import entry
from shallow.errors import ParameterError
from shallow.problems import (column_scene, dambreak_scene, draining_scene, steady_speed,
                              uniform_flow_scene)

G = 2.0
# a law of the kind the grains may give: h_stop a few d between 20 and 32 degrees
GLASS = PouliquenFriction(20.0, 32.0, 3.0, 0.136, 0.0, 0.01)
# the extended law (Edwards et al. 2017): gamma > beta, so beta_star is given
EXTENDED = PouliquenFriction(20.0, 32.0, 3.0, 0.65, 0.77, 0.01, beta_star=0.136)
# Pouliquen & Forterre's (2002) own form: h_stop the exponential fit of Pouliquen (1999)
EXPONENTIAL = PouliquenFriction(20.0, 32.0, 3.0, 0.136, 0.0, 0.01, form="exponential")


def with_law(scene, law):
    return scene.replace(effects=tuple(law if isinstance(e, CoulombFriction) else e
                                       for e in scene.effects))


def g_normal(angle):
    return G * np.cos(np.deg2rad(angle))


# -- (1) theta1 = theta2 is Coulomb friction at tan(theta1) ------------------------------
@pytest.mark.parametrize("geometry", ["planar", "axisymmetric"])
@pytest.mark.parametrize("order", [1, 2])
def test_equal_angles_are_coulomb_over_a_whole_column(geometry, order):
    theta = 24.0
    sc = column_scene(7.7, geometry, friction=CoulombFriction(float(np.tan(np.deg2rad(theta)))),
                      cells=300)
    num = Numerics(order=order, limiter="mc")
    a = run(sc, num)
    b = run(with_law(sc, PouliquenFriction(theta, theta, 2.0, 0.136, 0.0, 0.02,
                                           form="exponential" if order == 2 else "rational")),
            num)
    assert a.stopped and b.stopped and a.steps == b.steps
    scale = np.max(a.h)
    assert np.max(np.abs(a.h - b.h)) <= 1e-10 * scale
    assert np.max(np.abs(a.hu - b.hu)) <= 1e-10 * scale
    ra, rb = a.summary()["runout"], b.summary()["runout"]
    assert abs(ra - rb) <= 1e-10 * ra


@pytest.mark.parametrize("order", [1, 2])
def test_equal_angles_are_coulomb_on_a_slope(order):
    """The driven pass (slope) with mu(h, Fr) at theta1 = theta2 against Coulomb there."""
    mu = float(np.tan(np.deg2rad(22.0)))
    dam = dambreak_scene(Step(5.0, 1.0, 0.0), length=20.0, cells=300, t_end=3.0,
                         friction=CoulombFriction(mu))
    dam = dam.replace(effects=dam.effects + (Slope(15.0),))
    num = Numerics(order=order, limiter="mc")
    a = run(dam, num)
    b = run(with_law(dam, PouliquenFriction(22.0, 22.0, 5.0, 0.3, 0.1, 0.05)), num)
    assert a.steps == b.steps
    assert np.max(np.abs(a.h - b.h)) <= 1e-10 and np.max(np.abs(a.hu - b.hu)) <= 1e-10
    assert np.any(a.hu != 0.0)          # still flowing at t_end: the moving branch was used


# -- (2) a steady uniform flow keeps the law's Froude number -----------------------------
def slab(law, angle, h, u0, t_end=300.0):
    """A uniform layer on a slope with open ends: it stays uniform, each cell obeys
    du/dt = g sin - mu(h, Fr) g cos (20 cells, the CFL step; the slowest law here relaxes
    in about 6 t0)."""
    return uniform_flow_scene(law, angle, h, u0, cells=20, length=1.0, t_end=t_end, g=G)


@pytest.mark.parametrize("law", [GLASS, EXTENDED, EXPONENTIAL],
                         ids=["gamma=0", "extended", "exponential"])
@pytest.mark.parametrize("angle", [24.0, 28.0])
@pytest.mark.parametrize("start", [0.0, 2.0], ids=["from-rest", "from-faster"])
def test_steady_uniform_flow_has_the_flow_rule_froude_number(law, angle, start):
    h = 2.0 * float(law.h_stop(angle))
    expected = float(law.steady_froude(h, angle))     # beta h/h_stop - gamma
    assert expected >= law.beta_star                   # on the dynamic branch
    u0 = start * expected * np.sqrt(g_normal(angle) * h)
    res = run(slab(law, angle, h, u0), Numerics(stop_at_rest=False))
    assert np.all(res.h == h)                          # stays uniform
    froude = res.hu / res.h / np.sqrt(g_normal(angle) * res.h)
    assert np.max(np.abs(froude - expected)) <= 1e-9 * expected
    # and friction balances gravity there: mu(h, Fr) = tan(angle)
    assert abs(float(law.mu(h, froude[0])) - np.tan(np.deg2rad(angle))) <= 1e-12


@pytest.mark.parametrize("angle", [24.0, 28.0])
def test_a_uniform_layer_thinner_than_h_stop_stops_exactly(angle):
    h = 0.9 * float(GLASS.h_stop(angle))
    u0 = 0.3 * np.sqrt(g_normal(angle) * h)
    res = run(slab(GLASS, angle, h, u0, t_end=40.0))
    assert res.stopped and np.all(res.hu == 0.0) and np.all(res.h == h)
    # it stops within two steps of du/dt = g cos (tan - mu(h, Fr)) (to rtol 1e-12)
    gn, tan = g_normal(angle), np.tan(np.deg2rad(angle))

    def rhs(t, u):
        return [gn * (tan - float(GLASS.mu(h, max(u[0], 0.0) / np.sqrt(gn * h))))]
    stop = lambda t, u: u[0]                                    # noqa: E731
    stop.terminal = True
    t_stop = float(solve_ivp(rhs, (0.0, 40.0), [u0], rtol=1e-12, atol=1e-14, events=stop,
                             method="DOP853").t_events[0][0])
    dt_max = 0.9 * 0.05 / np.sqrt(g_normal(angle) * h)    # cfl dx / c, the longest step
    assert abs(res.rest_time - t_stop) <= 2 * dt_max


def test_start_stop_hysteresis():
    """Between h_stop and h_start a layer at rest stays at rest, and one flowing keeps
    flowing at the flow rule's Froude number."""
    law = PouliquenFriction(20.0, 32.0, 3.0, 0.136, 0.0, 0.01, theta3=22.0)
    angle = 25.0
    h_stop, h_start = float(law.h_stop(angle)), float(law.h_start(angle))
    assert h_start > h_stop
    h = 0.5 * (h_stop + h_start)
    rest = run(slab(law, angle, h, 0.0, t_end=5.0), Numerics(stop_at_rest=False))
    assert np.all(rest.hu == 0.0) and rest.energy_budget()["Dmu"] == 0.0
    expected = float(law.steady_froude(h, angle))
    flowing = run(slab(law, angle, h, expected * np.sqrt(g_normal(angle) * h)),
                  Numerics(stop_at_rest=False))
    froude = flowing.hu / flowing.h / np.sqrt(g_normal(angle) * flowing.h)
    assert np.max(np.abs(froude - expected)) <= 1e-9 * expected
    # above h_start the layer at rest starts
    deep = run(slab(law, angle, 1.1 * h_start, 0.0, t_end=1.0), Numerics(stop_at_rest=False))
    assert np.all(deep.hu > 0.0)


# -- (3) a draining layer leaves h_stop behind -------------------------------------------
def drained(angle, cells, length=8.0, order=1):
    """A layer 2 h_stop deep flowing at its steady speed down a slope, a wall at the top
    (x = 0), open at the bottom: it drains and leaves a deposit."""
    h0 = 2.0 * float(GLASS.h_stop(angle))
    sc = draining_scene(GLASS, angle, h0, steady_speed(GLASS, angle, h0, g=G), cells=cells,
                        length=length, t_end=300.0, g=G)
    res = run(sc, Numerics(order=order, limiter="mc"))
    assert res.stopped and np.all(res.hu == 0.0)
    x = sc.grid.centres
    return res.h[x <= 0.5 * length]          # the upper half: away from the open end


@pytest.mark.parametrize("angle", [24.0, 28.0])
def test_a_draining_layer_leaves_h_stop_behind(angle):
    """The deposit in the upper half of the chute is within 2 % of h_stop(theta) (h_stop
    = 0.066 r0 at 24 degrees, 0.017 r0 at 28), on 400 cells (dx = 0.02 r0) and on 800,
    which agree to 0.5 % of h_stop."""
    h_stop = float(GLASS.h_stop(angle))
    coarse, fine = drained(angle, 400), drained(angle, 800)
    for deposit in (coarse, fine):
        assert np.max(np.abs(deposit / h_stop - 1.0)) <= 0.02
    # the same deposit on both grids (every second fine cell sits beside a coarse one)
    fine_on_coarse = 0.5 * (fine[0::2] + fine[1::2])
    assert np.max(np.abs(fine_on_coarse - coarse)) <= 0.005 * h_stop


@pytest.mark.parametrize("angle", [24.0, 28.0])
def test_muscl_leaves_the_same_static_deposit(angle):
    """MUSCL-Hancock comes to rest too (its settle rule weighs the slope's pull over the
    second half step, where its friction holds) and leaves the first-order deposit (on
    400 cells they differ by 0.02 % of h_stop at 24 degrees, 0.54 % at 28; 0.29 % and
    0.18 % there on 800 and 1600 cells)."""
    h_stop = float(GLASS.h_stop(angle))
    muscl, first = drained(angle, 400, order=2), drained(angle, 400)
    assert np.max(np.abs(muscl / h_stop - 1.0)) <= 0.02
    assert np.max(np.abs(muscl - first)) <= 0.01 * h_stop


# -- the law ----------------------------------------------------------------------------
angles = st.tuples(st.floats(5.0, 40.0), st.floats(0.0, 20.0), st.floats(0.0, 10.0))
forms = st.sampled_from(["rational", "exponential"])
laws = st.builds(lambda a, L, beta, gamma, d, kappa, form: PouliquenFriction(
    a[0], a[0] + a[1], L, beta, gamma * beta, d, kappa=kappa, form=form),
    angles, st.floats(0.1, 20.0), st.floats(0.01, 2.0), st.floats(-1.0, 0.99),
    st.floats(1e-4, 0.5), st.floats(1e-4, 1.0), forms)
hysteretic = st.builds(lambda a, L, beta, gamma, d, form: PouliquenFriction(
    a[0], a[0] + a[1], L, beta, gamma, d, theta3=a[0] + a[2], beta_star=0.1, form=form),
    angles, st.floats(0.1, 20.0), st.floats(0.01, 2.0), st.floats(-0.09, 2.0),
    st.floats(1e-4, 0.5), forms)


@settings(max_examples=200, deadline=None)
@given(law=laws, h=st.floats(0.0, 10.0), dh=st.floats(1e-6, 10.0), fr=st.floats(0.0, 20.0))
def test_friction_lies_between_mu1_and_mu2_and_falls_with_depth(law, h, dh, fr):
    mu, deeper = float(law.mu(h, fr)), float(law.mu(h + dh, fr))
    tol = 1e-12
    assert law.mu1 - tol <= mu <= law.mu2 + tol
    assert deeper <= mu + tol


@settings(max_examples=200, deadline=None)
@given(law=hysteretic, h=st.floats(0.0, 10.0), fr=st.floats(0.0, 20.0))
def test_with_hysteresis_friction_lies_between_mu1_and_the_start_friction(law, h, fr):
    mu = float(law.mu(h, fr))
    assert min(law.mu1, law.mu3) - 1e-12 <= mu <= law.mu3 + law.mu2 - law.mu1 + 1e-12
    assert float(law.mu(h, 0.0)) == pytest.approx(float(law.mu_start(h)), abs=1e-15)


@settings(max_examples=100, deadline=None)
@given(law=laws, angle=st.floats(0.0, 89.0))
def test_h_stop_inverts_mu_stop(law, angle):
    h = float(law.h_stop(angle))
    if 0.0 < h < np.inf:
        assert float(law.mu_stop(h)) == pytest.approx(np.tan(np.deg2rad(angle)), rel=1e-9)
    else:
        assert angle <= law.theta1 or angle >= law.theta2 - 1e-9


@settings(max_examples=200, deadline=None)
@given(law=st.one_of(laws, hysteretic), h=st.floats(1e-6, 10.0), fr=st.floats(0.0, 20.0))
def test_compiled_law_is_the_documented_one(law, h, fr):
    mu, _ = entry(sources.pouliquen_mu)(h, fr, law.compiled(), 1.0)
    assert mu == pytest.approx(float(law.mu(h, fr)), rel=1e-13, abs=1e-15)
    start = entry(sources.pouliquen_start)(h, law.compiled())
    assert start == pytest.approx(float(law.mu_start(h)), rel=1e-14)


# Speeds of at least 1e-150 (or 0): below, h u and the friction terms reach the subnormal
# range (as for mu(I), tests/shallow/test_inertial_friction.py).
speeds = st.one_of(st.just(0.0), st.floats(1e-150, 20.0))


@settings(max_examples=300, deadline=None)
@given(law=st.one_of(laws, hysteretic), h=st.floats(2e-7 * 1.01, 10.0), u=speeds,
       dt=st.floats(1e-6, 0.1))
def test_implicit_update_is_monotone_and_solves_its_equation(law, h, u, dt):
    phys = R.physics(G, G, 2e-7)
    eff = R.effect_params(Grid("planar", 1.0, 10), phys, mu=law.mu3, pouliquen=law.compiled())
    q_star = h * u
    a = G * h * dt
    if q_star <= float(law.mu_start(h)) * a:
        return                              # held at rest by the static cap
    q = entry(sources.pouliquen_momentum)(q_star, h, dt, G, eff, False)
    assert np.isfinite(q) and 0.0 <= q < q_star

    def F(p):
        return p + float(law.mu(h, p / h / np.sqrt(G * h))) * a - q_star
    # q is the root: F changes sign within 1e-15 q* of it (on the intermediate branch F
    # can be so steep that the residual itself says little)
    step = 1e-15 * q_star
    assert abs(F(q)) <= 1e-11 * q_star or (F(max(q - step, 0.0)) <= 1e-13 * q_star
                                           and F(q + step) >= -1e-13 * q_star)


# -- validation, the measured law's loader --------------------------------------------
@pytest.mark.parametrize("kwargs,name", [
    (dict(theta1=0.0), "theta1"), (dict(theta1=90.0, theta2=91.0), "theta1"),
    (dict(theta2=19.0), "theta2"), (dict(theta2=90.0), "theta2"),
    (dict(theta3=19.0), "theta3"), (dict(theta3=90.0), "theta3"),
    (dict(L=0.0), "L"), (dict(L=float("nan")), "L"), (dict(beta=0.0), "beta"),
    (dict(gamma=float("inf")), "gamma"), (dict(gamma=0.2), "beta_star"),
    (dict(beta_star=0.0), "beta_star"), (dict(gamma=-0.5, beta_star=0.4), "beta_star"),
    (dict(grain_size=0.0), "grain_size"), (dict(grain_size=1.0), "grain_size"),
    (dict(kappa=0.0), "kappa"), (dict(kappa=1.5), "kappa"), (dict(theta1="x"), "theta1"),
    (dict(form="power"), "form"),
])
def test_bad_parameters_name_themselves(kwargs, name):
    base = dict(theta1=20.0, theta2=32.0, L=3.0, beta=0.136, gamma=0.0, grain_size=0.01)
    with pytest.raises(ParameterError) as info:
        PouliquenFriction(**{**base, **kwargs})
    assert info.value.parameter == name


def test_the_measured_law_loads_from_json(tmp_path):
    measured = {"theta1": 21.0, "theta2": 33.5, "L": 2.4, "beta": 0.19, "gamma": 0.05,
                "d": 2.0 / 60}
    path = tmp_path / "law.json"
    path.write_text(json.dumps(measured))
    law = PouliquenFriction.from_json(str(path))
    assert law == PouliquenFriction(21.0, 33.5, 2.4, 0.19, 0.05, 2.0 / 60)
    assert law == PouliquenFriction.from_dict(measured)
    assert law.length == pytest.approx(2.4 * 2.0 / 60)
    for bad, name in (({**measured, "theta4": 1.0}, "theta4"),
                      ({k: v for k, v in measured.items() if k != "d"}, "d"),
                      ({k: v for k, v in measured.items() if k != "beta"}, "beta"),
                      ({**measured, "grain_size": 0.1}, "d")):
        with pytest.raises(ParameterError) as info:
            PouliquenFriction.from_dict(bad)
        assert info.value.parameter == name
    (tmp_path / "bad.json").write_text("{theta1")
    with pytest.raises(ParameterError):
        PouliquenFriction.from_json(str(tmp_path / "bad.json"))


def test_one_friction_law_per_scene():
    with pytest.raises(ParameterError):
        Scene(grid=Grid("planar", 1.0, 10), initial=Uniform(1.0),
              effects=(EarthPressure(), CoulombFriction(0.4), GLASS))


def test_a_grain_size_shortens_the_column():
    """mu(h, Fr) >= mu1: a column with the law stops no further than Coulomb at mu1, and a
    coarser grain (a longer h_stop) stops it sooner."""
    sc = column_scene(3.0, "planar", friction=CoulombFriction(GLASS.mu1), cells=200)
    coulomb = run(sc).summary()["runout"]
    runouts = [run(with_law(sc, PouliquenFriction(20.0, 32.0, 3.0, 0.136, 0.0, d)))
               .summary()["runout"] for d in (0.005, 0.02, 0.08)]
    assert all(b < a for a, b in zip([coulomb] + runouts, runouts)), (coulomb, runouts)


@settings(max_examples=40, deadline=None)
@given(law=st.one_of(laws, hysteretic), seed=st.integers(0, 2**31 - 1),
       geometry=st.sampled_from(["planar", "axisymmetric"]),
       slope=st.one_of(st.just(0.0), st.floats(1.0, 45.0)), order=st.sampled_from([1, 2]))
def test_runs_stay_positive_finite_and_dissipative(law, seed, geometry, slope, order):
    """Random states, slopes and laws (with and without hysteresis): h >= 0, finite, and
    the friction only dissipates (the residual stays a dissipation with the slope's work)."""
    rng = np.random.default_rng(seed)
    n = 40
    h = np.maximum(rng.uniform(-0.2, 1.0, n), 0.0)
    hu = np.where(h > 0, rng.normal(0.0, 1.0, n) * h, 0.0)
    effects = (EarthPressure(1.0), law) + ((Slope(slope),) if slope else ())
    sc = Scene(grid=Grid(geometry, 2.0, n), initial=CellValues(tuple(h), tuple(hu)), t_end=0.5,
               g=G, effects=effects, contain_front=False)
    r = run(sc, Numerics(max_steps=200, order=order, limiter="mc"))
    budget = r.energy_budget()
    assert np.all(r.h >= 0) and np.all(np.isfinite(r.h)) and np.all(np.isfinite(r.hu))
    assert budget["Dmu"] >= 0.0
    scale = max(r.energy_initial + budget["Wg"], 1e-300)
    assert budget["residual"] >= -1e-12 * scale


@pytest.mark.parametrize("order", [1, 2])
def test_a_column_with_hysteresis_comes_to_rest(order):
    law = PouliquenFriction(20.0, 32.0, 3.0, 0.136, 0.0, 0.02, theta3=23.0)
    sc = column_scene(3.0, "planar", friction=law, cells=200)
    res = run(sc, Numerics(order=order, limiter="mc"))
    assert res.stopped and np.all(res.hu == 0.0)
    assert abs(res.summary()["mass_error"]) <= 1e-12
    # (its runout is longer than without hysteresis, 6.980 against 6.961 at first order,
    # 7.420 against 7.397 with MUSCL, though each step's friction is at least as large;
    # not asserted: why is not established)
