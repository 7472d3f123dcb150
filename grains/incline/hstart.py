"""h_start(theta) from the start protocol's runs, and the start/stop hysteresis.

Each start run (``InclineParams.protocol == "start"``, :mod:`grains.incline.start`) gives
one point: a layer of thickness h at rest starts to flow at the slope theta_start. Two
forms are fitted to the points of one bed, tilt rate and chute length:

* ``shift`` (Pouliquen & Forterre 2002): the start law is the stop law with theta1
  raised to theta3, the same theta2 - theta1 and L,

      tan theta_start(h) = tan theta3 + (tan theta2 - tan theta1) L d / (h + L d),

  with theta1, theta2 and L the bed's h_stop law: theta3 alone is fitted, by linear least
  squares in tan theta_start. This is the static branch of
  :class:`shallow.effects.PouliquenFriction` (``theta3``), so it is what the prediction
  can use.
* ``free``: h_start = L_s d (tan theta4 - tan theta)/(tan theta - tan theta3), all three
  fitted (the h_stop law's own fit on the start points): whether the data ask for
  another L or theta2 than the stop law's.

The hysteresis per point: ``stop_angle``, the slope at which the stop law holds the
layer's thickness as h_stop, and ``gap = theta_start - stop_angle`` [degrees], and
``h_over_h_stop``, the layer's thickness over h_stop at its start angle.

Intervals: a bootstrap over the start runs, each resample with one resample of the
stop law (``boot_laws``, from the h_stop fit's own bootstrap), so theta3's interval
carries the stop law's uncertainty too. The slope of the first motion reaching other
displacements (0.25-2 d: below a grain the slips count) is fitted the same way
(``threshold_sensitivity``); runs at other tilt rates
and chute lengths are set beside the fitted ones (``rate_check``, ``length_check``).
``max_angle`` runs (no start up to theta_max) are lower bounds, listed.
"""

import math

import numpy as np

from .law import _fit_law, h_stop_law
from .start import THRESHOLDS
from .store import finished_inclines


def collect_start(dirs) -> list:
    """One record per finished start-protocol run under ``dirs``."""
    rows = []
    for d in dirs:
        for side, meta in finished_inclines(d):
            if meta.get("params", {}).get("protocol", "stop") != "start":
                continue
            rows.append({"file": side, "bed": meta["bed"], "seed": int(meta["seed"]),
                         "thickness": float(meta["thickness"]), "length": float(meta["length"]),
                         "tilt_rate": float(meta["tilt_rate"]), "theta0": float(meta["theta"]),
                         "theta_max": float(meta["theta_max"]), "stopped_by": meta["stopped_by"],
                         "theta_start": meta.get("theta_start"),
                         "theta_start_at": meta.get("theta_start_at", {}),
                         "slips": len(meta.get("slips", [])),
                         "start_displacement": float(meta["params"]["start_displacement"]),
                         "h": float(meta["h_layer"])})
    rows.sort(key=lambda r: (r["bed"], r["length"], r["tilt_rate"], r["thickness"], r["seed"]))
    return rows


def _most_common(values):
    values = list(values)
    return max(sorted(set(values)), key=values.count)


def _tans(law):
    """tan theta1, tan theta2 and L [d] of a stop law {theta1, theta2, L}."""
    return (math.tan(math.radians(law["theta1"])), math.tan(math.radians(law["theta2"])),
            law["L"])


def stop_angle(h, law) -> np.ndarray:
    """The slope [degrees] at which the stop law's h_stop equals h [d]."""
    m1, m2, L = _tans(law)
    h = np.asarray(h, float)
    return np.degrees(np.arctan(m1 + (m2 - m1) * L / (h + L)))


def start_angle(h, theta3, law) -> np.ndarray:
    """The shift form's start slope [degrees] of a layer h [d] thick."""
    m1, m2, L = _tans(law)
    h = np.asarray(h, float)
    return np.degrees(np.arctan(math.tan(math.radians(theta3)) + (m2 - m1) * L / (h + L)))


def h_start_law(theta_deg, theta3, law) -> np.ndarray:
    """The shift form's h_start(theta) [d], the inverse of :func:`start_angle` (NaN at and
    below theta3 and where it is not positive)."""
    m1, m2, L = _tans(law)
    m3 = math.tan(math.radians(theta3))
    t = np.tan(np.radians(np.asarray(theta_deg, float)))
    with np.errstate(divide="ignore", invalid="ignore"):
        h = L * (m3 + m2 - m1 - t) / (t - m3)
    return np.where((t > m3) & (h > 0), h, np.nan)


