"""The friction law measured on the incline: h_stop(theta) and the flow rule, fitted to stored runs.

Laws (Pouliquen 1999; Forterre & Pouliquen 2003), with d = 1 (lengths in d)::

    h_stop(theta) = L d (tan theta2 - tan theta) / (tan theta - tan theta1),  theta1 < theta < theta2
    Fr = u / sqrt(g h cos theta) = beta h / h_stop(theta) - gamma

Data (:func:`collect`): each finished run of :mod:`grains.incline.runner`.

* ``stopped_by == "rest"`` with a **uniform** deposit: its thickness is a
  measurement of h_stop(theta): these are the fit's points. Pouliquen's h_stop
  is the thickness of a uniform layer; a deposit whose upstream third of the
  window stands more than ``UNIFORM_DROP`` above its downstream third (the
  window's thirds are stored with every run, ``h_final_thirds``) is **tilted**:
  the layer stopped before it had drained to a uniform thickness, and its
  mean thickness in the window is where the stopping draining profile froze,
  not h_stop (``surface_angle``: its surface to the horizontal). Removing the
  upstream wall for the drain (``--drain open``) leaves such deposits as tilted,
  so the wall does not make them. Tilted deposits are listed, not fitted; the
  fit with other thresholds (and with every rest run, as before they were
  told apart) is in ``drop_max_sensitivity``.
* ``"no_flow"``: the layer never flowed, so h_stop(theta) >= its thickness (a
  lower bound; the angle is below the layer's start angle).
* ``"max_time"``: still creeping when the run ended, so h_stop(theta) < its
  last thickness (an upper bound).
* ``"drained"``: the window emptied (nothing is left: h_stop = 0, at or
  beyond theta2, or a layer sliding off as a block).

The fit is least squares in h over the "rest" points (with 0 < ``theta1`` <
every such angle < ``theta2`` < 90 degrees enforced by the parametrisation), and its 95 %
interval is the percentile bootstrap over runs (resampled with replacement,
refitted). The bounds are not fitted but checked: :func:`fit_bed` reports
every bound the fitted law violates. The flow rule is fitted (linear least
squares) over the steady flows (:data:`grains.incline.runner.STEADY_DRIFT_H`),
with h/h_stop from the same resample's h_stop law, so its interval carries
the h_stop law's uncertainty.

Runs whose drain may last less than ``MIN_DRAIN_TIME`` (the flow-rule runs, which only
feed) give their steady flow to the flow rule and nothing to h_stop. A feed that put back
more than ``CROWDED_MAX`` of its recirculated grains with no free place (overlapping:
pymunk pushes them apart, feeding the flow energy; the 32 d layers did, 17-50 %) gives
no steady flow to the flow rule; such runs are listed in ``crowded_feeds``.

The chute-length check pairs runs that differ only in their length and
compares what they measured (h_stop or its bound, steady h, u, Fr).

**The upstream wall's push.** During the feed the layer leans on the upstream wall and
leaves the chute over a free lip; the recirculated grains carry their momentum back in, so
along the chute the layer's momentum balance per unit length is

    tau / (rho g cos theta h) = tan theta + K h / (2 L)

(the wall's earth-pressure force K rho g cos theta h^2 / 2 spread over the length L, K = 1
as in the model, :data:`infra.paper.K`). A steady flow of a finite chute therefore runs at
the effective slope ``theta_eff = atan(tan theta + K h / (2 L))`` (:func:`effective_angle`),
above the bed's by 3 degrees for a 16 d layer on 150 d and 1.5 on 300 d. The flow rule is
fitted at theta_eff (``h/h_stop(theta_eff)``, ``flow_rule``); the rule at the bed's angle
is kept beside it (``flow_rule_bed_angle``), and :func:`wall_push_check` shows what the
correction does to the two chute lengths' Froude numbers. Nothing is fitted in it.
"""

import glob
import math
import os

import numpy as np

from infra.paper import K as PAPER_K

from .hstart import collect_start, fit_start, format_start
from .law import _fit_law, h_stop_law
from .store import finished_inclines

