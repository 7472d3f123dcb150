"""Snapshot files: round trip, sidecar, damaged files raise ValueError naming the file."""

import json
import os

import numpy as np
import pytest

from grains.snapshots import FORMAT_VERSION, FrameWriter, load_run, sidecar_path, write_run


def _write(tmp_path, n=4, n_grains=6, vdtype="float16"):
    rng = np.random.default_rng(0)
    writer = FrameWriter(str(tmp_path), n_grains, vdtype)
    frames = [rng.normal(size=(4, n_grains)) for _ in range(n)]
    for f in frames:
        writer.append(*f)
    writer.flush()
    out = tmp_path / "run.npz"
    series = {"times": np.arange(n) * 0.5, "front_t": np.arange(n) * 0.5,
              "front": np.linspace(0, 1, n), "front_thick": np.linspace(0, 0.8, n)}
    write_run(out, {k: writer.read(k) for k in ("x", "y", "vx", "vy")},
              np.full(n_grains, 0.5), series, {"runout": 1.0})
    writer.close()
    return out, frames


def test_round_trip(tmp_path):
    out, frames = _write(tmp_path)
    run = load_run(out)
    assert run.meta["format_version"] == FORMAT_VERSION and run.meta["runout"] == 1.0
    assert run.x.dtype == np.float32 and run.vx.dtype == np.float16
    assert np.allclose(run.x[2], frames[2][0], atol=1e-6)
    assert np.allclose(run.vy[3], frames[3][3], atol=2e-3)
    snap = run.snapshot(-1)
    assert snap.t == 1.5 and np.array_equal(snap.radius, run.radius)
    assert run.front.r[-1] == 1.0 and len(run) == 4
    assert load_run(sidecar_path(out)).meta == run.meta


def test_writer_resumes_by_truncating_to_the_checkpointed_frames(tmp_path):
    w = FrameWriter(str(tmp_path), 3, "float32")
    for k in range(5):
        w.append(*(np.full((4, 3), k)))
    w.close()
    w = FrameWriter(str(tmp_path), 3, "float32", frames=2)
    w.append(*(np.full((4, 3), 9)))
    assert w.read("x")[:, 0].tolist() == [0, 1, 9]
    w.close()


def test_unpickling_a_writer_does_not_touch_its_files(tmp_path):
    # A checkpoint inspected from another process must not truncate the live
    # run's frame files (that once zeroed frames of a running run).
    import pickle

    w = FrameWriter(str(tmp_path), 3, "float32")
    w.append(*(np.ones((4, 3))))
    w.flush()
    blob = pickle.dumps(w)
    w.append(*(np.full((4, 3), 2.0)))
    w.flush()
    size = os.path.getsize(tmp_path / "x.raw")
    pickle.loads(blob)
    assert os.path.getsize(tmp_path / "x.raw") == size
    w.append(*(np.full((4, 3), 3.0)))
    assert w.read("x")[:, 0].tolist() == [1, 2, 3]
    w.close()


def test_truncated_file_raises_naming_it(tmp_path):
    out, _ = _write(tmp_path)
    blob = out.read_bytes()
    out.write_bytes(blob[: len(blob) // 2])
    with pytest.raises(ValueError, match="run.npz"):
        load_run(out)


def test_corrupted_or_missing_sidecar_raises(tmp_path):
    out, _ = _write(tmp_path)
    side = sidecar_path(out)
    with open(side, "w") as fh:
        fh.write("{not json")
    with pytest.raises(ValueError, match="run.json"):
        load_run(out)
    os.remove(side)
    with pytest.raises(ValueError, match="run.json"):
        load_run(out)


def test_consistent_checksum_but_wrong_shapes_raise(tmp_path):
    out, _ = _write(tmp_path)
    import hashlib
    import zipfile

    bad = tmp_path / "bad.npz"
    with zipfile.ZipFile(out) as src, zipfile.ZipFile(bad, "w") as dst:
        for item in src.namelist():
            data = src.read(item)
            if item == "radius.npy":
                import io
                buf = io.BytesIO()
                np.save(buf, np.zeros(2, np.float32))
                data = buf.getvalue()
            dst.writestr(item, data)
    meta = json.loads(open(sidecar_path(out)).read())
    meta["npz_sha256"] = hashlib.sha256(bad.read_bytes()).hexdigest()
    with open(sidecar_path(bad), "w") as fh:
        json.dump(meta, fh)
    with pytest.raises(ValueError, match="bad.npz"):
        load_run(bad)


def test_frame_writer_refuses_a_frame_of_another_size(tmp_path):
    from grains.snapshots import FrameWriter

    w = FrameWriter(str(tmp_path), 3, "float32")
    w.append(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match="writer holds 3"):
        w.append(np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(4))
