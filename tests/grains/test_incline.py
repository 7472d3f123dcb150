"""grains.incline: parameters, window measurements, a small run end to end, resume, fits, CLI."""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from grains.cli import main
from grains.incline import CheckpointPolicy, InclineParams, run_incline
from grains.incline import hstop
from grains.incline.chute import start_chute
from grains.incline.store import FORMAT, finished_inclines, load_arrays, read_sidecar
from grains.incline.window import linear_drift, measure, window_edges
from grains.snapshots import finished_runs

SMALL = dict(thickness=4.0, length=40.0, feed_time=20.0, max_time=20.0, steady_span=20.0)


def test_params_validate():
    with pytest.raises(ValueError, match="theta"):
        InclineParams(theta=70)
    with pytest.raises(ValueError, match="bed"):
        InclineParams(theta=20, bed="ice")
    with pytest.raises(ValueError, match="steady_span"):
        InclineParams(theta=20, feed_time=10, steady_span=20)
    with pytest.raises(ValueError, match="drain"):
        InclineParams(theta=20, drain="half")
    with pytest.raises(TypeError):
        InclineParams(theta=20, colour="red")
    p = InclineParams(theta=30)
    assert p.gravity == pytest.approx((0.5, -math.sqrt(3) / 2))
    assert InclineParams.from_dict(p.to_dict()) == p


def test_window_measures_a_square_packing():
    # disks of diameter 1 on a square lattice, 6 layers on the flat floor, all at u = 2
    xs, ys = np.meshgrid(np.arange(-20, 20) + 0.5, np.arange(6) + 0.5)
    x, y = xs.ravel(), ys.ravel()
    r = np.full(x.size, 0.5)
    vx = np.full(x.size, 2.0)
    s = measure(x, y, vx, np.zeros_like(x), r, np.pi * r ** 2, window_edges(40.0, 0.5), 0.0)
    assert s.h_top == pytest.approx(6.0)
    assert s.h_cm == pytest.approx(6.0)
    assert s.h_solid == pytest.approx(6 * math.pi / 4)
    assert s.u == pytest.approx(2.0)
    assert np.allclose(s.profile[:6], 2.0) and np.isnan(s.profile[6:]).all()
    assert s.grains == 6 * 20


def test_linear_drift():
    t = np.linspace(0, 10, 11)
    assert linear_drift(t, 5 + 0 * t) == pytest.approx(0, abs=1e-12)
    assert linear_drift(t, 10 + t) == pytest.approx(10 / 15)


def test_preparation_uses_the_collapse_rain():
    p = InclineParams(theta=20, **SMALL)
    scene, prep, rain = start_chute(p)
    assert rain.preparation == "layers" and rain.iterations == p.iterations == 30
    assert rain.expected_grains == p.expected_grains


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("incline") / "run.npz"
    p = InclineParams(theta=28, **SMALL)
    meta = run_incline(p, out=out)
    return p, out, meta


def test_small_run_files(small_run):
    p, out, meta = small_run
    side = read_sidecar(out)
    assert side["format"] == FORMAT and side["params"] == p.to_dict()
    assert [s for s, _ in finished_inclines(out.parent)] == [str(out)[:-4] + ".json"]
    assert list(finished_runs(out.parent)) == []          # collapse readers ignore it
    a = load_arrays(out)
    n = side["grains"]
    assert a["x"].shape[1] == n == len(a["radius"])
    series = a["series"]
    feed = series[:, 1] == 0
    # the feed keeps every grain in the chute (recirculation conserves mass) ...
    assert meta["recirculated"] > 0 and meta["crowded"] == 0
    # ... and the drain removes what leaves: gone grains are NaN in the last frame
    assert meta["removed"] == int(np.isnan(a["x"][-1]).sum()) > 0
    assert np.isfinite(a["x"][0]).all()
    assert series[feed, 0].max() <= p.feed_time + 1e-6
    assert meta["stopped_by"] in ("rest", "drained", "max_time", "no_flow")


