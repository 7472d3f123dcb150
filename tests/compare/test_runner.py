"""compare.sweeps.Runner: cached points are read in the parent; kernels load only to solve."""
import json

import numpy as np

from compare.accuracy import ACCURATE
from compare.calibrate import column_point
from compare.sweeps import Runner


def test_the_runner_loads_kernels_and_starts_a_pool_only_when_it_solves(tmp_path):
    calls = []
    points = [column_point(2.0, 0.45, 50), column_point(3.0, 0.45, 50)]
    first = Runner(ACCURATE.numerics, str(tmp_path), 1, warm_up=lambda: calls.append("a"))
    solved = first.results(points)
    assert calls == ["a"]                       # once, however many points
    again = Runner(ACCURATE.numerics, str(tmp_path), 2, warm_up=lambda: calls.append("b"))
    read = again.results(points + points[:1])
    assert calls == ["a"] and again._pool is None          # all cached: no kernel, no pool
    rows = lambda rs: [json.dumps(r[0], sort_keys=True, default=str) for r in rs]   # NaN-safe
    assert rows(read) == rows(solved) + rows(solved[:1])
    assert all(np.array_equal(x[2], y[2]) for x, y in zip(read, solved))