#: Confidence level of every interval.
CONFIDENCE = 0.95
#: A run whose drain may last less than this measures no h_stop (a flow-rule run) [sqrt(d/g)].
MIN_DRAIN_TIME = 100.0
#: Largest thickness drop [d] from the window's upstream third to its downstream third of a
#: uniform deposit (about half a grain: the bin tops' own scatter in the uniform deposits at
#: 20-24 degrees is 0.05-0.3 d); a deposit more tilted is not fitted (module docstring).
UNIFORM_DROP = 0.5
#: Largest fraction of the recirculated grains put back with no free place found
#: (``crowded``, overlapping what is there: pymunk then pushes them apart, which feeds the
#: flow energy); a feed above it gives no steady flow to the flow rule (``crowded_feeds``).
CROWDED_MAX = 1e-3
#: The thresholds :func:`fit_all` also fits with, to show what the choice does [d].
DROP_SENSITIVITY = (0.5, 1.0, 2.0, math.inf)
#: Where ``python -m grains hstop`` looks by default: the stop protocol's runs and the start
#: protocol's (``hstart*``).
DEFAULT_GLOBS = (os.path.join("data", "grains", "incline*"),
                 os.path.join("data", "grains", "hstart*"))


def default_dirs() -> list:
    return sorted(d for g in DEFAULT_GLOBS for d in glob.glob(g) if os.path.isdir(d))


def collect(dirs) -> list:
    """One record per finished incline run under ``dirs`` (dicts, sorted by bed, length, theta)."""
    rows = []
    for d in dirs:
        for side, meta in finished_inclines(d):
            if meta.get("params", {}).get("protocol", "stop") != "stop":
                continue        # the start protocol's runs: grains.incline.hstart
            rows.append({
                "file": os.path.relpath(side), "bed": meta["bed"], "theta": float(meta["theta"]),
                "seed": int(meta["seed"]), "thickness": float(meta["thickness"]),
                "length": float(meta["length"]), "stopped_by": meta["stopped_by"],
                "h_final": float(meta["h_final"]), "steady": bool(meta.get("steady")),
                "steady_h": meta.get("steady_h"), "steady_u": meta.get("steady_u"),
                "froude": meta.get("froude"), "feed_end": meta.get("feed_end"),
                "drain_time": float(meta["params"]["max_time"]),
                "feed_time": float(meta["params"]["feed_time"]),
                "drain": meta["params"].get("drain", "wall"),
                "drop": deposit_drop(meta.get("h_final_thirds")),
                "crowded": int(meta.get("crowded", 0)),
                "recirculated": int(meta.get("recirculated", 0)),
                "window_length": float(meta["params"]["window"]) * float(meta["length"])})
    rows.sort(key=lambda r: (r["bed"], r["length"], r["thickness"], r["theta"], r["feed_time"],
                             r["seed"]))
    return rows


def deposit_drop(thirds):
    """Thickness of the window's upstream third minus its downstream third [d] (None without)."""
    if not thirds or len(thirds) != 3:
        return None
    return float(thirds[0]) - float(thirds[2])


def is_crowded(row) -> bool:
    """Whether the run's feed put back more than :data:`CROWDED_MAX` of its grains overlapping."""
    return row.get("crowded", 0) > CROWDED_MAX * max(row.get("recirculated", 0), 1)


def is_tilted(row, drop_max=UNIFORM_DROP) -> bool:
    """Whether a run that came to rest left a tilted deposit rather than a uniform layer."""
    drop = row.get("drop")
    return row["stopped_by"] == "rest" and drop is not None and abs(drop) > drop_max


def surface_angle(row) -> float:
    """The deposit surface's angle to the horizontal [deg]: the bed's theta plus the tilt
    of the surface across the window (thirds' centres 2/3 of the window apart)."""
    tilt = math.degrees(math.atan2(row["drop"], 2.0 * row["window_length"] / 3.0))
    return row["theta"] + tilt


