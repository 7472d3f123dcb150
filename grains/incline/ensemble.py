"""Ensembles of inclined-layer runs: local processes or a Dask cluster, ``incline.csv``.

Every (bed, length, thickness, theta, seed) is one run, written to
``DIR/{bed}_L{length}_H{thickness}_t{theta}_s{seed}.npz``; the CSV holds one
row per finished run (:func:`grains.incline.runner.result_line`) and is
rewritten after each. ``resume=True`` keeps finished runs (refusing one made
with other parameters) and continues killed ones from their checkpoints.
On Dask, each run is made in a temporary directory of its worker and its
bytes come back to be checked and written here, as the collapses' Dask
ensembles do (:mod:`grains.cluster`).
"""

import csv
import io
import json
import multiprocessing
import os
import tempfile
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass

from tqdm import tqdm

from ..atomic import atomic_write_bytes, sha256_bytes, write_json, write_text
from ..ensemble import _format as _fmt
from ..errors import InstabilityError
from ..snapshots import sidecar_path
from .params import InclineParams
from .runner import START_KEYS, result_line, run_incline
from .store import finished_inclines, read_sidecar

CSV_NAME = "incline.csv"
FAILURES_NAME = "failures.json"
COLUMNS = ("theta", "bed", "seed", "thickness", "length", "grains", "feed_end", "steady",
           "steady_h", "steady_u", "froude", "drift_h", "drift_u", "stopped_by", "h_stop",
           "h_stop_lower_bound", "h_final", "final_time", "wall_s", "file")


#: The columns of a directory of start-protocol runs.
START_COLUMNS = START_KEYS + ("file",)


def csv_columns(rows, protocols=()) -> tuple:
    """The stop protocol's columns, the start protocol's, or both when a directory mixes them
    (with no finished run yet: the protocols of the runs to come)."""
    start = {"theta_start" in r for r in rows} or {p == "start" for p in protocols}
    if start == {True}:
        return START_COLUMNS
    if True in start:
        return COLUMNS + tuple(c for c in START_COLUMNS if c not in COLUMNS)
    return COLUMNS


@dataclass(frozen=True)
class InclineTask:
    """One run: its parameters and output path."""

    params: InclineParams
    out: str


def run_file_name(p: InclineParams) -> str:
    if p.protocol == "start":
        return (f"{p.bed}_L{p.length:g}_H{p.thickness:g}_from{p.theta:g}_r{p.tilt_rate:g}"
                f"_s{p.seed}.npz")
    return f"{p.bed}_L{p.length:g}_H{p.thickness:g}_t{p.theta:g}_s{p.seed}.npz"


def incline_tasks(thetas, seeds, out_dir, beds=("rough",), thicknesses=(16.0,),
                  lengths=(150.0,), **param_kw) -> list:
    """Every (bed, length, thickness, theta, seed), in that nesting order."""
    tasks = []
    for bed in beds:
        for length in lengths:
            for thickness in thicknesses:
                for theta in thetas:
                    for seed in seeds:
                        p = InclineParams(theta=theta, seed=seed, bed=bed, thickness=thickness,
                                          length=length, **param_kw)
                        tasks.append(InclineTask(p, os.path.join(out_dir, run_file_name(p))))
    return tasks


def _row(meta: dict, out: str) -> dict:
    row = result_line(meta)
    row["file"] = os.path.basename(out)
    return row


def _check_same(meta: dict, task: InclineTask) -> None:
    stored = InclineParams.from_dict(meta.get("params", {}))
    if stored != task.params:
        raise ValueError(f"{task.out} was made with other parameters: "
                         "use another --out or drop --resume")



