"""Cell-updates per second of the first-order scheme: ours, numpy, PyClaw.

One session, the same 1000-cell dam break (h = 1 | 0.1 at x = 20 in a
walled box of length 40, K g = 2), the same fixed dt = 1e-3 and the same
number of steps for every implementation:

(a) our compiled kernel (``shallow.run``),
(b) the plain-numpy step (``shallow.reference.step``) in a Python loop,
(c) PyClaw's compiled Roe solver with entropy fix
    (``clawpack.riemann.shallow_roe_with_efix_1D``, first order), if
    clawpack is installed (``bash benchmarks/setup_pyclaw.sh``); else skipped.

Three cases: the bare Roe step (all three), the Roe step with Coulomb
friction and rain (ours and numpy: PyClaw has neither), and the paper's
planar column at a = 7.7 (1000 cells, dt = 1e-3, mu = 0.45, rain for
t <= t_f = 2.76, then the spreading; length 30 r0, so most faces ahead of
the front are dry prelayer), ours and numpy. Medians of
``--repeats`` runs, the implementations of a case timed round-robin (so a
change in the machine's load hits all alike), with the fastest and slowest
of our runs beside the median (the machine is shared: a wide spread means
a noisy session); compile time (a fresh numba cache) is measured
separately, in a subprocess. Our result is checked against numpy's and
PyClaw's (same scheme): the largest difference in h and hu is printed with
the tolerance it must meet.

With ``--wide-vectors`` (hosts with AVX-512) our kernel is also compiled for
512-bit vectors (see :func:`wide_vector_env`) and timed in a separate
process; its final states must equal the default build's bit for bit.

With ``--against TREE`` (another checkout of the repository, e.g. made by
``git worktree add``), this tree's kernel and TREE's are timed side by side
instead: the same cases plus a MUSCL-Hancock column, each run in a fresh
process (warmed first) with ``PYTHONPATH`` set to its tree, the two trees
alternating round-robin; the final states must agree bit for bit. Only the
public API (``shallow.run``) is used, so any two versions can be compared.

Run: ``python benchmarks/kernel_speed.py [--steps 5000] [--repeats 5] [--wide-vectors]``
or ``python benchmarks/kernel_speed.py --against /tmp/old-tree [--repeats 5]``
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import machine_load, table, timed_interleaved  # noqa: E402

from shallow import CoulombFriction, EarthPressure, Numerics, Rain, Step, run  # noqa: E402
from shallow.problems import dambreak_scene  # noqa: E402
from shallow.problems.column import column_scene  # noqa: E402
from shallow.reference import step as numpy_step  # noqa: E402

CELLS, LENGTH, DAM, H_LEFT, H_RIGHT, DT = 1000, 40.0, 20.0, 1.0, 0.1, 1e-3
MU, RAIN_RADIUS = 0.1, 5.0
AGREE_TOL = 1e-10     # max |difference| in h and hu (values O(1)): round-off over the run


def scene(effects, steps):
    if effects == "column a=7.7":
        return column_scene(7.7, "planar", cells=CELLS, length=30.0, t_end=1.5 * steps * DT)
    extra = []
    if "friction" in effects:
        extra.append(CoulombFriction(MU))
    if "rain" in effects:     # rains throughout the run: t_f = steps * dt
        extra.append(Rain(radius=RAIN_RADIUS, fall_height=(steps * DT) ** 2))
    base = dambreak_scene(Step(at=DAM, h_left=H_LEFT, h_right=H_RIGHT), length=LENGTH,
                          cells=CELLS, t_end=1.5 * steps * DT)
    return base.replace(effects=(EarthPressure(1.0),) + tuple(extra), contain_front=False)


def ours(sc, steps):
    r = run(sc, Numerics(dt=DT, stop_at_rest=False, max_steps=steps))
    assert r.steps == steps and r.dt_reductions == 0 and r.retakes == 0
    return r.h.copy(), r.hu.copy()


def numpy_loop(sc, steps):
    grid = sc.grid
    h, hu = sc.initial_state()
    g = sc.g
    gK = sc.K * g
    mu = sc.friction.mu if sc.friction else None
    rain = sc.rain
    weight = grid.overlap_fraction(-rain.radius, rain.radius) if rain else None
    h_dry = Numerics().dry_depth(sc.eps)
    hu[h <= h_dry] = 0.0
    t = 0.0
    for _ in range(steps):
        depth = rain.depth_between(t, t + DT, g) if rain else 0.0
        h, hu = numpy_step(h, hu, grid, DT, gK, g, "roe", h_dry, mu=mu, rain_depth=depth,
                           rain_weight=weight)
        t += DT
    return h, hu


def pyclaw_setup(sc, steps):
    """A PyClaw solver on the same grid, data and dt; returns a run() closure."""
    from clawpack import pyclaw, riemann

    h0, hu0 = sc.initial_state()

    def go():
        solver = pyclaw.ClawSolver1D(riemann.shallow_roe_with_efix_1D)
        solver.kernel_language = "Fortran"
        solver.order = 1
        solver.bc_lower[0] = pyclaw.BC.wall
        solver.bc_upper[0] = pyclaw.BC.wall
        solver.dt_variable = False
        solver.dt_initial = DT
        solver.dt = DT
        solver.cfl_max = 1.0
        solver.cfl_desired = 0.9
        solver.max_steps = steps + 10
        solver.verbosity = 0
        x = pyclaw.Dimension(0.0, LENGTH, CELLS, name="x")
        domain = pyclaw.Domain(x)
        state = pyclaw.State(domain, 2)
        state.problem_data["grav"] = sc.K * sc.g
        state.q[0, :] = h0
        state.q[1, :] = hu0
        solution = pyclaw.Solution(state, domain)
        solver.setup(solution)
        solver.evolve_to_time(solution, steps * DT)
        taken = solver.status["numsteps"]
        return state.q[0].copy(), state.q[1].copy(), taken

    return go


def compile_seconds():
    """Time to the first results of both schemes with an empty numba cache (a fresh
    process): the schemes' loops compiled side by side, as a fresh report does
    (``shallow.jitcache.compile_side_by_side``; in sequence on one core)."""
    code = ("import time; t=time.perf_counter(); from shallow import run, Numerics, jitcache; "
            "from shallow.problems import dambreak_scene; sc = dambreak_scene(cells=50, t_end=0.01); "
            "jitcache.compile_side_by_side([lambda: run(sc), lambda: run(sc, Numerics(order=2))]); "
            "print(time.perf_counter()-t)")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             env=env, timeout=900)
    return float(out.stdout.strip().splitlines()[-1]) if out.returncode == 0 else float("nan")


CASES = ("roe", "roe+friction+rain", "column a=7.7")


def wide_vector_env():
    """numba settings for 512-bit vectors on an AVX-512 host (None if it has none).

    LLVM prefers 256-bit vectors on such CPUs by default (``prefer-256-bit``);
    ``NUMBA_CPU_FEATURES`` with ``-prefer-256-bit`` lifts that. Elementwise
    IEEE arithmetic and our explicit reductions give the same bits at either
    width, so this changes the speed, not the results (checked below).
    """
    import llvmlite.binding as ll
    features = ll.get_host_cpu_features().flatten()
    if "+avx512f" not in features.split(","):
        return None
    return {"NUMBA_CPU_NAME": ll.get_host_cpu_name(),
            "NUMBA_CPU_FEATURES": features + ",-prefer-256-bit"}


def ours_in_subprocess(env, case_index, steps, cache):
    """One timed run of our kernel on CASES[case_index], in a fresh process with ``env``
    (compiled code loaded and warmed first); returns (wall s of the run, h, hu)."""
    with tempfile.TemporaryDirectory() as out_dir:
        out = os.path.join(out_dir, "ours.npz")
        full = dict(os.environ, NUMBA_CACHE_DIR=cache, **env)
        done = subprocess.run([sys.executable, os.path.abspath(__file__), "--ours-only", out,
                               "--case", str(case_index), "--steps", str(steps)],
                              capture_output=True, text=True, env=full, timeout=3600)
        if done.returncode != 0:
            raise RuntimeError(done.stderr.strip().splitlines()[-1])
        with np.load(out) as z:
            return float(z["wall"]), z["h"], z["hu"]


def ours_only(path, case_index, steps):
    """Time one run of our kernel on one case (after a warm-up); save it to ``path``."""
    sc = scene(CASES[case_index], steps)
    ours(sc, 10)
    (h, hu), wall, _ = timed_interleaved({"ours": lambda: ours(sc, steps)}, 1)["ours"]
    np.savez(path, wall=wall, h=h, hu=hu)


TREE_CASES = CASES + ("column a=7.7, MUSCL",)
TREE_SNIPPET = """
import sys, time
from dataclasses import replace
import numpy as np
from shallow import CoulombFriction, EarthPressure, Grid, Numerics, Rain, Scene, Step, run
from shallow.problems.column import column_scene
case, steps, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
dt = {dt!r}
if case.startswith("column"):
    sc = column_scene(7.7, "planar", cells={cells}, length=30.0, t_end=1.5 * steps * dt)
