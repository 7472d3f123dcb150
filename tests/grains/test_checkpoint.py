"""Checkpoints: round trip, corruption detected, kill-and-resume."""

import dataclasses
import json
import os
import signal
import subprocess
import sys

import numpy as np
import pytest

from grains.checkpoint import CHECKPOINT_NAME, load_checkpoint, save_checkpoint
from grains.errors import CheckpointError
from grains.params import RunParams
from grains.runner import FAULT_KILL_ENV, run, work_dir
from grains.snapshots import load_run
from pymunk._chipmunk_cffi import lib

from .conftest import REPO, run_cli

RUN_ARGS = ["run", "--aspect", "3", "--width", "10", "--seed", "0", "--no-progress", "--json"]
#: The killed run checkpoints at every monitor time, so the fault hook's kill point is
#: the first monitor time past its threshold, whatever the machine's load.
KILL_ARGS = [*RUN_ARGS, "--checkpoint-every", "0"]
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


def _cli(*args, env=()):
    """Run ``python -m grains ARGS`` with the fault hook unset, then ``env`` added."""
    environ = dict(os.environ, PYTHONPATH=REPO)
    environ.pop(FAULT_KILL_ENV, None)
    environ.update(env)
    return subprocess.run([sys.executable, "-m", "grains", *args], cwd=REPO, env=environ,
                          capture_output=True, text=True, timeout=300)


def _kill_and_resume(out, kill_after_t0):
    """Kill a run (the runner's fault hook) at its first checkpoint past ``kill_after_t0``
    [t0], check what the kill left, resume it; return the checkpoint's collapse time [t0]."""
    killed = _cli(*KILL_ARGS, "--out", str(out), env={FAULT_KILL_ENV: repr(kill_after_t0)})
    assert killed.returncode == -signal.SIGKILL, (killed.returncode, killed.stderr)
    assert not out.exists() and not out.with_suffix(".json").exists()
    state = load_checkpoint(os.path.join(work_dir(out), CHECKPOINT_NAME))  # whole: checksummed
    times = state.collapse.times
    assert state.phase == "collapse" and times[-2] < kill_after_t0 <= times[-1], times[-2:]
    resumed = _cli(*RUN_ARGS, "--out", str(out), "--resume")
    assert resumed.returncode == 0, resumed.stderr
    return times[-1]


def _deposit_spread(path):
    """Median |x| of the final deposit [r0]: how far it spread, insensitive to strays."""
    run_ = load_run(path)
    return float(np.median(np.abs(run_.x[-1]))) / run_.meta["r0_d"]


def test_killed_run_resumes_and_matches_within_seed_scatter(tmp_path, monkeypatch):
    monkeypatch.delenv(FAULT_KILL_ENV, raising=False)  # the in-process seed runs below
    full = tmp_path / "full.npz"
    assert _cli(*RUN_ARGS, "--out", str(full)).returncode == 0  # checkpoints change nothing
    full_meta = json.loads(full.with_suffix(".json").read_text())
    kill_after_t0 = KILL_AFTER_FRACTION * full_meta["duration_99"]
    killed, again = tmp_path / "killed.npz", tmp_path / "again.npz"
    killed_at = _kill_and_resume(killed, kill_after_t0)
    assert _kill_and_resume(again, kill_after_t0) == killed_at
    meta = json.loads(killed.with_suffix(".json").read_text())
    assert meta["resumed"] == 1
    # the same kill point, the same checkpoint: the same resumed run, bit for bit
    run_killed, run_again = load_run(killed), load_run(again)
    assert np.array_equal(run_killed.x[-1], run_again.x[-1])
    assert np.array_equal(run_killed.y[-1], run_again.y[-1])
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
    for path in (killed, again, full):
        run_ = load_run(path)
        assert np.all(np.diff(run_.times) > 0) and np.all(np.diff(run_.front.t) > 0)
        assert np.all(np.any(run_.y > 0, axis=1))  # no zeroed frames


@pytest.mark.parametrize("value", ["0", "-1", "inf", "nan", "soon"])
def test_bad_fault_hook_value_is_one_line_and_exit_2(tmp_path, value):
    out = tmp_path / "r.npz"
    res = _cli(*KILL_ARGS, "--out", str(out), env={FAULT_KILL_ENV: value})
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and res.stderr.startswith(f"error: {FAULT_KILL_ENV}")
    assert not out.exists() and not os.path.exists(work_dir(out))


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


def _restored(payload, pooled):
    """The scene of a pickled scene, restored by pymunk (pooled False) or by loads_checkpoint's
    pooled-arbiter path."""
    import pickle

    from grains import checkpoint

    if not pooled:
        return pickle.loads(payload)
    with checkpoint._pooled_arbiter_unpickling():
        return pickle.loads(payload)