def effective_angle(theta, h, length, K=PAPER_K):
    """The slope a recirculated layer of thickness ``h`` on a chute ``length`` long runs at
    [deg] (the module docstring: the upstream wall's push added to the bed's slope)."""
    return math.degrees(math.atan(math.tan(math.radians(theta)) + K * h / (2.0 * length)))


def wall_push_check(rows, thickness=16.0) -> dict:
    """Do the chute lengths' feeds agree at the effective slope? Every feed of ``thickness``
    with a Froude number, on every chute length: one quadratic Fr(angle) pooled over the
    lengths, at the bed's angle and at :func:`effective_angle`; per length the mean residual
    (a chute whose flows run faster than the pooled curve: > 0) and the pooled rms."""
    feeds = [r for r in rows if r["thickness"] == thickness and r["froude"] is not None
             and r["steady_h"] is not None and not is_crowded(r)]
    lengths = sorted({r["length"] for r in feeds})
    if len(lengths) < 2 or len(feeds) < 4:
        return None
    fr = np.array([r["froude"] for r in feeds])
    of = np.array([r["length"] for r in feeds])
    out = {"thickness": thickness, "feeds": len(feeds), "lengths": lengths,
           "K": PAPER_K}
    for name, angle in (("bed_angle", lambda r: r["theta"]),
                        ("effective_angle", lambda r: effective_angle(r["theta"], r["steady_h"],
                                                                      r["length"]))):
        x = np.array([angle(r) for r in feeds])
        res = fr - np.polyval(np.polyfit(x, fr, 2), x)
        out[name] = {"rms": float(np.sqrt(np.mean(res ** 2))),
                     "mean_residual": {f"{L:g}": float(res[of == L].mean()) for L in lengths}}
    return out


def _whole_deposit(row) -> dict:
    """The run's deposit along the whole chute (:mod:`grains.incline.deposit`); nothing for
    a record that names no stored run."""
    from .deposit import describe

    if "file" not in row:
        return {}
    d = describe(row["file"][:-len(".json")] + ".npz")
    return {"surface_angle_chute": d["surface_angle"], "driving_angle": d["driving_angle"],
            "plateau": d["plateau"], "taper": d["taper"]}


def _heaps(tilted, uniform_angles) -> list:
    """The tilted deposits measured along the chute on beds below every uniform deposit."""
    if not uniform_angles:
        return []
    low = min(uniform_angles)
    return [t for t in tilted if t["theta"] < low and "surface_angle_chute" in t]


def heap_summary(tilted, uniform_angles) -> dict:
    """The tilted deposits on beds below every uniform deposit's angle: heaps.

    A layer that stops where h_stop has diverged leaves a heap whose surface stands at its
    own angle whatever the bed's (``surface_angle_chute``). In the depth-averaged law a layer
    keeps flowing while it is thicker than h_stop at the slope it feels
    (``driving_angle``, the surface's, with hydrostatic pressure), so an arrested heap of
    thickness h says h_stop(driving angle) >= h: a lower bound at each heap, checked against
    the fitted law by :func:`fit_bed` (``heaps.bounds_violated``, ``heaps.law_over_heap``),
    not fitted. ``None`` without such deposits."""
    heaps = _heaps(tilted, uniform_angles)
    if not heaps:
        return None
    low = min(uniform_angles)
    a = np.array([t["surface_angle_chute"] for t in heaps])
    return {"below_theta": low, "deposits": len(heaps),
            "bed_angles": [min(t["theta"] for t in heaps), max(t["theta"] for t in heaps)],
            "surface_mean": float(a.mean()), "surface_sd": float(a.std(ddof=1)) if len(a) > 1
            else None, "surface_range": [float(a.min()), float(a.max())],
            "plateau_range": [min(t["plateau"] for t in heaps),
                              max(t["plateau"] for t in heaps)]}


