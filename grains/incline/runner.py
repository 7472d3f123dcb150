"""One inclined-layer run: rain, tilt, recirculating feed (steady flow), drain (h_stop).

Phases
------
``prepare``
    The collapse's layered rain into an L x thickness box, settled
    (:mod:`grains.incline.chute`).
``feed`` (``feed_time``; flow time t from 0 at the tilt)
    Gravity tilted to theta, the downstream wall removed. Grains that leave
    by the open end come back at the upstream end with their velocity and
    height (:meth:`ChuteScene.recirculate`), so the layer keeps its mass and
    momentum flux: a pseudo-periodic chute whose middle reaches a steady
    uniform flow if theta allows one. Over the last
    ``steady_span`` the window's thickness and speed are averaged, with their
    drift (relative change of a least-squares line over the span): the
    flow is *steady* when both drifts are below ``STEADY_DRIFT_H`` and
    ``STEADY_DRIFT_U``. A flow whose window speed passes ``ACCELERATING_SPEED``
    ends its feed there (``feed_end = "accelerating"``).
``drain``
    The feed stops: leaving grains are removed. The layer thins and, below
    theta2, stops; what it leaves in the window is the deposit of thickness
    h_stop(theta) (Pouliquen 1999's protocol). The run stops when every
    window grain has been slower than ``rest_speed`` for ``rest_hold``
    (``stopped_by = "rest"``), when the window holds less than half a
    monolayer (``"drained"``: nothing is left, e.g. a layer that slides off as
    a block), or at ``feed_time + max_time`` (``"max_time"``). A layer whose
    window never moved more than ``NO_FLOW_DISPLACEMENT`` down the slope is
    ``"no_flow"``: its thickness is only a lower bound of h_stop.

``ramp`` (``protocol = "start"`` instead of feed and drain)
    Gravity tilted to theta, both walls kept (a closed box, so no exit face collapses
    towards the window), then the slope raised at ``tilt_rate``: over each monitor
    interval gravity stands at the slope of the interval's middle (steps of
    ``tilt_rate * monitor_interval``, 0.01 degrees by default). The run stops when one
    motion of the window has moved it ``start_displacement`` down the slope
    (``stopped_by = "started"``) or the slope reaches ``theta_max`` (``"max_angle"``: the
    layer's start angle is above it). The window's motion is counted in events
    (:class:`grains.incline.start.Events`): the layer slips and stops again before it
    starts, so only one uninterrupted motion of ``start_displacement`` is a start;
    :mod:`grains.incline.start` reads the start angle from the series.

Outputs (``OUT.npz`` + sidecar ``OUT.json`` of format ``grains-incline``):
the window series at every monitor time, velocity profiles every
``PROFILE_EVERY`` monitors and averaged over the steady span, and frames of
every grain every ``frame_interval`` (NaN once a grain has left). Units: d,
sqrt(d/g), sqrt(g d); x down the slope from the chute's middle, y normal to
the bed from the floor (the rough bed's tops are at 0.5).

Checkpoints (``OUT.npz.partial/checkpoint.pkl``) are wall-clock paced as the
collapses' are; ``resume=True`` goes on from the last one.
"""

import math
import os
import shutil
import time
from dataclasses import dataclass, field

import numpy as np
from tqdm import tqdm

from ..atomic import check_writable
from ..checkpoint import CHECKPOINT_NAME, encode_checkpoint, load_checkpoint, write_checkpoint
from ..errors import CheckpointError, InstabilityError
from ..prepare import advance_preparation
from ..provenance import provenance
from ..runner import work_dir
from ..snapshots import FrameWriter, sidecar_path
from ..stability import MAX_SPEED
from . import store
from .chute import ChuteScene, bed_level, leaving, start_chute
from .params import InclineParams
from .start import Events, start_summary
from .window import PROFILE_LAYERS, linear_drift, measure, thirds, window_edges

#: Steady flow: largest relative drift of the window thickness over the steady span.
STEADY_DRIFT_H = 0.03
#: Steady flow: largest relative drift of the window speed over the steady span.
STEADY_DRIFT_U = 0.05
#: A feed whose window speed passes this ends there: no steady flow [sqrt(g d)].
ACCELERATING_SPEED = 25.0
#: Below this cumulative displacement of the window the layer never flowed [d].
NO_FLOW_DISPLACEMENT = 1.0
#: The window is drained below this solid thickness (half a monolayer) [d].
DRAINED_SOLID = 0.5 * math.pi / 4
#: A velocity profile is stored every this many monitors.
PROFILE_EVERY = 20
#: Names of the scalar window series, in the npz member ``series`` (columns).
SERIES = ("t", "phase", "h_top", "h_cm", "h_solid", "u", "speed_max", "grains")
PHASE_CODE = {"feed": 0, "drain": 1, "ramp": 2}


