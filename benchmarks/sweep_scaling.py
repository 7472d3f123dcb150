"""Sweep speed-up on the local cores, and the 28-run paper sweep's wall time.

The paper sweep: the 14 aspect ratios of ``infra.paper.ASPECTS`` x planar
and axisymmetric, 1000 cells, the default numerics, no cache. Timed, in one
session: serial (one process), the default process pool with 2 workers,
and the Dask path (:mod:`shallow.distributed`) on a local cluster of 1 and of
2 single-threaded workers. Cluster start-up is timed separately; the first
sweep on a fresh cluster ("cold": the workers load the compiled kernels) and
the median of ``--repeats`` further sweeps ("warm") are both shown. At 1000
cells a whole run takes milliseconds, so the same sweep is repeated at
``--scaling-cells`` (default 4000) to measure the parallel speed-up.

Run: ``python benchmarks/sweep_scaling.py [--repeats 3]`` (needs the dask extra)
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import machine_load, table  # noqa: E402

from shallow import Numerics  # noqa: E402
from infra.paper import ASPECTS  # noqa: E402
from shallow.sweep import column_points, run_sweep  # noqa: E402

LIMIT_S = 10.0


def wall(fn):
    t = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t


def measure(points, numerics, repeats):
    """Rows [how, cluster start, cold, warm median, same runouts] for the four ways."""
    from dask import distributed

    from shallow import distributed as sd

    rows = []
    reference = None

    def record(name, startup, times, table_):
        nonlocal reference
        reference = table_ if reference is None else reference
        same = bool((table_["runout"].to_numpy() == reference["runout"].to_numpy()).all())
        warm = statistics.median(times[1:]) if len(times) > 1 else times[0]
        rows.append([name, startup, times[0], warm, same])

    def sweep_times(fn):
        outs = [wall(fn) for _ in range(repeats + 1)]
        return [t for _, t in outs], outs[0][0]

    times, tab = sweep_times(lambda: run_sweep(points, numerics, workers=1, progress=False))
    record("serial (1 process)", 0.0, times, tab)
    times, tab = sweep_times(lambda: run_sweep(points, numerics, workers=2, progress=False))
    record("process pool, 2 workers", 0.0, times, tab)
    for n in (1, 2):
        t0 = time.perf_counter()
        with distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                      dashboard_address=None) as cluster, \
                distributed.Client(cluster):
            startup = time.perf_counter() - t0
            address = cluster.scheduler_address
            times, tab = sweep_times(lambda: sd.run_sweep_dask(points, numerics,
                                                                scheduler=address,
                                                                progress=False))
        record(f"dask local cluster, {n} worker{'s' if n > 1 else ''}", startup, times, tab)
    base = rows[0][3]
    for r in rows:
        r.insert(4, base / r[3])
    return rows


HEAD = ["how", "cluster start s", "cold sweep s", "warm sweep s (median)", "speed-up vs serial",
        "same runouts"]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--scaling-cells", type=int, default=4000,
                   help="cells of the heavier copy of the sweep used for the speed-up")
    args = p.parse_args(argv)
    numerics = Numerics()
    print(f"{os.cpu_count()} cores, load average {machine_load():.2f}; warm = median of "
          f"{args.repeats} sweeps after the first (cold) one")
    run_sweep(column_points(aspects=(2.0,), cells=(100,)), numerics, workers=1, progress=False)
    for cells in (1000, args.scaling_cells):
        points = column_points(geometries=("planar", "axisymmetric"), aspects=ASPECTS,
                               cells=(cells,))
        print(f"\n{len(points)} runs (14 aspects x 2 geometries), {cells} cells")
        rows = measure(points, numerics, args.repeats if cells == 1000 else 1)
        print(table(rows, HEAD))
        print(f"speed-up of the Dask sweep from 1 to 2 local workers: "
              f"{rows[2][3] / rows[3][3]:.2f}x (warm)")
        if cells == 1000:
            total = rows[3][1] + rows[3][2]
            print(f"28-run paper sweep on a fresh 2-worker local cluster, start-up + cold sweep: "
                  f"{total:.2f} s wall ({'within' if total <= LIMIT_S else 'OVER'} the "
                  f"{LIMIT_S:g} s budget); warm sweep {rows[3][3]:.2f} s")


if __name__ == "__main__":
    main()
