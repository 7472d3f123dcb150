"""compare.studies.predict: the measured law in shallow water, the scores, the finite-size form, the CLI."""
import dataclasses
import json
import math
import os

import numpy as np
import pandas as pd
import pytest

from compare.cli import main
from compare.studies.predict import core
from compare.studies.predict.report import table_text
from shallow.effects import CoulombFriction, PouliquenFriction

LAW = {"theta1": 18.0, "theta2": 28.0, "L": 2.0, "beta": 0.6, "gamma": 0.2}
SAVED = os.path.join("data", "predict", "prediction.json")


def test_friction_of_a_box_and_its_limit():
    f = core.friction_of(LAW, 60.0)
    assert isinstance(f, PouliquenFriction) and f.grain_size == pytest.approx(2 / 60)
    lim = core.friction_of(LAW, math.inf)
    assert isinstance(lim, CoulombFriction) and lim.mu == pytest.approx(math.tan(math.radians(18)))


def test_a_law_with_a_start_branch_keeps_it_down_to_its_limit():
    law = dict(LAW, theta3=21.0)
    f = core.friction_of(law, 60.0)
    assert isinstance(f, PouliquenFriction) and f.theta3 == 21.0
    lim = core.friction_of(law, math.inf)
    # d -> 0 with hysteresis is not Coulomb: a layer at rest starts at tan theta3
    assert isinstance(lim, PouliquenFriction) and lim.theta3 == 21.0
    assert lim.grain_size == core.LIMIT_GRAIN_SIZE
    plain = core.without_start(law)
    assert "theta3" not in plain and isinstance(core.friction_of(plain, math.inf),
                                                CoulombFriction)
    # theta3 = theta1 is no start branch at all
    assert isinstance(core.friction_of(dict(LAW, theta3=18.0), math.inf), CoulombFriction)


def test_load_law_takes_the_start_branch_only_above_the_stop_law(tmp_path):
    path = tmp_path / "fit.json"
    for theta3, used in ((21.0, True), (16.5, False)):
        start = {"shift": {"theta3": theta3, "rms_residual_deg": 0.5},
                 "intervals": {"theta3": [theta3 - 1, theta3 + 1]}, "tilt_rate": 0.01}
        path.write_text(json.dumps({"beds": {"rough": {
            "law": {"theta1": 18, "theta2": 28, "L": 2},
            "flow_rule": {"beta": 0.6, "gamma": 0.2}, "start": start}}}))
        law = core.load_law(path, "rough")
        assert law["start_measured"]["used"] is used
        assert law.get("theta3") == (theta3 if used else None)
        text = table_text({"law": dict(law, bed="rough"), "boxes": [], "limits": [],
                           "models": {}, "accuracy": {"largest_runout_rel_error": 0.0,
                                                      "target": 0.005, "held": True,
                                                      "how": "-"}})
        assert ("theta3 21.00" in text) if used else ("NOT used" in text)


def test_load_law_names_a_missing_bed(tmp_path):
    path = tmp_path / "fit.json"
    path.write_text(json.dumps({"beds": {"floor": {"law": None, "flow_rule": None}}}))
    with pytest.raises(ValueError, match="no h_stop law and flow rule for the floor bed"):
        core.load_law(path, "floor")
    path.write_text(json.dumps({"beds": {"rough": {"law": {"theta1": 18, "theta2": 28, "L": 2},
                                                   "flow_rule": {"beta": 0.6, "gamma": 0.2}}}}))
    law = core.load_law(path, "rough")
    assert {k: law[k] for k in LAW} == LAW


def test_score_is_the_rms_log_misfit_and_z():
    boxes = pd.DataFrame({"runout": [10.0, 20.0], "ln_runout_se": [0.1, 0.05]})
    s = core.score([10.0 * math.e ** 0.1, 20.0], boxes)
    assert s["rms_log"] == pytest.approx(math.sqrt(0.01 / 2))
    assert s["z"] == pytest.approx([1.0, 0.0]) and s["within_2se"] == 2


def test_finite_size_fit_recovers_an_exact_form():
    rows = []
    for a, r_inf, amp in ((4.0, 11.0, 20.0), (7.7, 18.0, 35.0)):
        for w in (30.0, 40.0, 60.0, 90.0, 120.0):
            rows.append({"aspect": a, "width": w, "runout": r_inf - amp * w ** -0.5})
    fit = core.finite_size_fit(pd.DataFrame(rows))
    assert fit["inverse_nu"] == pytest.approx(0.5, abs=1e-9)
    assert fit["per_aspect"][4.0]["R_inf"] == pytest.approx(11.0)
    assert fit["rms_log"] == pytest.approx(0.0, abs=1e-12)


