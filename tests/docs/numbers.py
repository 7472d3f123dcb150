"""The number check of README.md and docs/results.md (issue 40).

A result number in those two files is written with its source right after it,
in an HTML comment that markdown does not show::

    runout 16.89<!--= row('studies/results/sweep_cells16000.csv', geometry='planar', aspect=7.7).runout -->

The comment holds a Python expression, evaluated in the namespace of
:func:`namespace`: readers of the stored results (``data/``, ``studies/results``,
``benchmarks/results``, the stored report outputs in ``docs/results-data/report``)
and of outputs the tests compute cheaply from stored data (``python -m grains
continuum``, ``summary``, ``numerics-table`` on ``data/grains``). The number
passes when it is the expression's value rounded to the digits written: 16.89
matches 16.885-16.895. A number with a decimal point that carries no tag fails
too, unless it is a parameter of the study (an aspect, a thickness, a setting:
``PARAMETERS``), so a result cannot be typed in by hand without its source.
Numbers inside code (backticks, fenced blocks) are commands, not results.
"""
from __future__ import annotations

import functools
import json
import math
import os
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
REPORT = "docs/results-data/report"

# values that are inputs of a study, not its results (aspects, thicknesses,
# friction and settings as chosen before any run): allowed untagged
PARAMETERS = {"7.7", "9.1", "0.45", "0.05", "0.1", "0.2", "0.3", "0.5", "0.0125",
              "0.8", "1.2", "0.9",
              "3.11"}  # the last: the Python version

NUMBER = r"[+\-−]?\d+(?:\.\d+)?"
TAG = re.compile(rf"(?P<num>{NUMBER})<!--=\s*(?P<expr>.*?)\s*-->", re.S)
DECIMAL = re.compile(r"(?<![\w.])[+\-−]?\d+\.\d+(?![\w.])")


