"""Sweeps through Dask (dask.distributed): a local cluster, or an existing one.

Optional: needs the ``dask`` extra (``pip install -e '.[dask]'``); nothing
else in the package imports this module, so the default sweep
(:func:`shallow.sweep.run_sweep`, a process pool) works without dask.

* :func:`run_sweep_dask` -- shallow-water column sweeps. Every finished point
  is written to ``cache_dir`` under the hash of its parameters and numerics
  (:func:`shallow.sweep.point_key`, the same files as the default sweep) *by
  the client, as soon as it arrives*, so an interrupted sweep resumes and a
  remote cluster needs no shared file system. Results are gathered into one
  pandas table, in the order of the points.
* :func:`run_grain_ensemble_dask` -- grain ensembles (:mod:`grains.ensemble`)
  on the same cluster; a finished run is its output file (named by its
  parameters), reused with ``resume=True``.

``scheduler=None`` starts a :class:`~dask.distributed.LocalCluster` with
``workers`` single-threaded worker processes (default: all cores);
``scheduler="tcp://host:8786"`` uses an existing cluster. Workers import
``shallow`` (and ``grains``) themselves: install the package there too.
"""
from __future__ import annotations

import contextlib
import json
import os

import pandas as pd

from .errors import ParameterError
from .numerics import Numerics
from .storage import atomic_write_bytes, load_npz, save_npz
from .sweep import CACHE_KIND, _compute_point, point_key


def _dask():
    try:
        from dask import distributed
    except ImportError:
        raise ParameterError("dask", "the Dask sweep needs dask.distributed: "
                             "pip install -e '.[dask]'") from None
    return distributed


@contextlib.contextmanager
def cluster_client(scheduler: str | None = None, workers: int | None = None):
    """A dask Client: on ``scheduler`` if given, else on a new local cluster
    (closed on exit) of ``workers`` single-threaded processes."""
    distributed = _dask()
    if scheduler:
        with distributed.Client(scheduler) as client:
            yield client
        return
    n = workers or os.cpu_count() or 1
    if n < 1:
        raise ParameterError("workers", "must be >= 1")
    with distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            yield client


def compute_point(params: dict, numerics: Numerics):
    """One sweep point on a worker: (row, r, final h). No file access."""
    return _compute_point(params, numerics)


def _cached(path):
    if path and os.path.exists(path):
        try:
            arrays, meta = load_npz(path, CACHE_KIND)
            return meta["row"], arrays["r"], arrays["h"]
        except ValueError:
            os.unlink(path)            # corrupted: recompute
    return None


def pending_points(points, numerics: Numerics, cache_dir: str | None) -> list:
    """Indices of the points that have no valid cached result in ``cache_dir``."""
    if not cache_dir:
        return list(range(len(points)))
    return [i for i, p in enumerate(points)
            if _cached(os.path.join(cache_dir, point_key(p, numerics) + ".npz")) is None]


def run_sweep_dask(points, numerics: Numerics | None = None, scheduler: str | None = None,
                   workers: int | None = None, cache_dir: str | None = None,
                   out: str | None = None, progress: bool = True) -> pd.DataFrame:
    """Run every point on a Dask cluster; return one row per point (in order).

    Parameters
    ----------
    points : list of dict
        As made by :func:`shallow.sweep.column_points`.
    numerics : Numerics, optional
    scheduler : str, optional
        Address of an existing scheduler; None: a local cluster.
    workers : int, optional
        Worker processes of the local cluster (default: all cores).
    cache_dir : str, optional
        Finished points are stored here (and reused) under their hash.
    out : str, optional
        CSV path; the deposits go beside it as ``<out>.deposits.npz``.
    """
    numerics = numerics or Numerics()
    points = list(points)
    if cache_dir:
        os.makedirs(cache_dir, exist_ok=True)
    paths = [os.path.join(cache_dir, point_key(p, numerics) + ".npz") if cache_dir else None
             for p in points]
    results = [_cached(path) for path in paths]
    todo = [i for i, r in enumerate(results) if r is None]
    if todo:
        distributed = _dask()
        with cluster_client(scheduler, workers) as client:
            futures = {client.submit(compute_point, points[i], numerics, pure=False): i
                       for i in todo}
            bar = _bar(len(points), len(points) - len(todo), progress)
            for future in distributed.as_completed(futures):
                i = futures[future]
                results[i] = future.result()
                if paths[i]:
                    row, r, h = results[i]
                    save_npz(paths[i], {"r": r, "h": h}, {"row": row}, CACHE_KIND)
                if bar is not None:
                    bar.update(1)
            if bar is not None:
                bar.close()
    table = pd.DataFrame([r[0] for r in results])
    if out:
        atomic_write_bytes(out, table.to_csv(index=False).encode())
        arrays = {}
        for i, (_, r, h) in enumerate(results):
            arrays[f"r_{i}"] = r
            arrays[f"h_{i}"] = h
        save_npz(out + ".deposits.npz", arrays, {"rows": len(results)}, "shallow-deposits")
    return table


def run_grain_ensemble_dask(aspects, seeds, out_dir, widths=(40.0,), scheduler=None,
                            workers=None, resume=True, progress=True, **param_kw):
    """Grain ensemble (as :func:`grains.ensemble.run_ensemble`) on a Dask cluster.

    Returns the rows as a pandas table (also written to ``out_dir/ensemble.csv``
    after every finished run). Runs whose output file and sidecar exist are
    reused when ``resume``; unstable runs are listed in ``failures.json``.
    """
    from grains import ensemble as ge
    from grains.snapshots import sidecar_path

    out_dir = os.fspath(out_dir)
    os.makedirs(out_dir, exist_ok=True)
    tasks = ge.ensemble_tasks(aspects, seeds, widths, out_dir, **param_kw)
    order = {t.out: i for i, t in enumerate(tasks)}
    done, failures, pending = {}, [], []
    for task in tasks:
        side = sidecar_path(task.out)
        if resume and os.path.exists(side) and os.path.exists(task.out):
            with open(side, encoding="utf-8") as fh:
                done[task.out] = ge.row_from_meta(json.load(fh), task.out)
        else:
            pending.append(task)
    csv_path = os.path.join(out_dir, ge.CSV_NAME)

    def flush():
        rows = [done[k] for k in sorted(done, key=order.get)]
        ge.write_rows(csv_path, rows)
        if failures:
            from grains.atomic import write_json
            write_json(os.path.join(out_dir, ge.FAILURES_NAME), failures)
        return rows

    rows = flush()
    if pending:
        distributed = _dask()
        with cluster_client(scheduler, workers) as client:
            futures = [client.submit(ge._execute, t, pure=False) for t in pending]
            bar = _bar(len(tasks), len(done), progress)
            for future in distributed.as_completed(futures):
                task, row, error = future.result()
                if error is None:
                    done[task.out] = row
                else:
                    failures.append({"file": os.path.basename(task.out), "error": error,
                                     "params": task.params.to_dict()})
                rows = flush()
                if bar is not None:
                    bar.update(1)
            if bar is not None:
                bar.close()
    return pd.DataFrame(rows)


def _bar(total, initial, progress):
    if not progress:
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, initial=initial, disable=None, leave=False, unit="run")
