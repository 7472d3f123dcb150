"""sha256 manifests detect changed, missing and unlisted files."""

import pytest

from grains.manifest import verify_manifest, write_manifest


def test_write_verify_and_tamper(tmp_path):
    (tmp_path / "a.csv").write_text("x\n1\n")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b.json").write_text("{}")
    write_manifest(tmp_path)
    assert set(verify_manifest(tmp_path)) == {"a.csv", "sub/b.json"}
    (tmp_path / "a.csv").write_text("x\n2\n")
    with pytest.raises(ValueError, match="a.csv"):
        verify_manifest(tmp_path)
    write_manifest(tmp_path)
    (tmp_path / "c.txt").write_text("new")
    with pytest.raises(ValueError, match="c.txt"):
        verify_manifest(tmp_path)
    (tmp_path / "c.txt").unlink()
    (tmp_path / "sub" / "b.json").unlink()
    with pytest.raises(ValueError, match="missing"):
        verify_manifest(tmp_path)