def _run_json(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run([sys.executable, "-m", *args, "--json"], cwd=ROOT, env=env,
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


@functools.lru_cache(maxsize=None)
def cont(iterations=None):
    """``python -m grains continuum data/grains --json`` (the reference series, or
    the series at ``iterations``); ``cont()['aspects']['7.7']['limits']['runout']``."""
    extra = () if iterations is None else ("--iterations", str(iterations))
    return _run_json("grains", "continuum", "data/grains", *extra)


@functools.lru_cache(maxsize=None)
def summ(iterations=None, preparation=None):
    """``python -m grains summary data/grains --json``."""
    extra = ()
    if iterations is not None:
        extra += ("--iterations", str(iterations))
    if preparation is not None:
        extra += ("--preparation", preparation)
    return _run_json("grains", "summary", "data/grains", *extra)


@functools.lru_cache(maxsize=None)
def ntable(csv, mass=False):
    """``python -m grains numerics-table CSV --json`` on a stored numerics study."""
    return _run_json("grains", "numerics-table", csv, *(("--mass",) if mass else ()))


def _path(path):
    return ROOT / path.replace("R/", REPORT + "/", 1) if path.startswith("R/") else ROOT / path


@functools.lru_cache(maxsize=None)
def csv(path):
    """A stored table (``R/`` = the stored report outputs)."""
    import pandas as pd
    return pd.read_csv(_path(path))


def row(path, **equal):
    """The one row of ``csv(path)`` whose columns equal ``equal`` (floats to 1e-9)."""
    table = csv(path)
    mask = None
    for column, value in equal.items():
        col = table[column]
        if isinstance(value, (int, float)) and col.dtype.kind == "f":
            m = (col == value) | ((col - value).abs() < 1e-9)
        else:
            m = col == value
        mask = m if mask is None else mask & m
    hit = table[mask]
    if len(hit) != 1:
        raise LookupError(f"{path}: {len(hit)} rows match {equal}")
    return hit.iloc[0]


@functools.lru_cache(maxsize=None)
def js(path):
    """A stored JSON file (``R/`` = the stored report outputs)."""
    return json.loads(_path(path).read_text())


def txt(path, pattern, group=1):
    """The number matched by ``pattern`` (a regex, one group) in a stored text file."""
    m = re.search(pattern, _path(path).read_text(), re.M)
    if not m:
        raise LookupError(f"{path}: no match for {pattern!r}")
    return float(m.group(group))


def pct(x):
    return 100.0 * x


# short readers of the sources results.md quotes most (each one line over the above)
def lim(aspect, quantity="runout", iterations=None):
    """The W -> inf limit of ``quantity`` at ``aspect``: ``python -m grains continuum``'s
    'limits' entry (keys limit, interval, half_width_relative, log_growth, form)."""
    return cont(iterations)["aspects"][str(float(aspect))]["limits"][quantity]


def ws(aspect, width):
    """The report's width study row (grains per box, shallow water at its measured aspect)."""
    return row("R/width_study.csv", aspect=aspect, width=width)


def cl(aspect):
    """The report's many-grain-limit row (continuum.csv, width = inf) for ``aspect``."""
    return row("R/continuum.csv", aspect=aspect, width=math.inf)


def mu(aspects, width=math.inf):
    """The report's mu fitted to the grains' runout (continuum_mu.csv): ``aspects`` '7.7' or '4;7.7;9.1'."""
    scope = "joint" if ";" in str(aspects) else "aspect"
    return row("R/continuum_mu.csv", aspects=str(aspects), width=width, scope=scope)


def prof(aspect, quantity, width=math.inf):
    """The report's deposit front at a thickness (profiles.csv), e.g. quantity 'front_0.3r0'."""
    return row("R/profiles.csv", aspect=aspect, width=width, quantity=quantity)


def mass(aspect, fraction, width=math.inf):
    """The report's mass front (mass_fronts.csv): the distance holding ``fraction`` of the deposit."""
    return row("R/mass_fronts.csv", aspect=aspect, width=width, fraction=fraction)


def cmp(aspect, quantity):
    """The report's headline comparison at ``aspect`` (comparison.csv, the rows without t/t_inf)."""
    table = csv("R/comparison.csv")
    hit = table[(table.aspect == aspect) & (table.quantity == quantity) & table.t_over_tinf.isna()]
    if len(hit) != 1:
        raise LookupError(f"comparison.csv: {len(hit)} rows for {aspect}, {quantity}")
    return hit.iloc[0]


def law(quantity, geometry, a_min, setting="16000 cells, CFL 0.9"):
    """A power law fitted to the stored shallow-water sweeps (studies/results/laws_by_resolution.csv)."""
    return row("studies/results/laws_by_resolution.csv", quantity=quantity, geometry=geometry,
               a_min=a_min, setting=setting)


def sw(aspect, sweep="sweep_cells16000", geometry="planar"):
    """One column of a stored shallow-water sweep (studies/results/SWEEP.csv)."""
    return row(f"studies/results/{sweep}.csv", geometry=geometry, aspect=aspect)


@functools.lru_cache(maxsize=None)
def experiments():
    """``python -m compare experiments --json`` (reads the saved table data/experiments/sweep.csv)."""
    return _run_json("compare", "experiments")


def claim(key, geometry, law=None):
    """One of the paper's claims against the experiments (issue 38): ours, ours_lo, ours_hi,
    theirs_lo, theirs_hi, verdict, extra."""
    hit = [c for c in experiments()["claims"] if c["key"] == key and c["geometry"] == geometry
           and (law is None or c["law"] == law)]
    if len(hit) != 1:
        raise LookupError(f"experiments: {len(hit)} claims {key}, {geometry}, {law}")
    return hit[0]


def hs(bed="rough", chute=None):
    """The law measured on the incline, one bed's fit: the main chute's
    (data/grains/incline_hstop.json) or, with ``chute`` = 300, the 300 d chute's
    (data/grains/incline_hstop_L300.json, ``hstop --length 300``)."""
    name = "incline_hstop.json" if chute is None else f"incline_hstop_L{chute:g}.json"
    return js("data/grains/" + name)["beds"][bed]


def hs_long(bed="rough"):
    """The law fitted to the 300 and 600 d chutes (data/grains/incline_hstop_long.json,
    ``hstop --length 300,600 --uniform-drop 1``)."""
    return js("data/grains/incline_hstop_long.json")["beds"][bed]


def hwall(angle, key, length=None, bed="rough"):
    """The upstream wall's push check of the incline fit: ``angle`` is ``bed_angle`` or
    ``effective_angle``, ``key`` ``rms`` or ``mean_residual`` (then of ``length``)."""
    w = js("data/grains/incline_hstop.json")["wall_push_check"][bed][angle][key]
    return w if length is None else w[f"{length:g}"]


def hs_check(theta, length, feed=150.0, seed=0, bed="rough", drain=None):
    """The chute-length check's entry of the incline fit at ``theta``, ``length``, the feed
    time and the seed (``drain``: the drain's duration, where a length has two)."""
    for c in js("data/grains/incline_hstop.json")["length_check"]:
        if (c["bed"] == bed and c["theta"] == theta and c["seed"] == seed
                and c.get("feed_time", 150.0) == feed):
            hit = [b for b in c["by_length"] if b["length"] == length
                   and (drain is None or b.get("drain_time") == drain)]
            if len(hit) > 1:
                raise LookupError(f"{len(hit)} runs at {theta}, {length}: give the drain")
            if hit:
                return hit[0]
    raise LookupError(f"no length check at {theta}, {length}, feed {feed}, seed {seed}")


def hl(theta, length, seed=0):
    """The deposit a 150 sqrt(d/g) feed left at ``theta`` on the ``length`` chute (d):
    ``hs_check(theta, length, 150, seed)['h_final']``."""
    return hs_check(theta, length, 150.0, seed)["h_final"]


def hs_sens(drop_max, bed="rough"):
    """The incline law fitted with the tilt threshold ``drop_max`` [d] (None: every deposit)."""
    for s in js("data/grains/incline_hstop.json")["drop_max_sensitivity"][bed]:
        if s["drop_max"] == drop_max:
            return s
    raise LookupError(f"no fit at drop_max {drop_max}")


def hst(check=None, thickness=None, value=None, key="theta_start_mean", bed="rough"):
    """The start protocol's fit of the incline (``hs()['start']``), or one entry of its
    ``rate_check`` / ``length_check`` (``check``): the seed mean at ``thickness`` and the tilt
    rate or chute length ``value``."""
    f = js("data/grains/incline_hstop.json")["beds"][bed]["start"]
    if check is None:
        return f
    by = "by_tilt_rate" if check == "rate_check" else "by_length"
    field = by[3:]
    for c in f[check]:
        if c["thickness"] == thickness:
            hit = [b for b in c[by] if b[field] == value]
            if hit:
                return hit[0][key]
    raise LookupError(f"no {check} entry at H = {thickness}, {value}")


def hst_points(key, bed="rough"):
    """One field over the fitted start runs (``hst()['points']``)."""
    return [p[key] for p in hst(bed=bed)["points"]]


def pstart(stat="max"):
    """What the start branch does to the prediction: the largest (``max``) or smallest
    (``min``) change of a box's runout, law with theta3 against without, in %."""
    changes = [100.0 * (b["law_runout"] / b["law_no_start_runout"] - 1.0)
               for b in pred()["boxes"]]
    return {"max": max, "min": min}[stat](changes)


def pred_limit(aspect):
    """The stored prediction's W -> inf entry at ``aspect``."""
    hit = [l for l in pred()["limits"] if l["aspect"] == aspect]
    if len(hit) != 1:
        raise LookupError(f"prediction: {len(hit)} limits at a = {aspect}")
    return hit[0]


def pred():
    """The stored prediction (data/predict/prediction.json, ``python -m compare predict``)."""
    return js("data/predict/prediction.json")


def pm(name, key="rms_log"):
    """A model's score in the stored prediction (``pred()['models']``)."""
    return pred()["models"][name][key]


def pw(name):
    """How many boxes a model predicts within 2 seed standard errors."""
    return pred()["models"][name]["within_2se"]


def pt(name, key="rms_log"):
    """A model's score on the front thicker than 0.1 r0 (``pred()['thick_front_models']``)."""
    return pred()["thick_front_models"][name][key]


def pa(aspect, key):
    """The prediction's verdict at one aspect (``pred()['verdict']['per_aspect']``)."""
    return pred()["verdict"]["per_aspect"][str(float(aspect))][key]


def pacc(key):
    """The prediction's discretisation accuracy entry."""
    return pred()["accuracy"][key]


def namespace():
    from infra import paper
    return {"cont": cont, "summ": summ, "ntable": ntable, "csv": csv, "row": row, "js": js,
            "txt": txt, "pct": pct, "paper": paper, "math": math, "abs": abs, "min": min, "max": max,
            "lim": lim, "ws": ws, "cl": cl, "mu": mu, "prof": prof, "mass": mass, "cmp": cmp,
            "law": law, "sw": sw, "inf": math.inf, "claim": claim, "hs": hs, "pred": pred,
            "hs_check": hs_check, "hs_long": hs_long, "hst": hst, "hst_points": hst_points, "pstart": pstart, "hl": hl, "hs_sens": hs_sens, "hwall": hwall, "pred_limit": pred_limit, "pm": pm,
            "pw": pw, "pt": pt, "pa": pa, "pacc": pacc}


def _strip_code(text):
    text = re.sub(r"```.*?```", lambda m: " " * len(m.group(0)), text, flags=re.S)
    return re.sub(r"`[^`\n]*`", lambda m: " " * len(m.group(0)), text)


def _matches(written, value):
    written = written.replace("−", "-")
    decimals = len(written.split(".")[1]) if "." in written else 0
    return abs(float(written) - float(value)) <= 0.5 * 10 ** -decimals * (1 + 1e-9) + 1e-12


def check(text, name="text"):
    """Every problem with the numbers of ``text``: a list of one-line strings (empty: all true)."""
    problems = []
    ns = namespace()
    text = _strip_code(text)
    for m in TAG.finditer(text):
        try:
            value = eval(m.group("expr"), {"__builtins__": {}}, ns)  # noqa: S307 (our own docs)
        except Exception as exc:  # the message names the tag
            problems.append(f"{name}: {m.group('num')} <!--= {m.group('expr')} -->: {type(exc).__name__}: {exc}")
            continue
        try:
            ok = _matches(m.group("num"), value)
        except (TypeError, ValueError) as exc:
            problems.append(f"{name}: {m.group('num')} <!--= {m.group('expr')} -->: not a number: {exc}")
            continue
        if not ok:
            problems.append(f"{name}: {m.group('num')} written, the source gives {value!r} ({m.group('expr')})")
    bare = TAG.sub(lambda m: " " * len(m.group(0)), text)
    bare = re.sub(r"<!--.*?-->", lambda m: " " * len(m.group(0)), bare, flags=re.S)
    bare = re.sub(r"\]\([^)]*\)", lambda m: " " * len(m.group(0)), bare)   # link targets
    bare = re.sub(r"(?m)^(#+\s+)[\d.]+|§[\d.]*\d", lambda m: " " * len(m.group(0)), bare)  # section numbers
    for m in DECIMAL.finditer(bare):
        if m.group(0).lstrip("+-−") not in PARAMETERS:
            line = text.count("\n", 0, m.start()) + 1
            problems.append(f"{name}:{line}: {m.group(0)} has no source tag")
    return problems


def tags(text):
    """The source tags of ``text`` outside code."""
    return list(TAG.finditer(_strip_code(text)))
