"""The start protocol's measurement: the slope at which a layer at rest starts to flow.

A layer rained at rest between the chute's two walls is tilted to theta and its
slope raised at a constant rate (``InclineParams.protocol == "start"``, the run
loop in :mod:`grains.incline.runner`). On the way the window (the middle 0.3 of the
chute) does not creep smoothly: it slips, a few tenths of a grain at a time, and
stops again (the walls of the closed box take up the slip), until one slip runs on.
So the window's motion is cut into **events**: runs of consecutive monitors at which
some window grain moves faster than ``rest_speed`` (the stop protocol's rest test),
each with its displacement, the window's mass-weighted speed u integrated over it
(each monitor interval at the speed measured at its end, :class:`Events`):

    X_event = sum over the event's monitors of u_k (t_k - t_(k-1)).

The layer has **started** when one event has moved the window ``D`` down the slope
(``start_displacement``, 2 d by default: the slips that stop move it less than a
grain); ``theta_start`` is the slope at the start of that event (its last monitor at
rest). The slope at which an event first reaches other D (:data:`THRESHOLDS`) is
stored beside it (``theta_start_at``: the smaller D count the slips too), with every
slip before the start (``slips``: slope, displacement). The layer's thickness h is
the window's mean h_top before that event: (h, theta_start) is one point of
h_start(theta), the thickness above which a layer at rest on a slope theta flows
(Pouliquen & Forterre 2002).
"""

import math
from dataclasses import dataclass, field

import numpy as np

#: Displacements of one event at which the start angle is also read [d].
THRESHOLDS = (0.25, 0.5, 1.0, 2.0)
#: A slip that moves the window less than this is rattling, not listed [d].
SLIP_LISTED = 0.05


@dataclass
class Events:
    """The window's motion cut into events (module docstring), fed one monitor at a time.

    Attributes
    ----------
    rest_speed : float
        A monitor is at rest when the window's largest grain speed is below it [sqrt(g d)].
    start : float or None
        Time of the last monitor at rest before the current event (None at rest).
    moved : float
        Displacement of the current event [d] (0 at rest).
    done : list of (t_start, t_end, displacement)
        The events that ended.
    """

    rest_speed: float
    start: float = None
    moved: float = 0.0
    last_t: float = None
    done: list = field(default_factory=list)

    def update(self, t: float, u: float, speed_max: float) -> float:
        """Take the monitor at time t; return the current event's displacement [d]."""
        if self.last_t is None:          # the first monitor: the tilt's instant, no interval
            self.last_t = t
            return 0.0
        dt, self.last_t, previous = t - self.last_t, t, self.last_t
        if speed_max >= self.rest_speed:
            if self.start is None:
                self.start, self.moved = previous, 0.0
            self.moved += u * dt
        elif self.start is not None:
            self.done.append((self.start, previous, self.moved))
            self.start, self.moved = None, 0.0
        return self.moved


def start_summary(t, u, h_top, speed_max, slope_at, rest_speed: float,
                  start_displacement: float) -> dict:
    """The start angles of one run's window series (see the module docstring).

    Parameters
    ----------
    t, u, h_top, speed_max : ndarray (m,)
        Monitor times [sqrt(d/g)], window speed and largest grain speed [sqrt(g d)] and
        thickness [d] of the ramp.
    slope_at : callable
        Slope [degrees] at a flow time (``InclineParams.slope_at``).
    rest_speed, start_displacement : float
        The run's (``InclineParams``).

    Returns
    -------
    dict
        ``theta_start`` (None if no event reached start_displacement), ``t_start``,
        ``theta_start_at`` {D: slope at the start of the first event reaching D, or None},
        ``slips`` (the events before: slope at their start, displacement), ``h_layer`` and
        ``h_layer_std`` (the window before the start event) [d].
    """
    t, u, h_top, speed_max = (np.asarray(a, float) for a in (t, u, h_top, speed_max))
    ev = Events(rest_speed)
    first = {level: None for level in THRESHOLDS}
    t_start = None
    for tk, uk, vk in zip(t, u, speed_max):
        moved = ev.update(tk, uk, vk)
        for level in THRESHOLDS:
            if first[level] is None and moved >= level:
                first[level] = ev.start
        if moved >= start_displacement:
            t_start = ev.start
            break
    at = {f"{level:g}": None if first[level] is None else float(slope_at(first[level]))
          for level in THRESHOLDS}
    before = t <= (t_start if t_start is not None else math.inf)
    h = h_top[before] if before.any() else h_top[:1]
    slips = [{"slope": float(slope_at(a)), "displacement": float(x)}
             for a, _, x in ev.done if x >= SLIP_LISTED]
    return {"theta_start": None if t_start is None else float(slope_at(t_start)),
            "t_start": t_start, "theta_start_at": at, "slips": slips,
            "h_layer": float(np.mean(h)), "h_layer_std": float(np.std(h))}
