"""Ensembles: one CSV row per run, parallel equals serial, resume reuses runs."""

import json
import os

import pandas as pd
import pytest

from grains.ensemble import COLUMNS, run_ensemble


def test_rows_and_parallel_equals_serial(tmp_path):
    kw = dict(aspects=[1.5, 2.0], seeds=[0, 1], widths=[10.0], progress=False)
    serial = run_ensemble(out_dir=tmp_path / "s", workers=1, **kw)
    parallel = run_ensemble(out_dir=tmp_path / "p", workers=2, **kw)
    assert len(serial) == 4
    df = pd.read_csv(tmp_path / "s" / "ensemble.csv")
    assert tuple(df.columns) == COLUMNS
    assert list(zip(df["aspect"], df["seed"])) == [(1.5, 0), (1.5, 1), (2.0, 0), (2.0, 1)]
    for a, b in zip(serial, parallel):
        assert a["runout"] == b["runout"] and a["grains"] == b["grains"]
    for _, row in df.iterrows():
        meta = json.loads((tmp_path / "s" / row["file"].replace(".npz", ".json")).read_text())
        assert meta["runout"] == pytest.approx(row["runout"], rel=1e-12)


def test_resume_reuses_finished_runs(tmp_path):
    kw = dict(aspects=[1.5], seeds=[0], widths=[10.0], progress=False, out_dir=tmp_path)
    first = run_ensemble(**kw)
    stamp = os.path.getmtime(tmp_path / first[0]["file"])
    again = run_ensemble(resume=True, **kw)
    assert again == first
    assert os.path.getmtime(tmp_path / first[0]["file"]) == stamp
    # a finished run is reused only for the very parameters it was made with
    with pytest.raises(ValueError, match=r"iterations 10 \(stored\) != 30"):
        run_ensemble(resume=True, iterations=30, **kw)
    assert os.path.getmtime(tmp_path / first[0]["file"]) == stamp


def test_bad_arguments(tmp_path):
    with pytest.raises(ValueError, match="workers"):
        run_ensemble([2.0], [0], tmp_path, widths=[10.0], workers=0, progress=False)
    with pytest.raises(ValueError, match="aspect"):
        run_ensemble([-1.0], [0], tmp_path, progress=False)