def monotone_conflicts(heaps, points) -> list:
    """The heaps no decreasing h_stop(theta) can hold beside the uniform deposits.

    A heap of thickness h at rest at its driving angle says h_stop(driving angle) >= h;
    a uniform deposit of thickness h_u left on a bed at theta says h_stop(theta) = h_u.
    A heap thicker than a deposit left on a bed no steeper than its driving angle
    contradicts every h_stop that decreases with the slope, whatever its form. Returns
    those heaps (``heaps``: ``driving_angle``, ``h_window``; ``points``: ``theta``,
    ``h_stop``)."""
    return [t for t in heaps
            if any(p["theta"] <= t["driving_angle"] and p["h_stop"] < t["h_window"]
                   for p in points)]


def _h_over_h_stop(flows, law, effective=True) -> list:
    """h / h_stop of each steady flow, h_stop at the flow's effective slope (or the bed's);
    inf at or beyond theta2 (no finite point: the flow-rule fit leaves it out)."""
    hs = h_stop_law([effective_angle(r["theta"], r["steady_h"], r["length"]) if effective
                     else r["theta"] for r in flows], *law)
    with np.errstate(divide="ignore"):
        return [float(v) for v in np.array([r["steady_h"] for r in flows]) / hs]


def _fit_flow_rule(x, fr):
    """Linear least squares Fr = beta x - gamma; (beta, gamma) or None."""
    x, fr = np.asarray(x, float), np.asarray(fr, float)
    ok = np.isfinite(x) & np.isfinite(fr)
    if ok.sum() < 2 or np.ptp(x[ok]) == 0:
        return None
    beta, c = np.polyfit(x[ok], fr[ok], 1)
    return float(beta), float(-c)


def _interval(values):
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], float)
    if len(v) < 10:
        return None
    a = 100 * (1 - CONFIDENCE) / 2
    return [float(np.percentile(v, a)), float(np.percentile(v, 100 - a))]


