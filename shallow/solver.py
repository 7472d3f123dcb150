"""Run a scene: build the records (:mod:`shallow.records`), drive the compiled loop
(:mod:`shallow.loop`) between profile times, collect diagnostics."""
from __future__ import annotations

import time as _time

import numpy as np

from . import jitcache
from . import ledger as L
from . import muscl
from . import records as R
from .diagnostics import energy, mass
from .effects import InertialFriction, PouliquenFriction, static_mu
from .errors import DomainTooShortError, ParameterError, UnstableRunError
from .loop import advance
from .numerics import Numerics
from .passes import front_position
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
    jitcache.prepare()          # once per process, before compiled code is loaded
    numerics = numerics or Numerics()
    if not isinstance(scene, Scene):
        raise ParameterError("scene", "must be a shallow.Scene")
    if not isinstance(numerics, Numerics):
        raise ParameterError("numerics", "must be a shallow.Numerics")
    grid = scene.grid
    times = _validate_times(times, scene.t_end)
    g = scene.g
    g_n, g_t = scene.slope.components(g) if scene.slope is not None else (g, 0.0)
    gK = scene.K * g_n
    h_dry = numerics.dry_depth(scene.eps)
    threshold = scene.eps + scene.front_threshold
    friction = scene.basal_friction
    inertial = friction if isinstance(friction, InertialFriction) else None
    pouliquen = friction if isinstance(friction, PouliquenFriction) else None
    rain = scene.rain
    source = scene.source

    h, hu = scene.initial_state()
    h = np.ascontiguousarray(h, dtype=np.float64)
    hu = np.ascontiguousarray(hu, dtype=np.float64)
    hu[h <= h_dry] = 0.0
    geom = R.geometry(grid)
    phys = R.physics(g, gK, h_dry, g_n=g_n)
    rain_end = rain.fall_time(g) if rain is not None else 0.0
    src_h = np.zeros(grid.cells)
    src_hu = np.zeros(grid.cells)
    mu = None if friction is None else static_mu(friction)
    eff = R.effect_params(
        grid, phys, mu=mu,
        rain=(grid.overlap_fraction(-rain.radius, rain.radius), rain_end) if rain is not None else None,
        source=(src_h, src_hu) if source is not None else None,
        inertial=(inertial.mu_2, inertial.I0, inertial.grain_size) if inertial is not None else None,
        drive=g_t, pouliquen=pouliquen.compiled() if pouliquen is not None else None)
    ctl = R.Controls(
        order=int(numerics.order), solver_id=int(SOLVERS[numerics.solver].id),
        limiter=int(muscl.LIMITERS[numerics.limiter]), cfl=float(numerics.cfl),
        dt_fixed=float(numerics.dt or 0.0), left_open=scene.left == "open",
        right_open=scene.right == "open", front_threshold=float(threshold),
        check_front=bool(scene.far_field_is_dry()), stop_at_rest=bool(numerics.stop_at_rest),
        max_steps=int(numerics.max_steps), sample_every=float(numerics.sample_every),
        active_window=bool(numerics.active_window))

    E_initial = energy(grid, h, hu, gK, h_dry)
    M_initial = mass(grid, h)
    i0 = np.flatnonzero(h > threshold)
    front0 = float(front_position(h, geom.centres, grid.dx, int(i0[-1]) if i0.size else -1,
                                  threshold))

    ledger = np.zeros(L.SIZE)
    # grown on demand (SAMPLES_FULL), so a huge t_end costs no memory up front
    capacity = int(min(np.ceil(scene.t_end / numerics.sample_every), 100_000)) + 4
    track = R.track(front0, capacity)
    counters, front_state = track.counters, track.front
    front_state[R.NEXT_SAMPLE] = numerics.sample_every
    profiles = _ProfileStore(history, grid.centres)
    stops = [t for t in times] + [scene.t_end]
    t = 0.0
    status = R.REACHED_T_STOP
    wall0 = _time.perf_counter()
    if 0.0 in times:
        profiles.add(0.0, h, hu)
    for t_stop in stops:
        while t < t_stop:
            one_step = source is not None
            if one_step:
                sh, shu = source.func(geom.centres, t)
                src_h[:] = sh
                src_hu[:] = shu
            budget = 1 if one_step else numerics.max_steps - int(counters[R.STEPS])
            status, t = advance(h, hu, geom, phys, ctl._replace(max_steps=int(budget)), eff,
                                ledger, track, t, t_stop)
            if progress is not None:
                progress(t, scene.t_end)
            if status == R.SAMPLES_FULL:
                track = track._replace(
                    sample_t=np.concatenate([track.sample_t, np.empty(capacity)]),
                    sample_front=np.concatenate([track.sample_front, np.empty(capacity)]))
                continue
            if status == R.MAX_STEPS and one_step:
                continue
            if status != R.REACHED_T_STOP:
                break
        if status not in (R.REACHED_T_STOP,):
            break
        if t_stop in times and t_stop not in profiles:
            profiles.add(t_stop, h, hu)
    wall = _time.perf_counter() - wall0

    if status in (R.NON_FINITE, R.FRONT_AT_BOUNDARY):
        profiles.finish(status)          # a streamed history is removed, never left half-made
    if status == R.NON_FINITE:
        raise UnstableRunError(f"non-finite values at t = {t:.6g} after {counters[R.STEPS]} "
                               f"steps (scene {scene.name}); this is a solver defect, please "
                               f"report it")
    if status == R.FRONT_AT_BOUNDARY:
        raise DomainTooShortError(
            "length", f"the front reached the outer boundary (r = {grid.edges[-1]:g}) at "
            f"t = {t:.4g}: the runout would be truncated; use a longer domain")
    n_samples = int(counters[R.N_SAMPLES])
    sample_t, sample_front = track.sample_t, track.sample_front
    if status == R.AT_REST:
        # the state stays as it is: fill the profiles asked for after the rest time
        for tp in times:
            if tp not in profiles:
                profiles.add(tp, h, hu)
    if n_samples == 0 or sample_t[n_samples - 1] < t:
        # the front series ends at the final state, not at the last sampling time before it
        # (a front still moving at t_end would otherwise be up to sample_every stale)
        if n_samples >= sample_t.size:
            sample_t = np.concatenate([sample_t, np.empty(4)])
            sample_front = np.concatenate([sample_front, np.empty(4)])
        sample_t[n_samples] = t
        sample_front[n_samples] = front_state[R.FRONT]
        n_samples += 1

    M_now = mass(grid, h)
    E_now = energy(grid, h, hu, gK, h_dry)
    return Result(
        scene=scene, numerics=numerics, t=t, h=h, hu=hu,
        t_front=sample_t[:n_samples].copy(), front=sample_front[:n_samples].copy(),
        profiles=profiles.finish(status), ledger=ledger.copy(), steps=int(counters[R.STEPS]),
        dt_reductions=int(counters[R.DT_REDUCTIONS]), retakes=int(counters[R.RETAKES]),
        stopped=status == R.AT_REST,
        rest_time=float(front_state[R.REST_TIME]) if status == R.AT_REST else float("nan"),
        front_stop_time=float(front_state[R.FRONT_MOVED_AT]),
        status=status, wall_s=wall, mass_initial=M_initial, mass_now=M_now,
        energy_initial=E_initial, energy_now=E_now, h_dry=h_dry,
        rain_end=rain_end if rain is not None else float("nan"),
        cell_steps=int(counters[R.STEPPED]),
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
            if status in (R.NON_FINITE, R.FRONT_AT_BOUNDARY):
                self.writer.abort()
            else:
                self.writer.close({"status": int(status)})
        return self.memory