def test_model_values_carry_their_half_grid_error():
    m = core.Model("paper")
    v = m.values(2.0, core.friction_of(LAW, 40.0))
    assert v["runout"] > 0 and 0 <= v["runout_error"] < 0.05 * v["runout"]
    assert m.runs == 2
    # a smaller grain (a wider box) runs further with this law
    assert m.values(2.0, core.friction_of(LAW, 400.0), with_error=False)["runout"] > v["runout"]


def test_observed_order_recovers_a_known_rate():
    # first order: changes halve, the error is the last change
    v = core.observed_error(1.0 + 0.01, 1.0 + 0.02, 1.0 + 0.04, "q")
    assert v["q_order"] == pytest.approx(1.0) and v["q_error_observed"] == pytest.approx(0.01)
    # order 0.25: the changes barely shrink, the error is far larger than the last change
    r = 2 ** -0.25
    v = core.observed_error(1 + r ** 2, 1 + r, 2.0, "q")
    assert v["q_order"] == pytest.approx(0.25)
    # 2, 1 + r, 1 + r^2 tend to 1 geometrically: the finest is r^2 away, 3.4 times its change
    assert v["q_error_observed"] == pytest.approx(r ** 2)
    # growing changes: not converging; oscillating: the larger change
    assert core.observed_error(1.3, 1.1, 1.0, "q")["q_error_observed"] == math.inf
    assert core.observed_error(1.01, 0.98, 1.02, "q")["q_error_observed"] == pytest.approx(0.04)


def test_refinement_doubles_the_grids_until_the_runout_error_is_held():
    """A runout converging at first order from R = 10: error 10/N relative to 10, so the
    0.5 % target needs N >= 200; the model starts at 50 cells and doubles twice at most."""

    class Converging(core.Model):
        def _solve(self, aspect, friction, cells):
            self.runs += 1
            r = 10.0 + 10.0 / cells
            return {"runout": r, "runout_thick": r, "duration": 1.0, "final_height": 1.0}

    m = Converging("paper")
    m.setting = dataclasses.replace(m.setting, cells=50)
    v = m.values(2.0, None, observed_order=True, refine_to=0.005)
    assert v["cells"] == 200
    assert v["runout_error_observed"] == pytest.approx(10.0 / 200)
    assert v["runout_error_observed"] <= 0.005 * v["runout"]
    # never beyond MAX_REFINEMENTS doublings, held or not
    v = m.values(2.0, None, observed_order=True, refine_to=1e-9)
    assert v["cells"] == 50 * 2 ** core.MAX_REFINEMENTS
    # without a target: the setting's grid
    assert m.values(2.0, None, observed_order=True)["cells"] == 50


def test_cli_without_a_saved_result_is_bad_input(tmp_path, capsys):
    assert main(["predict", "--result", str(tmp_path / "none.json")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_saved_prediction_agrees_with_its_own_table_and_law():
    """The stored result: its scores are the table's, its law is the stored incline fit's."""
    with open(SAVED) as fh:
        result = json.load(fh)
    boxes = pd.DataFrame(result["boxes"])
    grains = pd.DataFrame({"runout": boxes["grains_runout"],
                           "ln_runout_se": [math.nan] * len(boxes)})
    rms = float(np.sqrt(np.mean(np.log(boxes["law_runout"] / boxes["grains_runout"]) ** 2)))
    assert result["models"]["measured_law"]["rms_log"] == pytest.approx(rms, rel=1e-12)
    assert core.score(boxes["law_runout"], grains)["rms_log"] == pytest.approx(rms)
    stored = core.load_law(result["law"]["source"], result["law"]["bed"])
    assert {k: stored[k] for k in LAW} == {k: result["law"][k] for k in LAW}
    assert stored.get("theta3") == result["law"].get("theta3")
    assert ("measured_law_no_start" in result["models"]) == ("theta3" in result["law"])
    assert "measured_law" in table_text(result)


def test_inputs_of_a_new_result_without_compute_are_bad_input(tmp_path, capsys):
    assert main(["predict", "--also-law", str(tmp_path / "x.json")]) == 2
    assert "only with --compute" in capsys.readouterr().err


def test_a_sensitivity_law_is_named_by_its_chute(tmp_path):
    path = tmp_path / "fit.json"
    path.write_text(json.dumps({"main_length": 300.0, "beds": {}}))
    assert core.law_name(path) == "L300"
    path.write_text(json.dumps({"main_length": 300.0, "fitted_lengths": [300.0, 600.0],
                                "beds": {}}))
    assert core.law_name(path) == "L300+600"


def test_the_table_prints_a_sensitivity_laws_limit():
    with open(SAVED) as fh:
        result = json.load(fh)
    for row in result["limits"]:
        row["law_limit_L300+600"] = 12.345
    text = table_text(result)
    assert text.count("; L300+600 12.35") == len(result["limits"])
