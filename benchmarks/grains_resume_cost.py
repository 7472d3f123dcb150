"""Grains: what a resumed run's steps cost, by how its checkpoint was restored.

pymunk's ``Space.__setstate__`` rebuilds each pickled contact arbiter with its
own ``malloc``; in a packing at rest those arbiters last for the rest of the
run and every solver iteration touches them. ``grains.checkpoint`` restores a
space without them and replays their warm start instead (docs/grains.md,
"Resumed runs stepped four times slower"). For one checkpoint (a run's work
directory ``checkpoint.pkl`` or the one inside a parked ``.parked.tar.xz`` or ``.parked.tar.gz``)
this benchmark steps, each in its own process so that nothing but the
restore differs:

* ``pymunk``: the space as pymunk's own restore rebuilds it (every resumed run
  before commit 0a737f5);
* ``pooled``: as ``grains.checkpoint.load_checkpoint`` restores it now;
* ``fresh``: a new space built from the checkpoint's grain positions and
  velocities (no contact history at all): the engine's cost for these grains.

It prints seconds per step (median of ``--repeats`` blocks of ``--steps``
steps, after one untimed step), the ratio to ``pooled``, and how far each
state is, after the timed steps, from the state pymunk's restore reaches
(positions [d] and velocities [sqrt(g d)], max abs): the check that ``pooled``
continues the same run. It is pymunk's bit for bit unless a pickled pair out of
touch at the pickled step touches at the first one, which pymunk's restore
warm-starts with an ended contact's impulse and ``pooled``, as chipmunk, does
not (``grains.checkpoint._WarmStart``; in a packing at rest no such pair).
Copies run one after the other; other load on the machine lands in the
numbers alike.

Run: ``python benchmarks/grains_resume_cost.py CHECKPOINT [--steps 3]
[--repeats 2]``; printed and appended to
``benchmarks/results/grains_resume_cost.txt``.
"""
from __future__ import annotations

import argparse
import datetime
import multiprocessing as mp
import os
import pickle
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import RESULTS, machine_load, table  # noqa: E402

MODES = ("pymunk", "pooled", "fresh")
HEAD = ["restore", "grains", "iterations", "s / step", "x pooled", "max |state - pymunk's|"]


def read_payload(path: str) -> bytes:
    """The pickled state of a checkpoint file or of a parked run's archive."""
    from grains.checkpoint import MAGIC
    from grains.parking import PARKED_SUFFIXES, read_parked_checkpoint

    suffix = next((s for s in PARKED_SUFFIXES if path.endswith(s)), None)
    if suffix is not None:
        blob = read_parked_checkpoint(path[:-len(suffix)])
    else:
        with open(path, "rb") as fh:
            blob = fh.read()
    if not blob.startswith(MAGIC):
        raise ValueError(f"{path}: not a grains checkpoint")
    return blob[len(MAGIC) + 65:]


def restore(payload: bytes, mode: str):
    """(scene, dt) of the checkpoint, restored the way ``mode`` names."""
    from grains import checkpoint
    from grains.scene import Scene

    if mode == "pooled":
        with checkpoint._pooled_arbiter_unpickling():
            state = pickle.loads(payload)
    else:
        state = pickle.loads(payload)
    scene, p = state.scene, state.params
    if mode == "fresh":
        x, y, vx, vy, _ = scene.state_arrays()
        fresh = Scene(p.iterations, p.collision_slop)
        if scene.walls:
            fresh.add_walls(p.r0, max(w.b.y for w in scene.walls))
        fresh.add_grains(x, y, scene.radius, vx, vy)
        scene = fresh
    return scene, p.dt


def _copy(payload, mode, steps, repeats, out):
    scene, dt = restore(payload, mode)
    scene.step(dt, 1)
    walls = []
    for _ in range(repeats):
        start = time.perf_counter()
        scene.step(dt, steps)
        walls.append((time.perf_counter() - start) / steps)
    out.put((len(scene.radius), scene.space.iterations, statistics.median(walls),
             np.array(scene.state_arrays()[:4])))
    out.close()
    out.join_thread()
    os._exit(0)          # skip pymunk's one-body-at-a-time teardown


def measure(payload: bytes, mode: str, steps: int, repeats: int) -> dict:
    ctx = mp.get_context("fork")
    out = ctx.Queue()
    proc = ctx.Process(target=_copy, args=(payload, mode, steps, repeats, out))
    proc.start()
    n, iterations, step_s, state = out.get()
    proc.join()
    return {"n": n, "iterations": iterations, "step_s": step_s, "state": state}


def _gap(state, ref) -> str:
    """max |state - ref|, and "0 (bit for bit)" when the arrays are equal."""
    return "0 (bit for bit)" if np.array_equal(state, ref) else f"{np.abs(state - ref).max():.2e}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("checkpoint", help="checkpoint.pkl or OUT.npz.parked.tar.xz (or .tar.gz)")
    ap.add_argument("--steps", type=int, default=3, help="steps per timed block")
    ap.add_argument("--repeats", type=int, default=2, help="timed blocks per restore")
    args = ap.parse_args(argv)
    if args.steps < 1 or args.repeats < 1:
        print("grains_resume_cost: --steps and --repeats take positive integers",
              file=sys.stderr)
        return 2
    try:
        payload = read_payload(args.checkpoint)
    except (OSError, ValueError) as exc:
        print(f"grains_resume_cost: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 2
    started = datetime.datetime.now(datetime.timezone.utc)
    load_before = machine_load()
    res = {mode: measure(payload, mode, args.steps, args.repeats) for mode in MODES}
    ref = res["pymunk"]["state"]
    rows = [[mode, m["n"], m["iterations"], m["step_s"], m["step_s"] / res["pooled"]["step_s"],
             _gap(m["state"], ref)] for mode, m in res.items()]
    lines = [f"## {started:%Y-%m-%d %H:%M} UTC  {args.checkpoint}  (load before "
             f"{load_before:.2f}, after {machine_load():.2f}; 1 untimed step, then "
             f"{args.steps} steps x {args.repeats} blocks, median)", "",
             table(rows, HEAD), "", ""]
    text = "\n".join(lines)
    print(text)
    with open(os.path.join(RESULTS, "grains_resume_cost.txt"), "a", encoding="utf-8") as fh:
        fh.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
