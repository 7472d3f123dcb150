"""Unstable runs are detected and stopped; nothing is written."""

import os

import numpy as np
import pytest

from grains.errors import InstabilityError
from grains.params import RunParams
from grains.runner import run, work_dir
from grains.stability import check_stability


def _ok():
    n = 5
    return dict(x=np.zeros(n), y=np.full(n, 0.5), vx=np.zeros(n), vy=np.zeros(n),
                radius=np.full(n, 0.5), energy=1.0, initial_energy=1.0, x_limit=10.0)


def test_physical_state_passes():
    check_stability(**_ok())


@pytest.mark.parametrize("change,match", [
    ({"y": np.array([0.5, 0.5, 0.1, 0.5, 0.5])}, "below the floor"),
    ({"x": np.array([0, 0, 0, 0, 11.0])}, "escaped"),
    ({"vx": np.array([0, 0, np.nan, 0, 0])}, "non-finite"),
    ({"vy": np.array([0, 0, 0, 0, 1e3])}, "faster"),
    ({"energy": 1.05}, "energy grew"),
])
def test_unphysical_states_raise(change, match):
    with pytest.raises(InstabilityError, match=match):
        check_stability(**dict(_ok(), **change))


def test_too_large_dt_is_detected_and_nothing_written(tmp_path):
    params = RunParams(aspect=2.0, width=10.0)
    object.__setattr__(params, "dt", 0.3)  # bypass validation to force a blow-up
    out = tmp_path / "unstable.npz"
    with pytest.raises(InstabilityError):
        run(params, out=out)
    assert os.listdir(tmp_path) == []
    assert not os.path.exists(work_dir(out))
