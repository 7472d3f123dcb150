"""Shallow water against grains at one aspect ratio: fronts, profiles, misfits.

Everything is computed here and saved (npz); figures 3, 5 and 6 read the file.

Comparison bins
    Profiles are compared on bins of ``factor`` shallow-water cells (about
    ``bin_r0`` wide, default 0.1 r0 = 2 d for r0 = 20 d): the shallow-water
    cells are averaged onto them (mean h, u = sum hu / sum h) and the grains
    coarse-grained onto the same edges (:mod:`compare.coarse`), since single
    cells (0.03 r0 = 0.6 d) are narrower than a grain.
Times
    Each model at its own t/t_inf (grains: the valid snapshot nearest f t_inf).
    The paper's t_inf is when the front stops, "once the front has stopped most
    of the grains are stationary, and only minor surface flows involving a few
    particles are observed". For grains we use ``duration_99`` (99 % of the
    contiguous mass at rest, :data:`GRAIN_T_INF`): ``duration`` (every grain at
    rest) includes that late surface creep, and the gap-rule front cannot give a
    stop time, because it retreats at the end of a run when edge grains detach
    (by 0.4-0.9 r0 in the first runs). All three times are in ``comparison.csv``.
Widths
    Seeds of one column width (one r0 in d) form an ensemble: by default the
    width with the most runs at that aspect (ties: the widest).
Grain ensemble
    Profiles are averaged over seeds; misfits are given for that mean profile
    and, per seed, as their mean and spread.
"""
from __future__ import annotations

import numpy as np

from .grainruns import front_curve, profiles_at
from .misfit import l1_distance, l1_relative, relative_difference
from .swdynamics import FRACTIONS, rebin, run_dynamics

#: The grain run's time used as t_inf (see the module docstring).
GRAIN_T_INF = "duration_99"
#: Normalised time grid for ensemble fronts, t/t_inf.
TAU = np.linspace(0.0, 1.2, 241)