def fit_bed(rows, n_boot: int = 2000, seed: int = 0, drop_max: float = UNIFORM_DROP) -> dict:
    """Fit the h_stop law and the flow rule to one bed's runs (see the module docstring).

    Runs with a drain shorter than :data:`MIN_DRAIN_TIME` (flow-rule runs) give steady flows
    only, no h_stop; rest runs that left a tilted deposit (:func:`is_tilted` at ``drop_max``)
    are listed under ``tilted``, not fitted."""
    steady_rows = rows
    rows = [r for r in rows if r["drain_time"] >= MIN_DRAIN_TIME]
    tilted = [r for r in rows if is_tilted(r, drop_max)]
    rest = [r for r in rows if r["stopped_by"] == "rest" and not is_tilted(r, drop_max)]
    crowded = [r for r in steady_rows if is_crowded(r)]
    steady = [r for r in steady_rows if r["steady"] and r["froude"] is not None
              and not is_crowded(r)]
    outcomes = {k: sum(r["stopped_by"] == k for r in rows)
                for k in ("rest", "no_flow", "max_time", "drained")}
    outcomes["rest"] -= len(tilted)
    outcomes["tilted"] = len(tilted)
    out = {"runs": len(rows), "uniform_drop_max": drop_max,
           "outcomes": outcomes,
           "points": [{"theta": r["theta"], "seed": r["seed"], "thickness": r["thickness"],
                       "length": r["length"], "feed_time": r.get("feed_time"),
                       "drain": r.get("drain", "wall"),
                       "h_stop": r["h_final"], "drop": r.get("drop")} for r in rest],
           "crowded_feeds": [{"theta": r["theta"], "seed": r["seed"],
                              "thickness": r["thickness"], "crowded": r["crowded"],
                              "recirculated": r["recirculated"]} for r in crowded],
           "tilted": [{"theta": r["theta"], "seed": r["seed"], "thickness": r["thickness"],
                      "feed_time": r["feed_time"], "drain": r.get("drain", "wall"),
                      "h_window": r["h_final"], "drop": r["drop"],
                      "surface_angle": surface_angle(r), **_whole_deposit(r)}
                      for r in tilted],
           "lower_bounds": [{"theta": r["theta"], "seed": r["seed"], "h_stop_at_least": r["h_final"]}
                            for r in rows if r["stopped_by"] == "no_flow"],
           "upper_bounds": [{"theta": r["theta"], "seed": r["seed"], "h_stop_below": r["h_final"]}
                            for r in rows if r["stopped_by"] == "max_time"],
           "drained": [{"theta": r["theta"], "seed": r["seed"]} for r in rows
                       if r["stopped_by"] == "drained"],
           "steady_flows": [{"theta": r["theta"], "seed": r["seed"], "thickness": r["thickness"],
                             "h": r["steady_h"], "u": r["steady_u"], "froude": r["froude"]}
                            for r in steady]}
    out["heaps"] = heap_summary(out["tilted"], [r["theta"] for r in rest])
    if out["heaps"]:
        # not a property of the fitted law: of every law decreasing with the slope
        out["heaps"]["monotone_conflicts"] = len(monotone_conflicts(
            _heaps(out["tilted"], [r["theta"] for r in rest]), out["points"]))
    law = _fit_law([r["theta"] for r in rest], [r["h_final"] for r in rest]) if rest else None
    if law is not None and out["heaps"]:
        hb = _heaps(out["tilted"], [r["theta"] for r in rest])
        under = [t for t in hb if h_stop_law(t["driving_angle"], *law) < t["h_window"]]
        out["heaps"]["bounds_violated"] = len(under)
        out["heaps"]["law_over_heap"] = [float(h_stop_law(t["driving_angle"], *law)
                                               / t["h_window"]) for t in hb]
    if law is None:
        out["law"] = None
        out["why_no_law"] = (f"{len(rest)} runs left a uniform deposit after flowing, at "
                             f"{len({r['theta'] for r in rest})} angles: the law needs 3 angles")
        return out
    t1, t2, L = law
    h_fit = h_stop_law([r["theta"] for r in rest], t1, t2, L)
    out["law"] = {"theta1": t1, "theta2": t2, "L": L,
                  "rms_residual": float(np.sqrt(np.mean((h_fit - [r["h_final"] for r in rest]) ** 2)))}
    out["violated_bounds"] = (
        [b for b in out["lower_bounds"]
         if h_stop_law(b["theta"], t1, t2, L) < b["h_stop_at_least"]]
        + [b for b in out["upper_bounds"]
           if h_stop_law(b["theta"], t1, t2, L) >= b["h_stop_below"]])
    rule = None
    if steady:
        x = _h_over_h_stop(steady, law)
        rule = _fit_flow_rule(x, [r["froude"] for r in steady])
        bed = _fit_flow_rule(_h_over_h_stop(steady, law, effective=False),
                             [r["froude"] for r in steady])
        out["flow_rule_bed_angle"] = None if bed is None else {"beta": bed[0], "gamma": bed[1]}
        for s, r, xi in zip(out["steady_flows"], steady, x):
            s["h_over_h_stop"] = xi
            s["theta_eff"] = effective_angle(r["theta"], r["steady_h"], r["length"])
    out["flow_rule"] = None if rule is None else {"beta": rule[0], "gamma": rule[1]}
    rng = np.random.default_rng(seed)
    boot = {k: [] for k in ("theta1", "theta2", "L", "beta", "gamma")}
    for _ in range(n_boot):
        rs = [rest[i] for i in rng.integers(0, len(rest), len(rest))]
        f = _fit_law([r["theta"] for r in rs], [r["h_final"] for r in rs])
        if f is None:
            continue
        for k, v in zip(("theta1", "theta2", "L"), f):
            boot[k].append(v)
        if steady:
            ss = [steady[i] for i in rng.integers(0, len(steady), len(steady))]
            fr = _fit_flow_rule(_h_over_h_stop(ss, f), [r["froude"] for r in ss])
            if fr is not None:
                boot["beta"].append(fr[0])
                boot["gamma"].append(fr[1])
    out["intervals"] = {k: _interval(v) for k, v in boot.items()}
    # the resampled laws, for the start fit's intervals (fit_all takes them out)
    out["_boot_laws"] = [dict(theta1=a, theta2=b, L=c)
                         for a, b, c in zip(boot["theta1"], boot["theta2"], boot["L"])]
    out["bootstrap"] = {"resamples": n_boot, "law_fits": len(boot["theta1"]),
                        "confidence": CONFIDENCE, "seed": seed}
    return out


