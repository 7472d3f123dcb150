"""Atomic writes: a failed write leaves neither a partial nor a temporary file."""

import os

import pytest

from grains import atomic, snapshots
from grains.runner import run, work_dir


def test_atomic_path_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "f.txt"
    with pytest.raises(RuntimeError):
        with atomic.atomic_path(target) as tmp:
            with open(tmp, "w") as fh:
                fh.write("half")
            raise RuntimeError("boom")
    assert os.listdir(tmp_path) == []
    atomic.write_text(target, "whole")
    assert target.read_text() == "whole"
    assert os.listdir(tmp_path) == ["f.txt"]
    assert oct(target.stat().st_mode & 0o777) == oct(atomic.FILE_MODE)


def test_failed_sidecar_write_removes_the_npz(tmp_path, tiny_params, monkeypatch):
    def fail(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(snapshots, "write_json", fail)
    out = tmp_path / "r.npz"
    with pytest.raises(OSError):
        run(tiny_params, out=out)
    leftovers = [p for p in os.listdir(tmp_path) if not p.endswith(".partial")]
    assert leftovers == []


def test_unwritable_output_is_refused_before_running(tmp_path, tiny_params):
    with pytest.raises(ValueError, match="does not exist"):
        run(tiny_params, out=tmp_path / "missing" / "r.npz")
    with pytest.raises(ValueError, match=".npz"):
        run(tiny_params, out=tmp_path / "r.txt")
    assert os.listdir(tmp_path) == []


def test_successful_run_leaves_only_its_two_files(tmp_path, tiny_params):
    out = tmp_path / "r.npz"
    run(tiny_params, out=out)
    assert sorted(os.listdir(tmp_path)) == ["r.json", "r.npz"]
    assert not os.path.exists(work_dir(out))