def comparison_edges(sw: dict, bin_r0=0.1):
    """(factor, edges) of the comparison bins for a shallow-water dynamics dict."""
    if not bin_r0 > 0:
        raise ValueError(f"bin_r0: must be > 0, got {bin_r0!r}")
    dx = float(sw["edges"][1] - sw["edges"][0])
    factor = max(1, int(round(bin_r0 / dx)))
    n = (sw["r"].size // factor) * factor
    return factor, np.asarray(sw["edges"])[: n + 1: factor]


def normalised_front(t, runout, t_inf, r_inf):
    """Front (r - r0)/(r_inf - r0) on :data:`TAU` from (t [t0], (r - r0)/r0)."""
    t = np.asarray(t, float)
    runout = np.asarray(runout, float)
    return np.interp(TAU, t / t_inf, runout / r_inf, right=np.nan)


def half_grid(aspect, mu, cells, length, numerics=None) -> dict:
    """Runout, t_inf and h_inf of a planar column on ``cells // 2`` cells over ``length`` [r0]."""
    from shallow.problems.column import solve_column
    s = solve_column(dict(aspect=float(aspect), geometry="planar", mu=float(mu),
                          cells=max(int(cells) // 2, 1), length=float(length)), numerics).summary()
    return {"cells": int(cells), "half_cells": max(int(cells) // 2, 1),
            "runout_half": float(s["runout"]), "duration_half": float(s["duration"]),
            "final_height_half": float(s["final_height"])}


def sw_part(aspect, mu, cells, bin_r0, fractions, numerics=None, prefix="sw_"):
    """Shallow-water arrays (prefixed) and the comparison edges for one column."""
    sw = run_dynamics(aspect, mu=mu, cells=cells, fractions=fractions, numerics=numerics)
    # the same column on half the cells, same domain: the discretisation error
    sw.update(half_grid(aspect, mu, cells, float(sw["edges"][-1]), numerics))
    factor, edges = comparison_edges(sw, bin_r0)
    _, h, u = rebin(sw["edges"], sw["h"], sw["hu"], factor)
    out = {f"{prefix}{k}": np.asarray(v) for k, v in sw.items()}
    out[f"{prefix}h_bin"] = h
    out[f"{prefix}u_bin"] = u / np.sqrt(2.0)
    out[f"{prefix}front_norm"] = normalised_front(sw["t_front"], sw["front"], sw["duration"],
                                                  sw["runout"])
    return out, edges


def grain_part(runs, edges, fractions, load_run) -> dict:
    """Grain arrays (prefixed ``g_``) for the runs of one aspect.

    Parameters
    ----------
    runs : pandas.DataFrame
        Rows of :func:`compare.grainruns.find_runs` (one aspect).
    edges : ndarray
        Comparison bin edges [r0].
    fractions : sequence of float
    load_run : callable
        ``grains.load_run``.
    """
    seeds, runout, duration, duration_99, fronts, final_height = [], [], [], [], [], []
    h, h_top, u, t_snap, outside = [], [], [], [], []
    for _, row in runs.iterrows():
        run = load_run(row["path"])
        t_inf = float(row[GRAIN_T_INF])
        r_inf = float(row["runout"])
        t, r = front_curve(run)
        fronts.append(normalised_front(t, r, t_inf, r_inf))
        ph, pt, pu, ts, po = [], [], [], [], []
        for f in fractions:
            p = profiles_at(run, f * t_inf, edges)
            ph.append(p["h"])
            pt.append(p["h_top"])
            pu.append(p["u"])
            ts.append(p["t"])
            po.append(p["outside"])
        h.append(ph)
        h_top.append(pt)
        u.append(pu)
        t_snap.append(ts)
        outside.append(po)
        seeds.append(int(row["seed"]))
        runout.append(r_inf)
        duration.append(float(row["duration"]))
        duration_99.append(float(row["duration_99"]))
        final_height.append(float(row["final_height"]) if "final_height" in row else np.nan)
    return {"g_seed": np.array(seeds, int), "g_width": np.asarray(runs["width"], float), "g_runout": np.array(runout),
            "g_duration": np.array(duration), "g_duration_99": np.array(duration_99),
            "g_final_height": np.array(final_height, float),
            "g_front_norm": np.array(fronts).reshape(len(seeds), TAU.size),
            "g_h": np.array(h).reshape(len(seeds), len(fractions), edges.size - 1),
            "g_h_top": np.array(h_top).reshape(len(seeds), len(fractions), edges.size - 1),
            "g_u": np.array(u).reshape(len(seeds), len(fractions), edges.size - 1),
            "g_t_snap": np.array(t_snap).reshape(len(seeds), len(fractions)),
            "g_outside": np.array(outside).reshape(len(seeds), len(fractions))}


def pick_width(runs):
    """The runs of the width with the most runs (ties: the widest); empty stays empty."""
    if runs is None or len(runs) == 0:
        return runs
    counts = runs.groupby("width").size()
    best = max(counts.index, key=lambda w: (counts[w], w))
    return runs[runs["width"] == best]


def dynamics(aspect, runs=None, mu=0.45, mu_fit=None, cells=1000, bin_r0=0.1,
             fractions=FRACTIONS, numerics=None, load_run=None) -> dict:
    """All arrays for figures 3, 5, 6 at one aspect ratio (see module docstring).

    Parameters
    ----------
    aspect : float
    runs : pandas.DataFrame or None
        The grain runs at this aspect (None or empty: shallow water only);
        only those of one width are used (:func:`pick_width`).
    mu : float
        The paper's friction (0.45).
    mu_fit : float, optional
        A calibrated friction: its shallow-water run is stored with prefix ``swfit_``.
    cells, bin_r0, fractions, numerics
        See :func:`compare.swdynamics.run_dynamics` and :func:`comparison_edges`.
    load_run : callable, optional
        Loader of grain runs (default ``grains.load_run``).
    """
    out, edges = sw_part(aspect, mu, cells, bin_r0, fractions, numerics)
    out["edges_bin"] = edges
    out["tau"] = TAU
    if mu_fit is not None and np.isfinite(mu_fit):
        fit, _ = sw_part(aspect, mu_fit, cells, bin_r0, fractions, numerics, prefix="swfit_")
        out.update(fit)
    runs = pick_width(runs)
    if runs is not None and len(runs):
        if load_run is None:
            from grains import load_run
        out.update(grain_part(runs, edges, fractions, load_run))
    return out


COMPARISON_COLUMNS = ("aspect", "quantity", "t_over_tinf", "shallow_water", "shallow_water_error",
                      "shallow_water_error_relative", "shallow_water_cells", "shallow_water_setting",
                      "grains_mean", "grains_std", "seeds", "relative_difference", "l1",
                      "l1_relative", "l1_seed_mean", "l1_seed_std", "paper_shallow_water",
                      "paper_grains")


def setting_summary(aspect, setting, mu=0.45) -> dict:
    """Runout, t_inf, h_inf of the planar column on a named setting and on half its cells.

    Keys ``runout``, ``duration``, ``final_height`` and the same with
    ``_half``, ``cells``, ``setting`` (the paper's setting's row in ``comparison.csv``).
    """
    from shallow.problems.column import solve_column
    s = solve_column(dict(aspect=float(aspect), geometry="planar", mu=float(mu),
                          cells=int(setting.cells)), setting.numerics).summary()
    out = {"runout": float(s["runout"]), "duration": float(s["duration"]),
           "final_height": float(s["final_height"]), "setting": setting.name,
           "cells": int(setting.cells)}
    out.update(half_grid(aspect, mu, setting.cells, float(s["length"]), setting.numerics))
    return out


def comparison_rows(d: dict, paper=None, setting="accurate", alternative=None) -> list:
    """Rows of ``comparison.csv`` for one aspect from a :func:`dynamics` dict.

    Scalar rows (quantity ``runout`` [r0]; ``duration`` and ``duration_99``
    [t0]; the shallow-water value of ``duration_99`` is its ``duration``;
    ``final_height`` [r0]; ``runout_mu_fit`` and ``duration_99_mu_fit`` for
    shallow water at the calibrated mu, if it was run): shallow-water value,
    its estimated discretisation error (``shallow_water_error`` [units of the
    quantity] and ``_relative``, from the same run on half the cells,
    :func:`compare.accuracy.richardson_error`), its cells and setting name,
    grain ensemble mean and standard deviation, seeds, relative difference
    (SW - grains)/grains, and the paper's values where it quotes them
    (``paper`` = {quantity: (sw, grains)}). ``alternative``
    (:func:`setting_summary` of another setting) adds the rows
    ``runout_<setting>`` and ``duration_<setting>``.
    Profile rows (quantity ``h`` [r0] or ``u`` [sqrt(g r0)], one per
    t/t_inf): ``l1`` = L1 distance between the shallow-water profile and the
    seed-mean grain profile [r0 x unit], ``l1_relative`` = that over the sum of
    the two profiles' L1 norms, L1(sw, g) / (|sw|_1 + |g|_1), in [0, 1]
    (:func:`compare.misfit.l1_relative`: 0 for identical profiles, 1 for
    disjoint ones), ``l1_seed_mean``/``l1_seed_std`` = the L1 distances to
    each seed's profile. Missing values are NaN.
    """
    from .accuracy import richardson_error
    nan = float("nan")
    aspect = float(d["sw_aspect"])
    have = "g_runout" in d and len(d["g_runout"]) > 0
    paper = paper or {}
    rows = []

    def blank(quantity, frac):
        return dict({c: nan for c in COMPARISON_COLUMNS}, aspect=aspect, quantity=quantity,
                    t_over_tinf=frac, seeds=int(len(d["g_runout"])) if have else 0,
                    shallow_water_setting="")

    def scalar(quantity, value, half, cells, name, g_key):
        r = blank(quantity, nan)
        r["shallow_water"] = float(value)
        if half is not None:
            r["shallow_water_error"] = float(richardson_error(value, half))
            r["shallow_water_error_relative"] = r["shallow_water_error"] / abs(float(value))
        r["shallow_water_cells"] = cells
        r["shallow_water_setting"] = name
        if have and g_key is not None and g_key in d:
            g = np.asarray(d[g_key], float)
            r["grains_mean"] = float(np.mean(g))
            r["grains_std"] = float(np.std(g, ddof=1)) if g.size > 1 else nan
            r["relative_difference"] = relative_difference(r["shallow_water"], r["grains_mean"])
        p_sw, p_g = paper.get(quantity, (nan, nan))
        r["paper_shallow_water"], r["paper_grains"] = p_sw, p_g
        return r

    def half_of(prefix, q):
        key = f"{prefix}{q}_half"
        return float(d[key]) if key in d else None

    cells = int(d["sw_cells"]) if "sw_cells" in d else nan
    for quantity, q, g_key in (("runout", "runout", "g_runout"),
                               ("duration", "duration", "g_duration"),
                               ("duration_99", "duration", "g_duration_99"),
                               ("final_height", "final_height", "g_final_height")):
        rows.append(scalar(quantity, d[f"sw_{q}"], half_of("sw_", q), cells, setting, g_key))
    if "swfit_runout" in d:          # shallow water at the calibrated mu
        for quantity, q, g_key in (("runout_mu_fit", "runout", "g_runout"),
                                   ("duration_99_mu_fit", "duration", "g_duration_99")):
            rows.append(scalar(quantity, d[f"swfit_{q}"], half_of("swfit_", q), cells, setting,
                               g_key))
    if alternative:
        for q, g_key in (("runout", "g_runout"), ("duration", "g_duration_99")):
            rows.append(scalar(f"{q}_{alternative['setting']}_setting", alternative[q],
                               alternative.get(f"{q}_half"), alternative["cells"],
                               alternative["setting"], g_key))
    edges = d["edges_bin"]
    for j, f in enumerate(d["sw_fractions"]):
        for quantity, sw_key, g_key in (("h", "sw_h_bin", "g_h"), ("u", "sw_u_bin", "g_u")):
            r = blank(quantity, float(f))
            if have:
                mean_profile = d[g_key][:, j].mean(axis=0)
                r["l1"] = l1_distance(edges, d[sw_key][j], mean_profile)
                r["l1_relative"] = l1_relative(edges, d[sw_key][j], mean_profile)
                per_seed = [l1_distance(edges, d[sw_key][j], p) for p in d[g_key][:, j]]
                r["l1_seed_mean"] = float(np.mean(per_seed))
                r["l1_seed_std"] = float(np.std(per_seed, ddof=1)) if len(per_seed) > 1 else nan
            rows.append(r)
    return rows
