"""Status of unfinished runs: which checkpoint is read, and what is reported from it."""

import json
import os
import shutil
import signal

import pytest

from grains import parking, status
from grains.checkpoint import CHECKPOINT_NAME, load_checkpoint
from grains.collapse import CollapseState
from grains.params import RunParams
from grains.runner import FAULT_KILL_ENV, _new_state, work_dir

from .test_checkpoint import KILL_ARGS, _cli


def _fake_work(out, checkpoint=True):
    os.makedirs(work_dir(out))
    if checkpoint:
        with open(os.path.join(work_dir(out), CHECKPOINT_NAME), "wb") as fh:
            fh.write(b"x")


def test_the_work_directory_is_read_before_the_parked_file_as_resume_does(tmp_path):
    (tmp_path / "s").mkdir()
    both, parked_only, empty = tmp_path / "a.npz", tmp_path / "s" / "b.npz", tmp_path / "c.npz"
    _fake_work(both)
    parking.park_run(both)                      # a parked file and a live checkpoint
    _fake_work(parked_only)
    parking.park_run(parked_only)
    shutil.rmtree(work_dir(parked_only))        # parked only (a fresh clone)
    _fake_work(empty, checkpoint=False)         # a run that has not checkpointed yet
    assert status.unfinished_runs(tmp_path) == [(str(both), status.WORK),
                                                 (str(parked_only), status.PARKED)]
    with pytest.raises(ValueError, match="does not exist"):
        status.unfinished_runs(tmp_path / "missing")


def test_a_preparing_run_reports_its_rain():
    params = RunParams(aspect=3, width=10, seed=0, preparation="layers")
    state = _new_state(params, None)
    row = status._describe("r.npz", status.WORK, None, state)
    pr = row["prepare"]
    assert row["phase"] == "prepare" and row["collapse"] is None
    assert row["grains"] == len(state.scene.radius) > 0
    assert pr["grains_pending"] == params.expected_grains - row["grains"] > 0
    assert pr["scene_time"] == state.scene.time and not pr["settled"]
    assert row["us_per_grain_step"] is None     # no step yet


def test_the_rest_streak_counts_the_trailing_monitors_at_rest():
    params = RunParams(aspect=3, width=10, seed=0)
    state = _new_state(params, None)
    state.phase = "collapse"
    col = CollapseState(r0=params.r0, t0=1.0, initial_energy=1.0)
    col.times = [0.0, 0.05, 0.10, 0.15, 0.20]
    col.all_rest = [True, False, True, True, True]
    col.front = [params.r0, 1.5 * params.r0, 2.0 * params.r0, 2.0 * params.r0, 3.0 * params.r0]
    col.speed_max = [0.0, 0.2, 0.04, 0.03, 0.025]
    state.collapse = col
    c = status._describe("r.npz", status.WORK, None, state)["collapse"]
    assert c["at_rest_for_t0"] == pytest.approx(0.15)
    assert c["runout"] == pytest.approx(2.0)
    assert c["speed_max_over_rest"] == pytest.approx(0.025 / params.rest_speed)
    assert c["time_t0"] == 0.20 and c["stopped_by"] is None


def test_a_killed_run_reads_the_same_from_its_work_directory_and_its_parked_file(tmp_path):
    out = tmp_path / "killed.npz"
    res = _cli(*KILL_ARGS, "--out", str(out), env={FAULT_KILL_ENV: "0.5"})
    assert res.returncode == -signal.SIGKILL, res.stderr
    state = load_checkpoint(os.path.join(work_dir(out), CHECKPOINT_NAME))
    res = _cli("status", str(tmp_path), "--json")
    assert res.returncode == 0, res.stderr
    (live,) = json.loads(res.stdout)
    assert live["source"] == status.WORK and live["phase"] == "collapse"
    assert live["collapse"]["time_t0"] == state.collapse.times[-1] >= 0.5
    assert live["collapse"]["runout"] == pytest.approx(
        (state.collapse.front[-1] - state.collapse.r0) / state.collapse.r0)
    assert live["steps"] == state.scene.steps_total > 0 and live["us_per_grain_step"] > 0
    assert live["checkpoint_written_utc"].endswith("+00:00")
    parking.park_run(out)
    shutil.rmtree(work_dir(out))
    (parked,) = status.status(tmp_path)
    assert parked["source"] == status.PARKED and parked["checkpoint_written_utc"] is None
    same = {k: v for k, v in live.items() if k not in ("source", "checkpoint_written_utc")}
    assert {k: parked[k] for k in same} == same
    text = _cli("status", str(tmp_path))
    assert text.returncode == 0 and "collapse at" in text.stdout and "parked file" in text.stdout


def test_status_cli_bad_input_is_one_line(tmp_path):
    res = _cli("status", "/nonexistent-dir")
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    out = tmp_path / "a.npz"
    _fake_work(out)                                  # a checkpoint that is not one
    res = _cli("status", str(tmp_path))
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    assert "corrupted checkpoint" in res.stderr and "Traceback" not in res.stderr
    empty = tmp_path / "empty"
    empty.mkdir()
    res = _cli("status", str(empty))
    assert res.returncode == 0 and "no unfinished run" in res.stdout


def test_a_run_that_finishes_between_the_listing_and_the_reading_is_left_out(
        tmp_path, monkeypatch):
    gone, live = tmp_path / "gone.npz", tmp_path / "live.npz"
    _fake_work(live)                           # unreadable: a checkpoint of one byte
    monkeypatch.setattr(status, "unfinished_runs",
                        lambda directory: [(str(gone), status.WORK), (str(live), status.WORK)])
    with pytest.raises(ValueError, match="live"):
        status.status(tmp_path)                # a run still there that cannot be read: an error
    shutil.rmtree(work_dir(live))
    assert status.status(tmp_path) == []       # both finished meanwhile: nothing to report
