"""How far the unfinished runs under a directory have got, read from their checkpoints.

A long run made with ``--no-progress`` in the background, or parked between
sessions (:mod:`grains.parking`), shows nothing of its progress but its
checkpoint. :func:`status` reads, for every unfinished run under a directory,
the checkpoint its ``--resume`` would continue from: the work directory's
``OUT.npz.partial/checkpoint.pkl`` if there is one, else the one inside
``OUT.npz.parked.tar.xz`` (the same precedence as :func:`grains.runner.run`).
Nothing is written or restored.

Reported per run (times of the preparation in sqrt(d/g), of the collapse in
t0 = sqrt(2 r0/g), lengths in r0):

* ``phase``: ``prepare`` (the rain and the settling) or ``collapse``;
* preparation: the scene time, the grains in the box and still to be rained
  (layered rain), the mean kinetic energy per grain against the settle rule's
  ``settle_energy`` [m g d];
* collapse: the time against ``max_time``, the gap-rule front as a runout
  (x_f - r0)/r0, the fastest deposit grain over the rest speed, and how long
  every deposit grain has been below it against ``rest_hold`` (the rest rule
  stops the run when that reaches ``rest_hold``);
* cost so far: wall time summed over sessions, times resumed, steps, and the
  stepping cost per grain-step averaged over the steps (the rain's early steps
  have fewer grains, so it is below the cost of a step now).

Loading a checkpoint unpickles its pymunk space: 10.8 s of CPU for two runs of
31 543 and 26 000 grains (measured 21 Dec 2026 beside two grain runs).
"""
from __future__ import annotations

import datetime
import os

from .checkpoint import CHECKPOINT_NAME, load_checkpoint, loads_checkpoint
from .errors import CheckpointError
from .parking import (WORK_SUFFIX, checkpointed_runs, parked_path, parked_runs,
                      read_parked_checkpoint)

#: Where a run's checkpoint was read from.
WORK, PARKED = "work directory", "parked file"


def unfinished_runs(directory) -> list:
    """``[(out, source)]`` of every unfinished run below ``directory``, in path order:
    a work directory with a checkpoint, else a parked file."""
    found = {out: PARKED for out in parked_runs(directory)}
    found.update({out: WORK for out in checkpointed_runs(directory)})
    return sorted(found.items())


def run_status(out, source=None) -> dict:
    """The status of the run writing ``out``, from the checkpoint ``--resume`` would use."""
    out = os.fspath(out)
    checkpoint = os.path.join(out + WORK_SUFFIX, CHECKPOINT_NAME)
    if source is None:
        source = WORK if os.path.isfile(checkpoint) else PARKED
    if source == WORK:
        state = load_checkpoint(checkpoint)
        written = datetime.datetime.fromtimestamp(os.path.getmtime(checkpoint),
                                                  datetime.timezone.utc)
        written = written.isoformat(timespec="seconds")
    else:
        state = loads_checkpoint(read_parked_checkpoint(out), parked_path(out))
        written = None                       # an archive holds no time (reproducible bytes)
    if not hasattr(state, "params") or not hasattr(state, "phase"):
        raise CheckpointError(f"checkpoint of {out}: not a run state")
    return _describe(out, source, written, state)


def _describe(out, source, written, state) -> dict:
    p, scene = state.params, state.scene
    grains = int(len(scene.radius))
    row = {"run": out, "source": source, "checkpoint_written_utc": written,
           "phase": state.phase, "aspect": p.aspect, "width": p.width, "seed": p.seed,
           "iterations": p.iterations, "dt": p.dt, "preparation": p.preparation,
           "grains": grains, "wall_s": float(state.wall_s), "resumed": int(state.resumed),
           "rebuild_steps": int(p.rebuild_steps), "rebuilds": int(state.rebuilds),
           "steps": int(scene.steps_total),
           "us_per_grain_step": (1e6 * scene.stepping_s / (scene.steps_total * grains)
                                 if scene.steps_total and grains else None)}
    prep = state.prep
    pending = getattr(prep, "pending", None)
    row["prepare"] = {
        "scene_time": float(scene.time) if state.phase == "prepare" else None,
        "grains_pending": int(len(pending[0])) if pending is not None else 0,
        "mean_kinetic": float(prep.mean_kinetic), "settle_energy": p.settle_energy,
        "settled": bool(prep.settled)}
    col = state.collapse
    if state.phase != "prepare" and col is not None and col.times:
        dt_monitor = col.times[-1] - col.times[-2] if len(col.times) > 1 else 0.0
        streak = 0
        for at_rest in reversed(col.all_rest):
            if not at_rest:
                break
            streak += 1
        row["collapse"] = {
            "time_t0": float(col.times[-1]), "max_time_t0": p.max_time,
            "runout": float((col.front[-1] - col.r0) / col.r0),
            "speed_max_over_rest": float(col.speed_max[-1] / p.rest_speed),
            "at_rest_for_t0": float(streak * dt_monitor), "rest_hold_t0": p.rest_hold,
            "stopped_by": col.stopped_by or None}
    else:
        row["collapse"] = None
    return row


def status(directory) -> list:
    """:func:`run_status` of every unfinished run below ``directory``; a run that finishes
    (its work directory and parked file gone) between the listing and the reading is left
    out, as a listing a moment later would."""
    rows = []
    for out, source in unfinished_runs(directory):
        try:
            rows.append(run_status(out, source))
        except CheckpointError:
            if os.path.exists(out + WORK_SUFFIX) or os.path.exists(parked_path(out)):
                raise
    return rows


def to_lines(rows) -> list:
    """One line per run, readable in a terminal."""
    lines = []
    for r in rows:
        head = (f"{r['run']} ({r['source']}): a = {r['aspect']:g}, {r['width']:g} d, seed "
                f"{r['seed']}, {r['iterations']} iterations, dt {r['dt']:g}, {r['preparation']}; "
                f"{r['grains']} grains")
        if r["phase"] == "prepare":
            pr = r["prepare"]
            where = (f"preparing at {pr['scene_time']:.1f} sqrt(d/g), {pr['grains_pending']} "
                     f"grains still to rain, kinetic {pr['mean_kinetic']:.2g} (settled below "
                     f"{pr['settle_energy']:g})")
        else:
            c = r["collapse"]
            where = (f"collapse at {c['time_t0']:.2f} of {c['max_time_t0']:g} t0, runout "
                     f"{c['runout']:.2f} r0, fastest {c['speed_max_over_rest']:.2f} x rest "
                     f"speed, all at rest for {c['at_rest_for_t0']:.2f} of "
                     f"{c['rest_hold_t0']:g} t0")
        cost = (f"{r['wall_s'] / 3600:.2f} h wall so far, resumed {r['resumed']} times, "
                f"{r['steps']} steps")
        if r["rebuild_steps"]:
            cost += f", rebuilt {r['rebuilds']} times (every {r['rebuild_steps']} steps)"
        if r["us_per_grain_step"] is not None:
            cost += f", {r['us_per_grain_step']:.1f} us per grain-step on average"
        if r["checkpoint_written_utc"]:
            cost += f"; checkpoint {r['checkpoint_written_utc']}"
        lines.append(f"{head}\n  {where}\n  {cost}")
    return lines
