"""Atomic writes: whole files or none, with the user's umask (not mkstemp's 0600)."""
import os
import stat

import numpy as np
import pandas as pd
import pytest

from infra import files, storage


@pytest.fixture
def umask():
    """Set a umask for the test and restore the old one."""
    old = os.umask(0o022)
    os.umask(old)

    def set_(mask):
        os.umask(mask)
        return mask
    yield set_
    os.umask(old)


def _mode(path):
    return stat.S_IMODE(os.stat(path).st_mode)


@pytest.mark.parametrize("mask, mode", [(0o022, 0o644), (0o002, 0o664), (0o077, 0o600)])
def test_written_files_get_the_umask(tmp_path, umask, mask, mode):
    umask(mask)
    assert files.current_umask() == mask and files.file_mode() == mode
    files.write_text(tmp_path / "a.txt", "x")
    files.write_json(tmp_path / "a.json", {"x": 1})
    files.atomic_write_bytes(tmp_path / "a.bin", b"x")
    storage.save_npz(str(tmp_path / "a.npz"), {"x": np.arange(3)}, {}, "k")
    storage.save_table(str(tmp_path / "t.csv"), pd.DataFrame({"x": [1]}), {}, "k")
    names = sorted(os.listdir(tmp_path))
    assert names == ["a.bin", "a.json", "a.npz", "a.txt", "t.csv", "t.csv.meta.json"]
    assert {n: oct(_mode(tmp_path / n)) for n in names} == {n: oct(mode) for n in names}


def test_umask_022_gives_0644_like_open(tmp_path, umask):
    umask(0o022)
    with open(tmp_path / "plain", "w"):
        pass
    files.write_text(tmp_path / "atomic", "x")
    assert _mode(tmp_path / "atomic") == _mode(tmp_path / "plain") == 0o644


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "f.txt"
    files.write_text(target, "old")
    with pytest.raises(RuntimeError):
        with files.atomic_path(target) as tmp:
            with open(tmp, "w") as fh:
                fh.write("half")
            raise RuntimeError("killed")
    assert target.read_text() == "old"
    assert os.listdir(tmp_path) == ["f.txt"]


def test_checksummed_files_refuse_damage(tmp_path):
    path = str(tmp_path / "a.npz")
    storage.save_npz(path, {"x": np.arange(100.0)}, {"m": 1}, "kind")
    arrays, meta = storage.load_npz(path, "kind")
    assert meta["m"] == 1 and np.array_equal(arrays["x"], np.arange(100.0))
    with pytest.raises(ValueError, match="expected format"):
        storage.load_npz(path, "other")
    table = str(tmp_path / "t.csv")
    storage.save_table(table, pd.DataFrame({"x": [1.5, 2.5]}), {"m": 2}, "kind")
    with open(table, "a") as fh:
        fh.write("3.5\n")
    with pytest.raises(ValueError, match="checksum"):
        storage.load_table(table, "kind")
