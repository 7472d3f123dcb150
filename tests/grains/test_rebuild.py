"""Rebuilds (``RunParams.rebuild_steps``): a run that goes on from a fresh space restored
from its own checkpoint bytes every N steps, and checkpoints only there, resumes
exactly as it would have gone on."""

import json
import os
import pickle
import signal

import numpy as np
import pytest

from grains import status
from grains.checkpoint import CHECKPOINT_NAME, load_checkpoint
from grains.params import RunParams
from grains.runner import FAULT_KILL_ENV, run, work_dir
from grains.snapshots import load_run

from .test_checkpoint import _cli

#: Not a multiple of the 50-step settle checks nor of the monitor interval's steps:
#: rebuilds fall where the step count first reaches the next multiple.
REBUILD_STEPS = 97
RUN_ARGS = ["run", "--aspect", "3", "--width", "10", "--seed", "0", "--no-progress", "--json",
            "--rebuild-steps", str(REBUILD_STEPS)]


def test_killed_and_resumed_rebuilding_run_is_the_uninterrupted_one_bit_for_bit(
        tmp_path, monkeypatch):
    monkeypatch.delenv(FAULT_KILL_ENV, raising=False)
    params = RunParams(aspect=3.0, width=10.0, rebuild_steps=REBUILD_STEPS)
    full = tmp_path / "full.npz"
    full_meta = run(params, out=full)       # in this process, checkpoints at the policy's pace
    assert full_meta["rebuilds"] >= full_meta["steps_total"] // (2 * REBUILD_STEPS)
    killed = tmp_path / "killed.npz"
    kill_after_t0 = 0.5 * full_meta["duration_99"]
    res = _cli(*RUN_ARGS, "--checkpoint-every", "0", "--out", str(killed),
               env={FAULT_KILL_ENV: repr(kill_after_t0)})
    assert res.returncode == -signal.SIGKILL, (res.returncode, res.stderr)
    state = load_checkpoint(os.path.join(work_dir(killed), CHECKPOINT_NAME))
    assert state.phase == "collapse" and state.collapse.times[-1] >= kill_after_t0
    assert state.rebuilt_at_steps == state.scene.steps_total   # checkpointed at a rebuild
    row = status.run_status(killed)
    assert (row["rebuild_steps"], row["rebuilds"]) == (REBUILD_STEPS, state.rebuilds)
    assert state.rebuilds > 0
    assert f"rebuilt {state.rebuilds} times" in status.to_lines([row])[0]
    res = _cli(*RUN_ARGS, "--out", str(killed), "--resume")
    assert res.returncode == 0, res.stderr
    meta = json.loads(killed.with_suffix(".json").read_text())
    assert meta["resumed"] == 1 and meta["rebuilds"] == full_meta["rebuilds"]
    a, b = load_run(full), load_run(killed)
    for name in ("x", "y", "vx", "vy"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert np.array_equal(a.front.t, b.front.t) and np.array_equal(a.front.r, b.front.r)
    for key in ("runout", "duration_99", "final_height", "steps_total"):
        assert meta[key] == full_meta[key], key


def test_no_rebuild_by_default_and_stored_parameters_read_as_never():
    assert RunParams(aspect=4).rebuild_steps == 0
    stored = {k: v for k, v in RunParams(aspect=4).to_dict().items() if k != "rebuild_steps"}
    assert RunParams.from_dict(stored).rebuild_steps == 0
    # a checkpoint pickled before the field existed resumes as it ran: without rebuilds
    p = RunParams(aspect=4, rebuild_steps=5)
    reduced = p.__reduce_ex__(2)
    state = {k: v for k, v in reduced[2].items() if k != "rebuild_steps"}
    old = reduced[0](*reduced[1])
    old.__setstate__(state)
    assert old.rebuild_steps == 0 and old == RunParams(aspect=4)
    assert pickle.loads(pickle.dumps(p)) == p


@pytest.mark.parametrize("value", [-1, 2.5, True])
def test_bad_rebuild_steps_name_the_field(value):
    with pytest.raises(ValueError, match="rebuild_steps"):
        RunParams(aspect=4, rebuild_steps=value)


@pytest.mark.parametrize("value", ["-3", "x"])
def test_bad_rebuild_steps_on_the_command_line_is_one_line_and_exit_2(value):
    res = _cli("run", "--aspect", "3", "--width", "10", "--rebuild-steps", value)
    assert res.returncode == 2 and res.stderr.count("\n") == 1, res.stderr
    assert "rebuild" in res.stderr
