"""RunParams validation: every bad value raises ValueError naming the parameter."""

import dataclasses
import math

import pytest

from grains.params import MIN_WIDTH, PREPARATION_BEFORE_FIELD, PREPARATIONS, RunParams


def test_defaults_are_the_documented_ones():
    p = RunParams(aspect=4)
    assert (p.width, p.dt, p.iterations, p.collision_slop) == (40.0, 0.02, 10, 0.01)
    assert (p.polydispersity, p.snapshot_interval, p.front_gap, p.thick_threshold) == (
        0.2, 0.05, 0.5, 1.5)
    assert not (p.rough_floor or p.sleeping or p.rolling_resistance)
    assert p.r0 == 20.0


@pytest.mark.parametrize("field,value", [
    ("aspect", 0), ("aspect", -1), ("aspect", math.nan), ("aspect", math.inf),
    ("width", MIN_WIDTH - 0.1), ("width", math.nan), ("dt", 0.1), ("dt", 0.0), ("dt", -0.01),
    ("iterations", 0), ("iterations", 2.5), ("seed", -1), ("collision_slop", 0.5),
    ("polydispersity", 0.6), ("snapshot_interval", 0.0), ("velocity_dtype", "float64"),
    ("rolling_resistance", -1.0), ("sleeping", 1), ("max_time", -2.0),
])
def test_bad_values_name_the_parameter(field, value):
    kwargs = {"aspect": 4.0, field: value}
    with pytest.raises(ValueError, match=field):
        RunParams(**kwargs)


def test_dt_bound_follows_smallest_diameter():
    p = RunParams(aspect=4)
    assert p.max_stable_dt == pytest.approx(0.05 * math.sqrt(0.8))
    RunParams(aspect=4, dt=p.max_stable_dt)
    with pytest.raises(ValueError, match="dt"):
        RunParams(aspect=4, dt=p.max_stable_dt * 1.01)


def test_frozen_and_round_trip():
    p = RunParams(aspect=7.7, seed=3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.aspect = 2.0
    assert RunParams.from_dict(p.to_dict()) == p


def test_too_many_grains_is_refused():
    with pytest.raises(ValueError, match="aspect"):
        RunParams(aspect=1e4)


def test_a_stored_dict_without_a_preparation_is_read_as_the_one_before_the_field():
    # old sidecars have no "preparation": they were all the cloud, and stay so even
    # where the default preparation is another (a subclass defaulting to the layers)
    @dataclasses.dataclass(frozen=True)
    class LayeredByDefault(RunParams):
        preparation: str = "layers"

    stored = {k: v for k, v in RunParams(aspect=4).to_dict().items() if k != "preparation"}
    assert PREPARATION_BEFORE_FIELD == "cloud" and PREPARATION_BEFORE_FIELD in PREPARATIONS
    assert LayeredByDefault(aspect=4).preparation == "layers"
    assert LayeredByDefault.from_dict(stored).preparation == PREPARATION_BEFORE_FIELD
    assert LayeredByDefault.from_dict({**stored, "preparation": "layers"}).preparation == "layers"
