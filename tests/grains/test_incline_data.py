"""The stored incline runs (data/grains/incline_*) and the stored fit of the law (incline_hstop.json).

Invariants each stored run must satisfy, whatever its numbers: its sidecar is its arrays' (the
results recomputed from the stored series and frames), its outcome is what its series says, and
the stored fit is what ``python -m grains hstop`` makes of the stored runs today (seeded
bootstrap: exactly).
"""
import glob
import json
import os

import numpy as np
import pytest

from grains.incline import InclineParams
from grains.incline.hstop import CROWDED_MAX, fit_all
from grains.incline.runner import DRAINED_SOLID, NO_FLOW_DISPLACEMENT, SERIES
from grains.incline.store import finished_inclines, load_arrays

DATA = os.path.join(os.path.dirname(__file__), "..", "..", "data", "grains")
DIRS = sorted(d for d in glob.glob(os.path.join(DATA, "incline_*")) if os.path.isdir(d))
FIT = os.path.join(DATA, "incline_hstop.json")
#: Every stored fit: the main chute's and the other chutes' (``hstop --length``).
FITS = sorted(glob.glob(os.path.join(DATA, "incline_hstop*.json")))
RUNS = [(side, meta) for d in DIRS for side, meta in finished_inclines(d)]
#: The start protocol's runs (h_start): data/grains/hstart_*.
START_DIRS = sorted(d for d in glob.glob(os.path.join(DATA, "hstart_*")) if os.path.isdir(d))
START_RUNS = [(side, meta) for d in START_DIRS for side, meta in finished_inclines(d)]
COL = {name: k for k, name in enumerate(SERIES)}


def test_there_are_stored_runs_on_both_beds():
    assert {meta["bed"] for _, meta in RUNS} == {"rough", "floor"}


@pytest.mark.parametrize("side, meta", RUNS, ids=[os.path.basename(s) for s, _ in RUNS])
def test_a_stored_run_is_its_arrays(side, meta):
    p = InclineParams.from_dict(meta["params"])
    # sidecars made before --drain existed have no drain: theirs was the wall; made before
    # --protocol, theirs is the stop protocol (its defaults)
    stop = {k: v for k, v in InclineParams(theta=p.theta).to_dict().items()
            if k in ("protocol", "tilt_rate", "theta_max", "start_displacement")}
    assert p.to_dict() == {**stop, "drain": "wall", **meta["params"]}
    assert p.protocol == "stop"
    a = load_arrays(side)                         # checks the npz's sha256 against the sidecar
    s = a["series"].astype(float)
    last = s[-1]
    assert meta["h_final"] == pytest.approx(last[COL["h_top"]], rel=1e-6)
    assert meta["final_time"] == pytest.approx(last[COL["t"]], rel=1e-6)
    # frames: one column per grain created; grains gone in the drain are NaN at the end
    assert a["x"].shape[1] == meta["grains"] == len(a["radius"])
    assert np.isfinite(a["x"][0]).all()
    assert int(np.isnan(a["x"][-1]).sum()) == meta["removed"]
    # grains put back where no free place was found: a feed with more than one in a thousand
    # recirculated gives the flow rule nothing (grains.incline.hstop.CROWDED_MAX)
    if meta["crowded"] > CROWDED_MAX * max(meta["recirculated"], 1):
        fit = json.load(open(FIT))["beds"][meta["bed"]]
        assert {(c["theta"], c["seed"], c["thickness"]) for c in fit["crowded_feeds"]} >= {
            (meta["theta"], meta["seed"], meta["thickness"])}
        assert (meta["theta"], meta["seed"], meta["thickness"]) not in {
            (s["theta"], s["seed"], s["thickness"]) for s in fit["steady_flows"]}
    feed = s[:, COL["phase"]] == 0
    assert s[feed, COL["t"]].max() <= p.feed_time + 1e-6
    if meta["stopped_by"] == "rest":
        # the window was at rest for rest_hold before the end
        hold = s[:, COL["t"]] >= last[COL["t"]] - p.rest_hold + 1e-6
        assert np.all(s[hold, COL["speed_max"]] < p.rest_speed)
        assert meta["window_displacement"] >= NO_FLOW_DISPLACEMENT
        assert meta["h_stop"] == meta["h_final"]
    elif meta["stopped_by"] == "drained":
        assert last[COL["h_solid"]] < DRAINED_SOLID and meta["h_stop"] is None
    elif meta["stopped_by"] == "max_time":
        assert last[COL["t"]] == pytest.approx(p.feed_time + p.max_time, abs=1e-6)
    if meta.get("steady"):
        assert meta["drift_h"] < 0.03 and meta["drift_u"] < 0.05
        assert meta["froude"] == pytest.approx(
            meta["steady_u"] / np.sqrt(meta["steady_h"] * np.cos(np.radians(p.theta))))


