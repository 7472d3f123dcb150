"""benchmarks/grains_speed.py on a tiny column: its bare stepping pickles in linear time."""

import pickle

import pytest

from grains.params import RunParams

from .conftest import load_benchmark


@pytest.fixture(scope="module")
def speed():
    return load_benchmark("grains_speed")


def test_bare_stepping_copies_are_pymunks_own_pickle(speed, monkeypatch):
    scene = speed.collapse_start(RunParams(aspect=2.0, width=10.0))
    assert speed.dumps(scene) == pickle.dumps(scene, protocol=pickle.HIGHEST_PROTOCOL)
    calls = []
    monkeypatch.setattr(speed, "dumps", lambda s: calls.append(1) or pickle.dumps(s))
    times = speed.bare_stepping(scene, 0.02, 3, ("tree", "hash", "threads"), repeats=1)
    assert set(times) == {"tree", "hash", "threads"} and all(t > 0 for t in times.values())
    assert len(calls) == 2   # one plain, one threaded scene, never pymunk's quadratic pickle
