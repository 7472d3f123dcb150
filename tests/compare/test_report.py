"""The report end to end on a reduced set (quick sweeps, coarse grid, synthetic grains)."""
import json
import os

import numpy as np
import pandas as pd
import pytest

from compare.figures import FIGURES
from compare.report import build_report

from .synthetic import write_ensemble

CELLS = 100


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    root = tmp_path_factory.mktemp("report")
    write_ensemble(root / "grains", aspects=(7.7, 9.1), seeds=(0, 1))
    out = root / "out"
    info = build_report(str(out), quick=True, cells=CELLS, grains_dir=str(root / "grains"),
                        n_boot=20, progress=False)
    return out, info


def test_every_figure_is_a_png(report):
    out, info = report
    assert len(info["figures"]) == len(FIGURES) >= 9
    for name in FIGURES:
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_laws_table_is_complete_and_finite(report):
    out, _ = report
    laws = pd.read_csv(out / "laws.csv")
    from infra.paper import LAWS
    assert len(laws) == len(LAWS)
    cols = ["prefactor", "exponent", "prefactor_lo", "prefactor_hi", "prefactor_rel_diff",
            "exponent_diff", "value_rel_diff_mid"]
    assert np.all(np.isfinite(laws[cols].to_numpy()))


def test_comparison_table_is_finite(report):
    out, _ = report
    c = pd.read_csv(out / "comparison.csv")
    assert set(c["aspect"]) == {7.7, 9.1}
    scal = c[c["quantity"].isin(["runout", "duration", "duration_99", "runout_mu_fit",
                                 "duration_99_mu_fit"])]
    assert len(scal) == 10
    assert np.all(np.isfinite(scal[["shallow_water", "grains_mean", "grains_std",
                                    "relative_difference"]].to_numpy()))
    prof = c[c["quantity"].isin(["h", "u"])]
    assert len(prof) == 2 * 2 * 8
    assert np.all(np.isfinite(prof[["l1", "l1_relative", "l1_seed_mean"]].to_numpy()))
    assert np.all((prof["l1_relative"] >= 0) & (prof["l1_relative"] <= 1 + 1e-12))
    assert np.all(scal["seeds"] == 2)


def test_calibration_and_report_text(report):
    out, info = report
    cal = json.loads((out / "calibration.json").read_text())
    # the synthetic runs spread far less than any column (runout ~0.4 r0), so mu
    # sits at the upper bound of the search, and the calibration says so
    assert np.isfinite(cal["mu"]) and cal["interval"][0] <= cal["interval"][1]
    assert cal["at_bound"] is True
    text = (out / "report.md").read_text()
    for name in FIGURES:
        assert f"]({name})" in text
    assert "No grain data" not in text
    assert "laws.csv" in text and "comparison.csv" in text
    # the synthetic runs share one width: the width table is written, empty, and says so
    assert len(pd.read_csv(out / "width_study.csv")) == 0
    assert "No aspect ratio has grain runs in more than one box width." in text


def test_second_run_uses_the_cache(report):
    from compare.report import compute
    out, info = report
    again = compute(str(out), quick=True, cells=CELLS, grains_dir=str(out.parent / "grains"),
                    n_boot=20, progress=False)
    # every sweep point is read back from the cache: no solver run
    assert again["timings"]["sweeps"] < max(0.5 * info["timings"]["sweeps"], 0.5)


def test_report_without_grain_data_says_so(tmp_path):
    out = tmp_path / "out"
    info = build_report(str(out), quick=True, cells=CELLS, grains_dir=str(tmp_path / "none"),
                        progress=False, cache_dir=str(tmp_path / "cache"))
    assert info["grain_runs"] == 0 and info["mu"] is None
    text = (out / "report.md").read_text()
    assert "**No grain data.**" in text
    c = pd.read_csv(out / "comparison.csv")
    assert c["grains_mean"].isna().all() and c["l1"].isna().all()
    assert np.all(np.isfinite(c.loc[c["quantity"] == "runout", "shallow_water"]))
    for name in FIGURES:
        assert os.path.getsize(out / name) > 10_000
