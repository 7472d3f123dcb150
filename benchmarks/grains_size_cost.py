"""Grains: why a grain-step costs more in a wider box.

The stored sidecars show pymunk's stepping cost per grain-step rising from
about 2 us in the 30 d boxes to 12-17 us in those of 29 000 grains and more
(docs/grains.md, "What more runs would tell"). This benchmark separates the
candidate causes on the stored collapse-start frames (frame 0 of reference
runs: the settled column with its walls just removed), each rebuilt as a fresh
space with the run's own iterations and dt:

* **the work**: contacts per grain, counted from pymunk's arbiters after a few
  warm-up steps. The impulse solver's unit of work is one contact in one
  iteration, so ``ns per contact-iteration`` = step time / (iterations x
  contacts) is flat if the cost per grain-step grows only because there is
  more work per grain, and rises if each unit of work costs more;
* **memory layout**: the grains added in their stored order (the rain's, from
  the bottom up) and in a shuffled order (bodies scattered in memory);
* **shared-cache contention**: one copy stepping alone, and two copies
  stepping at the same moment on the two cores (as two grain runs do).

Each copy is built in its own process and all copies of a size start timing
together (a barrier), so nothing but the spaces' own stepping is timed.
Timings are medians over ``--repeats`` blocks of ``--steps`` steps. Run it on a
quiet machine: any other load lands in the numbers. A profile of a running
31 543-grain run (``perf record -e cpu-clock``) is the companion evidence:
see this benchmark's results file.

Run: ``python benchmarks/grains_size_cost.py [--runs FILE.npz ...] [--steps 10]
[--repeats 3]``; printed and appended to
``benchmarks/results/grains_size_cost.txt``.
"""
from __future__ import annotations

import argparse
import datetime
import json
import multiprocessing as mp
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import RESULTS, machine_load, table  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_RUNS = [
    "data/grains/iter30_layers_a4_w30/a4_w30_s0.npz",
    "data/grains/iter30_layers_a4_w60/a4_w60_s0.npz",
    "data/grains/iter30_layers_a4_w90/a4_w90_s0.npz",
    "data/grains/iter30_layers_a4_w120/a4_w120_s0.npz",
    "data/grains/iter30_layers_a7.7_w120/a7.7_w120_s0.npz",
]
WARMUP_STEPS = 3
HEAD = ["N", "W [d]", "a", "contacts / grain", "order", "copies", "ms / step",
        "ns / grain-step", "ns / contact-iteration"]


def run_settings(npz_path: str) -> dict:
    """The stored run's iterations, dt, collision slop, aspect and width (its sidecar)."""
    with open(os.path.splitext(npz_path)[0] + ".json", encoding="utf-8") as fh:
        params = json.load(fh)["params"]
    return {k: params[k] for k in ("iterations", "dt", "collision_slop", "aspect", "width")}


def build(npz_path: str, order: str):
    """A fresh scene of the run's first frame, grains added in ``order``, warmed up."""
    from grains.scene import Scene

    frames = np.load(npz_path)
    x, y, r = (frames["x"][0].astype(float), frames["y"][0].astype(float),
               frames["radius"].astype(float))
    idx = np.arange(len(x))
    if order == "shuffled":
        idx = np.random.default_rng(0).permutation(len(x))
    settings = run_settings(npz_path)
    scene = Scene(iterations=settings["iterations"], collision_slop=settings["collision_slop"])
    scene.add_grains(x[idx], y[idx], r[idx])
    scene.step(settings["dt"], WARMUP_STEPS)
    return scene, settings


def contact_count(space) -> int:
    """Contact points of all current arbiters (grain-grain and grain-floor)."""
    import pymunk.batch

    buffer = pymunk.batch.Buffer()
    pymunk.batch.get_space_arbiters(space, pymunk.batch.ArbiterFields.CONTACT_COUNT, buffer)
    return int(np.frombuffer(buffer.int_buf(), dtype=np.uintp).sum())


def _copy(npz_path, order, steps, repeats, barrier, out):
    scene, settings = build(npz_path, order)
    contacts = contact_count(scene.space)
    barrier.wait()
    walls = []
    for _ in range(repeats):
        start = time.perf_counter()
        scene.step(settings["dt"], steps)
        walls.append((time.perf_counter() - start) / steps)
    out.put((len(scene.radius), contacts, statistics.median(walls)))
    out.close()
    out.join_thread()
    # Skip tearing the space down: pymunk removes its bodies one at a time,
    # which costs more than the measurement at these sizes.
    os._exit(0)


def measure(npz_path: str, order: str, copies: int, steps: int, repeats: int) -> dict:
    """Median seconds per step of ``copies`` copies stepping together."""
    ctx = mp.get_context("fork")
    barrier = ctx.Barrier(copies)
    out = ctx.Queue()
    procs = [ctx.Process(target=_copy, args=(npz_path, order, steps, repeats, barrier, out))
             for _ in range(copies)]
    for p in procs:
        p.start()
    results = [out.get() for _ in procs]
    for p in procs:
        p.join()
    n, contacts = results[0][0], results[0][1]
    return {"n": n, "contacts": contacts,
            "step_s": statistics.median(r[2] for r in results)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", nargs="+", default=DEFAULT_RUNS,
                    help="stored run .npz files (their first frame is the collapse start)")
    ap.add_argument("--steps", type=int, default=10, help="steps per timed block")
    ap.add_argument("--repeats", type=int, default=3, help="timed blocks per copy")
    ap.add_argument("--orders", default="stored,shuffled")
    ap.add_argument("--copies", default="1,2", help="copies stepping at once")
    args = ap.parse_args(argv)
    orders = args.orders.split(",")
    copies = args.copies.split(",")
    if not set(orders) <= {"stored", "shuffled"} or not set(copies) <= {"1", "2"}:
        print("grains_size_cost: --orders takes stored,shuffled and --copies 1,2", file=sys.stderr)
        return 2
    copies = [int(c) for c in copies]
    started = datetime.datetime.now()
    load_before = machine_load()
    rows = []
    for rel in args.runs:
        path = rel if os.path.isabs(rel) else os.path.join(ROOT, rel)
        settings = run_settings(path)
        for order in orders:
            for c in copies:
                m = measure(path, order, c, args.steps, args.repeats)
                per_grain = m["contacts"] / m["n"]
                rows.append([m["n"], settings["width"], settings["aspect"], per_grain, order, c,
                             1e3 * m["step_s"], 1e9 * m["step_s"] / m["n"],
                             1e9 * m["step_s"] / (settings["iterations"] * m["contacts"])])
                print(table(rows[-1:], HEAD), flush=True)
    lines = [f"## {started:%Y-%m-%d %H:%M}  (load before {load_before:.2f}, after "
             f"{machine_load():.2f}; {args.steps} steps x {args.repeats} blocks, median; "
             f"{WARMUP_STEPS} warm-up steps)", "",
             "Bare Space.step on each run's collapse-start frame, rebuilt fresh "
             "(iterations and dt as the run):", "", table(rows, HEAD), "", ""]
    text = "\n".join(lines)
    print("\n" + text)
    with open(os.path.join(RESULTS, "grains_size_cost.txt"), "a", encoding="utf-8") as fh:
        fh.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
