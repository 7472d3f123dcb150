"""The collapse phase: walls removed, monitoring and the stop decision."""

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from grains.collapse import (REST_FRACTION, begin_collapse, durations_at, monitor,
                             rest_quantile, steps_per_monitor, summarise)
from grains.runner import run
from grains.snapshots import load_run
from grains.params import RunParams
from grains.prepare import advance_preparation, start_preparation


def _settled(params):
    scene, state = start_preparation(params)
    while not state.settled:
        advance_preparation(scene, state, params)
    return scene


def test_walls_removed_and_monitor_records(tiny_params):
    scene = _settled(tiny_params)
    state = begin_collapse(scene, tiny_params)
    assert scene.walls == [] and scene.time == 0.0
    monitor(scene, state, tiny_params)
    assert state.times == [0.0] and not state.done
    assert state.all_rest == [False]  # at rest before moving does not count
    assert state.front[0] == pytest.approx(tiny_params.r0, abs=0.1)


def test_stop_by_max_time(tiny_params):
    params = dataclasses.replace(tiny_params, max_time=0.5)
    scene = _settled(params)
    state = begin_collapse(scene, params)
    n = steps_per_monitor(params)
    while not state.done:
        scene.step(params.dt, n)
        monitor(scene, state, params)
    assert state.stopped_by == "max_time"
    out = summarise(state, params)
    assert out["duration"] is None and out["stopped_by"] == "max_time"
    assert out["end_time"] == pytest.approx(0.5, abs=0.05)


def test_steps_per_monitor_rounds_to_whole_steps():
    p = RunParams(aspect=4, width=40)  # t0 = sqrt(40) = 6.32: 0.05 t0 = 15.8 steps
    assert steps_per_monitor(p) == 16


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(0, 10, allow_nan=False), min_size=1, max_size=400),
       st.floats(0, 10, allow_nan=False))
def test_rest_quantile_decides_the_99_percent_rule(speeds, threshold):
    speed = np.array(speeds)
    by_rule = (speed < threshold).mean() >= REST_FRACTION
    assert by_rule == (rest_quantile(speed) < threshold)


def test_stop_rule_replayed_from_the_stored_series(tmp_path, tiny_params):
    out = tmp_path / "r.npz"
    meta = run(dataclasses.replace(tiny_params, snapshots=False), out=out)
    front = load_run(out).front
    assert len(front.speed_max) == len(front.speed_99) == len(front.t)
    duration, duration_99 = durations_at(front.t, front.speed_max, front.speed_99,
                                         tiny_params.rest_speed, tiny_params.rest_hold)
    assert meta["stopped_by"] == "rest"
    assert duration == meta["duration"] and duration_99 == meta["duration_99"]
    # a looser rest speed is met no later
    loose = durations_at(front.t, front.speed_max, front.speed_99,
                         2 * tiny_params.rest_speed, tiny_params.rest_hold)
    assert loose[1] <= duration_99
