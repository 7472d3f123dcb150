"""Bad input, fuzzed, on the public constructors (issue 7, item 3).

For each public constructor hypothesis draws valid keyword arguments, then
replaces one argument by an out-of-range, NaN, infinite, wrong-type or None
value. The constructor (or, for checks that need the grid, the run) must
raise a ``ValueError`` -- a ``shallow.ParameterError`` whose ``parameter``
names the argument. Valid draws must construct and run.

Missing arguments are Python's own ``TypeError`` naming the argument (tested
once per constructor). Inputs that escaped the validation once are
regression tests at the end (they raise ParameterError now).
"""
import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from shallow import (CellValues, Column, CoulombFriction, EarthPressure, ExternalSource, Grid,
                     Numerics, ParameterError, Profile, Rain, Scene, Step, Uniform, run)
from shallow.problems import column_scene, dambreak_scene, scene_from_point

from .counts import count

FUZZ = settings(max_examples=80, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow])

NAN, INF = float("nan"), float("inf")
NOT_A_NUMBER = [NAN, INF, -INF, "abc", None, [1.0], {}, object(), True, 1j]
NEG = [-1.0, -1e-300, -INF]
NONPOS = [0.0, -0.0] + NEG
NOT_AN_INT = [1.5, NAN, INF, "100", None, [100], True, 10.000001]

# for each entry point: valid kwargs strategy, {argument: invalid values},
# aliases (the name the error uses for an argument, when different)
def floats(lo, hi):
    return st.floats(lo, hi, allow_nan=False)


ENTRIES = {
    "Grid": (
        st.fixed_dictionaries({"geometry": st.sampled_from(["planar", "axisymmetric"]),
                               "length": floats(0.5, 50), "cells": st.integers(10, 400)}),
        {"geometry": ["spherical", "", None, 0, "PLANAR"],
         "length": NONPOS + NOT_A_NUMBER, "cells": [9, 0, -5] + NOT_AN_INT,
         "origin": NOT_A_NUMBER}, {}),
    "Numerics": (
        st.fixed_dictionaries({"solver": st.sampled_from(["roe", "hlle", "roe-nofix"]),
                               "cfl": floats(0.05, 1.0)}),
        dict({"solver": ["godunov", "", None, 0, "ROE"],
              # cfl=None means "the default for the order" (numerics.py)
              "cfl": [1.0000001, 2.0] + NONPOS + [v for v in NOT_A_NUMBER if v is not None],
         "dt": NONPOS + [NAN, INF, "x", [1e-3]], "dry_tolerance": NONPOS + [NAN, INF, "x"],
         "sample_every": NONPOS + [NAN, INF, "x"], "max_steps": [0, -1] + NOT_AN_INT,
         "stop_at_rest": ["yes", 1, None, 0.0]},
             # order / limiter arrived with MUSCL (being written): fuzz them when present
             **({"order": [0, 3, -1, "1", None, True, 1.5], "limiter": ["nope", "", None, 3]}
                if "order" in {f.name for f in dataclasses.fields(Numerics)} else {})), {}),
    "EarthPressure": (st.fixed_dictionaries({"K": floats(0.1, 5)}),
                      {"K": NONPOS + NOT_A_NUMBER}, {}),
    "CoulombFriction": (st.fixed_dictionaries({"mu": floats(0, 2)}),
                        {"mu": NEG + NOT_A_NUMBER}, {}),
    "Rain": (st.fixed_dictionaries({"radius": floats(0.1, 3), "fall_height": floats(0, 50)}),
             {"radius": NONPOS + NOT_A_NUMBER, "fall_height": NEG + NOT_A_NUMBER}, {}),
    "Uniform": (st.fixed_dictionaries({"h": floats(0, 3), "u": floats(-2, 2)}),
                {"h": NEG + NOT_A_NUMBER, "u": NOT_A_NUMBER}, {}),
    "Step": (st.fixed_dictionaries({"at": floats(0.5, 2.5), "h_left": floats(0, 2),
                                    "h_right": floats(0, 2)}),
             {"at": NOT_A_NUMBER + [-1.0, 3.0, 10.0], "h_left": NEG + NOT_A_NUMBER,
              "h_right": NEG + NOT_A_NUMBER, "u_left": NOT_A_NUMBER, "u_right": NOT_A_NUMBER},
             {"at": "dam_at"}),
    "Column": (st.fixed_dictionaries({"radius": floats(0.2, 2.5), "height": floats(0, 3)}),
               {"radius": NONPOS + NOT_A_NUMBER + [3.0, 10.0], "height": NEG + NOT_A_NUMBER,
                "base": NEG + NOT_A_NUMBER}, {"radius": ("radius", "length")}),
    "CellValues": (st.fixed_dictionaries({"h": st.lists(floats(0, 2), min_size=30, max_size=30)}),
                   {"h": [[1.0, NAN] + [1.0] * 28, [1.0, -1.0] + [1.0] * 28, [[1.0] * 30],
                          [1.0] * 29, [INF] * 30, None, 3.0],
                    "hu": [[NAN] * 30, [0.0] * 29, [INF] * 30, [[0.0] * 30]]}, {}),
    "column_scene": (
        st.fixed_dictionaries({"aspect": floats(0.5, 12), "geometry": st.sampled_from(
            ["planar", "axisymmetric"]), "mu": floats(0.3, 1.0), "cells": st.integers(20, 150),
            "K": floats(0.5, 2), "h_i": floats(0.01, 0.4), "eps": st.sampled_from([0, 1e-7])}),
        {"aspect": NONPOS + NOT_A_NUMBER + [1e-3], "geometry": ["spherical", None, 3],
         "mu": NEG + NOT_A_NUMBER, "K": NONPOS + NOT_A_NUMBER, "h_i": NONPOS + NOT_A_NUMBER + [20.0],
         "eps": NEG + [NAN, INF, -INF, 1j], "cells": [5, 0] + NOT_AN_INT,
         "length": NONPOS + [v for v in NOT_A_NUMBER if v is not None] + [0.5, 1.0, 1.05], "t_end": NONPOS + NOT_A_NUMBER,
         "r0": NONPOS + NOT_A_NUMBER, "g": NONPOS + NOT_A_NUMBER,
         "front_threshold": NONPOS + [NAN, INF, -INF, 1j]},   # other types: tested below
        {"aspect": ("aspect", "h_i"), "length": ("length",)}),
    "dambreak_scene": (
        st.fixed_dictionaries({"h_left": floats(0.1, 2), "h_right": st.sampled_from([0.0, 0.1]),
                               "dam_at": floats(5, 20), "cells": st.integers(20, 200),
                               "t_end": floats(0.05, 1), "geometry": st.sampled_from(
                                   ["planar", "axisymmetric"])}),
        {"h_left": NEG + NOT_A_NUMBER, "h_right": NEG + NOT_A_NUMBER,
         "dam_at": NOT_A_NUMBER + [-5.0, 0.0, 40.0, 100.0], "length": NONPOS + NOT_A_NUMBER,
         "cells": [3] + NOT_AN_INT, "geometry": ["cone", None], "t_end": NONPOS + NOT_A_NUMBER,
         "mu": NEG + [NAN, INF, "x", [1]], "K": NONPOS + NOT_A_NUMBER, "eps": NEG + NOT_A_NUMBER,
         "g": NONPOS + NOT_A_NUMBER, "right": ["symmetry", "left", None, 1],
         "left": ["nowhere", None]},
        {"dam_at": ("dam_at",)}),
}