else:
    # the dam break built from Scene itself: the builders' signatures change between trees
    extra = (CoulombFriction({mu}), Rain(radius={rr}, fall_height=(steps * dt) ** 2))
    sc = Scene(grid=Grid("planar", {length}, {cells}),
               initial=Step(at={dam}, h_left={hl}, h_right={hr}),
               effects=(EarthPressure(1.0),) + (extra if "rain" in case else ()),
               t_end=1.5 * steps * dt, front_threshold=1e-3 * {hl}, contain_front=False)
num = Numerics(dt=dt, stop_at_rest=False, **(dict(order=2) if "MUSCL" in case else {{}}))
run(sc, replace(num, max_steps=10))
t0 = time.perf_counter()
r = run(sc, replace(num, max_steps=steps))
wall = time.perf_counter() - t0
assert r.steps == steps
np.savez(out, wall=wall, h=r.h, hu=r.hu)
""".format(dt=DT, cells=CELLS, hl=H_LEFT, hr=H_RIGHT, dam=DAM, length=LENGTH, mu=MU,
           rr=RAIN_RADIUS)


def tree_run(tree, case, steps):
    """One timed run of ``case`` with the package of ``tree``, in a fresh process."""
    with tempfile.TemporaryDirectory() as out_dir:
        out = os.path.join(out_dir, "run.npz")
        env = dict(os.environ, PYTHONPATH=tree)
        done = subprocess.run([sys.executable, "-c", TREE_SNIPPET, case, str(steps), out],
                              capture_output=True, text=True, env=env, cwd=tree, timeout=3600)
        if done.returncode != 0:
            raise RuntimeError(f"{tree}: {done.stderr.strip().splitlines()[-1]}")
        with np.load(out) as z:
            return float(z["wall"]), z["h"].copy(), z["hu"].copy()


def against(other, steps, reps):
    """This tree's kernel beside ``other``'s, round-robin in fresh processes."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    trees = {"this tree": here, "other tree": os.path.abspath(other)}
    updates = CELLS * steps
    print(f"{CELLS} cells, dt = {DT}, {steps} steps, medians of {reps} runs per tree, "
          f"round-robin, fresh process per run; load average {machine_load():.2f} on "
          f"{os.cpu_count()} cores")
    for name, tree in trees.items():
        commit = subprocess.run(["git", "-C", tree, "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", tree, "status", "--porcelain", "shallow"],
                               capture_output=True, text=True).stdout.strip()
        print(f"  {name}: {tree} at {commit}{' + uncommitted shallow/ edits' if dirty else ''}")
    for tree in trees.values():                  # compile / load both trees' caches first
        for case in TREE_CASES:
            tree_run(tree, case, 10)
    walls = {(c, k): [] for c in TREE_CASES for k in trees}
    last = {}
    for _ in range(reps):
        for case in TREE_CASES:
            for k, tree in trees.items():
                w, h, hu = tree_run(tree, case, steps)
                walls[(case, k)].append(w)
                last[(case, k)] = (h, hu)
    rows = []
    for case in TREE_CASES:
        med = {k: float(np.median(walls[(case, k)])) for k in trees}
        for k in trees:
            ws = walls[(case, k)]
            rows.append((case, k, updates / med[k] / 1e6,
                         f"{updates / max(ws) / 1e6:.1f}-{updates / min(ws) / 1e6:.1f}",
                         med["other tree"] / med[k]))
        (ha, hua), (hb, hub) = last[(case, "this tree")], last[(case, "other tree")]
        same = np.array_equal(ha, hb) and np.array_equal(hua, hub)
        rows.append((case, "final states bit-identical", float("nan"), "yes" if same else "NO",
                     float("nan")))
    print()
    print(table(rows, ["case", "tree", "M cell-updates/s (wall)", "slowest-fastest run",
                       "other tree's time / this"]))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=5000)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--wide-vectors", action="store_true",
                   help="also time our kernel compiled for 512-bit vectors (AVX-512 hosts)")
    p.add_argument("--against", metavar="TREE",
                   help="time this tree's kernel side by side with another checkout's")
    p.add_argument("--ours-only", metavar="NPZ", help=argparse.SUPPRESS)
    p.add_argument("--case", type=int, default=0, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    steps, reps = args.steps, args.repeats
    if args.ours_only:
        return ours_only(args.ours_only, args.case, steps)
    if args.against:
        return against(args.against, steps, reps)
    updates = CELLS * steps
    print(f"{CELLS} cells, dt = {DT}, {steps} steps, medians of {reps} runs; "
          f"load average {machine_load():.2f} on {os.cpu_count()} cores")
    print(f"numba compile time (fresh cache, separate process, both schemes side by side): "
          f"{compile_seconds():.1f} s")

    try:
        here = os.getcwd()
        with tempfile.TemporaryDirectory() as tmp:    # PyClaw writes pyclaw.log into the cwd
            os.chdir(tmp)
            try:
                from clawpack import pyclaw  # noqa: F401
            finally:
                os.chdir(here)
        have_pyclaw = True
    except ImportError:
        have_pyclaw = False
        print("PyClaw: clawpack is not installed (bash benchmarks/setup_pyclaw.sh); skipped")

    rows, checks = [], []
    wide_env = wide_vector_env() if args.wide_vectors else None
    if args.wide_vectors and wide_env is None:
        print("--wide-vectors: this CPU has no AVX-512; skipped")
    if wide_env is not None:
        wide_cache = tempfile.mkdtemp(prefix="numba-wide-")
        ours_in_subprocess(wide_env, 0, 10, wide_cache)         # compile once, untimed
        print(f"512-bit vectors: NUMBA_CPU_NAME={wide_env['NUMBA_CPU_NAME']} "
              "NUMBA_CPU_FEATURES=<the host's features>,-prefer-256-bit (one fresh process "
              "per timed run, its own numba cache, warmed first; round-robin with the others)")
    for i, case in enumerate(CASES):
        sc = scene(case, steps)
        ours(sc, 10)                                   # load the compiled code first
        fns = {"ours": lambda: ours(sc, steps), "numpy": lambda: numpy_loop(sc, steps)}
        if case == "roe" and have_pyclaw:
            go = pyclaw_setup(sc, steps)
            go()
            fns["pyclaw"] = go
        wide_runs = []
        if wide_env is not None:
            fns["wide"] = lambda: wide_runs.append(ours_in_subprocess(wide_env, i, steps,
                                                                      wide_cache))
        timing = timed_interleaved(fns, reps, spread=True)
        (h_a, hu_a), w_a, c_a, lo_a, hi_a = timing["ours"]
        (h_b, hu_b), w_b, c_b, _, _ = timing["numpy"]
        rows.append((case, "ours (numba)", updates / w_a / 1e6, updates / c_a / 1e6,
                     f"{updates / hi_a / 1e6:.1f}-{updates / lo_a / 1e6:.1f}", 1.0))
        rows.append((case, "numpy reference", updates / w_b / 1e6, updates / c_b / 1e6, "",
                     w_b / w_a))
        if wide_runs:
            walls = [w for w, _, _ in wide_runs]
            w_w, h_w, hu_w = float(np.median(walls)), wide_runs[-1][1], wide_runs[-1][2]
            rows.append((case, "ours, 512-bit vectors", updates / w_w / 1e6, float("nan"),
                         f"{updates / max(walls) / 1e6:.1f}-{updates / min(walls) / 1e6:.1f}",
                         w_w / w_a))
            checks.append((case, "512-bit vs default build (bits)",
                           float(np.max(np.abs(h_w - h_a))), float(np.max(np.abs(hu_w - hu_a))),
                           0.0))
        checks.append((case, "ours vs numpy", float(np.max(np.abs(h_a - h_b))),
                       float(np.max(np.abs(hu_a - hu_b))), AGREE_TOL))
        if "pyclaw" in timing:
            (h_c, hu_c, taken), w_c, c_c, _, _ = timing["pyclaw"]
            assert taken == steps, f"PyClaw took {taken} steps, not {steps}"
            rows.append((case, "PyClaw Roe+efix (Fortran)", updates / w_c / 1e6,
                         updates / c_c / 1e6, "", w_c / w_a))
            checks.append((case, "ours vs PyClaw", float(np.max(np.abs(h_a - h_c))),
                           float(np.max(np.abs(hu_a - hu_c))), AGREE_TOL))
    if wide_env is not None:
        shutil.rmtree(wide_cache, ignore_errors=True)
    print()
    print(table(rows, ["case", "implementation", "M cell-updates/s (wall)",
                       "M cell-updates/s (CPU)", "slowest-fastest run", "ours faster by (wall)"]))
    print()
    print(table([c + ("yes" if max(c[2], c[3]) <= c[4] else "NO",) for c in checks],
                ["case", "check", "max|dh|", "max|dhu|", "tolerance", "agrees"]))


if __name__ == "__main__":
    main()
