"""Grain ensembles on Dask: the serial runner's rows, files written by the client,
resume without a cluster, and a lost worker or a failed task leaves no
half-written file and its run is redone."""

import functools
import os
import threading

import pandas as pd
import pytest

distributed = pytest.importorskip("dask.distributed")

from grains import cluster as gc  # noqa: E402
from grains.ensemble import run_ensemble  # noqa: E402
from grains.snapshots import load_run  # noqa: E402

KW = dict(aspects=[1.5, 2.0], seeds=[0], widths=[10.0], progress=False)
#: Columns that differ between two runs of the same parameters.
WALL = ["wall_s"]


def _rows(directory):
    return pd.read_csv(os.path.join(directory, "ensemble.csv")).drop(columns=WALL)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    run_ensemble(out_dir=out, workers=1, **KW)
    return _rows(out)


@pytest.fixture(scope="module")
def scheduler():
    """An existing cluster (two single-threaded worker processes) for the tests to use."""
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        yield cluster.scheduler_address


def _only_whole_runs(directory):
    names = sorted(os.listdir(directory))
    assert not [n for n in names if n.startswith(".") or n.endswith(".partial")], names
    for name in names:
        if name.endswith(".npz"):
            load_run(os.path.join(directory, name))       # verifies the sha256
    return names


def test_local_cluster_ensemble_equals_the_serial_runner(serial, tmp_path):
    rows = gc.run_ensemble_dask(out_dir=tmp_path, workers=2, **KW)
    pd.testing.assert_frame_equal(_rows(tmp_path), serial)
    assert [r["file"] for r in rows] == list(serial["file"])
    assert _only_whole_runs(tmp_path) == ["a1.5_w10_s0.json", "a1.5_w10_s0.npz",
                                          "a2_w10_s0.json", "a2_w10_s0.npz", "ensemble.csv"]


def test_resume_skips_finished_runs_without_a_cluster(scheduler, serial, tmp_path, monkeypatch):
    gc.run_ensemble_dask(out_dir=tmp_path, scheduler=scheduler, **KW)
    stamps = {n: os.stat(tmp_path / n).st_mtime_ns for n in os.listdir(tmp_path)
              if n.endswith(".npz")}

    def no_cluster(*args, **kwargs):
        raise AssertionError("a cluster was used although every run is finished")
    monkeypatch.setattr(gc._cluster, "cluster_client", no_cluster)
    gc.run_ensemble_dask(out_dir=tmp_path, resume=True, **KW)
    assert {n: os.stat(tmp_path / n).st_mtime_ns for n in stamps} == stamps
    pd.testing.assert_frame_equal(_rows(tmp_path), serial)


def _first_attempt_marker(markers, task):
    """True on a task's first attempt (creates its marker), False afterwards."""
    path = os.path.join(markers, os.path.basename(task.out) + ".tried")
    try:
        os.close(os.open(path, os.O_CREAT | os.O_EXCL))
    except FileExistsError:
        return False
    return True


def kill_worker_once(markers, task):
    """On a task's first attempt, kill this worker process 0.1 s into the run (a run
    takes about 0.3 s), or as it returns if the run was faster: nothing arrives."""
    if _first_attempt_marker(markers, task):
        threading.Timer(0.1, os._exit, (1,)).start()
        gc.run_remote(task)
        os._exit(1)
    return gc.run_remote(task)


def raise_once(markers, task):
    if _first_attempt_marker(markers, task):
        raise OSError(28, "No space left on device")
    return gc.run_remote(task)


@pytest.mark.parametrize("fault", [kill_worker_once, raise_once], ids=["worker-killed", "raised"])
def test_a_lost_or_failed_run_is_redone_and_leaves_no_half_file(fault, scheduler, serial,
                                                                 tmp_path):
    markers, out = tmp_path / "markers", tmp_path / "out"
    markers.mkdir()
    tasks = gc.ensemble_tasks(KW["aspects"], KW["seeds"], KW["widths"], str(out))
    out.mkdir()
    gc.run_tasks_dask(tasks, out / "ensemble.csv", scheduler, progress=False,
                      execute=functools.partial(fault, str(markers)))
    assert sorted(os.listdir(markers)) == ["a1.5_w10_s0.npz.tried", "a2_w10_s0.npz.tried"]
    pd.testing.assert_frame_equal(_rows(out), serial)
    _only_whole_runs(out)


def test_a_damaged_transfer_writes_nothing(tmp_path):
    task = gc.ensemble_tasks([2.0], [0], [10.0], str(tmp_path))[0]
    finished = gc.run_remote(task)
    assert os.listdir(tmp_path) == []                   # the worker wrote nothing here
    damaged = gc.Finished(task, finished.npz[:-10], finished.sidecar)
    with pytest.raises(ValueError, match="damaged"):
        gc.store(damaged)
    assert os.listdir(tmp_path) == []
    gc.store(finished)
    assert sorted(os.listdir(tmp_path)) == ["a2_w10_s0.json", "a2_w10_s0.npz"]
