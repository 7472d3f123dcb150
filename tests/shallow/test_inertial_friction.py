"""mu(I) basal friction: its Coulomb limit, a sliding slab against the ODE, static
piles, properties of the implicit update, and the sign of the grain-size effect."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from shallow import (CellValues, CoulombFriction, EarthPressure, Grid, Numerics, Scene,
                     Uniform, run)
from shallow import records as R
from shallow import sources
from shallow.compiled import entry
from shallow.effects import InertialFriction, Slope
from shallow.errors import ParameterError
from shallow.problems import column_scene

G = 2.0


def with_law(scene, law):
    return scene.replace(effects=tuple(law if isinstance(e, CoulombFriction) else e
                                       for e in scene.effects))


@pytest.mark.parametrize("geometry", ["planar", "axisymmetric"])
@pytest.mark.parametrize("order", [1, 2])
def test_mu2_equal_mus_is_coulomb(geometry, order):
    sc = column_scene(7.7, geometry, friction=CoulombFriction(0.45), cells=300)
    a = run(sc, Numerics(order=order))
    b = run(with_law(sc, InertialFriction(0.45, 0.45, 0.4, 0.05)), Numerics(order=order))
    ra, rb = a.summary()["runout"], b.summary()["runout"]
    assert abs(rb - ra) <= 1e-10 * ra
    assert np.allclose(a.h, b.h, rtol=0, atol=1e-12) and a.steps == b.steps


def slab(law, u0, h, dt):
    grid = Grid("planar", 1.0, 20)
    return Scene(grid=grid, initial=Uniform(h, u0), effects=(EarthPressure(1.0), law),
                 t_end=10.0, g=G, left="open", right="open", eps=0.0), Numerics(dt=dt)


def ode_speed(law, u0, h, times):
    """u(t) of du/dt = -mu(I(u)) g for a uniform layer, to rtol 1e-12, and its stop time."""
    def rhs(t, u):
        return [-law.mu(law.inertial_number(h, max(u[0], 0.0), G)) * G]
    stop = lambda t, u: u[0]
    stop.terminal = True
    sol = solve_ivp(rhs, (0.0, 10.0), [u0], rtol=1e-12, atol=1e-14, events=stop,
                    dense_output=True, method="DOP853")
    return sol.sol(times)[0], float(sol.t_events[0][0])


def test_sliding_slab_follows_the_ode_and_stops_when_it_does():
    law = InertialFriction(0.3, 0.7, 0.3, 0.05)
    u0, h = 1.5, 0.2
    times = [0.2, 0.5, 1.0]
    exact, t_stop = ode_speed(law, u0, h, times)
    errors = []
    for dt in (2e-3, 1e-3, 5e-4):
        sc, num = slab(law, u0, h, dt)
        res = run(sc, num, times=times)
        u = np.array([res.profiles[t][1][10] / h for t in times])
        errors.append(np.max(np.abs(u - exact)))
        assert res.stopped and np.all(res.hu == 0.0)
        assert abs(res.rest_time - t_stop) <= 2 * dt     # stops within a step of the ODE
    assert errors[-1] < 1e-3 * u0
    assert errors[1] / errors[0] < 0.6 and errors[2] / errors[1] < 0.6   # first order in dt
    # mu(I) >= mu_s: it stops no later than Coulomb friction at mu_s would
    assert t_stop <= u0 / (law.mu_s * G)


@pytest.mark.parametrize("geometry", ["planar", "axisymmetric"])
def test_pile_below_mus_over_K_is_bit_identical(geometry):
    grid = Grid(geometry, 4.0, 200)
    h = np.maximum(1.0 - 0.99 * 0.45 * grid.centres, 0.0)
    sc = Scene(grid=grid, initial=CellValues(tuple(h)), t_end=2.0, g=G,
               effects=(EarthPressure(1.0), InertialFriction(0.45, 0.9, 0.3, 0.05)))
    h0, _ = sc.initial_state()
    r = run(sc, Numerics(stop_at_rest=False, dt=1e-3))
    assert r.steps >= 2000
    assert np.array_equal(r.h, h0) and np.all(r.hu == 0)
    assert r.energy_budget()["Dmu"] == 0.0


laws = st.builds(lambda ms, extra, i0, d: InertialFriction(ms, ms + extra, i0, d),
                 st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.floats(1e-3, 2.0),
                 st.floats(1e-4, 0.5))


# Speeds of at least 1e-150 (or 0): below, h u and the friction terms reach the subnormal
# range, where a relative residual of 1e-12 is not representable (hypothesis found
# u = 1.1e-308: q* = 8.7e-311, residual 5.7e-322, about a hundred subnormal spacings).
speeds = st.one_of(st.just(0.0), st.floats(1e-150, 20.0), st.floats(-20.0, -1e-150))


@settings(max_examples=200, deadline=None)
@given(law=laws, h=st.floats(2e-7 * 1.01, 10.0), u=speeds, dt=st.floats(1e-6, 0.1))
def test_implicit_update_is_monotone_and_solves_its_equation(law, h, u, dt):
    phys = R.physics(G, G, 2e-7)
    eff = R.effect_params(Grid("planar", 1.0, 10), phys, mu=law.mu_s,
                          inertial=(law.mu_2, law.I0, law.grain_size))
    q_star = abs(h * u)
    if q_star <= law.mu_s * G * h * dt:
        return                              # held at rest by the static cap
    q = entry(sources.inertial_momentum)(q_star, h, dt, G, eff)
    assert np.isfinite(q)
    assert max(q_star - law.mu_2 * G * h * dt, 0.0) <= q <= q_star - law.mu_s * G * h * dt
    residual = q + law.mu(law.inertial_number(h, q / h, G)) * G * h * dt - q_star
    if q > 0:
        assert abs(residual) <= 1e-12 * q_star


@settings(max_examples=40, deadline=None)
@given(law=laws, seed=st.integers(0, 2**31 - 1), geometry=st.sampled_from(["planar",
                                                                           "axisymmetric"]),
       slope=st.one_of(st.just(0.0), st.floats(1.0, 45.0)), order=st.sampled_from([1, 2]))
def test_runs_stay_positive_finite_and_dissipative(law, seed, geometry, slope, order):
    """With a slope its work W_g is booked, so the residual is still a dissipation."""
    rng = np.random.default_rng(seed)
    n = 40
    grid = Grid(geometry, 2.0, n)
    h = np.maximum(rng.uniform(-0.2, 1.0, n), 0.0)
    hu = np.where(h > 0, rng.normal(0.0, 1.0, n) * h, 0.0)
    effects = (EarthPressure(1.0), law) + ((Slope(slope),) if slope else ())
    sc = Scene(grid=grid, initial=CellValues(tuple(h), tuple(hu)), t_end=0.5, g=G,
               effects=effects, contain_front=False)
    r = run(sc, Numerics(max_steps=200, order=order, limiter="mc"))
    budget = r.energy_budget()
    assert np.all(r.h >= 0) and np.all(np.isfinite(r.h)) and np.all(np.isfinite(r.hu))
    assert budget["Dmu"] >= 0.0
    if slope == 0.0:
        assert budget["Wg"] == 0.0
    scale = max(r.energy_initial + budget["Wg"], 1e-300)
    assert budget["residual"] >= -1e-12 * scale


@pytest.mark.parametrize("aspect", [1.0, 3.0, 7.7])
def test_a_larger_grain_never_lengthens_the_runout(aspect):
    sc = column_scene(aspect, "planar", friction=CoulombFriction(0.4), cells=200)
    runouts = [run(with_law(sc, InertialFriction(0.4, 0.7, 0.3, d))).summary()["runout"]
               for d in (0.005, 0.02, 0.05, 0.1)]
    assert all(b <= a for a, b in zip(runouts, runouts[1:])), runouts
    assert runouts[-1] < runouts[0]


@pytest.mark.parametrize("kwargs,name", [
    (dict(mu_s=0.5, mu_2=0.4, I0=0.3, grain_size=0.05), "mu_2"),
    (dict(mu_s=0.5, mu_2=0.6, I0=0.0, grain_size=0.05), "I0"),
    (dict(mu_s=0.5, mu_2=0.6, I0=0.3, grain_size=0.0), "grain_size"),
    (dict(mu_s=0.5, mu_2=0.6, I0=0.3, grain_size=1.0), "grain_size"),
    (dict(mu_s=-0.1, mu_2=0.6, I0=0.3, grain_size=0.1), "mu_s"),
])
def test_bad_parameters_name_themselves(kwargs, name):
    with pytest.raises(ParameterError) as info:
        InertialFriction(**kwargs)
    assert info.value.parameter == name


def test_one_friction_law_per_scene():
    with pytest.raises(ParameterError):
        Scene(grid=Grid("planar", 1.0, 10), initial=Uniform(1.0),
              effects=(EarthPressure(), CoulombFriction(0.4), InertialFriction(0.4, 0.5, 0.3, 0.1)))
