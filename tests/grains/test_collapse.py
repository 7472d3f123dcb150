"""The collapse phase: walls removed, monitoring and the stop decision."""

import dataclasses

import pytest

from grains.collapse import begin_collapse, monitor, steps_per_monitor, summarise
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
