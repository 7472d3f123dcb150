"""Summary of the stored reference data: the numbers quoted in docs/grains.md.

``python -m grains summary DATA_DIR`` prints them as Markdown (``--json`` as JSON).
"""

import glob
import os

import numpy as np
import pandas as pd

from infra.paper import GRAINS_A77, GRAINS_LAW

from .analysis import fit_power_law, front_stop_time
from . import numerics as _numerics
from .snapshots import load_run

#: Staron & Hinch's discrete law (r_inf - r0)/r0 = 3.25 a^0.7 and the a = 7.7 values
#: (the paper's numbers: :mod:`infra.paper`).
LAW_PREFACTOR, LAW_EXPONENT = GRAINS_LAW
PAPER_RUNOUT_77, PAPER_TINF_77 = GRAINS_A77["runout"], GRAINS_A77["duration"]


def _read(directory, name="ensemble.csv"):
    """Read an ensemble CSV and add ``t_front99``: the thick front's stop time [t0]."""
    path = os.path.join(directory, name)
    try:
        df = pd.read_csv(path)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise ValueError(f"cannot read {path}: {exc}") from None
    stops = []
    for name_ in df["file"]:
        front = load_run(os.path.join(directory, name_)).front
        stops.append(front_stop_time(front.t, front.r_thick))
    df["t_front99"] = stops
    return df


def _stats(values):
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    return {"mean": float(v.mean()), "std": float(v.std(ddof=1)) if len(v) > 1 else float("nan"),
            "min": float(v.min()), "max": float(v.max()), "n": int(len(v))}


def summarise_data(data_dir) -> dict:
    """Return the summary numbers of the data in ``data_dir`` (see module docstring)."""
    out = {}
    ens = _read(os.path.join(data_dir, "ensemble_a7.7_a9.1_w30"))
    sweep = pd.concat([_read(os.path.join(data_dir, "sweep_w30")), ens], ignore_index=True)
    sweep = sweep.sort_values(["aspect", "seed"])
    for column in ("runout", "runout_thick", "final_height", "duration_99", "duration",
                   "t_front99"):
        fit = fit_power_law(sweep["aspect_measured"], sweep[column])
        out[f"sweep_fit_{column}"] = fit.to_dict()
    small = sweep[sweep["aspect"] <= 10]
    out["sweep_fit_runout_a_le_10"] = fit_power_law(small["aspect_measured"],
                                                    small["runout"]).to_dict()
    out["sweep_per_aspect"] = {
        float(a): {c: _stats(g[c]) for c in ("aspect_measured", "grains", "runout",
                                             "runout_thick", "final_height", "duration",
                                             "duration_99", "t_front99", "stray_grains",
                                             "wall_s", "packing_fraction")}
        for a, g in sweep.groupby("aspect")}
    out["law_at_sweep"] = {float(a): LAW_PREFACTOR * s["aspect_measured"]["mean"] ** LAW_EXPONENT
                           for a, s in out["sweep_per_aspect"].items()}
    out["ensembles"] = {}
    for name in ("ensemble_a7.7_a9.1_w30", "extra_a7.7_w40"):  # snapshots at 30 d; one at 40 d
        ens = _read(os.path.join(data_dir, name))
        out["ensembles"][name] = {
            float(a): {c: _stats(g[c]) for c in ("aspect_measured", "grains", "runout",
                                                 "runout_thick", "final_height", "duration",
                                                 "duration_99", "t_front99", "stray_grains",
                                                 "wall_s", "packing_fraction")}
            for a, g in ens.groupby("aspect")}
    out["width_study"] = _width_study(data_dir, sweep)
    numerics_path = os.path.join(data_dir, "numerics_a4_w30.csv")
    if os.path.exists(numerics_path):
        table = pd.read_csv(numerics_path)
        out["numerics"] = {c: _numerics.compare_variants(table, c)
                           for c in ("runout", "runout_thick", "duration_99")}
        out["numerics_wall_s"] = {v: float(g["wall_s"].mean())
                                  for v, g in table.groupby("variant")}
    return out


def _width_study(data_dir, reference):
    """{aspect: {width: stats}} for every aspect with a width study.

    A width study is any ``width_a{A}_w{W}`` directory (and ``extra_a{A}_w{W}``
    ones); the reference width is the sweep's runs at the same aspect.
    """
    found = {}
    for prefix in ("width", "extra"):
        for path in sorted(glob.glob(os.path.join(data_dir, f"{prefix}_a*_w*"))):
            if os.path.exists(os.path.join(path, "ensemble.csv")):
                runs = _read(path)
                for aspect in set(runs["aspect"]):
                    found.setdefault(float(aspect), []).append(runs[runs["aspect"] == aspect])
    study = {}
    for aspect, parts in sorted(found.items()):
        runs = pd.concat([reference[reference["aspect"] == aspect]] + parts, ignore_index=True)
        study[aspect] = {float(w): {c: _stats(g[c]) for c in ("grains", "runout", "runout_thick",
                                                              "final_height", "duration_99",
                                                              "stray_grains", "wall_s")}
                         for w, g in runs.groupby("width")}
    return study


