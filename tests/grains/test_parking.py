"""Parking: an unfinished run packed into one committable file and resumed from it."""

import json
import os
import shutil
import signal
import tarfile

import numpy as np
import pytest

from grains import parking
from grains.checkpoint import CHECKPOINT_NAME
from grains.manifest import verify_manifest, write_manifest
from grains.runner import FAULT_KILL_ENV, work_dir
from grains.snapshots import load_run

from .test_checkpoint import KILL_ARGS, RUN_ARGS, _cli


def _work(tmp_path, name="a.npz"):
    out = tmp_path / name
    wd = work_dir(out)
    os.makedirs(wd)
    with open(os.path.join(wd, CHECKPOINT_NAME), "wb") as fh:
        fh.write(b"checkpoint bytes")
    with open(os.path.join(wd, "x.raw"), "wb") as fh:
        fh.write(bytes(range(256)) * 4)
    return out, wd


def _contents(wd):
    return {n: open(os.path.join(wd, n), "rb").read() for n in sorted(os.listdir(wd))}


def test_park_and_unpark_restore_the_work_directory_byte_for_byte(tmp_path):
    out, wd = _work(tmp_path)
    before = _contents(wd)
    info = parking.park_run(out)
    assert info["parked"] == parking.parked_path(out) and os.path.getsize(info["parked"]) > 0
    first = open(info["parked"], "rb").read()
    parking.park_run(out)
    assert open(info["parked"], "rb").read() == first      # no time in the archive
    with tarfile.open(info["parked"]) as tar:
        assert tar.getnames()[0] == CHECKPOINT_NAME        # the checkpoint first
    shutil.rmtree(wd)
    assert parking.unpark_run(out) is True
    assert _contents(wd) == before
    assert os.path.exists(info["parked"])                   # kept until the run finishes
    assert parking.unpark_run(out) is False                 # a checkpoint is there: untouched
    parking.discard_parked(out)
    assert not os.path.exists(info["parked"])


def test_park_needs_a_checkpoint(tmp_path):
    out, wd = _work(tmp_path)
    os.remove(os.path.join(wd, CHECKPOINT_NAME))
    with pytest.raises(ValueError, match="no checkpoint"):
        parking.park_run(out)
    assert parking.park(tmp_path) == []


def test_park_finds_every_unfinished_run_below_a_directory(tmp_path):
    (tmp_path / "s").mkdir()
    a, _ = _work(tmp_path, "a.npz")
    b, _ = _work(tmp_path / "s", "b.npz")
    assert [p["run"] for p in parking.park(tmp_path)] == [str(a), str(b)]
    with pytest.raises(ValueError, match="does not exist"):
        parking.park(tmp_path / "missing")


@pytest.mark.parametrize("member", ["../evil", "sub/x.raw"])
def test_an_archive_with_paths_is_refused(tmp_path, member):
    out = tmp_path / "a.npz"
    with tarfile.open(parking.parked_path(out), "w:gz") as tar:
        for name in (CHECKPOINT_NAME, member):
            path = tmp_path / "payload"
            path.write_bytes(b"x")
            tar.add(path, arcname=name)
    with pytest.raises(ValueError, match="not a parked run"):
        parking.unpark_run(out)
    assert not (tmp_path / "evil").exists()


def test_a_truncated_archive_is_one_clear_error(tmp_path):
    out, wd = _work(tmp_path)
    parking.park_run(out)
    shutil.rmtree(wd)
    target = parking.parked_path(out)
    blob = open(target, "rb").read()
    open(target, "wb").write(blob[: len(blob) // 2])
    with pytest.raises(ValueError, match="cannot restore"):
        parking.unpark_run(out)


def test_parked_files_stay_out_of_the_manifest(tmp_path):
    (tmp_path / "r.csv").write_text("a\n")
    out, _ = _work(tmp_path)
    parking.park_run(out)
    write_manifest(tmp_path)
    assert set(verify_manifest(tmp_path)) == {"r.csv"}


def test_a_parked_run_resumes_as_its_work_directory_would(tmp_path):
    """Kill a run at a checkpoint, park it, lose the work directory (a fresh clone keeps
    only committed files) and resume: the same run, bit for bit, as resuming from the
    work directory itself; the finished run leaves no parked file behind."""
    killed, kept = tmp_path / "killed.npz", tmp_path / "kept.npz"
    res = _cli(*KILL_ARGS, "--out", str(killed), env={FAULT_KILL_ENV: "0.5"})
    assert res.returncode == -signal.SIGKILL, res.stderr
    res = _cli("park", str(tmp_path), "--json")
    assert res.returncode == 0, res.stderr
    assert [p["run"] for p in json.loads(res.stdout)] == [str(killed)]
    shutil.copytree(work_dir(killed), work_dir(kept))
    shutil.rmtree(work_dir(killed))
    for out in (killed, kept):
        res = _cli(*RUN_ARGS, "--out", str(out), "--resume")
        assert res.returncode == 0, res.stderr
    assert not os.path.exists(parking.parked_path(killed))
    assert not os.path.exists(work_dir(killed))
    a, b = load_run(killed), load_run(kept)
    assert a.meta["resumed"] == b.meta["resumed"] == 1
    assert np.array_equal(a.x[-1], b.x[-1]) and np.array_equal(a.y[-1], b.y[-1])


def test_park_cli_bad_directory_is_one_line():
    res = _cli("park", "/nonexistent-dir")
    assert res.returncode == 2 and res.stderr.count("\n") == 1


def _gzip_park(out, wd):
    """Park ``wd`` as earlier versions did: a gzip tar, the checkpoint first."""
    with tarfile.open(str(out) + ".parked.tar.gz", "w:gz") as tar:
        for name in [CHECKPOINT_NAME] + sorted(n for n in os.listdir(wd) if n != CHECKPOINT_NAME):
            tar.add(os.path.join(wd, name), arcname=name)


def test_a_run_parked_with_gzip_is_still_found_restored_and_replaced(tmp_path):
    # runs parked before the xz format (OUT.npz.parked.tar.gz, committed) must resume
    out, wd = _work(tmp_path)
    before = _contents(wd)
    _gzip_park(out, wd)
    shutil.rmtree(wd)
    assert parking.parked_path(out) == str(out) + ".parked.tar.gz"
    assert parking.parked_runs(tmp_path) == [str(out)]
    assert parking.read_parked_checkpoint(out) == before[CHECKPOINT_NAME]
    assert parking.unpark_run(out) is True and _contents(wd) == before
    info = parking.park_run(out)               # parked again: xz, and the gzip file goes
    assert info["parked"] == str(out) + parking.PARKED_SUFFIX
    assert sorted(os.listdir(tmp_path)) == sorted([os.path.basename(wd),
                                                   os.path.basename(info["parked"])])
    assert not os.path.exists(str(out) + ".parked.tar.gz")
    with open(info["parked"], "rb") as fh:
        assert fh.read(6) == b"\xfd7zXZ\x00"    # the xz magic
    _gzip_park(out, wd)                         # both present: discard removes both
    parking.discard_parked(out)
    assert not any(os.path.exists(str(out) + s) for s in parking.PARKED_SUFFIXES)