def _settled_scene(tiny_params):
    from grains.prepare import advance_preparation, start_preparation

    scene, state = start_preparation(tiny_params)
    for _ in range(20):  # grains landed and in contact: warm-start impulses to restore
        advance_preparation(scene, state, tiny_params)
    return scene


def test_restore_without_pymunks_arbiters_steps_as_pymunks_restore(tiny_params):
    """The pooled restore (no arbiter rebuilt one malloc at a time) replays pymunk's warm
    start: in a settled packing, where every pickled pair is in touch, 2 and 20 steps
    later the state is pymunk's restore's bit for bit; without that
    replay (no impulses, a cold start) the states part at once. Afterwards no Python callback is left
    on the space, and the space pickles again."""
    import pickle

    import pymunk

    from grains.checkpoint import dumps

    scene = _settled_scene(tiny_params)
    payload = dumps(scene)
    saved = [v for k, v in scene.space.__getstate__()["special"] if k == "arbiters"][0]
    assert sum(c["jnAcc"] != 0 for d in saved for c in d["contacts"]) > 10

    def state_after(restored, steps):
        restored.step(tiny_params.dt, steps)
        return np.array(restored.state_arrays()[:4])

    for steps, tol in ((2, 0.0), (20, 0.0)):
        ours = _restored(payload, pooled=True)
        want = state_after(_restored(payload, pooled=False), steps)
        got = state_after(ours, steps)
        assert np.abs(got - want).max() <= tol, (steps, np.abs(got - want).max())
    handler = ours.space._handlers.get((None, None))
    assert handler is not None and handler.pre_solve is None       # chipmunk's own again
    cold = _restored(payload, pooled=True)
    cold.space.on_collision(None, None, pre_solve=pymunk.empty_callback)
    assert np.abs(state_after(cold, 2) - state_after(_restored(payload, pooled=False), 2)).max() > 1e-6
    again = pickle.loads(dumps(ours))
    assert np.array_equal(np.array(again.state_arrays()), np.array(ours.state_arrays()))


def _flowing_scene(iterations):
    """A collapsing tiny column (aspect 3, 10 d, seed 0) 5 steps after its solver was set
    to ``iterations``: contacts are made and broken, so some pickled pairs are cached but
    out of touch."""
    from grains.collapse import begin_collapse
    from grains.prepare import advance_preparation, start_preparation

    params = RunParams(aspect=3.0, width=10.0)
    scene, prep = start_preparation(params)
    while not prep.settled:
        advance_preparation(scene, prep, params)
    begin_collapse(scene, params)
    scene.step(params.dt, 200)
    scene.space.iterations = iterations
    scene.step(params.dt, 5)
    return scene, params.dt


def test_restore_of_a_flowing_space_steps_as_chipmunk_not_as_pymunks_restore():
    """A pickled pair out of touch at the pickled step (chipmunk's CACHED) that touches
    again is, in chipmunk, a first collision: impulses copied, no warm start. pymunk's
    restore puts it in the step's arbiter list, so it is warm-started with stale
    impulses; the pooled restore does not. With a converged solver (2 000 iterations),
    over 30 successive steps of a collapse, the pooled restore's next step is never
    farther from the uninterrupted space's than pymunk's restore's, and at least 10 times
    nearer at 3 or more of them (6 of 30 when written: 1e-3 to 3e-2 against 0.33-0.74 √(g d)).
    Both part from it at other steps (up to 3 √(g d) on one grain): a contact one space
    makes and the other just misses, after a difference a step earlier; not pymunk's."""
    from grains.checkpoint import dumps

    scene, dt = _flowing_scene(2000)
    ours_off, theirs_off, cached = [], [], 0
    for _ in range(STEPS_CHECKED):
        payload = dumps(scene)
        saved = [v for k, v in scene.space.__getstate__()["special"] if k == "arbiters"][0]
        cached += sum(d["state"] == lib.CP_ARBITER_STATE_CACHED for d in saved)
        ours, theirs = _restored(payload, pooled=True), _restored(payload, pooled=False)
        for s in (scene, ours, theirs):
            s.step(dt, 1)
        want = np.array(scene.state_arrays())
        ours_off.append(np.abs(np.array(ours.state_arrays()) - want).max())
        theirs_off.append(np.abs(np.array(theirs.state_arrays()) - want).max())
    assert cached > 0
    ours_off, theirs_off = np.array(ours_off), np.array(theirs_off)
    assert np.all(ours_off <= theirs_off + 1e-12), (ours_off, theirs_off)
    assert np.count_nonzero(10 * ours_off < theirs_off) >= 3, (ours_off, theirs_off)


#: Successive steps of the collapse restored and compared.
STEPS_CHECKED = 30
