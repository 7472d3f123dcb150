"""Shallow water against the grains' many-grain limit: tables, mu, saved files, figure, report, CLI.

The grain data are tiny synthetic runs in width-series directories; shallow
water is replaced by an exact stand-in, R_sw = 2 a / mu (+ a grid term), so
the calibration has a closed-form answer and the tests stay fast.
"""
import json
import os

import numpy as np
import pandas as pd
import pytest

import compare.studies.continuum as cc
from compare.accuracy import ACCURATE, Setting, richardson_error
from compare.report.figures.fig_continuum import plot as plot_continuum
from compare.sweeps import Runner
from grains.measure import continuum as gc

from .synthetic import write_synthetic_run

TINY = Setting("tiny", ACCURATE.numerics, cells=200, sweep_cells=100, description="test grids")
WIDTHS = (10.0, 14.0, 20.0)
SEEDS = (0, 1, 2)


def _law(aspect, width, seed):
    """Grain values of the synthetic runs: linear in d/W plus a seed wobble."""
    wobble = 0.05 * (seed - 1) * (1 + 0.3 * aspect / width)
    return {"runout": 3.0 * aspect - 40.0 / width + wobble,
            "duration_99": 2.0 + aspect + 10.0 / width - wobble,
            "final_height": 0.5 * aspect - 2.0 / width + 0.1 * wobble,
            "aspect_measured": aspect - 1.0 / width + 0.01 * wobble}


def write_width_series(root, aspects=(2.0, 3.0), widths=WIDTHS, seeds=SEEDS):
    """``root/width_a{a}_w{w}/`` with tiny runs and an ``ensemble.csv`` following :func:`_law`."""
    for a in aspects:
        for w in widths:
            d = os.path.join(root, f"width_a{a:g}_w{w:g}")
            rows = []
            for s in seeds:
                name = f"a{a:g}_w{w:g}_s{s}.npz"
                meta = write_synthetic_run(os.path.join(d, name), aspect=a, r0_d=w / 2, seed=s,
                                           n_snap=4)
                rows.append({"aspect": a, "seed": s, "grains": meta["grains"], "width": w,
                             "file": name, **_law(a, w, s)})
            pd.DataFrame(rows).to_csv(os.path.join(d, "ensemble.csv"), index=False)


class _Result:
    """What :func:`compare.studies.continuum.ShallowWater` reads of a solver result."""

    def __init__(self, point):
        a, mu, n = point["aspect"], point["mu"], point["cells"]
        self.runout = 2.0 * a / mu + 1.0 / n
        self.r = np.linspace(0.0, 1.0 + self.runout, 201)
        self.h = np.linspace(1.0, 0.0, 201)       # h >= 0.1 up to 90 % of the deposit

    def summary(self):
        return {"runout": self.runout, "duration": 4.0 + 0.5 * self.runout,
                "final_height": 1.0 / self.runout}


@pytest.fixture
def stand_in(monkeypatch):
    calls = []

    def solve(point, numerics):
        calls.append(point)
        return _Result(point)
    def results(self, points, desc=""):
        out = []
        for p in points:
            res = solve(p, self.numerics)
            out.append((res.summary(), res.r, res.h))
        return out
    monkeypatch.setattr(cc, "solve_column", solve)
    monkeypatch.setattr(Runner, "results", results)
    return calls


@pytest.fixture(scope="module")
def series(tmp_path_factory):
    root = tmp_path_factory.mktemp("continuum")
    write_width_series(str(root / "grains"))
    return root


@pytest.fixture
def result(series, stand_in):
    return cc.compare_continuum(str(series / "grains"), TINY, bootstrap=40)


def test_table_has_every_width_and_the_limit_with_shallow_water_at_the_measured_aspect(result):
    t = result["table"]
    assert len(t) == 2 * (len(WIDTHS) + 1)
    runs = result["runs"]
    for aspect in (2.0, 3.0):
        at = t[t["aspect"] == aspect]
        assert sorted(at["width"]) == sorted(WIDTHS) + [np.inf]
        for _, r in at[np.isfinite(at["width"])].iterrows():
            mine = runs[(runs["aspect"] == aspect) & (runs["width"] == r["width"])]
            assert r["runout"] == pytest.approx(mine["runout"].mean())
            assert r["aspect_used"] == pytest.approx(mine["aspect_measured"].mean())
        lim = at[~np.isfinite(at["width"])].iloc[0]
        sub = runs[runs["aspect"] == aspect]
        want = gc.limit(1.0 / sub["width"].to_numpy(), sub["runout"].to_numpy(),
                        sub["width"].to_numpy(), bootstrap=40)
        assert lim["runout"] == pytest.approx(want["limit"])
        assert [lim["runout_low"], lim["runout_high"]] == pytest.approx(want["interval"])
        # the law is linear in d/W: the limit is near its intercept 3a
        assert lim["runout"] == pytest.approx(3.0 * aspect, abs=0.1)
    # shallow water at each row's aspect, with the half-grid error of the stand-in
    for _, r in t.iterrows():
        fine = 2.0 * r["aspect_used"] / 0.45 + 1.0 / TINY.cells
        coarse = 2.0 * r["aspect_used"] / 0.45 + 2.0 / TINY.cells
        assert r["sw_runout"] == pytest.approx(fine)
        assert r["sw_runout_error"] == pytest.approx(richardson_error(fine, coarse))
        assert r["difference_runout"] == pytest.approx((r["sw_runout"] - r["runout"]) / r["runout"])
        assert r["sw_runout_thick"] == pytest.approx(0.9 * (1.0 + fine) - 1.0, abs=0.01 * fine)


