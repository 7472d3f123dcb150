"""Misfits between shallow water and grains: relative differences and L1 distances."""
from __future__ import annotations

import numpy as np


def relative_difference(model, reference) -> float:
    """``(model - reference) / reference`` (dimensionless); NaN if either is missing."""
    model, reference = float(model), float(reference)
    if not (np.isfinite(model) and np.isfinite(reference)) or reference == 0.0:
        return float("nan")
    return (model - reference) / reference


def l1_distance(edges, a, b) -> float:
    """L1 distance ``sum_k |a_k - b_k| (e_{k+1} - e_k)`` of two binned profiles.

    Parameters
    ----------
    edges : ndarray (n+1,)
        Bin edges [r0].
    a, b : ndarray (n,)
        Profiles on those bins (e.g. h [r0] or u [sqrt(g r0)]).

    Returns
    -------
    float
        In [r0] x [unit of a] (e.g. r0^2 for h).
    """
    edges = np.asarray(edges, float)
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    if a.shape != b.shape or a.shape != (edges.size - 1,):
        raise ValueError("a, b: profiles must have one value per bin of edges")
    return float(np.sum(np.abs(a - b) * np.diff(edges)))


def l1_relative(edges, model, reference) -> float:
    """Normalised L1 distance ``L1(a, b) / (|a|_1 + |b|_1)``, in [0, 1] (dimensionless).

    0 for identical profiles, 1 for profiles with disjoint support (or of
    opposite sign). Symmetric, and finite when one profile is zero (as a
    velocity profile at rest is), unlike a ratio to either norm alone.
    """
    zero = np.zeros_like(np.asarray(reference, float))
    norm = l1_distance(edges, zero, model) + l1_distance(edges, zero, reference)
    return l1_distance(edges, model, reference) / norm if norm > 0 else 0.0