@pytest.mark.parametrize("path", FITS, ids=os.path.basename)
def test_the_stored_fit_is_what_hstop_makes_of_the_stored_runs(path):
    with open(path) as fh:
        stored = json.load(fh)
    boot = stored["beds"]["rough"]["bootstrap"]
    dirs = [os.path.join(DATA, os.path.basename(d)) for d in stored["dirs"]]
    again = json.loads(json.dumps(fit_all(dirs, n_boot=boot["resamples"], seed=boot["seed"],
                                          main_length=stored.get("fitted_lengths",
                                                                 stored["main_length"]),
                                          drop_max=stored["beds"]["rough"]["uniform_drop_max"])))
    for bed, f in stored["beds"].items():
        g = again["beds"][bed]
        if f is None:                      # no run of this bed on the chutes fitted
            assert g is None
            continue
        assert (f["law"] is None) == (g["law"] is None)
        if f["law"]:
            for k in ("theta1", "theta2", "L"):
                assert g["law"][k] == pytest.approx(f["law"][k], rel=1e-9)
            for k, iv in f["intervals"].items():
                assert (iv is None and g["intervals"][k] is None) or \
                    g["intervals"][k] == pytest.approx(iv, rel=1e-9)
        assert g["outcomes"] == f["outcomes"]
        assert (f.get("heaps") is None) == (g.get("heaps") is None)
        if f.get("heaps"):
            assert g["heaps"]["surface_mean"] == pytest.approx(f["heaps"]["surface_mean"],
                                                               rel=1e-12)
            assert g["heaps"].get("bounds_violated") == f["heaps"].get("bounds_violated")
            assert g["heaps"].get("monotone_conflicts") == f["heaps"].get("monotone_conflicts")
        assert (f.get("start") is None) == (g.get("start") is None)
        if f.get("start"):
            fs, gs = f["start"], g["start"]
            assert gs["outcomes"] == fs["outcomes"] and len(gs["points"]) == len(fs["points"])
            assert (fs["shift"] is None) == (gs["shift"] is None)
            if fs["shift"]:
                assert gs["shift"]["theta3"] == pytest.approx(fs["shift"]["theta3"], rel=1e-12)
                assert gs["intervals"]["theta3"] == pytest.approx(fs["intervals"]["theta3"],
                                                                  rel=1e-12)


def test_there_are_stored_start_runs():
    assert len(START_RUNS) >= 12 and {m["params"]["protocol"] for _, m in START_RUNS} == {"start"}


@pytest.mark.parametrize("side, meta", START_RUNS, ids=[os.path.basename(s) for s, _ in START_RUNS])
def test_a_stored_start_run_is_its_arrays(side, meta):
    from grains.incline.start import Events, start_summary
    p = InclineParams.from_dict(meta["params"])
    assert p.to_dict() == meta["params"] and p.protocol == "start"
    a = load_arrays(side)
    s = a["series"].astype(float)
    t = s[:, COL["t"]]
    assert set(s[:, COL["phase"]]) == {2.0}                 # the ramp only
    # a closed box: every grain is still there in the last frame
    assert np.isfinite(a["x"][-1]).all() and a["x"].shape[1] == meta["grains"]
    ev = Events(p.rest_speed)
    moved = [ev.update(*row) for row in s[:, [COL["t"], COL["u"], COL["speed_max"]]]]
    if meta["stopped_by"] == "started":
        # the run stopped at the first monitor where one motion reached start_displacement
        # (float32 series: to a thousandth of a grain)
        assert moved[-1] >= p.start_displacement - 1e-3
        assert max(moved[:-1]) < p.start_displacement + 1e-3
        assert p.theta <= meta["theta_start"] <= meta["slope_final"]
    else:
        assert meta["stopped_by"] == "max_angle"
        assert t[-1] == pytest.approx(p.ramp_time, abs=1e-6)
    again = start_summary(t, s[:, COL["u"]], s[:, COL["h_top"]], s[:, COL["speed_max"]],
                          p.slope_at, p.rest_speed, p.start_displacement)
    assert (again["theta_start"] is None) == (meta["theta_start"] is None)
    if meta["theta_start"] is not None:
        assert again["theta_start"] == pytest.approx(meta["theta_start"], abs=1e-3)
    assert len(again["slips"]) == meta["slip_count"]
    assert again["h_layer"] == pytest.approx(meta["h_layer"], rel=1e-5)
