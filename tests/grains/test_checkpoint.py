"""Checkpoints: round trip, corruption detected, kill-and-resume."""

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from grains.checkpoint import CHECKPOINT_NAME, load_checkpoint, save_checkpoint
from grains.errors import CheckpointError
from grains.params import RunParams
from grains.runner import run, work_dir
from grains.snapshots import load_run

from .conftest import REPO, run_cli

KILL_ARGS = ["run", "--aspect", "3", "--width", "10", "--seed", "0",
             "--checkpoint-every", "0", "--no-progress", "--json"]
#: The run is killed at the first checkpoint past this fraction of the uninterrupted
#: run's duration_99 (late enough that the tiny, chaotic column has mostly spread).
KILL_AFTER_FRACTION = 0.5


def test_round_trip_and_corruption(tmp_path):
    path = tmp_path / "c.pkl"
    save_checkpoint(path, {"a": np.arange(3)})
    assert load_checkpoint(path)["a"].tolist() == [0, 1, 2]
    blob = path.read_bytes()
    path.write_bytes(blob[:-5])
    with pytest.raises(CheckpointError, match="checksum"):
        load_checkpoint(path)
    path.write_bytes(b"garbage")
    with pytest.raises(CheckpointError, match=str(path)):
        load_checkpoint(path)


def _kill_during_collapse(out, kill_after_t0):
    env = dict(os.environ, PYTHONPATH=REPO)
    proc = subprocess.Popen([sys.executable, "-m", "grains", *KILL_ARGS, "--out", str(out)],
                            cwd=REPO, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    ckpt = os.path.join(work_dir(out), CHECKPOINT_NAME)
    killed_at = None
    deadline = time.time() + 120
    while proc.poll() is None and time.time() < deadline:
        if os.path.exists(ckpt):
            try:
                state = load_checkpoint(ckpt)
            except CheckpointError:
                state = None
            if (state is not None and state.phase == "collapse"
                    and state.scene.time >= kill_after_t0 * state.collapse.t0):
                proc.send_signal(signal.SIGKILL)
                killed_at = state.scene.time / state.collapse.t0
                break
        time.sleep(0.01)
    proc.wait()
    return proc.returncode, killed_at


def _deposit_spread(path):
    """Median |x| of the final deposit [r0]: how far it spread, insensitive to strays."""
    run_ = load_run(path)
    return float(np.median(np.abs(run_.x[-1]))) / run_.meta["r0_d"]


def test_killed_run_resumes_and_matches_within_seed_scatter(tmp_path):
    full = tmp_path / "full.npz"
    assert run_cli(*KILL_ARGS, "--out", str(full)).returncode == 0
    full_meta = json.loads(full.with_suffix(".json").read_text())
    killed = tmp_path / "killed.npz"
    code, killed_at = _kill_during_collapse(killed,
                                            KILL_AFTER_FRACTION * full_meta["duration_99"])
    assert code == -signal.SIGKILL and killed_at is not None, (code, killed_at)
    assert not killed.exists()
    resumed = run_cli(*KILL_ARGS, "--out", str(killed), "--resume")
    assert resumed.returncode == 0, resumed.stderr
    meta = json.loads(killed.with_suffix(".json").read_text())
    assert meta["resumed"] == 1
    # pymunk does not export its cached contact impulses (warm starting), so the
    # resumed run cannot be bitwise equal to the uninterrupted one; it must agree
    # within the scatter between seeds of the same column.
    params = RunParams(aspect=3.0, width=10.0)
    spreads = [_deposit_spread(full)]
    for seed in range(1, 5):
        out = tmp_path / f"seed{seed}.npz"
        run(dataclasses.replace(params, seed=seed, snapshots=False), out=out)
        spreads.append(_deposit_spread(out))
    scatter = max(spreads) - min(spreads)
    difference = abs(_deposit_spread(killed) - _deposit_spread(full))
    assert difference <= scatter, (difference, spreads, killed_at)
    assert meta["grains"] == full_meta["grains"]
    assert meta["aspect_measured"] == full_meta["aspect_measured"]  # killed after settling
    for path in (killed, full):
        run_ = load_run(path)
        assert np.all(np.diff(run_.times) > 0) and np.all(np.diff(run_.front.t) > 0)
        assert np.all(np.any(run_.y > 0, axis=1))  # no zeroed frames


def test_corrupted_checkpoint_is_one_line_and_exit_2(tmp_path):
    out = tmp_path / "r.npz"
    os.makedirs(work_dir(out))
    with open(os.path.join(work_dir(out), CHECKPOINT_NAME), "wb") as fh:
        fh.write(b"GRAINS-CHECKPOINT-1\n" + b"0" * 64 + b"\nnot a pickle")
    res = run_cli(*KILL_ARGS, "--out", str(out), "--resume")
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and "corrupted checkpoint" in res.stderr
    assert not out.exists() and not out.with_suffix(".json").exists()


def test_checkpoint_with_other_parameters_is_refused(tmp_path):
    params = RunParams(aspect=2.0, width=10.0)
    out = tmp_path / "r.npz"
    state_dir = work_dir(out)
    from grains.runner import _new_state  # a fresh state as a checkpoint
    state = _new_state(params, str(out))
    save_checkpoint(os.path.join(state_dir, CHECKPOINT_NAME), state)
    with pytest.raises(CheckpointError, match="different parameters"):
        run(dataclasses.replace(params, seed=5), out=out, resume=True)


def test_linear_pickling_is_byte_identical_to_pymunks(tiny_params):
    import pickle

    from grains.checkpoint import dumps
    from grains.prepare import advance_preparation, start_preparation

    scene, state = start_preparation(tiny_params)
    for _ in range(5):  # grains in contact: arbiters to serialise
        advance_preparation(scene, state, tiny_params)
    assert dumps(scene) == pickle.dumps(scene, protocol=pickle.HIGHEST_PROTOCOL)
    again = pickle.loads(dumps(scene))
    assert np.array_equal(np.array(again.state_arrays()), np.array(scene.state_arrays()))
