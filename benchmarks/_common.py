"""Shared helpers for the benchmarks: timing by medians, plain-text tables.

Timings are never asserted anywhere; they are printed, side by side from one
session, as medians of repeated runs (wall clock and this process's CPU time:
the machine is shared, so CPU time is the steadier of the two).
"""
from __future__ import annotations

import os
import statistics
import time

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")


def timed(fn, repeats=5):
    """Run ``fn()`` ``repeats`` times; return (last result, median wall s, median CPU s)."""
    walls, cpus = [], []
    out = None
    for _ in range(repeats):
        c0 = time.process_time()
        w0 = time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    return out, statistics.median(walls), statistics.median(cpus)


def table(rows, headers):
    """Format rows (sequences) under headers as an aligned plain-text table."""
    cells = [[str(h) for h in headers]] + [[_fmt(v) for v in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _fmt(v):
    if isinstance(v, float):
        if v != v:
            return "-"
        if abs(v) >= 1e4 or (abs(v) < 1e-2 and v != 0):
            return f"{v:.3g}"
        return f"{v:.3f}" if abs(v) < 10 else f"{v:.1f}"
    return str(v)


def machine_load():
    """The 1-minute load average (context for the timings)."""
    try:
        return os.getloadavg()[0]
    except OSError:
        return float("nan")


def timed_interleaved(fns, repeats=5, spread=False):
    """Time several callables round-robin (so slow drifts of the machine's
    load hit all alike); returns {key: (last result, median wall, median CPU)},
    with ``spread`` also the fastest and slowest wall times:
    {key: (last result, median wall, median CPU, min wall, max wall)}."""
    walls = {k: [] for k in fns}
    cpus = {k: [] for k in fns}
    outs = {}
    for _ in range(repeats):
        for k, fn in fns.items():
            c0 = time.process_time()
            w0 = time.perf_counter()
            outs[k] = fn()
            walls[k].append(time.perf_counter() - w0)
            cpus[k].append(time.process_time() - c0)
    if spread:
        return {k: (outs[k], statistics.median(walls[k]), statistics.median(cpus[k]),
                    min(walls[k]), max(walls[k])) for k in fns}
    return {k: (outs[k], statistics.median(walls[k]), statistics.median(cpus[k])) for k in fns}
