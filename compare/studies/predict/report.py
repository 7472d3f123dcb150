"""Text of the prediction: the table (CLI) and the report's section, from the saved result."""
from __future__ import annotations

import math
import os


def _f(v, nd=2):
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{nd}f}"


def _start_text(law: dict) -> str:
    """The start branch: used, measured but not usable, or not measured."""
    m = law.get("start_measured")
    if not m:
        return "; no start branch measured (theta3 = theta1)"
    iv = m.get("interval")
    ci = "" if not iv else f" [{iv[0]:.2f}, {iv[1]:.2f}]"
    if m["used"]:
        return (f", theta3 {m['theta3']:.2f}{ci} deg (start branch, tilted at "
                f"{m['tilt_rate']:g} deg per sqrt(d/g))")
    return (f"; start branch NOT used: measured theta3 {m['theta3']:.2f}{ci} deg is below "
            f"theta1")


def table_text(result: dict) -> str:
    law = result["law"]
    lines = [f"law ({law['bed']} bed, {law['source']}): theta1 {law['theta1']:.2f} deg, "
             f"theta2 {law['theta2']:.2f} deg, L {law['L']:.3g} d, beta {law['beta']:.3g}, "
             f"gamma {law['gamma']:.3g}" + _start_text(law),
             "aspect  width  seeds  grains runout (se)  law (disc. err)  t_inf grains/law  "
             "h_inf grains/law  thick front grains/law"]
    for b in result["boxes"]:
        lines.append(
            f"{b['aspect']:6g} {b['width']:6g} {int(b['seeds']):6d}  {_f(b['grains_runout'])} "
            f"({_f(b['grains_runout_se'])})  {_f(b['law_runout'])} ({_f(b['law_runout_error'], 3)})"
            f"  {_f(b['grains_duration_99'])}/{_f(b['law_duration_99'])}"
            f"  {_f(b['grains_final_height'], 3)}/{_f(b['law_final_height'], 3)}"
            f"  {_f(b['grains_runout_thick_r0'])}/{_f(b['law_runout_thick_r0'])}")
    lines.append("W -> inf: aspect  grains limit [interval]  law (d -> 0: "
                 + ("mu_start tan theta3, mu_stop and mu_dyn tan theta1)" if "theta3" in law
                    else "Coulomb at tan theta1)"))
    for l in result["limits"]:
        lo, hi = l["grains_interval"]
        lines.append(f"  {l['aspect']:g}  {_f(l['grains_limit'])} [{_f(lo)}, {_f(hi)}]"
                     f"{'' if l['grains_limit_fixed'] else ' (not fixed)'}  "
                     f"{'infinite' if l.get('law_limit_infinite') else _f(l['law_limit'])}"
                     + "".join(f"; {k[len('law_limit_'):]} {_f(v)}" for k, v in l.items()
                               if k.startswith("law_limit_L") or k == "law_limit_no_start"))
    lines.append("model            rms log misfit  boxes within 2 se")
    for name, m in result["models"].items():
        lines.append(f"  {name:15s} {_f(m['rms_log'], 3)}          {m['within_2se']}/{m['boxes']}"
                     + (f"  ({m['note']})" if m.get("note") else ""))
    if result.get("thick_front_models"):
        lines.append("scored on the front thicker than 0.1 r0 (converged):")
        for name, m in result["thick_front_models"].items():
            lines.append(f"  {name:15s} {_f(m['rms_log'], 3)}          {m['within_2se']}/{m['boxes']}")
    acc = result["accuracy"]
    lines.append(f"discretisation: largest runout error {100 * acc['largest_runout_rel_error']:.2f} %"
                 f" (target {100 * acc['target']:.1f} %: {'held' if acc['held'] else 'NOT held'};"
                 f" {acc['how']})")
    if "largest_runout_rel_error_observed_order" in acc:
        pct = lambda v: "no estimate (changes not shrinking)" if v is None else f"{100 * v:.2f} %"
        lines.append(f"  with the observed order (smallest {acc['smallest_runout_order']:.2f}): "
                     f"runout {pct(acc['largest_runout_rel_error_observed_order'])}, front "
                     f"thicker than 0.1 r0 {pct(acc['largest_thick_front_rel_error_observed_order'])}")
    return "\n".join(lines) + "\n"


def section(result: dict, figure_name: str = None) -> str:
    v = result.get("verdict", {})
    out = ["## The grains' own friction law predicts the boxes? (issue 37)", "",
           "Raining shallow water with the Pouliquen-Forterre law measured on an incline in the "
           "same grains (`python -m grains hstop`), d = 2 r0/W, nothing taken from a collapse "
           "(`python -m compare predict`).", ""]
    if figure_name:
        out += [f"![prediction]({figure_name})", ""]
    out += ["```", table_text(result).rstrip(), "```", ""]
    if v:
        out.append(f"Boxes whose runout the law predicts within 2 seed standard errors: "
                   f"{v['boxes_within_2se']} of {v['boxes']}.")
    return "\n".join(out) + "\n"


#: What the report writes beside report.md.
FIGURE_NAME = "prediction.png"
INCLINE_FIGURE_NAME = "incline_law.png"


def _paths(path, law_path):
    from .core import LAW_FILE, RESULT_FILE
    return path or RESULT_FILE, law_path or LAW_FILE


def draw_figures(out_dir, path=None, law_path=None, draw_once=None) -> list:
    """Draw ``prediction.png`` and ``incline_law.png`` into ``out_dir`` from the saved
    results; their paths (none if a result file is missing: the section says why).

    ``draw_once(target, files, modules, plot)`` (the report's
    :func:`compare.report.stagecache.draw_once`) skips a figure already drawn from the
    same saved files by the same code; without it every figure is drawn.
    """
    import json

    path, law_path = _paths(path, law_path)
    if not os.path.exists(path) or not os.path.exists(law_path):
        return []
    with open(path) as fh:
        result = json.load(fh)
    with open(law_path) as fh:
        fit = json.load(fh)
    import importlib
    targets = []
    # by module name: matplotlib is imported only by a figure that is drawn
    for target, module, data, source in (
            (os.path.join(out_dir, FIGURE_NAME), f"{__package__}.figure", result, path),
            (os.path.join(out_dir, INCLINE_FIGURE_NAME), f"{__package__}.incline_figure", fit,
             law_path)):
        def plot(module=module, data=data, target=target):
            return importlib.import_module(module).draw(data, target)
        if draw_once is None:
            plot()
        else:
            draw_once(target, [source], (module,), plot)
        targets.append(target)
    return targets


def add_to_report(out_dir, path=None, law_path=None, draw_once=None, draw=True) -> list:
    """The section's markdown lines; with ``draw`` also its figures (:func:`draw_figures`,
    which the report calls in its figures stage instead)."""
    import json

    path, law_path = _paths(path, law_path)
    head = "## The grains' own friction law predicts the boxes? (issue 37)"
    if not os.path.exists(path) or not os.path.exists(law_path):
        return [head, "", f"Not shown: {path} or {law_path} is missing (`python -m grains hstop "
                          f"--out {law_path}`, then `python -m compare predict --compute`).", ""]
    with open(path) as fh:
        result = json.load(fh)
    if draw:
        draw_figures(out_dir, path, law_path, draw_once)
    return [section(result, FIGURE_NAME).rstrip(), "",
            f"![the law measured on the incline]({INCLINE_FIGURE_NAME})", ""]