# unhashable choices are drawn apart (test_unhashable_choice_is_a_parameter_error)
def _unhashable(v):
    return isinstance(v, (list, dict))


def build(entry, kwargs):
    """Construct the entry point and, where validation needs the grid, use it."""
    grid = Grid("planar", 3.0, 30)
    if entry == "Grid":
        g = Grid(**kwargs)
        return g.edges, g.volume
    if entry == "Numerics":
        return Numerics(**kwargs)
    if entry in ("EarthPressure", "CoulombFriction", "Rain"):
        return globals()[entry](**kwargs)
    if entry in ("Uniform", "Step", "Column", "CellValues"):
        state = globals()[entry](**kwargs)
        return state.cell_averages(grid)       # checks that need the grid
    if entry == "column_scene":      # the flat parameters of a sweep point
        scene = scene_from_point(kwargs)
        return scene.initial_state(), run(scene)
    if entry == "dambreak_scene":
        scene = dambreak_from_flat(kwargs)
        return scene.initial_state()


def dambreak_from_flat(kwargs):
    """dambreak_scene from flat scalars: the Step's and the friction's fields drawn apart."""
    kwargs = dict(kwargs)
    step = Step(at=kwargs.pop("dam_at", 20.0), h_left=kwargs.pop("h_left", 1.0),
                h_right=kwargs.pop("h_right", 0.0))
    friction = CoulombFriction(kwargs.pop("mu")) if "mu" in kwargs else None
    return dambreak_scene(step, friction=friction, **kwargs)


def names_for(entry, arg):
    alias = ENTRIES[entry][2].get(arg, arg)
    return (alias,) if isinstance(alias, str) else alias


@st.composite
def broken(draw, entry):
    valid, bad, _ = ENTRIES[entry]
    kwargs = draw(valid)
    arg = draw(st.sampled_from(sorted(bad)))
    values = bad[arg]
    if entry in ("Grid", "Numerics", "column_scene", "dambreak_scene") and arg in (
            "geometry", "solver"):
        values = [v for v in values if not _unhashable(v)]     # tested apart, below
    value = draw(st.sampled_from(values))
    if entry == "column_scene" and arg == "h_i" and value == 20.0:
        kwargs["aspect"] = 3.0
    kwargs[arg] = value
    return kwargs, arg


@pytest.mark.parametrize("entry", sorted(ENTRIES))
def test_valid_arguments_construct(entry):
    valid = ENTRIES[entry][0]

    @FUZZ
    @given(valid)
    def inner(kwargs):
        count(f"{entry} (api)", True)
        build(entry, kwargs)
    inner()