def test_an_open_drain_removes_the_upstream_wall_and_what_falls_off(tmp_path):
    from grains.incline.chute import leaving
    p = InclineParams(theta=28, drain="open", **SMALL)
    # the old sidecars and checkpoints have no drain: theirs is the wall
    old = {k: v for k, v in p.to_dict().items() if k != "drain"}
    assert InclineParams.from_dict(old).drain == "wall"
    x = np.array([-0.5 * p.length - 1.5, -0.5 * p.length + 1.0, 0.5 * p.length + 1.5])
    assert leaving(x, np.ones(3), p).tolist() == [True, False, True]
    scene, _, _ = start_chute(p)
    scene.open_downstream()
    scene.open_upstream()
    vertical = [sh for sh in scene.space.shapes if hasattr(sh, "a") and sh.a.x == sh.b.x]
    assert scene.walls == [] and vertical == []
    meta = run_incline(p, out=tmp_path / "open.npz")
    a = load_arrays(tmp_path / "open.npz")
    assert meta["removed"] == int(np.isnan(a["x"][-1]).sum()) > 0
    assert meta["stopped_by"] in ("rest", "drained", "max_time", "no_flow")
    assert meta["params"]["drain"] == "open"


def test_resume_continues_a_checkpoint(tmp_path):
    p = InclineParams(theta=26, **SMALL)
    out = tmp_path / "r.npz"
    code = ("import sys; from grains.incline import *; "
            f"p = InclineParams.from_dict({p.to_dict()!r}); "
            f"run_incline(p, out={str(out)!r}, checkpoints=CheckpointPolicy(0))")
    env = dict(os.environ, PYTHONPATH=os.getcwd())
    proc = subprocess.Popen([sys.executable, "-c", code], env=env)
    ckpt = tmp_path / "r.npz.partial" / "checkpoint.pkl"
    for _ in range(600):
        if ckpt.exists() and proc.poll() is None:
            import time
            time.sleep(0.5)
            break
        import time
        time.sleep(0.05)
    proc.kill()
    proc.wait()
    if out.exists():
        pytest.fail("the run finished before it could be killed: make it longer")
    meta = run_incline(p, out=out, resume=True)
    assert meta["resumed"] == 1
    assert read_sidecar(out)["resumed"] == 1
    with pytest.raises(ValueError, match="different parameters"):
        (tmp_path / "q.npz.partial").mkdir()
        os.replace(tmp_path / "r.npz", tmp_path / "keep.npz")
        # a checkpoint of other parameters is refused
        from grains.checkpoint import save_checkpoint
        from grains.incline.runner import _new_state
        st = _new_state(InclineParams(theta=27, **SMALL), None)
        save_checkpoint(str(tmp_path / "q.npz.partial" / "checkpoint.pkl"), st)
        run_incline(p, out=tmp_path / "q.npz", resume=True)


def test_law_fit_recovers_known_parameters():
    theta = np.repeat([19, 20, 21, 22, 23, 24, 25], 2).astype(float)
    h = hstop.h_stop_law(theta, 17.0, 27.0, 2.0)
    law = hstop._fit_law(theta, h)
    assert law == pytest.approx((17.0, 27.0, 2.0), rel=1e-6)


def test_fit_bed_on_stand_in_runs():
    rng = np.random.default_rng(1)
    rows = []
    for theta in (19, 20, 21, 22, 23, 24, 25):
        for seed in (0, 1):
            hs = float(hstop.h_stop_law(theta, 17.0, 32.0, 2.0)) * (1 + 0.03 * rng.normal())
            h = 16.0
            # the feed runs at the effective slope (the upstream wall's push)
            fr = 0.6 * h / float(hstop.h_stop_law(hstop.effective_angle(theta, h, 150.0),
                                                  17.0, 32.0, 2.0)) - 0.2
            rows.append({"bed": "rough", "theta": theta, "seed": seed, "thickness": 16.0,
                         "length": 150.0, "stopped_by": "rest", "h_final": hs, "steady": True,
                         "drain_time": 500.0,
                         "steady_h": h, "steady_u": fr * math.sqrt(h), "froude": fr})
    rows.append({"bed": "rough", "theta": 15.0, "seed": 0, "thickness": 16.0, "length": 150.0,
                 "drain_time": 500.0,
                 "stopped_by": "no_flow", "h_final": 16.0, "steady": False, "steady_h": None,
                 "steady_u": None, "froude": None})
    fit = hstop.fit_bed(rows, n_boot=200)
    lo, hi = fit["intervals"]["theta1"]
    assert lo <= 17.0 <= hi
    assert fit["law"]["L"] == pytest.approx(2.0, rel=0.2)
    assert fit["flow_rule"]["beta"] == pytest.approx(0.6, rel=0.1)
    assert fit["violated_bounds"] == []
    # a lower bound the law breaks is reported
    rows[-1]["theta"] = 24.0
    assert hstop.fit_bed(rows, n_boot=20)["violated_bounds"]


