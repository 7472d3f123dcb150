"""Detection of an unstable run: energy growth, grains under the floor, escapes, NaN.

The system is dissipative, so its mechanical energy (kinetic + potential) may
never exceed its value at the start of a phase by more than a small tolerance.
"""

import numpy as np

from .errors import InstabilityError

#: Allowed relative growth of the mechanical energy above its initial value.
ENERGY_GROWTH_TOLERANCE = 0.02
#: A grain whose centre is below this fraction of its radius has gone through the floor.
FLOOR_PENETRATION_FRACTION = 0.5
#: Speed above which a grain is flying away unphysically [sqrt(g d)] (free fall
#: from 2000 d reaches 63).
MAX_SPEED = 100.0


def check_stability(x, y, vx, vy, radius, energy, initial_energy, x_limit):
    """Raise :class:`InstabilityError` if the state is unphysical.

    Parameters
    ----------
    x, y, vx, vy : ndarray
        Grain centres [d] and velocities [sqrt(g d)].
    radius : ndarray
        Grain radii [d].
    energy, initial_energy : float
        Current and initial mechanical energy [m g d].
    x_limit : float
        Grains with |x| beyond this have escaped [d].
    """
    arrays = np.concatenate([x, y, vx, vy])
    if not np.all(np.isfinite(arrays)) or not np.isfinite(energy):
        raise InstabilityError("non-finite positions, velocities or energy")
    below = y < FLOOR_PENETRATION_FRACTION * radius
    if below.any():
        raise InstabilityError(
            f"{int(below.sum())} grains below the floor (lowest centre y = {y.min():.3g} d)")
    out = np.abs(x) > x_limit
    if out.any():
        raise InstabilityError(f"{int(out.sum())} grains escaped beyond |x| = {x_limit:g} d")
    fast = np.hypot(vx, vy) > MAX_SPEED
    if fast.any():
        raise InstabilityError(f"{int(fast.sum())} grains faster than {MAX_SPEED:g} sqrt(g d)")
    allowed = initial_energy + ENERGY_GROWTH_TOLERANCE * abs(initial_energy)
    if energy > allowed:
        raise InstabilityError(
            f"mechanical energy grew from {initial_energy:.6g} to {energy:.6g} (m g d)")
