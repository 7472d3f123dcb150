"""Prediction of the grain collapses by raining shallow water with the grains' own friction law.

The law is measured on an incline in the same grains (``python -m grains
hstop``: theta1, theta2, L, beta, gamma per bed, stored in
``data/grains/incline_hstop.json``) and used in raining shallow water as
:class:`shallow.effects.PouliquenFriction` with the grain size of each box,
``d = 2 r0 / W`` (a box W diameters wide has r0 = W/2 d). Nothing of the law
is taken from a collapse: this is the *prediction*.

For every stored box of the reference width series (``grains continuum``'s
runs: a = 4, 7.7, 9.1 ..., widths 30-180 d), at the seed mean of the columns'
measured aspect, the model gives the runout (front where h falls to the dry
threshold), the front thicker than 0.1 r0, t_inf and h_inf, each on the
report's accurate setting with its half-grid (Richardson) error.
The start branch (theta3, ``python -m grains incline --protocol start``: a layer at rest
tilted until it moves) is part of the measured law when the fit holds it (``start`` in the
fit, theta3 >= theta1); ``measured_law_no_start`` is the same prediction without it.
The law's own W -> inf value is d -> 0, where mu_stop(h) and mu_dyn(h, Fr)
both tend to mu1 = tan theta1: Coulomb friction at tan theta1 (run as such), or with a
start branch the law at a vanishing grain size (mu_start -> tan theta3);
it is set beside the grains' limit from :func:`grains.measure.continuum.continuum`.

Beside it, scored the same way (rms of ln(model / grain seed mean) over the
boxes, and per box z = (ln model - ln grains) / (standard error of ln grains
over the seeds)):

* ``hindcast``: the same law with theta1 and L fitted (least squares in log
  runout, theta2 - theta1, beta and gamma kept at the incline's values) to the
  collapses of the narrow boxes only (:data:`HINDCAST_WIDTHS`), predicting
  the wider ones;
* ``coulomb_paper``: Coulomb mu = 0.45;
* ``coulomb_best``: the single Coulomb mu fitted to every box;
* ``inertial``: the mu(I) law fitted to the collapses, read from a stored
  ``python -m compare calibrate --law inertial --json`` output when one is
  given (it is a fit to these very collapses, so it is a description, not a
  prediction);
* ``measured_law_<name>``: a sensitivity, not another model: the same prediction with the
  law fitted to another set of incline runs (``also_laws``, e.g. the 300 d chute's,
  ``python -m grains hstop --length 300``), everything else unchanged: what the prediction
  owes to the chute the law was measured on;
* ``finite_size``: the finite-size scaling R(a, W) = R_inf(a) - A(a) W^(-1/nu)
  with one nu for every aspect, fitted to the grain runouts (the form of
  finite-size scaling used by Man, Huppert & Galindo-Torres 2021 for the
  runout against r0/d; their own equation could not be read from the sources
  reachable here, so this is the generic form, named as such). It is a fit to
  the same boxes, a description, not a prediction.
"""
from __future__ import annotations

import json
import math
import os

import numpy as np
import pandas as pd

from grains.measure.continuum import THICK_R0, continuum, width_runs
from infra.fits import CONFIDENCE
from shallow.effects import CoulombFriction, PouliquenFriction
from shallow.problems.column import solve_column

from ...accuracy import ACCURATE, get_setting, richardson_error
from ...calibrate import MU_BOUNDS, PAPER_MU, column_point
from ..continuum import thick_front_of