def _fmt_fit(f):
    return (f"{f['prefactor']:.2f} [{f['prefactor_ci'][0]:.2f}, {f['prefactor_ci'][1]:.2f}] "
            f"a^{f['exponent']:.3f} [{f['exponent_ci'][0]:.3f}, {f['exponent_ci'][1]:.3f}] "
            f"({f['points']} runs)")


def _ms(s, digits=2):
    return f"{s['mean']:.{digits}f} ± {s['std']:.{digits}f}"


def to_markdown(s: dict) -> str:
    """Format :func:`summarise_data` as Markdown tables."""
    lines = ["### Fits over the aspect sweep (30 d box, one point per run, log-log least "
             "squares, 95 % intervals)",
             "", "| quantity | fit |", "|---|---|"]
    for key, name in (("sweep_fit_runout", "runout (gap rule)"),
                      ("sweep_fit_runout_a_le_10", "runout (gap rule), a ≤ 10"),
                      ("sweep_fit_runout_thick", "runout (thick front 1.5 d)"),
                      ("sweep_fit_final_height", "h∞/r0"),
                      ("sweep_fit_duration_99", "t∞/t0 (99 % at rest)"),
                      ("sweep_fit_duration", "t∞/t0 (all at rest)"),
                      ("sweep_fit_t_front99", "t∞/t0 (thick front at 99 % of final)")):
        lines.append(f"| {name} | {_fmt_fit(s[key])} |")
    lines += ["", "### Aspect sweep per aspect (mean ± std over seeds)", "",
              "| a (target) | a measured | N | runout | 3.25 a^0.7 | runout thick | h∞/r0 "
              "| t∞ (all) | t∞ (99 %) | t∞ (front) | strays | wall s |", "|---" * 12 + "|"]
    for a, p in s["sweep_per_aspect"].items():
        lines.append(
            f"| {a:g} | {_ms(p['aspect_measured'])} | {p['grains']['mean']:.0f} | "
            f"{_ms(p['runout'])} | {s['law_at_sweep'][a]:.2f} | {_ms(p['runout_thick'])} | "
            f"{_ms(p['final_height'], 3)} | {_ms(p['duration'])} | {_ms(p['duration_99'])} | "
            f"{_ms(p['t_front99'])} | {p['stray_grains']['mean']:.0f} "
            f"({p['stray_grains']['min']:.0f}–{p['stray_grains']['max']:.0f}) | "
            f"{p['wall_s']['mean']:.0f} |")
    lines += ["", "### Ensembles with snapshots", "",
              "| ensemble | a | seeds | a measured | N | runout | runout thick | h∞/r0 | t∞ (all) "
              "| t∞ (99 %) | t∞ (front) | strays | wall s |", "|---" * 13 + "|"]
    for name, a, p in [(n, a, p) for n, e in s["ensembles"].items() for a, p in e.items()]:
        lines.append(
            f"| {name} | {a:g} | {p['runout']['n']} | {_ms(p['aspect_measured'])} | "
            f"{p['grains']['mean']:.0f} | {_ms(p['runout'])} | {_ms(p['runout_thick'])} | "
            f"{_ms(p['final_height'], 3)} | {_ms(p['duration'])} | {_ms(p['duration_99'])} | "
            f"{_ms(p['t_front99'])} | {p['stray_grains']['mean']:.0f} "
            f"({p['stray_grains']['min']:.0f}–{p['stray_grains']['max']:.0f}) | "
            f"{p['wall_s']['mean']:.0f} |")
    for aspect, widths in s["width_study"].items():
        lines += ["", f"### Width study at a = {aspect:g}", "",
                  "| width [d] | runs | N | runout | runout thick | h∞/r0 | t∞ (99 %) | strays "
                  "| wall s |", "|---" * 9 + "|"]
        for w, p in widths.items():
            lines.append(f"| {w:g} | {p['runout']['n']} | {p['grains']['mean']:.0f} | "
                         f"{_ms(p['runout'])} | {_ms(p['runout_thick'])} | "
                         f"{_ms(p['final_height'], 3)} | {_ms(p['duration_99'])} | "
                         f"{p['stray_grains']['mean']:.0f} | {p['wall_s']['mean']:.0f} |")
    if "numerics" in s:
        lines += ["", "### Numerics and optional effects at a = 4, 30 d box (3 seeds)", "",
                  "| variant | runout | shift | seed scatter (std) | within | runout thick shift "
                  "| t∞ (99 %) shift | wall s |", "|---" * 8 + "|"]
        for v, r in s["numerics"]["runout"].items():
            th = s["numerics"]["runout_thick"][v]
            du = s["numerics"]["duration_99"][v]
            lines.append(f"| {v} | {r['mean']:.2f} ± {r['std']:.2f} | {r['shift']:+.2f} | "
                         f"{r['scatter']:.2f} | {'yes' if r['within_scatter'] else 'NO'} | "
                         f"{th['shift']:+.2f} (scatter {th['scatter']:.2f}) | "
                         f"{du['shift']:+.2f} (scatter {du['scatter']:.2f}) | "
                         f"{s['numerics_wall_s'][v]:.0f} |")
    return "\n".join(lines) + "\n"