@dataclass(frozen=True)
class CheckpointPolicy:
    """Wall-clock seconds between checkpoints (0: at every monitor, for tests)."""

    every_s: float = 300.0

    def __post_init__(self):
        if not (isinstance(self.every_s, (int, float)) and 0 <= self.every_s < math.inf):
            raise ValueError(f"checkpoint interval must be a finite number of seconds >= 0, "
                             f"got {self.every_s!r}")


@dataclass
class InclineState:
    """Everything needed to continue a run (pickled in checkpoints)."""

    params: InclineParams
    scene: ChuteScene
    prep: object
    rain: object
    phase: str = "prepare"
    t: float = 0.0
    settle_time: float = 0.0
    grains: int = 0
    series: list = field(default_factory=list)
    profiles: list = field(default_factory=list)
    profile_t: list = field(default_factory=list)
    frame_t: list = field(default_factory=list)
    writer: FrameWriter = None
    feed_end: str = ""
    drain_start: float = math.nan
    recirculated: int = 0
    crowded: int = 0
    removed: int = 0
    displacement: float = 0.0
    rest_since: float = math.nan
    events: Events = None
    stopped_by: str = ""
    wall_s: float = 0.0
    resumed: int = 0


class _Checkpointer:
    def __init__(self, out, policy: CheckpointPolicy, wall_start: float):
        self.out, self.policy, self.wall_start = out, policy, wall_start
        self.due = wall_start + policy.every_s

    def __call__(self, state: InclineState, force: bool = False) -> None:
        if self.out is None:
            return
        now = time.perf_counter()
        if now < self.due and not force:
            return
        if state.writer is not None:
            state.writer.flush()
        wall = state.wall_s
        state.wall_s = wall + now - self.wall_start
        try:
            blob = encode_checkpoint(state)
        finally:
            state.wall_s = wall
        write_checkpoint(os.path.join(work_dir(self.out), CHECKPOINT_NAME), blob)
        self.due = time.perf_counter() + self.policy.every_s


def _new_state(p: InclineParams, out) -> InclineState:
    scene, prep, rain = start_chute(p)
    state = InclineState(params=p, scene=scene, prep=prep, rain=rain)
    if out is not None:
        wd = work_dir(out)
        if os.path.exists(wd):
            shutil.rmtree(wd)
        os.makedirs(wd)
        state.writer = FrameWriter(wd, rain.expected_grains, p.velocity_dtype)
    return state


def _load_state(p: InclineParams, out) -> InclineState:
    path = os.path.join(work_dir(out), CHECKPOINT_NAME)
    state = load_checkpoint(path)
    if not isinstance(state, InclineState):
        raise CheckpointError(f"corrupted checkpoint {path}: not an incline run state")
    if state.params != p:
        raise CheckpointError(f"checkpoint {path} was written with different parameters")
    if state.writer is not None:
        state.writer.directory = work_dir(out)
    state.resumed += 1
    return state


def _frame(state: InclineState, arrays) -> None:
    if state.writer is None:
        return
    state.writer.append(*state.scene.full_frame(arrays))
    state.frame_t.append(state.t)


def _check(arrays, radius, length) -> None:
    x, y, vx, vy, _ = arrays
    if not np.all(np.isfinite(np.concatenate([x, y, vx, vy]))):
        raise InstabilityError("non-finite positions or velocities")
    # fallen through the bed, between the chute's upstream end and its middle (past an open
    # upstream end a grain falls off the bed: it is leaving, not an instability)
    below = (y < 0.5 * radius) & (x < 0.0) & (x > -0.5 * length)
    if below.any():
        raise InstabilityError(f"{int(below.sum())} grains below the bed")
    fast = np.hypot(vx, vy) > MAX_SPEED
    if fast.any():
        raise InstabilityError(f"{int(fast.sum())} grains faster than {MAX_SPEED:g} sqrt(g d)")


def _prepare(state: InclineState, progress: bool, checkpoint) -> None:
    p, scene = state.params, state.scene
    bar = tqdm(desc=f"rain theta={p.theta:g} {p.bed} s{p.seed}", unit="t", leave=False,
               disable=not progress)
    while not state.prep.settled:
        advance_preparation(scene, state.prep, state.rain)
        bar.update(scene.time - bar.n)
        checkpoint(state)
    bar.close()
    state.settle_time = scene.time
    state.grains = scene.total
    scene.tilt(p.theta)
    if p.protocol == "start":
        state.phase = "ramp"
    else:
        scene.open_downstream()
        state.phase = "feed"
    scene.reset_clock()
    arrays = scene.state_arrays()
    _monitor(state, arrays)
    _frame(state, arrays)


