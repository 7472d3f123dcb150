"""Shallow-water sweeps through Dask (dask.distributed): a local cluster, or an existing one.

Optional: needs the ``dask`` extra (``pip install -e '.[dask]'``); nothing
else in the package imports this module, so the default sweep
(:func:`shallow.sweep.run_sweep`, a process pool) works without dask. The
cluster comes from :func:`infra.cluster.cluster_client` (grain ensembles
use the same one: :mod:`grains.cluster`).

Every finished point is written to ``cache_dir`` under its key
(:func:`shallow.sweep.point_key`: parameters, numerics, solver sources; the
same files as the default sweep) *by the client, as soon as it arrives*,
so an interrupted sweep resumes and a remote cluster needs no shared file
system. The table is written by :func:`shallow.sweep.write_sweep`, the
default sweep's writer, so :func:`shallow.sweep.load_sweep` reads it.
"""
from __future__ import annotations

import os

import pandas as pd

from infra import cluster as _cluster

from .errors import ParameterError
from .numerics import Numerics
from .sweep import _compute_point, cached_point, point_path, store_point, write_sweep


def cluster_client(scheduler: str | None = None, workers: int | None = None):
    """A dask Client on ``scheduler``, or on a local cluster of ``workers``
    single-threaded processes (see :func:`infra.cluster.cluster_client`)."""
    try:
        return _cluster.cluster_client(scheduler, workers, what="the Dask sweep")
    except _cluster.DaskMissing as e:
        raise ParameterError("dask", str(e)) from None


def compute_point(params: dict, numerics: Numerics):
    """One sweep point on a worker: (row, r, final h). No file access."""
    return _compute_point(params, numerics)


def pending_points(points, numerics: Numerics, cache_dir: str | None) -> list:
    """Indices of the points that have no valid cached result in ``cache_dir``."""
    return [i for i, p in enumerate(points)
            if cached_point(point_path(cache_dir, p, numerics)) is None]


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
        Finished points are stored here (and reused) under their key.
    out : str, optional
        CSV path (checksummed sidecar ``<out>.meta.json``; deposits as
        ``<out>.deposits.npz``), as :func:`shallow.sweep.run_sweep` writes it.
    """
    numerics = numerics or Numerics()
    points = list(points)
    if cache_dir:
        os.makedirs(cache_dir, exist_ok=True)
    paths = [point_path(cache_dir, p, numerics) for p in points]
    results = [cached_point(path) for path in paths]
    todo = [i for i, r in enumerate(results) if r is None]
    if todo:
        dist = _cluster.distributed("the Dask sweep")
        with cluster_client(scheduler, workers) as client:
            futures = {client.submit(compute_point, points[i], numerics, pure=False): i
                       for i in todo}
            bar = _cluster.progress_bar(len(points), len(points) - len(todo), progress, "point")
            for future in dist.as_completed(futures):
                i = futures[future]
                results[i] = future.result()
                store_point(paths[i], results[i])
                if bar is not None:
                    bar.update(1)
            if bar is not None:
                bar.close()
    if out:
        return write_sweep(out, results, numerics)
    return pd.DataFrame([r[0] for r in results])
