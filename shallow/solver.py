"""Run a scene: set up arrays, drive the compiled loop, collect diagnostics."""
from __future__ import annotations

import time as _time

import numpy as np

from . import kernel as kn
from . import ledger as L
from . import muscl
from .diagnostics import energy, mass
from .errors import DomainTooShortError, ParameterError, UnstableRunError
from .numerics import Numerics
from .result import Result
from .riemann import SOLVERS
from .scene import Scene


def _validate_times(times, t_end):
    out = []
    for t in times:
        try:
            t = float(t)
        except (TypeError, ValueError):
            raise ParameterError("times", f"not a number: {t!r}") from None
        if not (0.0 <= t <= t_end):
            raise ParameterError("times", f"profile time {t} outside [0, t_end={t_end}]")
        out.append(t)
    return sorted(set(out))


def run(scene: Scene, numerics: Numerics | None = None, times=(), progress=None,
        history=None) -> Result:
    """Solve ``scene`` and return a :class:`~shallow.result.Result`.

    Parameters
    ----------
    scene : Scene
    numerics : Numerics, optional
    times : sequence of float
        Times (t0) at which to store profiles h, hu.
    progress : callable(t, t_end) or None
        Called between segments (for progress bars).
    history : str or None
        A folder to stream the profiles to (:class:`shallow.history.HistoryWriter`)
        instead of keeping them in ``Result.profiles``: memory stays flat
        however many profiles are asked for.

    Raises
    ------
    DomainTooShortError
        If the front reaches the outer boundary (the runout would be truncated).
    """
    numerics = numerics or Numerics()
    if not isinstance(scene, Scene):
        raise ParameterError("scene", "must be a shallow.Scene")
    if not isinstance(numerics, Numerics):
        raise ParameterError("numerics", "must be a shallow.Numerics")
    grid = scene.grid
    times = _validate_times(times, scene.t_end)
    g = scene.g
    gK = scene.K * g
    h_dry = numerics.dry_depth(scene.eps)
    threshold = scene.eps + scene.front_threshold
    friction = scene.friction
    rain = scene.rain
    source = scene.source

    h, hu = scene.initial_state()
    h = np.ascontiguousarray(h, dtype=np.float64)
    hu = np.ascontiguousarray(hu, dtype=np.float64)
    hu[h <= h_dry] = 0.0
    area = np.ascontiguousarray(grid.face_area, dtype=np.float64)
    volume = np.ascontiguousarray(grid.volume, dtype=np.float64)
    cfl_width = np.ascontiguousarray(grid.cfl_width, dtype=np.float64)
    centres = np.ascontiguousarray(grid.centres, dtype=np.float64)
    if rain is not None:
        rain_weight = grid.overlap_fraction(-rain.radius, rain.radius)
        rain_end = rain.fall_time(g)
    else:
        rain_weight = np.zeros(grid.cells)
        rain_end = 0.0
    src_h = np.zeros(grid.cells)
    src_hu = np.zeros(grid.cells)

    E_initial = energy(grid, h, hu, gK, h_dry)
    M_initial = mass(grid, h)
    check_front = scene.far_field_is_dry()
    i0 = np.flatnonzero(h > threshold)
    front0 = float(kn.front_position(h, centres, grid.dx, int(i0[-1]) if i0.size else -1, threshold))

    ledger = np.zeros(L.SIZE)
    counters = np.zeros(4, dtype=np.int64)
    front_state = np.array([front0, 0.0, np.nan])
    # grown on demand (SAMPLES_FULL), so a huge t_end costs no memory up front
    capacity = int(min(np.ceil(scene.t_end / numerics.sample_every), 100_000)) + 4
    sample_t = np.empty(capacity)
    sample_front = np.empty(capacity)
    sample_t[0], sample_front[0] = 0.0, front0
    n_samples = 1
    next_sample = numerics.sample_every
    profiles = _ProfileStore(history, grid.centres)
    stops = [t for t in times] + [scene.t_end]
    t = 0.0
    status = kn.REACHED_T_STOP
    wall0 = _time.perf_counter()
    if 0.0 in times:
        profiles.add(0.0, h, hu)
    for t_stop in stops:
        while t < t_stop:
            one_step = source is not None
            if one_step:
                sh, shu = source.func(centres, t)
                src_h[:] = sh
                src_hu[:] = shu
            args = (
                h, hu, area, volume, cfl_width, centres, grid.dx, t, t_stop,
                numerics.cfl, numerics.dt or 0.0, gK, g, SOLVERS[numerics.solver].id, h_dry,
                scene.left == "open", scene.right == "open",
                friction is not None, friction.mu if friction else 0.0,
                rain is not None, rain_weight, rain_end,
                source is not None, src_h, src_hu,
                threshold, check_front, numerics.stop_at_rest,
                1 if one_step else numerics.max_steps - int(counters[0]),
                numerics.sample_every, next_sample, sample_t, sample_front, n_samples,
                ledger, counters, front_state)
            if numerics.order == 1:
                status, t, n_samples, next_sample = kn.advance(*args)
            else:
                status, t, n_samples, next_sample = muscl.advance(
                    *args, muscl.LIMITERS[numerics.limiter])
            if progress is not None:
                progress(t, scene.t_end)
            if status == kn.SAMPLES_FULL:
                sample_t = np.concatenate([sample_t, np.empty(capacity)])
                sample_front = np.concatenate([sample_front, np.empty(capacity)])
                continue
            if status == kn.MAX_STEPS and one_step:
                continue
            if status != kn.REACHED_T_STOP:
                break
        if status not in (kn.REACHED_T_STOP,):
            break
        if t_stop in times and t_stop not in profiles:
            profiles.add(t_stop, h, hu)
    wall = _time.perf_counter() - wall0

    if status in (kn.NON_FINITE, kn.FRONT_AT_BOUNDARY):
        profiles.finish(status)          # a streamed history is removed, never left half-made
    if status == kn.NON_FINITE:
        raise UnstableRunError(f"non-finite values at t = {t:.6g} after {counters[0]} steps "
                               f"(scene {scene.name}); this is a solver defect, please report it")
    if status == kn.FRONT_AT_BOUNDARY:
        raise DomainTooShortError(
            "length", f"the front reached the outer boundary (r = {grid.edges[-1]:g}) at "
            f"t = {t:.4g}: the runout would be truncated; use a longer domain")
    if status == kn.AT_REST:
        # the state stays as it is: fill the profiles asked for after the rest time
        for tp in times:
            if tp not in profiles:
                profiles.add(tp, h, hu)
        if sample_t[n_samples - 1] < t:
            sample_t[n_samples] = t
            sample_front[n_samples] = front_state[0]
            n_samples += 1

    M_now = mass(grid, h)
    E_now = energy(grid, h, hu, gK, h_dry)
    return Result(
        scene=scene, numerics=numerics, t=t, h=h, hu=hu,
        t_front=sample_t[:n_samples].copy(), front=sample_front[:n_samples].copy(),
        profiles=profiles.finish(status), ledger=ledger.copy(), steps=int(counters[0]),
        dt_reductions=int(counters[1]), retakes=int(counters[2]),
        stopped=status == kn.AT_REST,
        rest_time=float(front_state[2]) if status == kn.AT_REST else float("nan"),
        front_stop_time=float(front_state[1]),
        status=status, wall_s=wall, mass_initial=M_initial, mass_now=M_now,
        energy_initial=E_initial, energy_now=E_now, h_dry=h_dry,
        rain_end=rain_end if rain is not None else float("nan"),
    )


class _ProfileStore:
    """Profiles in memory (a dict t -> (h, hu)) or streamed to a history folder."""

    def __init__(self, history, r):
        from .history import HistoryWriter
        self.memory = {}
        self.writer = HistoryWriter(history, r) if history else None

    def add(self, t, h, hu):
        if self.writer is not None:
            self.writer.append(t, h, hu)
        else:
            self.memory[t] = (h.copy(), hu.copy())

    def __contains__(self, t):
        return t in (self.writer if self.writer is not None else self.memory)

    def finish(self, status):
        if self.writer is not None:
            if status in (kn.NON_FINITE, kn.FRONT_AT_BOUNDARY):
                self.writer.abort()
            else:
                self.writer.close({"status": int(status)})
        return self.memory