def test_the_effective_slope_adds_the_walls_push():
    # tan theta + K h / (2 L): a 16 d layer on 150 d at 20 degrees runs at 22.9 degrees
    assert hstop.effective_angle(20.0, 16.0, 150.0) == pytest.approx(
        math.degrees(math.atan(math.tan(math.radians(20.0)) + 16.0 / 300.0)))
    assert hstop.effective_angle(20.0, 16.0, 1e12) == pytest.approx(20.0)
    assert hstop.effective_angle(20.0, 16.0, 150.0, K=0.0) == pytest.approx(20.0)


def test_the_wall_push_check_collapses_chutes_that_follow_the_effective_slope():
    # made-up feeds whose Froude number is a function of the effective slope alone
    rows = [{"bed": "rough", "theta": t, "length": L, "thickness": 16.0, "steady_h": 17.5,
             "froude": 0.05 * (hstop.effective_angle(t, 17.5, L) - 17.0) ** 1.5}
            for t in (18.0, 19.0, 20.0, 21.0, 22.0, 23.0, 24.0) for L in (150.0, 300.0)]
    w = hstop.wall_push_check(rows)
    assert w["effective_angle"]["rms"] < 0.01 < w["bed_angle"]["rms"]
    # at the bed's angle the short chute runs fast, the long one slow
    assert w["bed_angle"]["mean_residual"]["150"] > 0 > w["bed_angle"]["mean_residual"]["300"]
    assert hstop.wall_push_check([r for r in rows if r["length"] == 150.0]) is None


def test_a_tilted_deposit_is_listed_and_not_fitted():
    rows = [{"bed": "rough", "theta": t, "seed": 0, "thickness": 16.0, "length": 150.0,
             "stopped_by": "rest", "h_final": float(hstop.h_stop_law(t, 17.0, 27.0, 2.0)),
             "steady": False, "drain_time": 500.0, "steady_h": None, "steady_u": None,
             "froude": None, "drop": 0.1, "feed_time": 300.0, "window_length": 45.0}
            for t in (19.0, 21.0, 23.0, 25.0)]
    tilted = dict(rows[0], theta=16.0, h_final=30.0, drop=3.0)
    fit = hstop.fit_bed(rows + [tilted], n_boot=10)
    assert fit["outcomes"]["tilted"] == 1 and fit["outcomes"]["rest"] == 4
    assert [h["theta"] for h in fit["tilted"]] == [16.0]
    # 3 d over the thirds' 30 d: the surface 5.7 degrees steeper than the bed
    assert fit["tilted"][0]["surface_angle"] == pytest.approx(16.0 + math.degrees(math.atan(0.1)))
    assert fit["law"]["theta1"] == pytest.approx(17.0, rel=1e-6)     # the tilted deposit did not move it
    # fitted with it (no threshold), the law moves: the threshold matters
    with_tilted = hstop.drop_sensitivity(rows + [tilted], thresholds=(0.5, math.inf))
    assert with_tilted[0]["law"]["theta1"] == pytest.approx(17.0, rel=1e-6)
    assert with_tilted[1]["law"]["theta1"] != pytest.approx(17.0, rel=1e-3)


def _rest_row(theta, length, drain_time=500.0, seed=0, **kw):
    return dict({"bed": "rough", "theta": theta, "seed": seed, "thickness": 16.0,
                 "length": length, "stopped_by": "rest",
                 "h_final": float(hstop.h_stop_law(theta, 17.0, 27.0, 2.0)), "steady": False,
                 "drain_time": drain_time, "steady_h": None, "steady_u": None, "froude": None,
                 "drop": 0.1, "feed_time": 150.0, "drain": "open", "window_length": 45.0,
                 "crowded": 0, "recirculated": 0}, **kw)


