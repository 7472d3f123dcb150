"""Scenes are validated; unknown or inconsistent options raise, naming them."""
import math

import pytest

from shallow import (Column, CoulombFriction, EarthPressure, Grid, InertialFriction, Numerics,
                     ParameterError, Rain, Scene, Step, Uniform)
from shallow.problems import Layers, column_scene, dambreak_scene, scene_from_point


def test_effects_are_required_and_unique():
    grid = Grid("planar", 4.0, 40)
    with pytest.raises(ParameterError, match="EarthPressure"):
        Scene(grid=grid, initial=Uniform(1.0), effects=(CoulombFriction(0.4),))
    with pytest.raises(ParameterError, match="once"):
        Scene(grid=grid, initial=Uniform(1.0), effects=(EarthPressure(), EarthPressure()))
    with pytest.raises(ParameterError, match="effects"):
        Scene(grid=grid, initial=Uniform(1.0), effects=(EarthPressure(), "rain"))


@pytest.mark.parametrize("kwargs,name", [
    (dict(aspect=-1), "aspect"), (dict(aspect=math.nan), "aspect"), (dict(mu=-0.1), "mu"),
    (dict(cells=9), "cells"), (dict(K=0), "K"), (dict(h_i=8.0, aspect=7.7), "h_i"),
    (dict(length=0.5), "length"), (dict(geometry="spherical"), "geometry"),
    (dict(eps=-1e-7), "eps"), (dict(aspect="tall"), "aspect"), (dict(aspect=math.inf), "aspect"),
])
def test_column_bad_parameters_name_themselves(kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        scene_from_point(kwargs)


@pytest.mark.parametrize("kwargs,name", [
    (dict(solver="x"), "solver"), (dict(cfl=1.01), "cfl"), (dict(cfl=0), "cfl"),
    (dict(dt=-1.0), "dt"), (dict(dt=math.nan), "dt"),
])
def test_numerics_bad_parameters(kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        Numerics(**kwargs)


def test_axis_needs_symmetry_boundary():
    with pytest.raises(ParameterError, match="^left"):
        Scene(grid=Grid("axisymmetric", 4.0, 40), initial=Uniform(1.0), left="open")


def test_scene_is_frozen_and_hashable_key():
    s = column_scene(3.0)
    with pytest.raises(Exception):
        s.eps = 1.0
    assert s.key() == column_scene(3.0).key() != column_scene(3.1).key()


def test_exact_initial_volume_of_a_column_off_grid():
    for geometry, exact in (("planar", 2.0 * 1.37), ("axisymmetric", 2.0 * 1.37 ** 2 / 2)):
        grid = Grid(geometry, 5.0, 37)
        h, _ = Column(1.37, 2.0).cell_averages(grid)
        assert abs(grid.integrate(h) - exact) < 1e-13


# -- the builders' grouped arguments (issue 12: at most 12 parameters) --------------
@pytest.mark.parametrize("build,name", [
    (lambda: column_scene(friction=0.45), "friction"),
    (lambda: column_scene(friction=EarthPressure(1.0)), "friction"),
    (lambda: column_scene(layers=(0.1, 1e-7, 1e-3)), "layers"),
    (lambda: column_scene(layers=Layers(h_i=0.0)), "h_i"),
    (lambda: column_scene(layers=Layers(front_threshold=math.nan)), "front_threshold"),
    (lambda: dambreak_scene(1.0), "step"),
    (lambda: dambreak_scene(friction=0.3), "friction"),
    (lambda: scene_from_point(dict(mu=0.3, friction=InertialFriction(0.4, 0.5, 0.3, 0.05))), "mu"),
])
def test_grouped_arguments_are_validated_by_name(build, name):
    with pytest.raises(ParameterError, match=f"^{name}"):
        build()


def test_an_unknown_point_key_raises():
    with pytest.raises(TypeError, match="mu_s"):
        scene_from_point(dict(aspect=3.0, mu_s=0.4))


def test_a_flat_point_builds_the_structured_scene():
    flat = scene_from_point(dict(aspect=3.0, geometry="axisymmetric", mu=0.3, K=1.5, h_i=0.2,
                                 eps=1e-8, front_threshold=1e-4, cells=120, rain=True))
    grouped = column_scene(3.0, "axisymmetric", friction=CoulombFriction(0.3), K=1.5,
                           layers=Layers(h_i=0.2, eps=1e-8, front_threshold=1e-4), cells=120)
    assert flat.key() == grouped.key() and flat.describe() == grouped.describe()
    law = InertialFriction(0.4, 0.5, 0.3, 0.05)
    inertial = scene_from_point(dict(aspect=3.0, mu=0.4, friction=law))
    assert inertial.basal_friction == law and inertial.friction is None
    assert inertial.grid == column_scene(3.0, friction=CoulombFriction(0.4)).grid   # mu_s sets L


@pytest.mark.parametrize("friction", [None, CoulombFriction(0.0)])
def test_no_friction_is_no_effect(friction):
    assert column_scene(3.0, friction=friction).basal_friction is None
    assert dambreak_scene(friction=friction).basal_friction is None
    assert dambreak_scene(friction=CoulombFriction(0.3)).friction == CoulombFriction(0.3)
