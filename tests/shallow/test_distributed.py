"""Sweeps through Dask: same table as the default sweep, cached points reused,
an interrupted sweep resumes, and the default path needs no dask."""
import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from shallow import Numerics
from shallow.sweep import column_points, point_key, run_sweep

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


def _python(code):
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=600)


def test_default_sweep_works_without_dask(tmp_path):
    """With dask made unimportable, the default sweep runs and --dask fails cleanly."""
    out = tmp_path / "s.csv"
    block = "import sys; sys.modules['dask'] = None; sys.modules['distributed'] = None; "
    p = _python(block + "from shallow.cli import main; raise SystemExit(main(['sweep', "
                f"'--aspects', '2', '--cells', '100', '--out', {str(out)!r}]))")
    assert p.returncode == 0, p.stderr
    assert out.exists()
    p = _python(block + "from shallow.cli import main; raise SystemExit(main(['sweep', "
                f"'--aspects', '2', '--cells', '100', '--dask', '--out', {str(out)!r}]))")
    assert p.returncode == 2
    assert p.stderr.count("\n") == 1 and "dask" in p.stderr and "Traceback" not in p.stderr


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


def test_grain_ensemble_through_dask_matches_the_serial_runner(tmp_path):
    """Two tiny grain runs on a local cluster equal the same runs made serially."""
    pytest.importorskip("distributed")
    from grains import ensemble as ge
    from shallow.distributed import run_grain_ensemble_dask
    table = run_grain_ensemble_dask([1.5], [0, 1], tmp_path / "dask", widths=(10.0,),
                                    workers=2, progress=False)
    serial = ge.run_ensemble([1.5], [0, 1], str(tmp_path / "serial"), widths=(10.0,),
                             workers=1, progress=False)
    serial = pd.DataFrame(serial) if not isinstance(serial, pd.DataFrame) else serial
    assert list(table.seed) == [0, 1]
    for key in ("grains", "runout", "final_height", "duration"):
        assert np.allclose(table[key].to_numpy(float), serial[key].to_numpy(float)), key