def drop_sensitivity(rows, thresholds=DROP_SENSITIVITY) -> list:
    """The law fitted (no bootstrap) with each tilt threshold [d]; ``inf`` fits every rest run."""
    rows = [r for r in rows if r["drain_time"] >= MIN_DRAIN_TIME and r["stopped_by"] == "rest"]
    out = []
    for t in thresholds:
        pts = [r for r in rows if not is_tilted(r, t)]
        law = _fit_law([r["theta"] for r in pts], [r["h_final"] for r in pts]) if pts else None
        out.append({"drop_max": t if math.isfinite(t) else None, "points": len(pts),
                    "angles": sorted({r["theta"] for r in pts}),
                    "law": None if law is None else dict(zip(("theta1", "theta2", "L"), law))})
    return out


def length_check(rows) -> list:
    """Runs differing only in chute length (same feed time), and what each measured (a
    length may appear twice: the same run with a longer drain, ``drain_time``)."""
    key = lambda r: (r["bed"], r["thickness"], r["theta"], r["feed_time"], r["drain"], r["seed"])
    groups = {}
    for r in rows:
        groups.setdefault(key(r), []).append(r)
    out = []
    for k, rs in sorted(groups.items()):
        if len({r["length"] for r in rs}) < 2:
            continue
        out.append({"bed": k[0], "thickness": k[1], "theta": k[2], "feed_time": k[3],
                    "drain": k[4], "seed": k[5],
                    "by_length": [{"length": r["length"], "drain_time": r["drain_time"],
                                   "stopped_by": r["stopped_by"],
                                   "tilted": is_tilted(r), "drop": r["drop"],
                                   "h_final": r["h_final"], "steady_h": r["steady_h"],
                                   "steady_u": r["steady_u"], "froude": r["froude"]}
                                  for r in sorted(rs, key=lambda r: (r["length"],
                                                                     r["drain_time"]))]})
    return out


def seed_scatter(rows) -> list:
    """Per (bed, length, thickness, theta, feed time, drain, drain time): the spread over
    seeds of h_final and Fr."""
    groups = {}
    for r in rows:
        groups.setdefault((r["bed"], r["length"], r["thickness"], r["theta"], r["feed_time"],
                           r["drain"], r["drain_time"]), []).append(r)
    out = []
    for k, rs in sorted(groups.items()):
        h = [r["h_final"] for r in rs]
        fr = [r["froude"] for r in rs if r["froude"] is not None]
        out.append({"bed": k[0], "length": k[1], "thickness": k[2], "theta": k[3],
                    "feed_time": k[4], "drain": k[5], "drain_time": k[6],
                    "tilted": sum(is_tilted(r) for r in rs),
                    "seeds": len(rs), "outcomes": [r["stopped_by"] for r in rs],
                    "h_final_mean": float(np.mean(h)),
                    "h_final_sd": float(np.std(h, ddof=1)) if len(h) > 1 else None,
                    "froude_mean": float(np.mean(fr)) if fr else None,
                    "froude_sd": float(np.std(fr, ddof=1)) if len(fr) > 1 else None})
    return out


