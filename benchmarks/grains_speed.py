"""Grains: what a run costs against what pymunk's stepping costs.

For each column size it makes one full ``grains.run`` (rain, settle, collapse,
monitoring, checkpoints, the output file: what ``python -m grains run`` does)
and reports

* the run's wall and CPU time per grain-step, and the share of its wall time
  spent inside pymunk's stepping (``stepping_s`` of the run's metadata);
* the engine's limit: bare ``Space.step`` calls, with nothing else, on a copy of
  the same space taken at the start of the collapse (the walls just removed),
  for ``--bare-steps`` steps; with ``--engines`` also the same copy switched to
  pymunk's spatial hash (cell 1 d, 10 N cells) and/or the threaded solver
  (2 threads), stepped round-robin with the default so that load drifts hit
  all alike;
* how the cost per step grows with N (least-squares exponent over the sizes).

The collapse copy is the run's own state (same seed, same code path), so the
bare numbers are the same physics without the bookkeeping.

Run: ``python benchmarks/grains_speed.py [--sizes 7.7:22,7.7:42,7.7:60,4:120]
[--iterations 10] [--bare-steps 300] [--engines tree,hash,threads,hash+threads]``; results are
printed and written to ``benchmarks/results/grains_speed.txt`` (appended, one
section per session).
"""
from __future__ import annotations

import argparse
import datetime
import os
import pickle
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import RESULTS, machine_load, table  # noqa: E402

from grains.checkpoint import dumps  # noqa: E402
from grains.collapse import begin_collapse  # noqa: E402
from grains.params import RunParams  # noqa: E402
from grains.prepare import advance_preparation, start_preparation  # noqa: E402
from grains.runner import run  # noqa: E402

ENGINES = ("tree", "hash", "threads", "hash+threads")


def _sizes(text):
    out = []
    for item in text.split(","):
        aspect, width = item.split(":")
        out.append((float(aspect), float(width)))
    return out


def collapse_start(params: RunParams):
    """The scene of ``params`` at the start of its collapse (rain settled, walls removed)."""
    scene, prep = start_preparation(params)
    while not prep.settled:
        advance_preparation(scene, prep, params)
    begin_collapse(scene, params)
    return scene


def _threaded_pickle(scene) -> bytes:
    """Pickle ``scene`` so that it unpickles with a threaded pymunk space."""
    space_cls = type(scene.space)
    plain = space_cls.__getstate__

    def threaded(self):
        state = plain(self)
        state["init"] = [("threaded", True)]
        return state

    space_cls.__getstate__ = threaded
    try:
        return dumps(scene)
    finally:
        space_cls.__getstate__ = plain


def _engine_copy(blobs: dict, engine: str, n: int):
    space = pickle.loads(blobs["threads" in engine]).space
    if "threads" in engine:
        space.threads = 2
    if "hash" in engine:
        space.use_spatial_hash(1.0, 10 * n)
    return space


def bare_stepping(scene, dt: float, steps: int, engines, repeats: int = 3) -> dict:
    """Median wall seconds per step of ``steps`` bare steps from the same state, per engine."""
    # grains.checkpoint.dumps: pymunk's own pickle is quadratic in the grains
    # (over an hour at 30 000), the same bytes in linear time
    blobs = {False: dumps(scene)}
    if any("threads" in e for e in engines):
        blobs[True] = _threaded_pickle(scene)
    n = len(scene.bodies)
    times = {e: [] for e in engines}
    for _ in range(repeats):
        for engine in engines:
            space = _engine_copy(blobs, engine, n)
            step = space.step
            start = time.perf_counter()
            for _ in range(steps):
                step(dt)
            times[engine].append((time.perf_counter() - start) / steps)
    return {e: float(np.median(v)) for e, v in times.items()}


