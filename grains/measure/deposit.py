"""The deposit: contiguous mass, fronts, heights, strays and stop times.

Pure functions on arrays (lengths in d, x = 0 on the column's centre line).

Contiguous mass (gap rule)
    Two grains are connected when the gap between their surfaces is at most
    ``gap`` (default 0.5 d). The contiguous mass is the connected cluster of the
    grain nearest the bottom of the centre line (x = 0, y = 0).
Front (gap rule)
    The edges of the contiguous mass, ``left = min(x - r)`` and
    ``right = max(x + r)``; the folded front is ``(right - left) / 2``, the
    average of both sides' distances from the centre line.
Thick front
    Height profile of the contiguous mass on 1 d bins (highest grain top y + r
    per bin); on each side the outer edge of the outermost bin at least
    ``thickness`` (default 1.5 d) high; folded like the gap front.
Central height
    Mean of the height profile over the two bins next to x = 0 (|x| < 1 d).
Stray grains
    All grains outside the contiguous mass.
Stop time
    Start of the final run of monitor times, lasting to the end and at least
    ``hold`` long, in which a condition (e.g. "every grain of the contiguous mass
    slower than the rest speed") holds.
"""

import numpy as np

#: Default gap rule of the contiguous mass [d].
DEFAULT_GAP = 0.5
#: Default thickness of the thick front [d].
DEFAULT_THICKNESS = 1.5
#: Bin width of height profiles [d].
PROFILE_BIN_WIDTH = 1.0
#: Half-width of the central region for the central height [d].
CENTRAL_HALF_WIDTH = 1.0


def _arrays(x, y, radius):
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    radius = np.asarray(radius, float)
    if not (x.shape == y.shape == radius.shape) or x.ndim != 1:
        raise ValueError("x, y and radius must be 1-d arrays of the same length")
    return x, y, radius


def component_labels(n: int, i, j) -> np.ndarray:
    """Return a label per node such that two nodes share it iff they are connected.

    Parameters
    ----------
    n : int
        Number of nodes.
    i, j : ndarray of int
        The edges (undirected).

    Min-label hooking with pointer jumping, in numpy: labels only decrease and
    always name a node of the same component, and the loop ends when every
    edge joins equal labels. Written here rather than taken from
    ``scipy.sparse.csgraph`` because it runs at every monitor time, where it is
    faster at these sizes (0.2-0.25 ms against 0.5-0.8 ms at 1821 grains, on a
    par at 14 000), and importing ``scipy.sparse`` costs a grain run about 0.2 s (``tests/grains/test_deposit.py`` checks it against
    scipy's ``connected_components``).
    """
    labels = np.arange(n)
    while True:
        lo = np.minimum(labels[i], labels[j])
        hooked = labels.copy()
        np.minimum.at(hooked, labels[i], lo)
        np.minimum.at(hooked, labels[j], lo)
        while True:
            jumped = hooked[hooked]
            if np.array_equal(jumped, hooked):
                break
            hooked = jumped
        if np.array_equal(hooked, labels):
            return labels
        labels = hooked