@pytest.mark.parametrize("entry", sorted(ENTRIES))
def test_invalid_argument_raises_parameter_error_naming_it(entry):
    @FUZZ
    @given(broken(entry))
    def inner(case):
        kwargs, arg = case
        count(f"{entry} (api)", False)
        with pytest.raises(ValueError) as info:
            build(entry, kwargs)
        e = info.value
        assert isinstance(e, ParameterError), f"{entry}({arg}={kwargs[arg]!r}): bare {e!r}"
        assert e.parameter in names_for(entry, arg), \
            f"{entry}({arg}={kwargs[arg]!r}) names {e.parameter!r}: {e}"
        assert str(e).startswith(e.parameter) and "\n" not in str(e)
    inner()


def test_scene_invalid_arguments():
    """Scene: each bad argument raises ParameterError naming it."""
    grid = Grid("planar", 3.0, 30)
    ok = dict(grid=grid, initial=Uniform(1.0), effects=(EarthPressure(),))
    bad = {
        "grid": [None, "planar", (3.0, 30)],
        "initial": [None, 1.0, (1.0,) * 30, EarthPressure()],
        "effects": [None, 3, (EarthPressure(), EarthPressure()), (CoulombFriction(),), ("K",),
                    (EarthPressure(), Uniform(1.0))],
        "t_end": NONPOS + NOT_A_NUMBER, "eps": NEG + NOT_A_NUMBER, "g": NONPOS + NOT_A_NUMBER,
        "front_threshold": NONPOS + NOT_A_NUMBER,
        "left": ["x", None, 0, ["symmetry"]], "right": ["symmetry", None, "x"],
        "contain_front": ["yes", 1.5, [True]],
    }
    n = 0
    for arg, values in bad.items():
        for v in values:
            kwargs = dict(ok, **{arg: v})
            with pytest.raises(ParameterError) as info:
                Scene(**kwargs)
            assert info.value.parameter == arg, (arg, v, str(info.value))
            n += 1
            count("Scene (api)", False)
    # an axisymmetric grid from r = 0 needs the axis (a rain wider than the
    # domain is allowed since commit 7414a05: rain over the whole domain)
    with pytest.raises(ParameterError, match="^left"):
        Scene(**dict(ok, grid=Grid("axisymmetric", 3.0, 30), left="wall"))
    count("Scene (api)", False)
    for kwargs in (ok, dict(ok, left="open", right="open"), dict(ok, eps=0.0, t_end=0.01)):
        run(Scene(**kwargs), Numerics(max_steps=5))
        count("Scene (api)", True)


def test_external_source_needs_a_callable():
    for v in (None, 3.0, "f"):
        with pytest.raises(ParameterError, match="^func"):
            ExternalSource(v)
        count("ExternalSource (api)", False)
    ExternalSource(lambda r, t: (0 * r, 0 * r))
    count("ExternalSource (api)", True)


@pytest.mark.parametrize("ctor,missing", [
    (lambda: Grid("planar", 3.0), "cells"), (lambda: Grid(length=3.0, cells=10), "geometry"),
    (lambda: Rain(1.0), "fall_height"), (lambda: Step(at=1.0, h_left=1.0), "h_right"),
    (lambda: Column(height=1.0), "radius"), (lambda: Scene(grid=Grid("planar", 3, 10)), "initial"),
    (lambda: Uniform(), "h"), (lambda: CellValues(), "h"),
])
def test_missing_arguments_name_them(ctor, missing):
    count("missing arguments (api)", False)
    with pytest.raises(TypeError, match=missing):
        ctor()


# -- escapes the fuzzing once found (fixed; regression tests) -----------------
@pytest.mark.parametrize("ctor", [lambda: Grid(["planar"], 3.0, 30),
                                  lambda: Numerics(solver=["roe"]),
                                  lambda: column_scene(geometry={"planar": 1}, cells=50)],
                         ids=["Grid.geometry", "Numerics.solver", "column_scene.geometry"])
def test_unhashable_choice_is_a_parameter_error(ctor):
    with pytest.raises(ParameterError):
        ctor()


@pytest.mark.parametrize("kwargs", [{"h": "abc"}, {"h": (1.0, 2.0), "hu": "ab"},
                                    {"h": (1.0, "x")}], ids=["h-str", "hu-str", "h-item"])
def test_cellvalues_strings_name_the_parameter(kwargs):
    with pytest.raises(ParameterError):
        CellValues(**kwargs)


def test_profile_needs_a_callable():
    with pytest.raises(ParameterError):
        Profile(3)


def test_column_scene_rain_must_be_bool():
    with pytest.raises(ParameterError):
        column_scene(rain="no", cells=50)


def test_absurd_cells_is_a_parameter_error():
    with pytest.raises(ParameterError):
        Grid("planar", 3.0, 10 ** 13).edges


@pytest.mark.parametrize("arg", ["eps", "front_threshold"])
@pytest.mark.parametrize("value", ["abc", None, [1e-7], True], ids=["str", "None", "list", "True"])
def test_column_scene_eps_threshold_wrong_type(arg, value):
    with pytest.raises(ParameterError) as info:
        scene_from_point(dict(cells=50, **{arg: value}))
    assert info.value.parameter == arg