#: The parameters of a law, as reported (theta3 only when a start branch was measured).
LAW_KEYS = ("theta1", "theta2", "L", "beta", "gamma", "theta3")
#: Default store of the prediction (``python -m compare predict --compute``).
RESULT_FILE = os.path.join("data", "predict", "prediction.json")
#: Default store of the measured law (``python -m grains hstop --out``).
LAW_FILE = os.path.join("data", "grains", "incline_hstop.json")
#: The narrow boxes the hindcast is fitted to [d].
HINDCAST_WIDTHS = (30.0, 40.0, 60.0)
#: Largest number of objective evaluations of the hindcast fit (each a run per narrow box on the
#: calibration resolution, ``Setting.sweep_cells``).
HINDCAST_MAXFEV = 50
#: The quantities predicted: grain column -> model key.
QUANTITIES = {"runout": "runout", "runout_thick_r0": "runout_thick", "duration_99": "duration",
              "final_height": "final_height"}
#: Below this tan(theta1) the law's W -> inf limit is not run: with (almost) no friction left
#: a column spreads without end (the limit is reported as infinite).
MU_LIMIT_MIN = 0.02
#: The error the report holds a runout to (relative).
ACCURACY = 0.005
#: Finest grid a box is refined to when its runout's observed-order error is above
#: :data:`ACCURACY` on the setting's cells (the setting's cells doubled until then).
MAX_REFINEMENTS = 2


def load_law(path=LAW_FILE, bed="rough") -> dict:
    """The measured law of one bed: theta1, theta2, L, beta, gamma (and their intervals)."""
    with open(path) as fh:
        fit = json.load(fh)
    beds = fit.get("beds", {})
    f = beds.get(bed)
    if not f or not f.get("law") or not f.get("flow_rule"):
        raise ValueError(f"{path}: no h_stop law and flow rule for the {bed} bed "
                         f"(beds: {', '.join(k for k, v in beds.items() if v and v.get('law'))})")
    law = dict(f["law"])
    law.update(f["flow_rule"])
    out = {"bed": bed, "theta1": law["theta1"], "theta2": law["theta2"], "L": law["L"],
           "beta": law["beta"], "gamma": law["gamma"], "intervals": f.get("intervals", {}),
           "source": os.fspath(path)}
    start = (f.get("start") or {}).get("shift")
    if start:
        # the start branch measured on the same bed (grains.incline.hstart): used when it lies
        # above the stop law, as the law requires (theta3 >= theta1); otherwise said, not used
        out["start_measured"] = {"theta3": start["theta3"],
                                 "interval": f["start"]["intervals"]["theta3"],
                                 "rms_residual_deg": start["rms_residual_deg"],
                                 "tilt_rate": f["start"]["tilt_rate"],
                                 "used": bool(start["theta3"] >= law["theta1"])}
        if out["start_measured"]["used"]:
            out["theta3"] = start["theta3"]
    return out


def without_start(law: dict) -> dict:
    """The law without its start branch (theta3 = theta1: no hysteresis)."""
    return {k: v for k, v in law.items() if k != "theta3"}


#: The grain size [r0] that stands for d -> 0 in a law with a start branch (W = 2e9 d).
LIMIT_GRAIN_SIZE = 1e-9


def friction_of(law: dict, width: float):
    """The law as a shallow-water effect for a box ``width`` diameters wide (d = 2/W r0);
    ``width = inf`` gives its d -> 0 limit: Coulomb at tan theta1, or, with a start branch
    (theta3 > theta1), the law at d = :data:`LIMIT_GRAIN_SIZE`, where mu_stop and mu_dyn are
    mu1 and mu_start is mu3 (a layer at rest starts at tan theta3, one moving slows at
    tan theta1)."""
    theta3 = law.get("theta3")
    hysteresis = theta3 is not None and theta3 > law["theta1"]
    if not math.isfinite(width) and not hysteresis:
        return CoulombFriction(math.tan(math.radians(law["theta1"])))
    d = 2.0 / width if math.isfinite(width) else LIMIT_GRAIN_SIZE
    return PouliquenFriction(theta1=law["theta1"], theta2=law["theta2"], L=law["L"],
                             beta=law["beta"], gamma=law["gamma"], grain_size=d,
                             theta3=theta3 if hysteresis else None)


