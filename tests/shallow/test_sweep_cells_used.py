"""A sweep row says how many cells its run used when the solver grew the domain."""
import shallow.problems.column as column
from shallow.numerics import Numerics
from shallow.sweep import _compute_point, column_points


def test_a_grown_domain_reports_the_cells_it_ran_on(monkeypatch):
    (point,) = column_points(aspects=(2.0,), cells=(100,))
    row, r, h = _compute_point(point, Numerics())
    assert row["cells_used"] == row["cells"] == 100 == r.size        # room enough: no growth
    # a domain far too short: solve_column grows it (1.5 x length and cells) until the front fits
    monkeypatch.setattr(column, "auto_length", lambda *a, **k: 3.0)
    grown, r, h = _compute_point(point, Numerics())
    assert grown["cells"] == 100 and grown["cells_used"] == r.size > 100
    # the cell size is kept: length / cells_used is the starting 3 r0 / 100
    assert abs(grown["length"] / grown["cells_used"] - 0.03) < 0.03 * 0.02
