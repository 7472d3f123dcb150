"""Grain ensembles on a Dask cluster: runs on the workers, files written by the client.

Each run is :func:`grains.runner.run` on a worker, into a private temporary
directory there; the worker returns the finished run's bytes (the npz and
its JSON sidecar) and deletes its directory. The client checks the npz
against the sidecar's sha256 and writes both atomically (npz first, the
sidecar last, as :func:`grains.snapshots.write_run` does), then rewrites
the CSV (:class:`grains.ensemble.Ledger`, the serial runner's book-keeping).
So no shared file system is needed, and the output directory holds only
whole runs:

* a worker lost mid-run (killed, out of memory, its machine gone) has
  written nothing the client sees; the scheduler runs the task again on
  another worker (up to Dask's ``distributed.scheduler.allowed-failures``);
* a task that raises (e.g. its worker's disk is full) is retried
  ``retries`` times; an unstable run (:class:`InstabilityError`) is not an
  error but a ``failures.json`` entry, as in the serial runner;
* an interrupted ensemble keeps its finished runs; ``resume=True`` skips
  them (their npz and sidecar exist).

The cluster is :func:`infra.cluster.cluster_client`: a LocalCluster of
single-threaded worker processes by default, or an existing scheduler.
"""

import json
import os
import tempfile
from dataclasses import dataclass

from infra import cluster as _cluster

from .atomic import atomic_write_bytes, sha256_bytes
from .ensemble import CSV_NAME, Ledger, Task, ensemble_tasks, row_from_meta
from .errors import InstabilityError
from .runner import run
from .snapshots import sidecar_path

#: Times a task that raised is submitted again before the ensemble gives up.
RETRIES = 2


@dataclass(frozen=True)
class Finished:
    """What a worker sends back: the run's files as bytes, or its instability."""

    task: Task
    npz: bytes = None
    sidecar: bytes = None
    error: str = None


def _scratch_dir():
    """The Dask worker's local directory (Dask purges those of dead workers), else None."""
    try:
        from dask.distributed import get_worker
        return get_worker().local_directory
    except (ImportError, ValueError, AttributeError):   # not on a worker
        return None


def run_remote(task: Task) -> Finished:
    """Run ``task`` in a temporary directory of this (worker) machine; return its bytes.

    The directory is inside the worker's local directory, so the leftovers
    of a worker killed mid-run are removed with the dead worker's directory.
    """
    with tempfile.TemporaryDirectory(prefix="grains-run-", dir=_scratch_dir()) as tmp:
        out = os.path.join(tmp, os.path.basename(task.out))
        try:
            run(task.params, out=out, progress=False)
        except InstabilityError as exc:
            return Finished(task, error=str(exc))
        with open(out, "rb") as fh:
            npz = fh.read()
        with open(sidecar_path(out), "rb") as fh:
            sidecar = fh.read()
    return Finished(task, npz, sidecar)


def store(finished: Finished) -> dict:
    """Write a finished run's files atomically at its task's path; return its CSV row.

    Raises ValueError if the npz does not match the sidecar's sha256 (a
    transfer gone wrong), before anything is written.
    """
    meta = json.loads(finished.sidecar)
    out = finished.task.out
    if sha256_bytes(finished.npz) != meta.get("npz_sha256"):
        raise ValueError(f"run {os.path.basename(out)} arrived damaged (sha256 mismatch)")
    atomic_write_bytes(out, finished.npz)
    atomic_write_bytes(sidecar_path(out), finished.sidecar)   # last: marks the run finished
    return row_from_meta(meta, out)


def run_tasks_dask(tasks, csv_path, scheduler=None, workers=None, label_names=(),
                   resume=False, progress=True, execute=run_remote, retries=RETRIES) -> list:
    """Run tasks on a Dask cluster; write the files and the CSV at the client; return rows.

    Parameters
    ----------
    tasks : list of Task
    csv_path : path-like
    scheduler : str, optional
        Address of an existing scheduler (``tcp://host:port``); None: a
        LocalCluster of ``workers`` single-threaded processes (default: all cores).
    label_names, resume, progress
        As :func:`grains.ensemble.run_tasks`.
    execute : callable
        The function run on a worker, Task -> Finished (a test hook).
    retries : int
        Resubmissions of a task that raised.
    """
    dist = _cluster.distributed("the Dask ensemble")       # before anything is written
    ledger = Ledger(tasks, csv_path, label_names, resume)
    if not ledger.pending:
        ledger.flush()
    else:
        # connect first: an unreachable scheduler is bad input, and nothing is written
        with _cluster.cluster_client(scheduler, workers, what="the Dask ensemble") as client:
            ledger.flush()
            futures = [client.submit(execute, task, pure=False, retries=retries)
                       for task in ledger.pending]
            bar = _cluster.progress_bar(len(ledger.tasks), len(ledger.done), progress)
            for future in dist.as_completed(futures):
                finished = future.result()
                row = None if finished.error is not None else store(finished)
                ledger.record(finished.task, row, finished.error)
                if bar is not None:
                    bar.update(1)
            if bar is not None:
                bar.close()
    return ledger.rows


def run_ensemble_dask(aspects, seeds, out_dir, widths=(40.0,), scheduler=None, workers=None,
                      resume=False, progress=True, **param_kw) -> list:
    """Every (width, aspect, seed) on a Dask cluster; ``out_dir/ensemble.csv``; the rows.

    The same runs, files and CSV as :func:`grains.ensemble.run_ensemble`
    (only ``wall_s`` differs); see :func:`run_tasks_dask` for the cluster.
    """
    out_dir = os.fspath(out_dir)
    if not aspects or not seeds or not widths:
        raise ValueError("aspects, seeds and widths must not be empty")
    tasks = ensemble_tasks(aspects, seeds, widths, out_dir, **param_kw)
    os.makedirs(out_dir, exist_ok=True)
    return run_tasks_dask(tasks, os.path.join(out_dir, CSV_NAME), scheduler, workers,
                          resume=resume, progress=progress)
