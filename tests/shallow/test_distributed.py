"""Sweeps through Dask: same table as the default sweep, cached points reused,
an interrupted sweep resumes, and its table is the default sweep's file.

(The default sweep without dask: test_sweep_without_dask.py; grain
ensembles on Dask: tests/grains/test_cluster.py.)"""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from shallow import Numerics
from shallow.sweep import column_points, load_sweep, point_key, run_sweep

distributed = pytest.importorskip("dask.distributed")
from shallow import distributed as sd  # noqa: E402

NUMERICS = Numerics()
POINTS = column_points(geometries=("planar", "axisymmetric"), aspects=(2.0, 3.0), cells=(100,))


@pytest.fixture(scope="module")
def dask_table(tmp_path_factory):
    cache = str(tmp_path_factory.mktemp("cache"))
    table = sd.run_sweep_dask(POINTS, NUMERICS, workers=2, cache_dir=cache, progress=False)
    return table, cache


def test_dask_sweep_equals_the_default_sweep(dask_table):
    table, _ = dask_table
    default = run_sweep(POINTS, NUMERICS, workers=1, progress=False)
    assert list(table["aspect"]) == [p["aspect"] for p in POINTS]
    assert list(table["geometry"]) == [p["geometry"] for p in POINTS]
    for col in ("runout", "final_height", "duration", "steps", "mass_error"):
        assert np.array_equal(table[col].to_numpy(), default[col].to_numpy()), col


def test_finished_points_are_reused_without_a_cluster(dask_table, monkeypatch):
    table, cache = dask_table
    assert sd.pending_points(POINTS, NUMERICS, cache) == []

    def no_cluster(*a, **k):
        raise AssertionError("a cluster was started although every point is cached")

    monkeypatch.setattr(sd, "cluster_client", no_cluster)
    again = sd.run_sweep_dask(POINTS, NUMERICS, cache_dir=cache, progress=False)
    assert again.equals(table)


def test_interrupted_sweep_resumes(dask_table, tmp_path):
    table, cache = dask_table
    # an interrupted sweep: one point missing, one corrupted file
    os.unlink(os.path.join(cache, point_key(POINTS[1], NUMERICS) + ".npz"))
    with open(os.path.join(cache, point_key(POINTS[2], NUMERICS) + ".npz"), "wb") as f:
        f.write(b"truncated")
    assert sd.pending_points(POINTS, NUMERICS, cache) == [1, 2]
    out = tmp_path / "sweep.csv"
    resumed = sd.run_sweep_dask(POINTS, NUMERICS, workers=1, cache_dir=cache, out=str(out),
                                progress=False)
    assert sd.pending_points(POINTS, NUMERICS, cache) == []
    assert np.array_equal(resumed["runout"].to_numpy(), table["runout"].to_numpy())
    assert out.exists() and (tmp_path / "sweep.csv.deposits.npz").exists()
    # one writer: the Dask sweep's table is read (checksum verified) like the default one's
    loaded, meta = load_sweep(str(out))
    assert np.array_equal(loaded["runout"].to_numpy(), table["runout"].to_numpy())
    default_out = tmp_path / "default.csv"
    run_sweep(POINTS, NUMERICS, out=str(default_out), cache_dir=cache, progress=False)
    assert set(meta) == set(load_sweep(str(default_out))[1])


def test_cli_dask_sweep_with_cache(tmp_path):
    out, cache = tmp_path / "s.csv", tmp_path / "cache"
    args = ["sweep", "--aspects", "2,3", "--cells", "100", "--dask", "--workers", "1",
            "--cache-dir", str(cache), "--out", str(out), "--json"]
    p = subprocess.run([sys.executable, "-m", "shallow", *args], capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    rows = json.loads(p.stdout)
    assert [r["aspect"] for r in rows] == [2.0, 3.0]
    assert len(os.listdir(cache)) == 2


def test_dask_sweep_of_mu_of_i_points_equals_the_default_sweep(tmp_path):
    """The friction law travels with the point to the workers and into the one writer."""
    from shallow import InertialFriction
    points = column_points(aspects=(2.0,), cells=(80,),
                           frictions=[InertialFriction(0.4, 0.6, 0.3, d) for d in (0.05, 0.1)])
    out = str(tmp_path / "s.csv")
    table = sd.run_sweep_dask(points, NUMERICS, workers=1, cache_dir=str(tmp_path / "cache"),
                              out=out, progress=False)
    default = run_sweep(points, NUMERICS, workers=1, progress=False)
    for col in ("runout", "steps", "grain_size", "mu_2", "friction"):
        assert list(table[col]) == list(default[col]), col
    loaded, _ = load_sweep(out)
    assert list(loaded["grain_size"]) == [0.05, 0.1] and set(loaded["friction"]) == {"inertial"}
