"""Hard-case matrix (issue 7, item 1): every cell of tests/robustness/matrix.py.

Default tier: every cell at <= 1000 cells (about 3 s together). Slow tier
(``-m slow``): 4000 and 16000 cells, and the paper's fixed dt = 1e-3 at
16000 cells. The table with the numbers is in docs/robustness.md.
"""
import pytest

from .matrix import CELLS, Cell, check_cell

# cells that fail because of a known solver defect: {cell id: reason}. Empty:
# every cell passes, the hardest ones included (nothing is skipped).
KNOWN_DEFECTS: dict = {}


def _param(cell: Cell):
    marks = [pytest.mark.slow] if cell.slow else []
    if cell.id in KNOWN_DEFECTS:
        marks.append(pytest.mark.xfail(strict=True, reason=KNOWN_DEFECTS[cell.id]))
    return pytest.param(cell, id=cell.id, marks=marks)


@pytest.mark.parametrize("cell", [_param(c) for c in CELLS])
def test_hard_case(cell):
    row = check_cell(cell)
    assert row["ok"], f"{cell.id}: " + "; ".join(row["failures"])


def test_matrix_covers_the_axes():
    """The axes of issue 7 are all present, in both geometries, the hardest
    combinations in the default tier."""
    for geometry in ("planar", "axisymmetric"):
        cells = [c for c in CELLS if c.geometry == geometry]
        p = [c.column_params() for c in cells]
        assert {0.5, 2.0, 30.0, 50.0} <= {x["aspect"] for x in p}
        # eps above 1e-5 h_i is rejected by column_scene (tests/shallow/test_eps_bound.py)
        assert {0.0, 1e-12, 1e-7, 1e-6} <= {x["eps"] for x in p}
        assert {50, 16000} <= {x["cells"] for x in p}
        assert {0.0, 0.05, 0.45, 2.0} <= {x["mu"] for x in p}
        assert {0.5, 1.0, 2.0} <= {x["K"] for x in p}
        assert {0.01, 0.1, 1.0} <= {x["h_i"] for x in p}
        assert {0.1, 1.0} <= {c.cfl for c in cells}
        assert any(c.reduced for c in cells)
        fast = [c for c in cells if not c.slow]
        for a in (30.0, 50.0):
            assert any(c.column_params()["aspect"] == a and c.column_params()["eps"] == 0.0
                       for c in fast)


def test_check_cell_detects_a_failure(monkeypatch):
    """The checks can fail: a tampered ledger is reported as a mass error."""
    from shallow import ledger as L
    from shallow.problems import column as col

    real = col.solve_column

    def leaky(params, numerics=None, **kw):
        r = real(params, numerics, **kw)
        r.ledger[L.RAIN_VOLUME] *= 1 + 1e-9
        return r

    monkeypatch.setattr(col, "solve_column", leaky)
    row = check_cell(Cell("paper", "planar", {"cells": 200}))
    assert not row["ok"] and any("mass" in f for f in row["failures"])


def test_max_steps_ending_is_not_reported_as_t_end():
    """A run cut by Numerics.max_steps ends neither at rest nor at t_end."""
    from shallow import Numerics
    from shallow.problems import column_scene
    from shallow.solver import run
    r = run(column_scene(cells=200), Numerics(max_steps=10))
    assert not r.stopped and r.t < r.scene.t_end and r.steps == 10


def test_max_steps_ending_is_flagged_in_the_summary():
    from shallow import Numerics
    from shallow.problems import column_scene
    from shallow.solver import run
    s = run(column_scene(cells=200), Numerics(max_steps=10)).summary()
    assert s["ended_by"] == "max_steps" and s["stopped"] is False and s["steps"] == 10


@pytest.mark.slow
def test_fine_grid_duration_is_robust_to_round_off():
    from shallow import Numerics
    from shallow.problems.column import solve_column
    p = dict(aspect=50, geometry="axisymmetric", eps=0.0, cells=16000)
    a = solve_column(p, Numerics()).summary()
    b = solve_column(p, Numerics(), times=(0.5,)).summary()
    assert abs(a["runout"] - b["runout"]) <= 1e-4 * a["runout"]      # the runout is robust
    assert abs(a["duration"] - b["duration"]) <= 0.01 * a["duration"]