def test_the_length_check_keeps_a_longer_drain_of_the_same_chute_apart():
    rows = [_rest_row(20.0, 150.0), _rest_row(20.0, 600.0, stopped_by="max_time", h_final=7.7),
            _rest_row(20.0, 600.0, drain_time=1500.0, h_final=6.5)]
    (check,) = hstop.length_check(rows)
    assert [(b["length"], b["drain_time"], b["stopped_by"]) for b in check["by_length"]] == [
        (150.0, 500.0, "rest"), (600.0, 500.0, "max_time"), (600.0, 1500.0, "rest")]
    scatter = hstop.seed_scatter(rows)
    assert sorted((s["length"], s["drain_time"]) for s in scatter) == [
        (150.0, 500.0), (600.0, 500.0), (600.0, 1500.0)]


def test_fit_all_pools_the_chute_lengths_it_is_given(monkeypatch):
    rows = ([_rest_row(t, 300.0, seed=s) for t in (19.0, 21.0, 23.0) for s in (0, 1)]
            + [_rest_row(t, 600.0, drain_time=1500.0) for t in (20.0, 22.0, 25.0)]
            + [_rest_row(t, 150.0, h_final=1.0) for t in (19.0, 21.0, 23.0, 25.0)])
    monkeypatch.setattr(hstop, "collect", lambda dirs: rows)
    fit = hstop.fit_all(["stand-in"], n_boot=10, main_length=[600.0, 300.0])
    assert fit["fitted_lengths"] == [300.0, 600.0] and fit["main_length"] == 300.0
    assert fit["beds"]["rough"]["runs"] == 9
    assert fit["beds"]["rough"]["law"]["theta1"] == pytest.approx(17.0, rel=1e-6)
    assert hstop.format_fit(fit).startswith("chute lengths 300, 600 d;")
    one = hstop.fit_all(["stand-in"], n_boot=10, main_length=150.0)
    assert one["fitted_lengths"] == [150.0] and one["beds"]["rough"]["runs"] == 4
    with pytest.raises(ValueError, match="no incline runs on a 450 d chute"):
        hstop.fit_all(["stand-in"], n_boot=10, main_length=[300.0, 450.0])
    # the uniformity threshold is the caller's: a 0.1 d drop is tilted at 0.05 d
    strict = hstop.fit_all(["stand-in"], n_boot=10, main_length=300.0, drop_max=0.05)
    assert strict["beds"]["rough"]["uniform_drop_max"] == 0.05
    assert strict["beds"]["rough"]["outcomes"]["tilted"] == 6