def _monitor(state: InclineState, arrays):
    p, scene = state.params, state.scene
    x, y, vx, vy, _ = arrays
    sample = measure(x, y, vx, vy, scene.radius, scene.mass, window_edges(p.length, p.window),
                     bed_level(p.bed))
    if state.series:
        state.displacement += sample.u * (state.t - state.series[-1][0])
    state.series.append((state.t, PHASE_CODE.get(state.phase, 1), sample.h_top, sample.h_cm,
                         sample.h_solid, sample.u, sample.speed_max, sample.grains))
    if (len(state.series) - 1) % PROFILE_EVERY == 0:
        state.profiles.append(sample.profile.astype(np.float32))
        state.profile_t.append(state.t)
    return sample


def _recirculate_or_remove(state: InclineState, arrays):
    """Put leaving grains back upstream (feed) or remove them (drain); return fresh arrays."""
    p, scene = state.params, state.scene
    x, y, _, _, _ = arrays
    gone = leaving(x, y, p)
    if not gone.any():
        return arrays
    if state.phase == "feed":
        which = np.flatnonzero(gone)
        state.crowded += scene.recirculate(which, x[which], y[which], p.length)
        state.recirculated += len(which)
    else:
        scene.remove_grains(gone)
        state.removed += int(gone.sum())
    return scene.state_arrays()


def _flow(state: InclineState, progress: bool, checkpoint) -> None:
    p, scene = state.params, state.scene
    n = p.steps_per_monitor
    dt_monitor = n * p.dt
    end = p.feed_time + p.max_time
    bar = tqdm(desc=f"flow theta={p.theta:g} {p.bed} s{p.seed}", unit="t", total=round(end),
               leave=False, disable=not progress, initial=round(state.t))
    arrays = None
    while state.phase in ("feed", "drain"):
        if state.phase == "feed" and state.t >= p.feed_time - 1e-9:
            _start_drain(state, "feed_time")
        scene.step(p.dt, n)
        state.t += dt_monitor
        arrays = scene.state_arrays()
        _check(arrays, scene.radius, p.length)
        arrays = _recirculate_or_remove(state, arrays)
        sample = _monitor(state, arrays)
        if len(state.series) % p.monitors_per_frame == 0:
            _frame(state, arrays)
        if state.phase == "feed" and abs(sample.u) > ACCELERATING_SPEED:
            _start_drain(state, "accelerating")
        elif state.phase == "drain":
            _stop_test(state, sample, end)
        bar.update(round(state.t) - bar.n)
        checkpoint(state)
    bar.close()
    if not state.frame_t or state.frame_t[-1] != state.t:
        _frame(state, arrays if arrays is not None else scene.state_arrays())


def _ramp(state: InclineState, progress: bool, checkpoint) -> None:
    """The start protocol: raise the slope until the window moves (module docstring)."""
    p, scene = state.params, state.scene
    n = p.steps_per_monitor
    dt_monitor = n * p.dt
    bar = tqdm(desc=f"tilt from {p.theta:g} H={p.thickness:g} {p.bed} s{p.seed}", unit="t",
               total=round(p.ramp_time), leave=False, disable=not progress,
               initial=round(state.t))
    arrays = None
    if state.events is None:            # from the monitor at the tilt (t = 0)
        state.events = Events(p.rest_speed, last_t=state.series[-1][0])
    while state.phase == "ramp":
        scene.tilt(p.slope_at(state.t + 0.5 * dt_monitor))
        scene.step(p.dt, n)
        state.t += dt_monitor
        arrays = scene.state_arrays()
        _check(arrays, scene.radius, p.length)
        sample = _monitor(state, arrays)
        if len(state.series) % p.monitors_per_frame == 0:
            _frame(state, arrays)
        if state.events.update(state.t, sample.u, sample.speed_max) >= p.start_displacement:
            state.stopped_by = "started"
        elif state.t >= p.ramp_time - 1e-9:
            state.stopped_by = "max_angle"
        if state.stopped_by:
            state.phase = "done"
        bar.update(round(state.t) - bar.n)
        checkpoint(state)
    bar.close()
    if not state.frame_t or state.frame_t[-1] != state.t:
        _frame(state, arrays if arrays is not None else scene.state_arrays())