def fit_all(dirs, n_boot: int = 2000, seed: int = 0, main_length=None,
            drop_max: float = UNIFORM_DROP) -> dict:
    """Per bed, the fit over the runs of the chute lengths ``main_length``; the length check.

    ``main_length``: a length [d] or several (their runs pooled: chutes long enough that
    what they measure no longer depends on the length); default the length most runs have.
    ``drop_max``: the uniform deposit's largest drop [d] (:data:`UNIFORM_DROP`; its
    sensitivity is always beside the fit).

    Returns a JSON-ready dict ``{"beds": {bed: fit_bed(...)}, "main_length": the shortest
    length fitted, "fitted_lengths": [...], "length_check": [...], "seed_scatter": [...],
    "dirs": [...]}``.
    """
    rows = collect(dirs)
    if not rows:
        if collect_start(dirs):
            raise ValueError("only start-protocol runs under "
                             f"{', '.join(map(str, dirs))}: their fit is set against the bed's "
                             "h_stop law; give the stop protocol's directories too")
        raise ValueError(f"no finished incline runs under {', '.join(map(str, dirs))}")
    lengths = [r["length"] for r in rows]
    if main_length is None:
        fitted = [max(set(lengths), key=lengths.count)]
    else:
        fitted = sorted({float(v) for v in (main_length if isinstance(main_length, (list, tuple))
                                             else [main_length])})
    for value in fitted:
        if value not in set(lengths):
            raise ValueError(f"no incline runs on a {value:g} d chute (lengths stored: "
                             f"{', '.join(f'{v:g}' for v in sorted(set(lengths)))})")
    main_length = fitted[0]
    beds, sensitivity = {}, {}
    starts = collect_start(dirs)
    for bed in sorted({r["bed"] for r in rows}):
        sel = [r for r in rows if r["bed"] == bed and r["length"] in fitted]
        beds[bed] = fit_bed(sel, n_boot, seed, drop_max=drop_max) if sel else None
        sensitivity[bed] = drop_sensitivity(sel) if sel else None
        boot_laws = beds[bed].pop("_boot_laws", None) if beds[bed] else None
        mine = [r for r in starts if r["bed"] == bed]
        if beds[bed] is not None and mine:
            beds[bed]["start"] = fit_start(mine, beds[bed].get("law"), n_boot, seed,
                                           boot_laws=boot_laws, confidence=CONFIDENCE)
    return {"beds": beds, "main_length": main_length, "fitted_lengths": fitted,
            "drop_max_sensitivity": sensitivity,
            "length_check": length_check(rows),
            "wall_push_check": {bed: wall_push_check([r for r in rows if r["bed"] == bed])
                                for bed in beds},
            "seed_scatter": seed_scatter(rows), "dirs": [os.fspath(d) for d in dirs],
            "units": {"length": "d", "angles": "degrees",
                      "froude": "u / sqrt(g h cos theta)"}}


def _ci(iv):
    return "" if not iv else f" [{iv[0]:.3g}, {iv[1]:.3g}]"