def test_cli_incline_and_hstop(tmp_path, capsys):
    assert main(["incline", "--thetas", "28", "--out", str(tmp_path), "--no-progress",
                 "--thicknesses", "4", "--lengths", "40", "--feed-time", "20",
                 "--max-time", "20", "--steady-span", "20", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 1 and rows[0]["theta"] == 28.0
    assert (tmp_path / "incline.csv").exists()
    # too few angles for a law: said, not a traceback
    assert main(["hstop", str(tmp_path), "--json", "--bootstrap", "10"]) == 0
    fit = json.loads(capsys.readouterr().out)
    # a 20 sqrt(d/g) drain is a flow-rule run: it measures no h_stop, and there is no law
    assert fit["beds"]["rough"]["runs"] == 0 and fit["beds"]["rough"]["law"] is None


def test_incline_csv_lists_every_finished_run_of_its_directory(tmp_path, capsys):
    import pandas as pd
    small = ["--thicknesses", "4", "--lengths", "40", "--feed-time", "20", "--max-time", "20",
             "--steady-span", "20", "--no-progress", "--out", str(tmp_path)]
    assert main(["incline", "--thetas", "28"] + small) == 0
    assert main(["incline", "--thetas", "30", "--resume"] + small) == 0
    listed = pd.read_csv(tmp_path / "incline.csv")
    assert sorted(listed["theta"]) == [28.0, 30.0]      # the earlier command's run too
    capsys.readouterr()


@pytest.mark.parametrize("argv", [["incline", "--thetas", "x", "--out", "d"],
                                  ["incline", "--thetas", "20", "--out", "d", "--beds", "ice"],
                                  ["hstop", "/nonexistent/dir"],
                                  ["hstop", "--uniform-drop", "0"]])
def test_cli_bad_input(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        code = main(argv)
        raise SystemExit(code)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and len(err.strip().splitlines()) == 1


def test_a_heap_thicker_than_a_deposit_on_a_gentler_bed_conflicts_with_every_decreasing_law():
    from grains.incline.hstop import monotone_conflicts
    points = [{"theta": 20.0, "h_stop": 4.0}, {"theta": 22.0, "h_stop": 2.0}]
    heaps = [{"driving_angle": 20.5, "h_window": 6.0},    # > h_stop(20) at a steeper slope
             {"driving_angle": 20.5, "h_window": 3.0},    # h_stop(20.5) in [2, 4]: possible
             {"driving_angle": 19.5, "h_window": 9.0},    # below every deposit's bed: possible
             {"driving_angle": 22.0, "h_window": 2.5}]    # > h_stop(22) at 22 (<=): conflict
    assert monotone_conflicts(heaps, points) == [heaps[0], heaps[3]]
    assert monotone_conflicts(heaps, []) == []


# --- the start protocol (h_start) ------------------------------------------------------------

START = dict(thickness=4.0, length=40.0, protocol="start", tilt_rate=0.25, theta_max=45.0,
             frame_interval=1e6)


def test_start_params_validate():
    with pytest.raises(ValueError, match="protocol"):
        InclineParams(theta=20, protocol="sideways")
    with pytest.raises(ValueError, match="theta_max"):
        InclineParams(theta=20, protocol="start", theta_max=15)
    with pytest.raises(ValueError, match="tilt_rate"):
        InclineParams(theta=20, protocol="start", tilt_rate=0)
    for name, value in (("feed_time", 50.0), ("max_time", 50.0), ("drain", "open"),
                        ("steady_span", 30.0)):
        with pytest.raises(ValueError, match=f"{name} is not used by the start protocol"):
            InclineParams(theta=20, protocol="start", **{name: value})
    p = InclineParams(theta=20, protocol="start", tilt_rate=0.1, theta_max=30)
    assert p.slope_at(0) == 20 and p.slope_at(50) == pytest.approx(25)
    assert p.slope_at(1e6) == 30 and p.ramp_time == pytest.approx(100)
    # the stop protocol's slope does not move; sidecars made before the protocol existed
    # are the stop protocol's
    assert InclineParams(theta=20).slope_at(1e3) == 20
    old = {k: v for k, v in InclineParams(theta=20).to_dict().items()
           if k not in ("protocol", "tilt_rate", "theta_max", "start_displacement")}
    assert InclineParams.from_dict(old) == InclineParams(theta=20)


def test_start_summary_on_a_constructed_series():
    from grains.incline.start import Events, start_summary
    # a slip of 0.5 d at t = 10-11, rest, then at t = 20 a motion at 0.5 sqrt(g d) that runs on
    t = np.arange(0.0, 40.01, 0.5)
    moving = ((t > 10.0) & (t <= 11.0)) | (t > 20.0)
    u = np.where(moving, 0.5, 0.0)
    u[(t > 10.0) & (t <= 11.0)] = 0.5
    vmax = np.where(moving, 1.0, 0.0)
    h = np.where(t <= 20.0, 6.0, 7.0)
    slope = lambda tt: 12.0 + 0.1 * tt
    s = start_summary(t, u, h, vmax, slope, rest_speed=0.05, start_displacement=2.0)
    # the start: the motion that began at the last rest, t = 20 (the slip is not a start)
    assert s["t_start"] == 20.0 and s["theta_start"] == pytest.approx(14.0, abs=1e-12)
    assert s["slips"] == [{"slope": pytest.approx(13.0), "displacement": pytest.approx(0.5)}]
    # smaller displacements: the slip already reached 0.25 and 0.5 d
    assert s["theta_start_at"] == {"0.25": pytest.approx(13.0), "0.5": pytest.approx(13.0),
                                   "1": pytest.approx(14.0), "2": pytest.approx(14.0)}
    # the layer's thickness is the layer's before the start
    assert s["h_layer"] == pytest.approx(6.0) and s["h_layer_std"] == 0
    never = start_summary(t, np.zeros_like(t), h, np.zeros_like(t), slope, 0.05, 2.0)
    assert never["theta_start"] is None and never["slips"] == []
    # the tracker the run uses is the one the summary replays
    ev = Events(0.05)
    moved = [ev.update(tk, uk, vk) for tk, uk, vk in zip(t, u, vmax)]
    assert max(moved) == pytest.approx(0.5 * (40.0 - 20.0)) and len(ev.done) == 1


def test_the_shift_form_recovers_theta3():
    from grains.incline.hstart import fit_theta3, start_angle, stop_angle
    law = {"theta1": 17.0, "theta2": 30.0, "L": 1.5}
    h = np.array([2.0, 3.0, 5.0, 8.0, 16.0, 32.0])
    th = start_angle(h, 21.5, law)
    assert fit_theta3(h, th, law) == pytest.approx(21.5, abs=1e-10)
    # theta3 = theta1 is the stop law itself: no gap
    assert np.allclose(start_angle(h, 17.0, law), stop_angle(h, law), atol=1e-12)
    assert np.all(np.diff(th) < 0)          # thicker layers start on gentler slopes
    from grains.incline.hstart import h_start_law
    assert np.allclose(h_start_law(th, 21.5, law), h, rtol=1e-10)   # its inverse
    from grains.incline.hstop import h_stop_law
    assert np.allclose(h_stop_law(stop_angle(h, law), 17.0, 30.0, 1.5), h, rtol=1e-10)


@pytest.fixture(scope="module")
def start_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("start") / "run.npz"
    p = InclineParams(theta=20, **START)
    return p, out, run_incline(p, out=out)


def test_a_small_start_run(start_run):
    from grains.incline.start import start_summary
    p, out, meta = start_run
    a = load_arrays(out)
    s = a["series"].astype(float)
    # both walls stay: nothing leaves the closed box, every grain is there at the end
    assert meta["removed"] == 0 and meta["recirculated"] == 0
    assert np.isfinite(a["x"]).all() and len(a["frame_t"]) == 2
    assert set(s[:, 1]) == {2.0}                              # one phase: the ramp
    assert meta["stopped_by"] in ("started", "max_angle")
    if meta["stopped_by"] == "started":
        assert meta["window_displacement"] >= p.start_displacement
        assert p.theta < meta["theta_start"] <= meta["slope_final"] <= p.theta_max
    else:
        assert s[-1, 0] == pytest.approx(p.ramp_time)
    # the sidecar's start angles are what the stored series gives
    again = start_summary(s[:, 0], s[:, 5], s[:, 2], s[:, 6], p.slope_at, p.rest_speed,
                          p.start_displacement)
    for level, angle in meta["theta_start_at"].items():
        assert (angle is None) == (again["theta_start_at"][level] is None)
        if angle is not None:
            assert again["theta_start_at"][level] == pytest.approx(angle, abs=1e-4)


def test_cli_start_protocol_and_its_fit(tmp_path, capsys):
    args = ["incline", "--protocol", "start", "--thetas", "20", "--thicknesses", "4",
            "--lengths", "40", "--tilt-rate", "0.25", "--theta-max", "45",
            "--frame-interval", "1e6", "--out", str(tmp_path / "s"), "--no-progress", "--json"]
    assert main(args) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 1 and rows[0]["tilt_rate"] == 0.25 and "theta_start" in rows[0]
    import pandas as pd
    listed = pd.read_csv(tmp_path / "s" / "incline.csv")
    assert list(listed.columns)[:2] == ["theta", "tilt_rate"]
    assert listed["file"][0] == "rough_L40_H4_from20_r0.25_s0.npz"
    # alone, start runs have no stop law to be set against: one clear line
    with pytest.raises(ValueError, match="only start-protocol runs"):
        hstop.fit_all([str(tmp_path / "s")], n_boot=10)
    # options of the other protocol are refused
    assert main(["incline", "--thetas", "20", "--tilt-rate", "0.1", "--out",
                 str(tmp_path / "x")]) == 2
    assert "--tilt-rate is an option of --protocol start" in capsys.readouterr().err


def test_fit_start_on_constructed_runs():
    from grains.incline.hstart import fit_start, start_angle
    law = {"theta1": 17.0, "theta2": 30.0, "L": 1.5}
    rows = []
    for h in (3.0, 5.0, 8.0, 16.0):
        for seed in (0, 1):
            for rate in (0.01, 0.03):
                th = float(start_angle(h, 21.0, law)) + (0.5 if rate == 0.03 else 0.0)
                rows.append({"bed": "rough", "seed": seed, "thickness": h, "length": 150.0,
                             "tilt_rate": rate, "theta0": 10.0, "theta_max": 40.0,
                             "stopped_by": "started", "theta_start": th, "h": h, "slips": 1,
                             "start_displacement": 2.0,
                             "theta_start_at": {"0.25": th - 1, "0.5": th, "1": th, "2": th}})
    rows.append(dict(rows[0], tilt_rate=0.01, thickness=1.0, h=1.0, stopped_by="max_angle",
                     theta_start=None))
    f = fit_start(rows + [dict(rows[0], tilt_rate=0.01)], law, n_boot=50,
                  boot_laws=[law] * 7)
    # the most common rate is fitted, exactly; the other is the rate check
    assert f["tilt_rate"] == 0.01 and f["shift"]["theta3"] == pytest.approx(21.0, abs=1e-9)
    assert f["shift"]["rms_residual_deg"] == pytest.approx(0.0, abs=1e-9)
    assert f["intervals"]["theta3"] == pytest.approx([21.0, 21.0], abs=1e-9)
    assert f["outcomes"] == {"started": 9, "max_angle": 1}
    assert f["lower_bounds"] == [{"thickness": 1.0, "seed": 0, "h": 1.0,
                                  "theta_start_above": 40.0}]
    assert all(p["gap"] > 0 for p in f["points"])
    check = {c["thickness"]: c["by_tilt_rate"] for c in f["rate_check"]}
    assert check[8.0][1]["theta_start_mean"] - check[8.0][0]["theta_start_mean"] == \
        pytest.approx(0.5)
    # the slips count below a grain: theta3 read there is lower
    sens = {s["threshold"]: s["theta3"] for s in f["threshold_sensitivity"]}
    assert sens[0.25] < sens[2.0] == pytest.approx(21.0, abs=1e-9)


def test_a_start_run_resumed_keeps_its_ramp_and_its_events(tmp_path, monkeypatch):
    """The ramp's state is in the checkpoint: the resumed run keeps the series before the
    cut, the slope's clock and the events, so its stop is the one its whole series gives.
    (A resumed pymunk run is another realisation after the cut, not the same steps:
    grains.checkpoint.)"""
    import grains.incline.runner as runner
    from grains.incline.start import start_summary
    p = InclineParams(theta=20, **START)
    run_incline(p, out=tmp_path / "whole.npz")
    whole = load_arrays(tmp_path / "whole.npz")["series"]
    half = len(whole) // 2
    assert half > 5
    calls = {"n": 0}
    real = runner._monitor

    def interrupted(state, arrays):
        calls["n"] += 1
        if calls["n"] == half:
            raise KeyboardInterrupt
        return real(state, arrays)

    monkeypatch.setattr(runner, "_monitor", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run_incline(p, out=tmp_path / "cut.npz", checkpoints=CheckpointPolicy(0))
    monkeypatch.setattr(runner, "_monitor", real)
    meta = run_incline(p, out=tmp_path / "cut.npz", resume=True)
    assert meta["resumed"] == 1
    s = load_arrays(tmp_path / "cut.npz")["series"]
    assert np.array_equal(s[:half - 1], whole[:half - 1])        # before the cut: the same
    assert np.allclose(np.diff(s[:, 0]), p.monitor_interval)    # one clock through the cut
    again = start_summary(s[:, 0], s[:, 5], s[:, 2], s[:, 6], p.slope_at, p.rest_speed,
                          p.start_displacement)
    assert meta["stopped_by"] == "started"
    assert again["theta_start"] == pytest.approx(meta["theta_start"], abs=1e-3)
    assert len(again["slips"]) == meta["slip_count"]