def _start_drain(state: InclineState, why: str) -> None:
    state.phase = "drain"
    state.feed_end = why
    state.drain_start = state.t
    if state.params.drain == "open":
        state.scene.open_upstream()


def _stop_test(state: InclineState, sample, end: float) -> None:
    p = state.params
    if sample.h_solid < DRAINED_SOLID:
        state.stopped_by = "drained"
    elif sample.speed_max < p.rest_speed:
        if math.isnan(state.rest_since):
            state.rest_since = state.t
        if state.t - state.rest_since >= p.rest_hold - 1e-9:
            state.stopped_by = "rest" if state.displacement >= NO_FLOW_DISPLACEMENT else "no_flow"
    else:
        state.rest_since = math.nan
    if not state.stopped_by and state.t >= end - 1e-9:
        state.stopped_by = "max_time"
    if state.stopped_by:
        state.phase = "done"


def summarise(state: InclineState) -> dict:
    """The run's results: the steady flow of the feed and the deposit of the drain."""
    p = state.params
    s = np.asarray(state.series, float)
    t, phase = s[:, 0], s[:, 1]
    col = {name: s[:, k] for k, name in enumerate(SERIES)}
    if p.protocol == "start":
        out = {"stopped_by": state.stopped_by, "window_displacement": state.displacement,
               "slope_final": p.slope_at(float(t[-1])), "removed": state.removed,
               "recirculated": state.recirculated}
        out.update(start_summary(t, col["u"], col["h_top"], col["speed_max"], p.slope_at,
                                 p.rest_speed, p.start_displacement))
        out["slip_count"] = len(out["slips"])
        out.update(final_time=float(t[-1]), h_final=float(s[-1, 2]), steady=False,
                   h_stop=None, h_stop_lower_bound=None)
        return out
    feed = (phase == PHASE_CODE["feed"]) & (t > 0)
    span = feed & (t >= min(p.feed_time, state.drain_start) - p.steady_span)
    out = {"feed_end": state.feed_end, "stopped_by": state.stopped_by,
           "recirculated": state.recirculated, "crowded": state.crowded, "removed": state.removed,
           "window_displacement": state.displacement}
    if span.sum() >= 3 and state.feed_end == "feed_time":
        h, u = col["h_top"][span], col["u"][span]
        drift_h, drift_u = linear_drift(t[span], h), linear_drift(t[span], u)
        h_mean, u_mean = float(h.mean()), float(u.mean())
        cos = math.cos(math.radians(p.theta))
        out.update(steady_span=[float(t[span][0]), float(t[span][-1])],
                   steady_h=h_mean, steady_h_std=float(h.std()),
                   steady_h_cm=float(col["h_cm"][span].mean()),
                   steady_h_solid=float(col["h_solid"][span].mean()),
                   steady_u=u_mean, steady_u_std=float(u.std()),
                   drift_h=drift_h, drift_u=drift_u,
                   steady=bool(drift_h < STEADY_DRIFT_H and drift_u < STEADY_DRIFT_U
                               and u_mean > p.rest_speed),
                   froude=u_mean / math.sqrt(h_mean * cos) if h_mean > 0 else math.nan)
    else:
        out.update(steady=False)
    last = s[-1]
    out.update(final_time=float(last[0]), h_final=float(last[2]), h_final_cm=float(last[3]),
               h_final_solid=float(last[4]), final_speed_max=float(last[6]))
    x, y, _, _, _ = state.scene.state_arrays()
    out["h_final_thirds"] = thirds(x, y, state.scene.radius, window_edges(p.length, p.window),
                                   bed_level(p.bed))
    # h_stop: the deposit's thickness when the layer stopped after flowing
    out["h_stop"] = float(last[2]) if state.stopped_by == "rest" else None
    out["h_stop_lower_bound"] = float(last[2]) if state.stopped_by == "no_flow" else None
    return out


def _meta(state: InclineState, wall_s: float) -> dict:
    p = state.params
    meta = {"params": p.to_dict(), "theta": p.theta, "bed": p.bed, "seed": p.seed,
            "thickness": p.thickness, "length": p.length, "grains": state.grains,
            "settle_time": state.settle_time, "bed_level": bed_level(p.bed),
            "window_half_length": 0.5 * p.window * p.length,
            "monitor_interval": p.steps_per_monitor * p.dt,
            "steady_drift_limits": {"h": STEADY_DRIFT_H, "u": STEADY_DRIFT_U},
            "wall_s": wall_s, "resumed": state.resumed,
            "steps_total": state.scene.steps_total, "stepping_s": state.scene.stepping_s,
            "units": {"length": "d", "time": "sqrt(d/g)", "velocity": "sqrt(g d)",
                      "x": "down the slope from the chute's middle",
                      "y": "normal to the bed, from the floor (rough bed tops at 0.5)"}}
    if p.protocol == "start":
        meta.update(protocol=p.protocol, tilt_rate=p.tilt_rate, theta_max=p.theta_max)
    meta.update(summarise(state))
    meta.update(provenance())
    return meta