def fit_theta3(h, theta_start, law):
    """Least-squares theta3 [degrees] of the shift form (linear in tan), or None."""
    h, th = np.asarray(h, float), np.asarray(theta_start, float)
    if not len(h):
        return None
    m1, m2, L = _tans(law)
    mu3 = float(np.mean(np.tan(np.radians(th)) - (m2 - m1) * L / (h + L)))
    return math.degrees(math.atan(mu3))


def _interval(values, confidence):
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], float)
    if len(v) < 10:
        return None
    a = 100 * (1 - confidence) / 2
    return [float(np.percentile(v, a)), float(np.percentile(v, 100 - a))]


def _angle(row, threshold):
    v = row["theta_start_at"].get(f"{threshold:g}")
    return None if v is None else float(v)


def _grouped(rows, key) -> list:
    """Seed means of theta_start per (thickness, key value)."""
    groups = {}
    for r in rows:
        if r["theta_start"] is not None:
            groups.setdefault((r["thickness"], r[key]), []).append(r)
    out = {}
    for (thickness, value), rs in sorted(groups.items()):
        th = [r["theta_start"] for r in rs]
        out.setdefault(thickness, []).append(
            {key: value, "seeds": len(rs), "theta_start_mean": float(np.mean(th)),
             "theta_start_sd": float(np.std(th, ddof=1)) if len(th) > 1 else None,
             "h_mean": float(np.mean([r["h"] for r in rs]))})
    return [{"thickness": k, "by_" + key: v} for k, v in out.items() if len(v) > 1]


def fit_start(rows, law, n_boot: int = 2000, seed: int = 0, boot_laws=None,
              confidence: float = 0.95, rate=None, length=None) -> dict:
    """Fit one bed's start runs (module docstring); ``law``: its h_stop law (or None).

    ``rate``, ``length``: the tilt rate and chute length fitted (default: the most
    common); the other runs go to the rate and length checks.
    """
    if not rows:
        return None
    rate = _most_common(r["tilt_rate"] for r in rows) if rate is None else rate
    length = _most_common(r["length"] for r in rows) if length is None else length
    main = [r for r in rows if r["tilt_rate"] == rate and r["length"] == length]
    started = [r for r in main if r["stopped_by"] == "started" and r["theta_start"] is not None]
    out = {"tilt_rate": rate, "length": length, "runs": len(main),
           "threshold": _most_common(r["start_displacement"] for r in main) if main else None,
           "outcomes": {k: sum(r["stopped_by"] == k for r in main)
                        for k in ("started", "max_angle")},
           "lower_bounds": [{"thickness": r["thickness"], "seed": r["seed"], "h": r["h"],
                             "theta_start_above": r["theta_max"]}
                            for r in main if r["stopped_by"] == "max_angle"],
           "rate_check": _grouped([r for r in rows if r["length"] == length], "tilt_rate"),
           "length_check": _grouped([r for r in rows if r["tilt_rate"] == rate], "length")}
    points = []
    for r in started:
        p = {"thickness": r["thickness"], "seed": r["seed"], "h": r["h"],
             "theta_start": r["theta_start"], "slips": r["slips"]}
        if law is not None:
            p["stop_angle"] = float(stop_angle(r["h"], law))
            p["gap"] = r["theta_start"] - p["stop_angle"]
            hs = float(h_stop_law(r["theta_start"], law["theta1"], law["theta2"], law["L"]))
            # None where the start angle is at or above theta2 (the stop law has h_stop 0)
            p["h_over_h_stop"] = r["h"] / hs if hs > 0 else None
        points.append(p)
    out["points"] = points
    h = np.array([r["h"] for r in started])
    th = np.array([r["theta_start"] for r in started])
    free = _fit_law(th, h) if len(started) else None
    out["free"] = None if free is None else dict(zip(("theta3", "theta4", "L"), free))
    if out["free"]:
        # at its bounds (theta4 -> 90 degrees or L -> 0) the free form fits no h_start curve
        out["free"]["degenerate"] = bool(free[1] > 89.0 or free[2] < 1e-3)
    if law is None or not len(started):
        out["shift"] = None
        return out
    theta3 = fit_theta3(h, th, law)
    resid = th - start_angle(h, theta3, law)
    out["shift"] = {"theta3": theta3, "rms_residual_deg": float(np.sqrt(np.mean(resid ** 2))),
                    "law": {k: law[k] for k in ("theta1", "theta2", "L")}}
    gaps = [p["gap"] for p in points]
    out["gap"] = {"mean": float(np.mean(gaps)), "min": float(np.min(gaps)),
                  "max": float(np.max(gaps))}
    sens = []
    for level in THRESHOLDS:
        pts = [(r["h"], _angle(r, level)) for r in started if _angle(r, level) is not None]
        t3 = fit_theta3([a for a, _ in pts], [b for _, b in pts], law) if pts else None
        sens.append({"threshold": level, "points": len(pts), "theta3": t3})
    out["threshold_sensitivity"] = sens
    rng = np.random.default_rng(seed)
    laws = list(boot_laws or [])
    boot = {"theta3": [], "gap_mean": []}
    for k in range(n_boot):
        idx = rng.integers(0, len(started), len(started))
        lw = laws[k % len(laws)] if laws else law
        t3 = fit_theta3(h[idx], th[idx], lw)
        boot["theta3"].append(t3)
        boot["gap_mean"].append(float(np.mean(th[idx] - stop_angle(h[idx], lw))))
    out["intervals"] = {k: _interval(v, confidence) for k, v in boot.items()}
    out["bootstrap"] = {"resamples": n_boot, "with_stop_law_resamples": len(laws),
                        "confidence": confidence, "seed": seed}
    return out


