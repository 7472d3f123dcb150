"""The summary of the stored data (the numbers quoted in docs/grains.md)."""

import pytest

from grains.summary import summarise_data, to_markdown

from .conftest import DATA


@pytest.fixture(scope="module")
def summary():
    return summarise_data(DATA)


def test_fit_uses_every_sweep_run(summary):
    fit = summary["sweep_fit_runout"]
    n_runs = sum(p["runout"]["n"] for p in summary["sweep_per_aspect"].values())
    assert fit["points"] == n_runs >= 24
    assert fit["prefactor_ci"][0] < fit["prefactor"] < fit["prefactor_ci"][1]
    assert fit["exponent_ci"][0] < fit["exponent"] < fit["exponent_ci"][1]
    assert set(summary["sweep_per_aspect"]) == {2, 3, 4, 6, 7.7, 9.1, 12, 15}


def test_width_study_has_three_widths(summary):
    # the width series grows (90 and 120 d boxes, issue 13): these three stay
    assert {30.0, 40.0, 60.0} <= set(summary["width_study"][4.0])
    assert {30.0, 40.0} <= set(summary["width_study"][7.7])


def test_markdown_has_every_table(summary):
    text = to_markdown(summary)
    for heading in ("Fits over the aspect sweep", "Aspect sweep per aspect",
                    "Ensembles with snapshots", "Width study", "Numerics"):
        assert heading in text
