"""What the report is doing, on stderr: its stages with elapsed time, progress bars, compiling.

``Stages(quiet=False)`` prints one line per stage as it starts and ends::

    [   0.0 s] grains: reading the runs in data/grains
    [   0.1 s] grains: 43 runs (0.1 s)

and hands out tqdm progress bars (:meth:`Stages.bar`) on stderr for the
sweeps. ``quiet=True`` silences all of it. Nothing here touches results.
"""
from __future__ import annotations

import contextlib
import functools
import glob
import os
import sys
import time


def kernels_cached() -> bool:
    """True if numba's on-disk cache holds the shallow-water kernels (no compile ahead)."""
    from shallow import jitcache      # the caches of the sources as they are now
    return bool(glob.glob(os.path.join(jitcache.cache_dir(), "**", "*.nbi"), recursive=True))


class Stages:
    """Stage lines with elapsed time and progress bars on ``stream`` (stderr)."""

    def __init__(self, quiet=False, stream=None):
        self.quiet = bool(quiet)
        self.stream = stream or sys.stderr
        self.start = time.perf_counter()
        self.timings = {}

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def say(self, text) -> None:
        if not self.quiet:
            self.stream.write(f"[{self.elapsed():6.1f} s] {text}\n")
            self.stream.flush()

    @contextlib.contextmanager
    def stage(self, name, what=""):
        """Time a stage; ``yield`` a dict whose ``done`` entry is printed at its end."""
        self.say(f"{name}: {what}" if what else f"{name} ...")
        t = time.perf_counter()
        info = {"done": ""}
        yield info
        self.timings[name] = time.perf_counter() - t
        self.say(f"{name}: {info['done'] + ' ' if info['done'] else ''}"
                 f"({self.timings[name]:.1f} s)")

    def bar(self, total, desc):
        """A tqdm bar on the stream (None when quiet or tqdm is missing)."""
        if self.quiet:
            return None
        try:
            from tqdm import tqdm
        except ImportError:  # pragma: no cover
            return None
        return tqdm(total=total, desc=desc, file=self.stream, leave=False, mininterval=0.2)

    def compiling_notice(self) -> None:
        """Say so when the first solver call will compile the kernels."""
        if not kernels_cached():
            self.say("compiling the shallow-water kernels (first run after install or an edit "
                     "of the solver: the two schemes side by side, about 15 s on two idle "
                     "cores; cached afterwards)")

    def warm_up(self, numerics_list) -> None:
        """Compile (or load from the cache) the kernels in this process, before any fork.

        Worker processes forked afterwards inherit them instead of each
        compiling or loading its own copy. In a fresh cache the schemes'
        loops compile side by side (:func:`shallow.jitcache.compile_side_by_side`),
        then load here.
        """
        from shallow import jitcache
        from shallow.problems.column import solve_column
        compiling = not kernels_cached()
        if compiling:
            self.compiling_notice()
        with self.stage("kernels", "compiling" if compiling else "loading") as st:
            t = time.perf_counter()
            calls = [functools.partial(solve_column, dict(aspect=2.0, cells=50), numerics)
                     for numerics in numerics_list]
            if compiling:
                # one loop per scheme: the schemes compile side by side, one per core
                first_of_scheme = {}
                for numerics, call in zip(numerics_list, calls):
                    first_of_scheme.setdefault(numerics.order, call)
                jitcache.compile_side_by_side(first_of_scheme.values())   # runs them here too
                calls = [c for c in calls if c not in first_of_scheme.values()]
            for call in calls:
                call()
            # the cache can hold some kernels and not others (an older run of one scheme)
            st["done"] = ("ready" if compiling or time.perf_counter() - t < 5.0
                          else "compiled (the cache did not hold them all)")