def test_mu_inverts_the_stand_in_per_width_and_at_the_limit(result):
    mu, t = result["mu"], result["table"]
    assert set(mu["scope"]) == {"joint", "aspect"}
    for _, r in mu[mu["scope"] == "aspect"].iterrows():
        (a,) = r["aspects"]
        row = t[(t["aspect"] == a) & (t["width"] == r["width"])].iloc[0]
        # R = 2 a / mu + 1/sweep_cells, so mu = 2 a / (R - 1/sweep_cells)
        assert r["mu"] == pytest.approx(2 * row["aspect_used"] / (row["runout"] - 0.01), rel=1e-3)
        assert r["low"] <= r["mu"] <= r["high"]
    joint = mu[mu["scope"] == "joint"]
    assert sorted(joint["width"]) == sorted(WIDTHS) + [np.inf]
    assert not joint["degenerate"].any()
    # the limit's interval carries the bootstrap of the limits: wider than none
    lim = joint[~np.isfinite(joint["width"])].iloc[0]
    assert lim["high"] > lim["low"] and "extrapolation" in lim["interval_includes"]


def test_one_seed_at_a_width_is_flagged_degenerate(tmp_path, stand_in):
    write_width_series(str(tmp_path), aspects=(2.0,), widths=WIDTHS)
    write_width_series(str(tmp_path), aspects=(2.0,), widths=(28.0,), seeds=(0,))
    mu = cc.compare_continuum(str(tmp_path), TINY, bootstrap=20)["mu"]
    at28 = mu[mu["width"] == 28.0]
    assert list(at28["scope"]) == ["joint", "aspect"] and at28["degenerate"].all()
    assert np.all(at28["low"] == at28["high"])
    assert at28["mu"].iloc[0] == pytest.approx(at28["mu"].iloc[1])
    assert not mu[mu["width"] != 28.0]["degenerate"].any()


def test_too_few_widths_is_one_clear_error(tmp_path, stand_in):
    write_width_series(str(tmp_path), aspects=(2.0,), widths=(10.0, 14.0))
    with pytest.raises(ValueError, match="three box widths"):
        cc.compare_continuum(str(tmp_path), TINY, bootstrap=10)