class Model:
    """Raining-column values for a friction effect at an aspect, memoised, with half-grid errors."""

    def __init__(self, setting=ACCURATE):
        self.setting = get_setting(setting)
        self._memo = {}
        self.runs = 0

    def _solve(self, aspect, friction, cells):
        key = (round(float(aspect), 12), repr(friction), int(cells))
        if key not in self._memo:
            point = column_point(aspect, PAPER_MU, int(cells))
            point.pop("mu")
            point["friction"] = friction
            res = solve_column(point, self.setting.numerics)
            s = res.summary()
            # a column that has not come to rest by the run's end has no duration: NaN
            num = lambda v: math.nan if v is None else float(v)
            self._memo[key] = {"runout": num(s["runout"]),
                               "runout_thick": thick_front_of(res.r, res.h, THICK_R0),
                               "duration": num(s["duration"]),
                               "final_height": num(s["final_height"])}
            self.runs += 1
        return self._memo[key]

    def values(self, aspect, friction, with_error=True, observed_order=False,
               refine_to=None) -> dict:
        """``{q: value, q_error: half-grid estimate, cells}`` on the setting's cells.

        ``observed_order``: also the same run on a quarter of the cells, and per quantity
        the observed order ``q_order = log2(d_coarse / d_fine)`` of the two changes and the
        Richardson error with it, ``q_error_observed = |d_fine| r / (1 - r)`` with
        ``r = d_fine / d_coarse`` (oscillating, -1 < r < 0: the larger change; inf when the
        changes do not shrink: not converging).

        ``refine_to``: a relative error the runout is held to; while the larger of its two
        estimates is above it, the three grids are all made twice as fine, at most
        :data:`MAX_REFINEMENTS` times (``cells`` says which grid the values come from).
        """
        cells = int(self.setting.cells)
        for _ in range(MAX_REFINEMENTS + 1):
            out = self._values_on(aspect, friction, cells, with_error, observed_order)
            if refine_to is None or not with_error:
                break
            worst = max(out["runout_error"], out.get("runout_error_observed", 0.0))
            if not worst > refine_to * abs(out["runout"]):
                break                   # held (NaN runouts are not refined either)
            cells *= 2
        return out

    def _values_on(self, aspect, friction, cells, with_error, observed_order) -> dict:
        fine = self._solve(aspect, friction, cells)
        out = dict(fine)
        if with_error:
            coarse = self._solve(aspect, friction, cells // 2)
            for q in fine:
                out[q + "_error"] = float(richardson_error(fine[q], coarse[q]))
            if observed_order:
                coarser = self._solve(aspect, friction, cells // 4)
                for q in fine:
                    out.update(observed_error(fine[q], coarse[q], coarser[q], q))
        out["cells"] = cells
        return out

    def runout(self, aspect, friction, cells=None) -> float:
        return self._solve(aspect, friction, cells or int(self.setting.sweep_cells))["runout"]


def observed_error(fine, coarse, coarser, q="q") -> dict:
    """Observed order and Richardson error of ``fine`` from three grids, each twice as fine
    (see :meth:`Model.values`)."""
    d_fine, d_coarse = fine - coarse, coarse - coarser
    if not (math.isfinite(d_fine) and math.isfinite(d_coarse)) or d_coarse == 0:
        return {q + "_order": math.nan, q + "_error_observed": math.nan}
    r = d_fine / d_coarse
    order = math.log2(1.0 / abs(r)) if r != 0 else math.inf
    if 0 <= r < 1:              # monotone convergence: Richardson with the observed order
        err = abs(d_fine) * r / (1.0 - r)
    elif -1 < r < 0:            # oscillating: bounded by the larger change (as Roache's GCI)
        err = max(abs(d_fine), abs(d_coarse))
    else:                       # the changes do not shrink: no estimate
        err = math.inf
    return {q + "_order": order, q + "_error_observed": err}


def box_table(runs: pd.DataFrame) -> pd.DataFrame:
    """Per (aspect, width): seeds, the seed mean and standard error of each quantity and of
    its log, and the mean measured aspect."""
    rows = []
    for (aspect, width), g in runs.groupby(["aspect", "width"]):
        n = len(g)
        row = {"aspect": float(aspect), "width": float(width), "seeds": n,
               "aspect_used": float(g["aspect_measured"].mean())}
        for q in QUANTITIES:
            v = np.asarray(g[q], float)
            row[q] = float(v.mean())
            row[q + "_se"] = float(v.std(ddof=1) / math.sqrt(n)) if n > 1 else math.nan
            lv = np.log(v[v > 0])
            row["ln_" + q + "_se"] = (float(lv.std(ddof=1) / math.sqrt(len(lv)))
                                      if len(lv) > 1 else math.nan)
        rows.append(row)
    return pd.DataFrame(rows).sort_values(["aspect", "width"]).reset_index(drop=True)


def score(model_runout, boxes: pd.DataFrame, q="runout") -> dict:
    """rms log misfit over the boxes and per-box z against the seed scatter."""
    m = np.log(np.asarray(model_runout, float))
    g = np.log(np.asarray(boxes[q], float))
    se = np.asarray(boxes["ln_" + q + "_se"], float)
    z = (m - g) / se
    return {"rms_log": float(np.sqrt(np.mean((m - g) ** 2))),
            "z": [float(v) for v in z],
            "within_2se": int(np.sum(np.abs(z) <= 2.0)), "boxes": int(len(z))}


def _fit_coulomb(boxes, model: Model) -> float:
    a = boxes["aspect_used"].to_numpy()
    ln_g = np.log(boxes["runout"].to_numpy())

    def j(mu):
        return float(np.mean([(math.log(model.runout(ai, CoulombFriction(mu))) - t) ** 2
                              for ai, t in zip(a, ln_g)]))

    from scipy.optimize import minimize_scalar   # here: report.md imports this module
    res = minimize_scalar(j, bounds=MU_BOUNDS, method="bounded", options={"xatol": 1e-3})
    return float(res.x)


def _fit_hindcast(law: dict, boxes, model: Model) -> dict:
    """theta1 and L of the law fitted to ``boxes`` (log runout), theta2 - theta1, beta, gamma kept."""
    gap = law["theta2"] - law["theta1"]
    a = boxes["aspect_used"].to_numpy()
    w = boxes["width"].to_numpy()
    ln_g = np.log(boxes["runout"].to_numpy())

    def law_at(q):
        t1, ln_L = q
        out = dict(law, theta1=float(t1), theta2=float(t1) + gap, L=float(math.exp(ln_L)))
        if "theta3" in law:           # the start branch moves with theta1 (its gap kept)
            out["theta3"] = float(t1) + law["theta3"] - law["theta1"]
        return out

    def j(q):
        if not 1.0 < q[0] < 60.0 or not -8 < q[1] < 8:
            return 1e9
        lw = law_at(q)
        return float(np.mean([(math.log(model.runout(ai, friction_of(lw, wi))) - t) ** 2
                              for ai, wi, t in zip(a, w, ln_g)]))

    from scipy.optimize import minimize   # here: report.md imports this module
    res = minimize(j, [max(law["theta1"], 2.0), math.log(law["L"])], method="Nelder-Mead",
                   options={"xatol": 0.05, "fatol": 1e-5, "maxfev": HINDCAST_MAXFEV})
    fitted = law_at(res.x)
    fitted["objective"] = float(res.fun)
    fitted["evaluations"] = int(res.nfev)
    return fitted


def finite_size_fit(boxes: pd.DataFrame) -> dict:
    """R(a, W) = R_inf(a) - A(a) W^(-1/nu), one nu for every aspect (grid in 1/nu, linear
    least squares in (R_inf, A) per aspect at each); the rms misfit in log runout."""
    best = None
    for p in np.linspace(0.05, 3.0, 296):
        pred = np.empty(len(boxes))
        coefs = {}
        for aspect, g in boxes.groupby("aspect"):
            X = np.column_stack([np.ones(len(g)), -g["width"].to_numpy() ** (-p)])
            c, *_ = np.linalg.lstsq(X, g["runout"].to_numpy(), rcond=None)
            pred[g.index] = X @ c
            coefs[float(aspect)] = {"R_inf": float(c[0]), "A": float(c[1])}
        if np.any(pred <= 0):
            continue
        rms = float(np.sqrt(np.mean((np.log(pred) - np.log(boxes["runout"])) ** 2)))
        if best is None or rms < best["rms_log"]:
            best = {"inverse_nu": float(p), "per_aspect": coefs, "rms_log": rms,
                    "runout": [float(v) for v in pred]}
    return best


def law_limit(model, law, aspect, with_error=True) -> dict:
    """The law's W -> inf values at ``aspect`` (:func:`friction_of` at ``width = inf``:
    Coulomb at tan theta1, with a start branch its d -> 0 law), or an infinite runout where
    the moving friction tan theta1 is (almost) nil (below :data:`MU_LIMIT_MIN`: a column
    spreads without end)."""
    if math.tan(math.radians(law["theta1"])) < MU_LIMIT_MIN:
        return {"runout": math.inf, "runout_error": math.nan}
    return model.values(aspect, friction_of(law, math.inf), with_error=with_error)


def law_name(path) -> str:
    """The sensitivity model's name of a stored law: its chute length(s) (``L300``,
    ``L300+600``)."""
    with open(path) as fh:
        fit = json.load(fh)
    return "L" + "+".join(f"{v:g}" for v in fit.get("fitted_lengths") or [fit["main_length"]])


def predict(data_dir, law_path=LAW_FILE, bed="rough", setting=ACCURATE, inertial_path=None,
            hindcast_widths=HINDCAST_WIDTHS, bootstrap: int = 200, also_laws=()) -> dict:
    """The prediction, its errors and every comparison model (see the module docstring).

    ``also_laws``: paths of other stored incline fits; each gives the sensitivity model
    ``measured_law_<its chute length>``."""
    law = load_law(law_path, bed)
    others = {law_name(p): load_law(p, bed) for p in also_laws}
    if len(others) != len(also_laws) or law_name(law_path) in others:
        raise ValueError("also_laws: one law per chute length, none the main law's")
    runs = width_runs(data_dir)
    boxes = box_table(runs)
    model = Model(setting)
    rows = []
    for _, b in boxes.iterrows():
        v = model.values(b["aspect_used"], friction_of(law, b["width"]), observed_order=True,
                         refine_to=ACCURACY)
        row = {k: b[k] for k in ("aspect", "width", "seeds", "aspect_used")}
        row["law_cells"] = v["cells"]
        for q, mq in QUANTITIES.items():
            row["grains_" + q] = b[q]
            row["grains_" + q + "_se"] = b[q + "_se"]
            row["law_" + q] = v[mq]
            row["law_" + q + "_error"] = v[mq + "_error"]
        row["law_runout_rel_error"] = v["runout_error"] / v["runout"]
        for q in ("runout", "runout_thick"):
            row[f"law_{q}_order"] = v[q + "_order"]
            row[f"law_{q}_rel_error_observed"] = v[q + "_error_observed"] / v[q]
        rows.append(row)
    table = pd.DataFrame(rows)
    models = {"measured_law": score(table["law_runout"], boxes)}
    # the W -> inf limits: the law's (Coulomb at tan theta1) and the grains'
    grains_limit = continuum(runs, quantities=("runout", "aspect_measured"), bootstrap=bootstrap)
    limits = []
    for aspect, res in grains_limit["aspects"].items():
        lim = res["limits"]
        a_lim = lim["aspect_measured"]["limit"]
        mu_inf = math.tan(math.radians(law["theta1"]))
        v = law_limit(model, law, a_lim)
        limits.append({"aspect": float(aspect), "aspect_used": a_lim,
                       "grains_limit": lim["runout"]["limit"],
                       "grains_interval": lim["runout"]["interval"],
                       "grains_limit_fixed": bool(lim["runout"]["limit_fixed"]),
                       "law_limit": v["runout"], "law_limit_error": v["runout_error"],
                       "law_limit_mu": mu_inf})
    # Coulomb at the paper's mu and at the best single mu
    paper = [model.values(a, CoulombFriction(PAPER_MU), with_error=False)["runout"]
             for a in boxes["aspect_used"]]
    models["coulomb_paper"] = dict(score(paper, boxes), mu=PAPER_MU)
    table["coulomb_paper_runout"] = paper
    mu_best = _fit_coulomb(boxes, model)
    best = [model.values(a, CoulombFriction(mu_best), with_error=False)["runout"]
            for a in boxes["aspect_used"]]
    models["coulomb_best"] = dict(score(best, boxes), mu=mu_best)
    table["coulomb_best_runout"] = best
    # the same three models scored on the front thicker than 0.1 r0, which converges (the
    # runout at the dry threshold, a film thinner than a grain, does not: see accuracy)
    thick = {"measured_law": table["law_runout_thick_r0"],
             "coulomb_paper": [model.values(a, CoulombFriction(PAPER_MU), with_error=False)
                               ["runout_thick"] for a in boxes["aspect_used"]],
             "coulomb_best": [model.values(a, CoulombFriction(mu_best), with_error=False)
                              ["runout_thick"] for a in boxes["aspect_used"]]}
    thick_scores = {k: score(v, boxes, q="runout_thick_r0") for k, v in thick.items()}
    # hindcast: fitted to the narrow boxes, predicting the wide ones
    narrow = boxes["width"].isin(hindcast_widths)
    if narrow.sum() >= 2 and (~narrow).sum() >= 1:
        fitted = _fit_hindcast(law, boxes[narrow], model)
        hind = [model.values(a, friction_of(fitted, w), with_error=False)["runout"]
                for a, w in zip(boxes["aspect_used"], boxes["width"])]
        table["hindcast_runout"] = hind
        wide = ~narrow.to_numpy()
        models["hindcast"] = dict(score(np.asarray(hind)[wide], boxes[~narrow]),
                                  fitted_on_widths=[float(w) for w in hindcast_widths],
                                  law={k: fitted[k] for k in LAW_KEYS if k in fitted},
                                  note="scored on the wide boxes only")
    # mu(I), fitted to these collapses elsewhere (a stored calibration)
    if inertial_path:
        from shallow.effects import InertialFriction
        with open(inertial_path) as fh:
            cal = json.load(fh)
        mi = cal.get("inertial", cal)
        inert = [model.values(a, InertialFriction(mi["mu_s"], mi["mu_2"], mi["I0"], 2.0 / w),
                              with_error=False)["runout"]
                 for a, w in zip(boxes["aspect_used"], boxes["width"])]
        table["inertial_runout"] = inert
        models["inertial"] = dict(score(inert, boxes),
                                  law={k: mi[k] for k in ("mu_s", "mu_2", "I0")},
                                  source=os.fspath(inertial_path))
    # sensitivity: the law measured on another chute, nothing else changed
    for name, other in others.items():
        sens = [model.values(a, friction_of(other, w), with_error=False)["runout"]
                for a, w in zip(boxes["aspect_used"], boxes["width"])]
        table[f"law_{name}_runout"] = sens
        models[f"measured_law_{name}"] = dict(
            score(sens, boxes), law={k: other[k] for k in LAW_KEYS if k in other},
            source=other["source"], note="sensitivity: the law of another chute")
        for row in limits:        # its W -> inf limit too: Coulomb at its tan theta1
            row[f"law_limit_{name}"] = law_limit(model, other, row["aspect_used"],
                                                 with_error=False)["runout"]
    # sensitivity: the same law without its start branch (what the hysteresis does)
    if "theta3" in law:
        plain = without_start(law)
        sens = [model.values(a, friction_of(plain, w), with_error=False)["runout"]
                for a, w in zip(boxes["aspect_used"], boxes["width"])]
        table["law_no_start_runout"] = sens
        models["measured_law_no_start"] = dict(
            score(sens, boxes), law={k: plain[k] for k in LAW_KEYS if k in plain},
            note="sensitivity: the measured law without its start branch (theta3 = theta1)")
        for row in limits:
            row["law_limit_no_start"] = law_limit(model, plain, row["aspect_used"],
                                                  with_error=False)["runout"]
    fss = finite_size_fit(boxes)
    table["finite_size_runout"] = fss["runout"]
    models["finite_size"] = dict(score(fss["runout"], boxes),
                                 inverse_nu=fss["inverse_nu"], per_aspect=fss["per_aspect"])
    worst = float(table["law_runout_rel_error"].max())
    observed = float(table["law_runout_rel_error_observed"].max())
    thick_observed = float(table["law_runout_thick_rel_error_observed"].max())
    return {"law": law, "boxes": table, "limits": limits, "models": models,
            "thick_front_models": thick_scores,
            "accuracy": {"largest_runout_rel_error": worst, "target": ACCURACY,
                         "largest_runout_rel_error_observed_order": observed,
                         "smallest_runout_order": float(table["law_runout_order"].min()),
                         "largest_thick_front_rel_error_observed_order": thick_observed,
                         "held": bool(max(worst, observed) <= ACCURACY),
                         "how": "Richardson estimate from the same run on half the cells "
                                f"({int(model.setting.cells)} vs {int(model.setting.cells) // 2}), "
                                "and with the order observed on a quarter of them too; a box "
                                "whose runout error is above the target on them is computed "
                                "again on grids twice as fine (at most "
                                f"{MAX_REFINEMENTS} times, law_cells)",
                         "refined_boxes": int((table["law_cells"] > int(model.setting.cells)).sum()),
                         "finest_cells": int(table["law_cells"].max())},
            "setting": model.setting.name, "solver_runs": model.runs,
            "confidence": CONFIDENCE}


def verdict(result: dict) -> dict:
    """Whether the measured law predicts the width trend and the many-grain limit."""
    t = result["boxes"]
    out = {}
    for aspect, g in t.groupby("aspect"):
        g = g.sort_values("width")
        grains_growth = float(g["grains_runout"].iloc[-1] / g["grains_runout"].iloc[0] - 1)
        law_growth = float(g["law_runout"].iloc[-1] / g["law_runout"].iloc[0] - 1)
        out[float(aspect)] = {"widths": [float(w) for w in g["width"]],
                              "grains_growth": grains_growth, "law_growth": law_growth,
                              "law_over_grains": [float(v) for v in
                                                  g["law_runout"] / g["grains_runout"]]}
    z = np.asarray(result["models"]["measured_law"]["z"], float)
    return {"per_aspect": out,
            "boxes_within_2se": int(np.sum(np.abs(z) <= 2)), "boxes": int(len(z)),
            "limits": [{"aspect": l["aspect"],
                        "law_inside_grains_interval": bool(l["grains_interval"][0] <= l["law_limit"]
                                                           <= l["grains_interval"][1]),
                        "law_limit_infinite": bool(l["law_limit"] == math.inf)}
                       for l in result["limits"]]}


def _finite_or_none(obj):
    """JSON has no inf or NaN: such a value is written as null (limits say which are infinite)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite_or_none(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite_or_none(v) for v in obj]
    if isinstance(obj, np.generic):
        return _finite_or_none(obj.item())
    return obj


def to_jsonable(result: dict) -> dict:
    out = dict(result)
    for lim in out["limits"]:
        lim["law_limit_infinite"] = bool(lim["law_limit"] == math.inf)
    out["boxes"] = result["boxes"].to_dict(orient="records")
    out["verdict"] = verdict(result)
    return _finite_or_none(out)