def contiguous_mask(x, y, radius, gap=DEFAULT_GAP):
    """Return the boolean mask of the contiguous mass (see module docstring).

    Parameters
    ----------
    x, y, radius : array_like
        Grain centres and radii [d].
    gap : float
        Largest surface-to-surface gap that still connects two grains [d].
    """
    x, y, radius = _arrays(x, y, radius)
    n = len(x)
    if n == 0:
        return np.zeros(0, bool)
    if not gap >= 0:
        raise ValueError(f"gap must be >= 0, got {gap!r}")
    # Built afresh at every monitor time and queried once: an unbalanced,
    # non-compact tree builds in half the time and answers the same pairs.
    from scipy.spatial import cKDTree    # here: importing it costs a reader of stored runs 0.4 s
    tree = cKDTree(np.column_stack([x, y]), balanced_tree=False, compact_nodes=False)
    pairs = tree.query_pairs(2.0 * radius.max() + gap, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    dist = np.hypot(x[i] - x[j], y[i] - y[j])
    keep = dist - radius[i] - radius[j] <= gap
    i, j = i[keep], j[keep]
    labels = component_labels(n, i, j)
    seed = int(np.argmin(np.hypot(x, y)))
    return labels == labels[seed]


def height_profile(x, y, radius, edges):
    """Return the highest grain top (y + r) per bin [d]; 0 in empty bins.

    Parameters
    ----------
    x, y, radius : array_like
        Grain centres and radii [d]; a grain belongs to the bin of its centre.
    edges : array_like
        Increasing bin edges [d].
    """
    x, y, radius = _arrays(x, y, radius)
    edges = np.asarray(edges, float)
    top = np.zeros(len(edges) - 1)
    k = np.searchsorted(edges, x, side="right") - 1
    inside = (k >= 0) & (k < len(top))
    np.maximum.at(top, k[inside], (y + radius)[inside])
    return top


def _profile_edges(x, radius):
    reach = float(np.max(np.abs(x) + radius)) if len(x) else 0.0
    n = int(np.ceil(reach / PROFILE_BIN_WIDTH)) + 1
    return np.arange(-n, n + 1) * PROFILE_BIN_WIDTH


def stop_time(times, condition, hold=0.0):
    """Return the start of the final run of ``condition`` that lasts to the end.

    Parameters
    ----------
    times : array_like
        Increasing monitor times.
    condition : array_like of bool
        Whether the stop condition holds at each time.
    hold : float
        The final run must last at least this long (``times[-1] - start``).

    Returns
    -------
    float
        The start time, or NaN if the condition does not hold at the end or
        has not held for ``hold``.
    """
    times = np.asarray(times, float)
    condition = np.asarray(condition, bool)
    if times.shape != condition.shape:
        raise ValueError("times and condition must have the same length")
    if len(times) == 0 or not condition[-1]:
        return float("nan")
    false = np.nonzero(~condition)[0]
    start = 0 if len(false) == 0 else false[-1] + 1
    if times[-1] - times[start] < hold:
        return float("nan")
    return float(times[start])


class DepositMeasure:
    """All deposit measures of one state, computed from one contiguous mask.

    The one implementation of the front, thick front, central height and
    stray rules (module docstring); the functions ``front_position`` ...
    ``stray_count`` read single attributes of it.

    Parameters
    ----------
    x, y, radius : array_like, shape (N,)
        Grain centres and radii [d].
    gap : float
        Gap rule of the contiguous mass [d] (a run's ``front_gap``).
    thickness : float
        Height of the thick front [d] (a run's ``thick_threshold``).

    Attributes
    ----------
    mask : ndarray of bool
        Contiguous mass.
    left, right, front : float
        Gap-rule edges and folded front [d].
    thick_left, thick_right, thick_front : float
        Thick-front edges and folded thick front [d].
    central_height : float
        [d]
    strays : int
        Grains outside the contiguous mass.
    """

    def __init__(self, x, y, radius, gap=DEFAULT_GAP, thickness=DEFAULT_THICKNESS):
        x, y, radius = _arrays(x, y, radius)
        self.mask = m = contiguous_mask(x, y, radius, gap)
        xm, ym, rm = x[m], y[m], radius[m]
        self.left = float(np.min(xm - rm))
        self.right = float(np.max(xm + rm))
        self.front = 0.5 * (self.right - self.left)
        self._edges = _profile_edges(xm, rm)
        self._top = height_profile(xm, ym, rm, self._edges)
        self.thick_left, self.thick_right = self.thick_edges_at(thickness)
        self.thick_front = 0.5 * (self.thick_right - self.thick_left)
        centre = np.array([-CENTRAL_HALF_WIDTH, 0.0, CENTRAL_HALF_WIDTH])
        self.central_height = float(height_profile(xm, ym, rm, centre).mean())
        self.strays = int(np.count_nonzero(~m))


    def thick_edges_at(self, thickness):
        """(left, right) outer edges of the outermost bins >= ``thickness`` high [d].

        The same contiguous mass and height profile for every thickness, so a
        ladder of thicknesses costs one cluster search. (0, 0) if no bin is thick.
        """
        thick = np.nonzero(self._top >= thickness)[0]
        if not len(thick):
            return 0.0, 0.0
        return (min(float(self._edges[thick[0]]), 0.0),
                max(float(self._edges[thick[-1] + 1]), 0.0))

    def thick_front_at(self, thickness):
        """Folded front [d] of the profile thicker than ``thickness`` [d]."""
        left, right = self.thick_edges_at(thickness)
        return 0.5 * (right - left)


def front_edges(x, y, radius, gap=DEFAULT_GAP):
    """Return (left, right) edges of the contiguous mass [d] (``DepositMeasure.left/right``)."""
    m = DepositMeasure(x, y, radius, gap)
    return m.left, m.right


def front_position(x, y, radius, gap=DEFAULT_GAP):
    """Return the folded front ``(right - left) / 2`` of the contiguous mass [d]."""
    return DepositMeasure(x, y, radius, gap).front


def thick_front_edges(x, y, radius, thickness=DEFAULT_THICKNESS, gap=DEFAULT_GAP):
    """Return (left, right) outer edges of the outermost bins >= thickness high [d].

    Only grains of the contiguous mass count. Returns (0, 0) if no bin is thick.
    """
    m = DepositMeasure(x, y, radius, gap, thickness)
    return m.thick_left, m.thick_right


def thick_front_position(x, y, radius, thickness=DEFAULT_THICKNESS, gap=DEFAULT_GAP):
    """Return the folded thick front ``(right - left) / 2`` [d]."""
    return DepositMeasure(x, y, radius, gap, thickness).thick_front


def central_height(x, y, radius, gap=DEFAULT_GAP):
    """Return the mean top height of the contiguous mass over |x| < 1 d [d]."""
    return DepositMeasure(x, y, radius, gap).central_height


def stray_count(x, y, radius, gap=DEFAULT_GAP):
    """Return the number of grains outside the contiguous mass."""
    return DepositMeasure(x, y, radius, gap).strays