def test_saved_files_figure_and_report_section(result, tmp_path):
    from compare.report.markdown import continuum_section
    cc.save_continuum(str(tmp_path), result)
    fits = json.loads((tmp_path / "continuum_fits.json").read_text())
    assert set(fits["aspects"]) == {"2", "3"}
    assert fits["aspects"]["2"]["limits"]["runout"]["forms"]["linear"]["coef"]
    runs = pd.read_csv(tmp_path / "continuum_runs.csv")
    assert len(runs) == 2 * len(WIDTHS) * len(SEEDS) and "runout_thick_r0" in runs
    mu = pd.read_csv(tmp_path / "continuum_mu.csv")
    assert set(mu["aspects"]) >= {"2;3", "2", "3"}
    png = plot_continuum(str(tmp_path), str(tmp_path / "figure_continuum.png"))
    data = open(png, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    text = continuum_section(str(tmp_path))
    assert "figure_continuum.png" in text and "### Verdict" in text and "In sum" in text
    lim = result["table"][~np.isfinite(result["table"]["width"])]
    for value in lim["runout"]:
        assert f"{value:.4g}" in text          # the numbers come from the table
    assert "μ fitted to the limits" in text


def test_empty_files_when_no_width_series(tmp_path):
    from compare.report.markdown import continuum_section
    cc.save_continuum(str(tmp_path), None)
    png = plot_continuum(str(tmp_path), str(tmp_path / "f.png"))
    assert os.path.getsize(png) > 10_000
    assert "No aspect ratio has grain runs at three box widths" in continuum_section(str(tmp_path))


def _limit_row(sw, lo, hi, limit):
    row = {"aspect": 7.7, "width": np.inf}
    for q, (sw_col, _) in __import__("compare.report.markdown", fromlist=["x"]).CONTINUUM_QUANTITIES.items():
        row.update({q: limit, q + "_low": lo, q + "_high": hi, sw_col: sw, sw_col + "_error": 0.01,
                    "difference_" + q: (sw - limit) / limit})
    return row


def test_verdict_follows_the_numbers():
    from compare.report.markdown import continuum_status, continuum_verdict
    inside = pd.Series(_limit_row(sw=10.2, lo=9.8, hi=10.4, limit=10.0))
    st = continuum_status(inside, "runout")
    assert st["where"] == "inside" and st["fixed"] and st["difference"] == pytest.approx(0.02)
    above = pd.Series(_limit_row(sw=12.0, lo=9.8, hi=10.4, limit=10.0))
    assert continuum_status(above, "runout")["where"] == "above"
    # the error of shallow water counts: 10.405 - 0.01 meets the interval
    edge = pd.Series(_limit_row(sw=10.405, lo=9.8, hi=10.4, limit=10.0))
    assert continuum_status(edge, "runout")["where"] == "inside"
    wide = pd.Series(_limit_row(sw=10.0, lo=8.0, hi=12.0, limit=10.0))
    assert not continuum_status(wide, "runout")["fixed"]
    # a narrow interval from a form the widths do not support is not fixed either
    unbounded = pd.Series({**_limit_row(sw=10.0, lo=9.9, hi=10.1, limit=10.0),
                           "runout_limit_fixed": False})
    st = continuum_status(unbounded, "runout")
    assert not st["fixed"] and "ln W" in st["why_not_fixed"]
    mu = pd.DataFrame([{"width": np.inf, "scope": "joint", "aspects": "7.7", "mu": 0.5,
                        "low": 0.48, "high": 0.52, "interval_includes": "x", "degenerate": False}])
    said = " ".join(continuum_verdict(pd.DataFrame([above.to_dict()]), mu))
    assert "above it at a = 7.7" in said and "outside this interval" in said
    said = " ".join(continuum_verdict(pd.DataFrame([inside.to_dict()]), mu.assign(low=0.4)))
    assert "inside the grains' 95 % interval at a = 7.7" in said and "is inside this interval" in said


def test_cli_calibrate_limit_json(series, stand_in, capsys):
    from compare.cli import main
    assert main(["calibrate", "--width", "limit", "--json", "--bootstrap", "20", "--quiet",
                 "--grains",
                 str(series / "grains")]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("mu", "interval", "interval_includes", "interval_excludes", "per_width",
                "per_aspect", "numerics", "limits", "degenerate"):
        assert key in out, key
    # the limit's mu says whether the widths fix the grain limit it is fitted to
    assert out["limit_fixed"] == all(v["limit_fixed"] for v in out["limits"].values())
    assert all(isinstance(p["limit_fixed"], bool) for p in out["per_width"] + out["per_aspect"])
    assert out["interval"][0] <= out["mu"] <= out["interval"][1]
    assert [p["width"] for p in out["per_width"]] == ["limit"] + list(WIDTHS)
    assert {p["aspects"][0] for p in out["per_aspect"]} == {2.0, 3.0}
    assert main(["calibrate", "--width", "14", "--json", "--bootstrap", "20", "--quiet",
                 "--grains",
                 str(series / "grains")]) == 0
    assert json.loads(capsys.readouterr().out)["width"] == "14"


@pytest.mark.parametrize("width", ["abc", "-5", "0", "inf", "nan"])
def test_cli_bad_width_is_one_line_and_exit_2(width, capsys):
    from compare.cli import main
    with pytest.raises(SystemExit) as exc:
        main(["calibrate", "--width", width])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "width" in err


def test_cli_width_without_runs_is_one_line_and_exit_2(series, stand_in, capsys):
    from compare.cli import main
    assert main(["calibrate", "--width", "77", "--bootstrap", "10", "--quiet", "--grains",
                 str(series / "grains")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "no grain runs at 77 d" in err


def test_the_runner_gives_what_a_direct_solve_gives(tmp_path):
    # the real solver on tiny grids: batched through the runner's cache, or solved here
    a = 3.0
    direct = cc.ShallowWater(TINY)
    runner = Runner(TINY.numerics, str(tmp_path / "cache"), 1)
    batched = cc.ShallowWater(TINY, runner)
    batched.prefetch([(a, 0.45, TINY.cells), (a, 0.45, TINY.cells // 2)])
    assert len(os.listdir(tmp_path / "cache")) == 2
    assert batched.values(a) == direct.values(a)
    with pytest.raises(ValueError, match="numerics"):
        cc.ShallowWater(TINY, Runner(ACCURATE.numerics.__class__(), None, 1))


def test_verdict_on_mu_drift_and_the_misfit_across_aspects():
    from compare.report.markdown import continuum_verdict
    table = pd.DataFrame([_limit_row(sw=10.2, lo=9.8, hi=10.4, limit=10.0),
                          dict(_limit_row(sw=10.2, lo=9.8, hi=10.4, limit=10.0), aspect=9.1)])

    def row(width, scope, aspects, m, lo, hi, degenerate=False):
        return {"width": width, "scope": scope, "aspects": aspects, "mu": m, "low": lo,
                "high": hi, "interval_includes": "x", "degenerate": degenerate}
    rows = [row(np.inf, "joint", "7.7;9.1", 0.45, 0.44, 0.46),
            row(np.inf, "aspect", "7.7", 0.47, 0.46, 0.48),
            row(np.inf, "aspect", "9.1", 0.43, 0.42, 0.44),
            row(30.0, "joint", "7.7;9.1", 0.60, 0.59, 0.61),
            row(30.0, "aspect", "7.7", 0.62, 0.61, 0.63),
            row(30.0, "aspect", "9.1", 0.58, 0.57, 0.59),
            row(60.0, "joint", "7.7;9.1", 0.52, 0.51, 0.53),
            row(90.0, "joint", "7.7", 0.50, 0.50, 0.50, True)]
    said = continuum_verdict(table, pd.DataFrame(rows))
    text = " ".join(said)
    assert "no μ lies in all of these intervals" in text
    assert "30 d: 0.6 [0.59, 0.61], 60 d: 0.52 [0.51, 0.53] → limit 0.45" in text
    assert "falling monotonically with W" in text
    assert "a = 7.7: μ 30 d: 0.62 [0.61, 0.63] → limit 0.47 [0.46, 0.48]" in text
    assert "90 d (a = 7.7)" in text           # a width at only some aspects is set apart
    rows[2] = row(np.inf, "aspect", "9.1", 0.465, 0.455, 0.475)
    assert "some μ lies in every one" in " ".join(continuum_verdict(table, pd.DataFrame(rows)))


@pytest.mark.slow
def test_real_data_shallow_water_within_half_a_percent_beside_every_limit(tmp_path):
    from compare.grainruns import default_data_dir
    res = cc.compare_continuum(default_data_dir(), bootstrap=100,
                               runner=Runner(ACCURATE.numerics, str(tmp_path / "cache"), 2))
    t = res["table"]
    assert {4.0, 7.7, 9.1} <= set(t["aspect"])
    for col in ("sw_runout", "sw_runout_thick", "sw_duration", "sw_final_height"):
        assert np.all(t[col + "_error"] / t[col] <= 0.005), col
    lim = t[~np.isfinite(t["width"])]
    assert np.all((lim["runout_low"] <= lim["runout"]) & (lim["runout"] <= lim["runout_high"]))
    joint = res["mu"][(res["mu"]["scope"] == "joint") & ~np.isfinite(res["mu"]["width"])].iloc[0]
    assert joint["low"] <= joint["mu"] <= joint["high"]


def test_the_width_fits_fit_each_distinct_draw_once_and_give_every_draw_its_own_fit():
    """The memo of _width_fits: exactly (bit for bit) the fit each draw would get alone."""
    from scipy.interpolate import CubicSpline
    from compare.calibrate import MU_GRID
    lm = np.log(MU_GRID)
    a_used = [4.0, 7.7]
    splines = [CubicSpline(lm, np.log(2.0 * a / np.asarray(MU_GRID) + 1.0)) for a in a_used]
    rng = np.random.default_rng(3)
    seeds = [np.array([9.0, 9.6, 10.1]), np.array([15.2, 16.0])]
    draws = np.array([[rng.choice(s, len(s)).mean() for s in seeds] for _ in range(60)])
    means = [float(s.mean()) for s in seeds]
    joint, per_aspect = cc._width_fits(a_used, means, splines, draws)
    assert joint == [cc.fit_mu(a_used, d, None, splines)[0] for d in draws]
    for i in range(len(a_used)):
        alone, boot = per_aspect[i]
        assert alone == cc.fit_mu([a_used[i]], [means[i]], None, [splines[i]])[0]
        assert boot == [cc.fit_mu([a_used[i]], [t], None, [splines[i]])[0]
                        for t in draws[:, i]]
    # and the draws do repeat (what the memo saves): three seeds give few distinct means
    assert len({float(t) for t in draws[:, 0]}) < 30