def format_start(bed: str, f: dict) -> list:
    """Plain-text lines of :func:`fit_start`'s result."""
    lines = [f"{bed}, start protocol (tilted at {f['tilt_rate']:g} deg per sqrt(d/g), "
             f"{f['length']:g} d chute): {f['runs']} runs, outcomes {f['outcomes']}; the "
             f"start angle: where one motion of the window runs {f['threshold']:g} d"]
    for p in f["points"]:
        extra = f", after {p['slips']} slips"
        if "gap" in p:
            ratio = ("h_stop 0 there" if p["h_over_h_stop"] is None
                     else f"h/h_stop {p['h_over_h_stop']:.3g}")
            extra = (f", stop angle {p['stop_angle']:.2f} deg: gap {p['gap']:+.2f} deg, "
                     f"{ratio}")
        lines.append(f"  H{p['thickness']:g} s{p['seed']}: h {p['h']:.2f} d starts at "
                     f"{p['theta_start']:.2f} deg{extra}")
    for b in f["lower_bounds"]:
        lines.append(f"  H{b['thickness']:g} s{b['seed']}: no start up to "
                     f"{b['theta_start_above']:g} deg")
    if f.get("shift"):
        iv = f["intervals"]
        ci = "" if not iv["theta3"] else f" [{iv['theta3'][0]:.3g}, {iv['theta3'][1]:.3g}]"
        lines.append(f"  shift form (the stop law's theta2, L): theta3 "
                     f"{f['shift']['theta3']:.2f}{ci} deg, rms residual "
                     f"{f['shift']['rms_residual_deg']:.2f} deg; gap theta_start - stop angle "
                     f"{f['gap']['mean']:+.2f} ({f['gap']['min']:+.2f} to "
                     f"{f['gap']['max']:+.2f}) deg")
        lines.append("  theta3 at the first motion of: " + ", ".join(
            f"{s['threshold']:g} d: " + ("-" if s["theta3"] is None else f"{s['theta3']:.2f}")
            for s in f["threshold_sensitivity"]))
    if f.get("free"):
        g = f["free"]
        lines.append(f"  free form: theta3 {g['theta3']:.2f}, theta4 {g['theta4']:.2f} deg, "
                     f"L {g['L']:.3g} d" + (" (degenerate: at its bounds)" if g["degenerate"]
                                             else ""))
    for name in ("rate_check", "length_check"):
        key = "tilt_rate" if name == "rate_check" else "length"
        for c in f[name]:
            lines.append(f"  {name.replace('_', ' ')} H{c['thickness']:g}: " + "; ".join(
                f"{key} {b[key]:g}: {b['theta_start_mean']:.2f} deg ({b['seeds']} seeds)"
                for b in c["by_" + key]))
    return lines