def format_fit(fit: dict) -> str:
    """Plain-text table of :func:`fit_all`'s result."""
    fitted = fit.get("fitted_lengths") or [fit["main_length"]]
    lines = [f"chute length{'s' if len(fitted) > 1 else ''} "
             f"{', '.join(f'{v:g}' for v in fitted)} d; {int(100 * CONFIDENCE)} % bootstrap "
             f"intervals"]
    for bed, f in fit["beds"].items():
        if f is None:
            continue
        lines.append(f"{bed}: {f['runs']} runs, outcomes {f['outcomes']}")
        if f["law"] is None:
            lines.append(f"  no h_stop law: {f['why_no_law']}")
            continue
        iv = f["intervals"]
        lines.append(f"  theta1 {f['law']['theta1']:.2f}{_ci(iv['theta1'])} deg, "
                     f"theta2 {f['law']['theta2']:.2f}{_ci(iv['theta2'])} deg, "
                     f"L {f['law']['L']:.3g}{_ci(iv['L'])} d "
                     f"(rms residual {f['law']['rms_residual']:.2g} d)")
        if f["flow_rule"]:
            lines.append(f"  flow rule: beta {f['flow_rule']['beta']:.3g}{_ci(iv['beta'])}, "
                         f"gamma {f['flow_rule']['gamma']:.3g}{_ci(iv['gamma'])} "
                         f"({len(f['steady_flows'])} steady flows, h_stop at the effective "
                         f"slope)")
        if f.get("flow_rule_bed_angle"):
            b = f["flow_rule_bed_angle"]
            lines.append(f"  flow rule at the bed's angle: beta {b['beta']:.3g}, "
                         f"gamma {b['gamma']:.3g}")
        if f.get("violated_bounds"):
            lines.append(f"  bounds the law violates: {f['violated_bounds']}")
    for bed, f in fit["beds"].items():
        if f and f.get("crowded_feeds"):
            lines.append(f"{bed}: {len(f['crowded_feeds'])} feeds put back more than "
                         f"{CROWDED_MAX:g} of their grains overlapping (no steady flow used): "
                         + ", ".join(f"{c['theta']:g} deg H{c['thickness']:g} s{c['seed']}"
                                     for c in f["crowded_feeds"]))
        if f and f.get("tilted"):
            hs = f["tilted"]
            lines.append(f"{bed}: {len(hs)} tilted deposits (drop > {f['uniform_drop_max']:g} d "
                         f"across the "
                         f"window, not fitted) at {sorted({h['theta'] for h in hs})} deg; surface "
                         f"{min(h['surface_angle'] for h in hs):.1f}-"
                         f"{max(h['surface_angle'] for h in hs):.1f} deg to the horizontal")
        if f and f.get("heaps"):
            h = f["heaps"]
            lines.append(f"{bed}: heaps ({h['deposits']} tilted deposits on beds at "
                         f"{h['bed_angles'][0]:g}-{h['bed_angles'][1]:g} deg, below every "
                         f"uniform deposit; {h['plateau_range'][0]:.3g}-"
                         f"{h['plateau_range'][1]:.3g} d thick): whole-chute surface at "
                         f"{h['surface_mean']:.2f} +- {h['surface_sd'] or 0:.2f} deg "
                         f"({h['surface_range'][0]:.1f}-{h['surface_range'][1]:.1f}) to the "
                         f"horizontal")
            if "bounds_violated" in h:
                lines.append(f"{bed}: the law's h_stop at a heap's driving angle is below the "
                             f"heap's thickness (h_stop >= h, a lower bound) at "
                             f"{h['bounds_violated']} of {h['deposits']} heaps (law/heap "
                             f"{min(h['law_over_heap']):.2g}-{max(h['law_over_heap']):.2g})")
            if "monotone_conflicts" in h:
                lines.append(f"{bed}: {h['monotone_conflicts']} of {h['deposits']} heaps are "
                             f"thicker than a uniform deposit left on a bed no steeper than "
                             f"their driving angle: no h_stop decreasing with the slope, of any "
                             f"form, holds them")
    for bed, f in fit["beds"].items():
        if f and f.get("start"):
            lines.extend(format_start(bed, f["start"]))
    for bed, sens in fit.get("drop_max_sensitivity", {}).items():
        for s in sens or []:
            law = s["law"]
            drop = "every rest run" if s["drop_max"] is None else f"drop <= {s['drop_max']:g} d"
            lines.append(f"{bed}, fitted to {drop}: {s['points']} points at "
                         f"{len(s['angles'])} angles: " + ("no law" if law is None else
                         f"theta1 {law['theta1']:.2f}, theta2 {law['theta2']:.2f} deg, "
                         f"L {law['L']:.3g} d"))
    for bed, w in fit.get("wall_push_check", {}).items():
        if w:
            lines.append(
                f"{bed}: feeds of {w['thickness']:g} d on {', '.join(f'{v:g}' for v in w['lengths'])}"
                f" d chutes ({w['feeds']}), one quadratic Fr(angle): at the bed's angle rms "
                f"{w['bed_angle']['rms']:.3f}, mean residual per length "
                f"{w['bed_angle']['mean_residual']}; at theta_eff (K = {w['K']:g}) rms "
                f"{w['effective_angle']['rms']:.3f}, {w['effective_angle']['mean_residual']}")
    for c in fit["length_check"]:
        parts = "; ".join(f"L={b['length']:g}: {b['stopped_by']} h={b['h_final']:.3g} "
                          f"Fr={b['froude'] if b['froude'] is None else round(b['froude'], 3)}"
                          for b in c["by_length"])
        lines.append(f"length check {c['bed']} theta={c['theta']:g} feed={c['feed_time']:g} "
                     f"seed={c['seed']}: {parts}")
    return "\n".join(lines) + "\n"