def run_incline(params: InclineParams, out=None, resume: bool = False, progress: bool = False,
                checkpoints: CheckpointPolicy = CheckpointPolicy()) -> dict:
    """Run one inclined layer; return its metadata and results (JSON-ready).

    Parameters
    ----------
    params : InclineParams
    out : path-like, optional
        ``OUT.npz`` (+ ``OUT.json``); checkpoints in ``OUT.npz.partial/``.
    resume : bool
        Continue from ``out``'s checkpoint if there is one.
    progress : bool
        Progress bars on stderr.
    checkpoints : CheckpointPolicy

    Raises
    ------
    ValueError
        Bad parameters or output path, a corrupted or mismatched checkpoint.
    InstabilityError
        The run went unphysical; nothing is written.
    """
    if not isinstance(params, InclineParams):
        raise ValueError("params must be an InclineParams")
    if out is not None:
        out = os.fspath(out)
        if not out.endswith(".npz"):
            raise ValueError(f"output path {out} must end in .npz")
        check_writable(out)
        check_writable(sidecar_path(out))
    elif resume:
        raise ValueError("resume needs an output path")
    wall_start = time.perf_counter()
    state = None
    if resume and os.path.exists(os.path.join(work_dir(out), CHECKPOINT_NAME)):
        state = _load_state(params, out)
    if state is None:
        state = _new_state(params, out)
    checkpoint = _Checkpointer(out, checkpoints, wall_start)
    try:
        if state.phase == "prepare":
            _prepare(state, progress, checkpoint)
        if state.phase in ("feed", "drain"):
            _flow(state, progress, checkpoint)
        elif state.phase == "ramp":
            _ramp(state, progress, checkpoint)
    except InstabilityError:
        _discard(state, out)
        raise
    wall_s = state.wall_s + time.perf_counter() - wall_start
    meta = _meta(state, wall_s)
    if out is not None:
        w = state.writer
        w.flush()
        frames = {name: w.read(name) for name in ("x", "y", "vx", "vy")}
        arrays = {"frame_t": np.asarray(state.frame_t, float),
                  "series": np.asarray(state.series, np.float32),
                  "profile_t": np.asarray(state.profile_t, float),
                  "profiles": np.asarray(state.profiles, np.float32).reshape(-1, PROFILE_LAYERS),
                  "steady_profile": _steady_profile(state)}
        store.write_incline(out, frames, state.scene.created_radius, arrays, meta)
        del frames
        _discard(state, out)
    return meta


def _steady_profile(state: InclineState) -> np.ndarray:
    """The velocity profile averaged over the stored profiles of the steady span."""
    p = state.params
    t = np.asarray(state.profile_t, float)
    if not len(t) or state.feed_end != "feed_time":
        return np.full(PROFILE_LAYERS, np.nan, np.float32)
    take = (t >= p.feed_time - p.steady_span) & (t <= p.feed_time)
    if not take.any():
        return np.full(PROFILE_LAYERS, np.nan, np.float32)
    import warnings

    with warnings.catch_warnings():     # layers empty at every time stay NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmean(np.asarray(state.profiles)[take], axis=0).astype(np.float32)


def _discard(state: InclineState, out) -> None:
    if state.writer is not None:
        state.writer.close()
    if out is not None and os.path.exists(work_dir(out)):
        shutil.rmtree(work_dir(out))


def result_line(meta: dict) -> dict:
    """The headline results of a run (the CLI's --json and the ensemble CSV)."""
    if meta.get("params", {}).get("protocol", "stop") == "start":
        return {k: meta.get(k) for k in START_KEYS}
    keys = ("theta", "bed", "seed", "thickness", "length", "grains", "feed_end", "steady",
            "steady_h", "steady_u", "froude", "drift_h", "drift_u", "stopped_by", "h_stop",
            "h_stop_lower_bound", "h_final", "final_time", "wall_s")
    return {k: meta.get(k) for k in keys}


#: The headline results of a start-protocol run (``theta`` is the angle the ramp began at).
START_KEYS = ("theta", "tilt_rate", "bed", "seed", "thickness", "length", "grains", "stopped_by",
              "theta_start", "h_layer", "slip_count", "slope_final", "final_time", "wall_s")