def full_run(params: RunParams) -> dict:
    """One complete run writing its file; returns wall/CPU and the run's metadata."""
    with tempfile.TemporaryDirectory() as tmp:
        cpu = time.process_time()
        wall = time.perf_counter()
        meta = run(params, out=os.path.join(tmp, "run.npz"))
        wall = time.perf_counter() - wall
        cpu = time.process_time() - cpu
    return {"wall": wall, "cpu": cpu, "meta": meta}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    # the 30k size is a = 4 in a 120 d box (240 d tall): an a = 7.7, 88 d column
    # (330 d tall) does not settle with 10 iterations (docs/grains.md)
    ap.add_argument("--sizes", type=_sizes, default=_sizes("7.7:22,7.7:42,7.7:60,4:120"),
                    help="aspect:width pairs (default 7.7:22,7.7:42,7.7:60,4:120 = about "
                         "2k, 7k, 14k, 29k grains)")
    ap.add_argument("--iterations", type=int, default=RunParams.iterations,
                    help=f"contact-solver iterations (default {RunParams.iterations})")
    ap.add_argument("--bare-steps", type=int, default=300)
    ap.add_argument("--engines", default="tree,hash,threads",
                    help=f"bare-stepping engines, comma list of {','.join(ENGINES)}")
    ap.add_argument("--no-save", action="store_true", help="print only")
    args = ap.parse_args(argv)
    engines = [e for e in args.engines.split(",") if e]
    if "tree" not in engines:
        engines.insert(0, "tree")
    bad = [e for e in engines if e not in ENGINES]
    if bad:
        ap.error(f"unknown engines {bad}")

    rows, bare_rows, fit = [], [], []
    for aspect, width in args.sizes:
        params = RunParams(aspect=aspect, width=width, seed=0, snapshots=False,
                           velocity_dtype="float16", iterations=args.iterations)
        res = full_run(params)
        meta = res["meta"]
        n, steps = meta["grains"], meta["steps_total"]
        per = 1e9 / (n * steps)
        rows.append((f"{aspect:g}", f"{width:g}", n, steps, res["wall"], res["cpu"],
                     res["wall"] * per, meta["stepping_s"] * per,
                     meta["stepping_s"] / res["wall"]))
        bare = bare_stepping(collapse_start(params), params.dt, args.bare_steps, engines)
        bare_rows.append((n, *[bare[e] * 1e3 for e in engines],
                          *[bare["tree"] / bare[e] for e in engines if e != "tree"]))
        fit.append((n, meta["stepping_s"] / steps, bare["tree"]))
        print(table(rows[-1:], HEAD_RUN), flush=True)

    lines = [f"## {datetime.datetime.now():%Y-%m-%d %H:%M}  (load {machine_load():.2f}, "
             f"seed 0, dt 0.02, {args.iterations} iterations, --no-snapshots)", "",
             "Full runs (ns per grain-step; stepping = time inside Space.step):", "",
             table(rows, HEAD_RUN), "",
             f"Bare Space.step from the collapse start, {args.bare_steps} steps, median of 3 "
             "round-robin (ms per step; speed-up = tree / engine):", "",
             table(bare_rows, ["N", *[f"{e} ms" for e in engines],
                               *[f"{e} speed-up" for e in engines if e != "tree"]])]
    if len(fit) >= 2:
        n = np.log([f[0] for f in fit])
        run_exp = np.polyfit(n, np.log([f[1] for f in fit]), 1)[0]
        bare_exp = np.polyfit(n, np.log([f[2] for f in fit]), 1)[0]
        lines += ["", f"cost per step ~ N^{run_exp:.2f} in the runs (mean over the run), "
                      f"N^{bare_exp:.2f} bare at the collapse start"]
    text = "\n".join(lines)
    print("\n" + text)
    if not args.no_save:
        with open(os.path.join(RESULTS, "grains_speed.txt"), "a", encoding="utf-8") as fh:
            fh.write(text + "\n\n")
    return 0


HEAD_RUN = ["a", "W [d]", "N", "steps", "wall s", "CPU s", "wall ns/grain-step",
            "stepping ns/grain-step", "stepping share"]

if __name__ == "__main__":
    raise SystemExit(main())
