"""Independent runs in parallel processes, one CSV row per run.

Each run is a separate :func:`grains.runner.run` in a worker process (forked,
single-threaded, so it uses the code that was imported when the ensemble
started). After every finished run the CSV is rewritten atomically, so a killed
ensemble keeps its finished rows; ``resume=True`` reuses runs whose sidecar
exists and continues unfinished ones from their checkpoints. Unstable runs are not rows: they are listed in ``failures.json``.
"""

import csv
import io
import json
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass

from tqdm import tqdm

from .atomic import write_json, write_text
from .errors import InstabilityError
from .params import RunParams
from .runner import run
from .snapshots import sidecar_path

#: CSV columns of an ensemble (the issue's list, then the stop reason).
COLUMNS = ("aspect", "aspect_measured", "seed", "grains", "width", "packing_fraction",
           "runout", "runout_thick", "final_height", "duration", "duration_99",
           "stray_grains", "wall_s", "file", "stopped_by")
CSV_NAME = "ensemble.csv"
FAILURES_NAME = "failures.json"


@dataclass(frozen=True)
class Task:
    """One run of an ensemble: its label (extra CSV columns), parameters and output."""

    label: tuple
    params: RunParams
    out: str


def run_file_name(params: RunParams) -> str:
    """Return the file name ``a{aspect}_w{width}_s{seed}.npz`` of a run."""
    return f"a{params.aspect:g}_w{params.width:g}_s{params.seed}.npz"


def _check_same_params(meta: dict, task: Task) -> None:
    """Refuse to reuse a finished run made with other parameters than the task's.

    A parameter missing from an older sidecar takes its default (what that run used).
    """
    stored = RunParams.from_dict(meta.get("params", {})).to_dict()
    wanted = task.params.to_dict()
    differ = [f"{k} {stored[k]!r} (stored) != {wanted[k]!r}" for k in wanted
              if stored[k] != wanted[k]]
    if differ:
        raise ValueError(f"{task.out} was made with other parameters ({'; '.join(differ)}): "
                         "use another --out or drop --resume")


def row_from_meta(meta: dict, out: str) -> dict:
    """Return the CSV row (dict over COLUMNS) of a run's metadata."""
    row = {k: meta.get(k) for k in COLUMNS}
    row["file"] = os.path.basename(out)
    return row


def _execute(task: Task, resume: bool = False):
    # resume: a run killed mid-way (its checkpoint is in OUT.npz.partial/)
    # continues from there instead of starting again.
    try:
        meta = run(task.params, out=task.out, resume=resume, progress=False)
    except InstabilityError as exc:
        return task, None, str(exc)
    return task, row_from_meta(meta, task.out), None


def _format(value):
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return value


def write_rows(path, rows, label_names=()) -> None:
    """Atomically write rows (dicts) as CSV with label columns first."""
    names = tuple(label_names) + COLUMNS
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(names)
    for row in rows:
        writer.writerow([_format(row.get(n)) for n in names])
    write_text(path, buf.getvalue())


class Ledger:
    """The finished rows and failures of an ensemble, written after every run.

    Parameters
    ----------
    tasks : list of Task
    csv_path : path-like
        The ensemble CSV; ``failures.json`` goes beside it.
    label_names : tuple of str
        Extra leading CSV columns (a task's ``label``).
    resume : bool
        Take the rows of tasks whose output file and sidecar exist.
    """

    def __init__(self, tasks, csv_path, label_names=(), resume=False):
        self.tasks = list(tasks)
        self.csv_path = os.fspath(csv_path)
        self.label_names = tuple(label_names)
        self.failures_path = os.path.join(os.path.dirname(os.path.abspath(self.csv_path)),
                                          FAILURES_NAME)
        self._order = {task.out: i for i, task in enumerate(self.tasks)}
        self.done, self.failures, self.pending = {}, [], []
        for task in self.tasks:
            side = sidecar_path(task.out)
            if resume and os.path.exists(side) and os.path.exists(task.out):
                with open(side, encoding="utf-8") as fh:
                    meta = json.load(fh)
                _check_same_params(meta, task)
                self._add(task, row_from_meta(meta, task.out))
            else:
                self.pending.append(task)

    def _add(self, task, row):
        self.done[task.out] = dict(zip(self.label_names, task.label), **row)

    def record(self, task: Task, row, error) -> None:
        """Record a finished run (its row) or an unstable one (its error) and flush."""
        if error is None:
            self._add(task, row)
        else:
            self.failures.append({"file": os.path.basename(task.out), "error": error,
                                  "params": task.params.to_dict()})
            tqdm.write(f"unstable: {os.path.basename(task.out)}: {error}")
        self.flush()

    @property
    def rows(self) -> list:
        """The finished rows, in task order."""
        return [self.done[k] for k in sorted(self.done, key=self._order.get)]

    def flush(self) -> list:
        """Atomically rewrite the CSV (and failures.json, if any); return the rows."""
        rows = self.rows
        write_rows(self.csv_path, rows, self.label_names)
        if self.failures:
            write_json(self.failures_path, self.failures)
        return rows


def run_tasks(tasks, workers: int, csv_path, label_names=(), resume=False,
              progress=True) -> list:
    """Run tasks in ``workers`` processes; write the CSV after each; return the rows.

    Rows are sorted as the tasks were given. Failures (unstable runs) go to
    ``failures.json`` next to the CSV.
    """
    if not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    ledger = Ledger(tasks, csv_path, label_names, resume)
    ledger.flush()
    context = multiprocessing.get_context("fork")
    bar = tqdm(total=len(ledger.tasks), initial=len(ledger.done), desc="ensemble", unit="run",
               disable=not progress)
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        futures = [pool.submit(_execute, task, resume) for task in ledger.pending]
        for future in as_completed(futures):
            ledger.record(*future.result())
            bar.update(1)
    bar.close()
    return ledger.rows


def ensemble_tasks(aspects, seeds, widths, out_dir, **param_kw) -> list:
    """Return the tasks of every (width, aspect, seed) combination."""
    tasks = []
    for width in widths:
        for aspect in aspects:
            for seed in seeds:
                params = RunParams(aspect=aspect, width=width, seed=seed, **param_kw)
                tasks.append(Task((), params, os.path.join(out_dir, run_file_name(params))))
    return tasks


def run_ensemble(aspects, seeds, out_dir, widths=(40.0,), workers=1, resume=False,
                 progress=True, **param_kw) -> list:
    """Run every (width, aspect, seed) and write ``out_dir/ensemble.csv``; return rows.

    Parameters
    ----------
    aspects, seeds, widths : sequences
        Target aspect ratios, seeds, box widths [d].
    out_dir : path-like
        Directory (created if missing) for run files and the CSV.
    workers : int
        Parallel processes.
    param_kw
        Other :class:`RunParams` fields shared by all runs.
    """
    out_dir = os.fspath(out_dir)
    if not aspects or not seeds or not widths:
        raise ValueError("aspects, seeds and widths must not be empty")
    os.makedirs(out_dir, exist_ok=True)
    tasks = ensemble_tasks(aspects, seeds, widths, out_dir, **param_kw)
    return run_tasks(tasks, workers, os.path.join(out_dir, CSV_NAME), resume=resume,
                     progress=progress)