class _Ledger:
    def __init__(self, tasks, csv_path, resume):
        self.tasks, self.csv_path = list(tasks), os.fspath(csv_path)
        self.failures_path = os.path.join(os.path.dirname(os.path.abspath(self.csv_path)),
                                          FAILURES_NAME)
        self.order = {t.out: i for i, t in enumerate(self.tasks)}
        self.done, self.failures, self.pending = {}, [], []
        for task in self.tasks:
            if resume and os.path.exists(sidecar_path(task.out)) and os.path.exists(task.out):
                meta = read_sidecar(task.out)
                _check_same(meta, task)
                self.done[task.out] = _row(meta, task.out)
            else:
                self.pending.append(task)

    def record(self, task, row, error) -> None:
        if error is None:
            self.done[task.out] = row
        else:
            self.failures.append({"file": os.path.basename(task.out), "error": error,
                                  "params": task.params.to_dict()})
            tqdm.write(f"unstable: {os.path.basename(task.out)}: {error}")
        self.flush()

    @property
    def rows(self):
        return [self.done[k] for k in sorted(self.done, key=self.order.get)]

    def listed(self):
        """This command's rows, then every other finished run in the directory (an earlier
        command's): ``incline.csv`` lists the directory, not only the last command."""
        ours = {os.path.basename(k) for k in self.done}
        ours |= {os.path.basename(t.out) for t in self.tasks}
        others = []
        directory = os.path.dirname(os.path.abspath(self.csv_path))
        for side, meta in sorted(finished_inclines(directory)):    # each has its .npz
            run = os.path.splitext(side)[0] + ".npz"
            if os.path.basename(run) not in ours:
                others.append(_row(meta, run))
        return self.rows + others

    def flush(self):
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        rows = self.listed()
        columns = csv_columns(rows, [t.params.protocol for t in self.tasks])
        w.writerow(columns)
        for row in rows:
            w.writerow([_fmt(row.get(c)) for c in columns])
        write_text(self.csv_path, buf.getvalue())
        if self.failures:
            write_json(self.failures_path, self.failures)
        return self.rows


def _execute(task: InclineTask, resume: bool):
    try:
        meta = run_incline(task.params, out=task.out, resume=resume)
    except InstabilityError as exc:
        return task, None, str(exc)
    return task, _row(meta, task.out), None


def run_tasks(tasks, out_dir, workers: int = 1, resume: bool = False,
              progress: bool = True) -> list:
    """Run tasks in ``workers`` local processes; write ``out_dir/incline.csv``; return rows."""
    if not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    os.makedirs(out_dir, exist_ok=True)
    ledger = _Ledger(tasks, os.path.join(out_dir, CSV_NAME), resume)
    ledger.flush()
    bar = tqdm(total=len(ledger.tasks), initial=len(ledger.done), desc="incline", unit="run",
               disable=not progress)
    if workers == 1:
        for task in ledger.pending:
            ledger.record(*_execute(task, resume))
            bar.update(1)
    else:
        context = multiprocessing.get_context("fork")
        with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
            futures = [pool.submit(_execute, task, resume) for task in ledger.pending]
            for future in as_completed(futures):
                ledger.record(*future.result())
                bar.update(1)
    bar.close()
    return ledger.rows


@dataclass(frozen=True)
class _Finished:
    task: InclineTask
    npz: bytes = None
    sidecar: bytes = None
    error: str = None


def run_remote(task: InclineTask) -> _Finished:
    """Run ``task`` in a temporary directory of this (worker) machine; return its bytes."""
    from ..cluster import _scratch_dir

    with tempfile.TemporaryDirectory(prefix="grains-incline-", dir=_scratch_dir()) as tmp:
        out = os.path.join(tmp, os.path.basename(task.out))
        try:
            run_incline(task.params, out=out)
        except InstabilityError as exc:
            return _Finished(task, error=str(exc))
        with open(out, "rb") as fh:
            npz = fh.read()
        with open(sidecar_path(out), "rb") as fh:
            side = fh.read()
    return _Finished(task, npz, side)


def _store(finished: _Finished) -> dict:
    meta = json.loads(finished.sidecar)
    if sha256_bytes(finished.npz) != meta.get("npz_sha256"):
        raise ValueError(f"run {os.path.basename(finished.task.out)} arrived damaged")
    atomic_write_bytes(finished.task.out, finished.npz)
    atomic_write_bytes(sidecar_path(finished.task.out), finished.sidecar)
    return _row(meta, finished.task.out)


def run_tasks_dask(tasks, out_dir, scheduler=None, workers=None, resume=False, progress=True,
                   execute=run_remote) -> list:
    """Run tasks on a Dask cluster (an address, or a LocalCluster of ``workers``); the rows."""
    from infra import cluster as _cluster

    dist = _cluster.distributed("the Dask incline ensemble")
    os.makedirs(out_dir, exist_ok=True)
    ledger = _Ledger(tasks, os.path.join(out_dir, CSV_NAME), resume)
    ledger.flush()
    if ledger.pending:
        with _cluster.cluster_client(scheduler, workers, what="the Dask incline ensemble") as client:
            futures = [client.submit(execute, t, pure=False, retries=2) for t in ledger.pending]
            bar = _cluster.progress_bar(len(ledger.tasks), len(ledger.done), progress)
            for future in dist.as_completed(futures):
                finished = future.result()
                row = None if finished.error is not None else _store(finished)
                ledger.record(finished.task, row, finished.error)
                if bar is not None:
                    bar.update(1)
            if bar is not None:
                bar.close()
    return ledger.rows
