r"""Exact solutions used to verify the solver (c = sqrt(K g h)).

* Ritter's dry dam break: in the fan :math:`-c_0 \le \xi = (x - x_0)/t \le 2 c_0`,
  :math:`h = (2c_0 - \xi)^2/(9 K g)`, :math:`u = \tfrac23(\xi + c_0)`.
  At the dam :math:`h = 4h_0/9` for all t > 0.
* Stoker's wet dam break (downstream depth h_r): the plateau speed c_m
  solves :math:`-8 K g h_r c_m^2 (c_0 - c_m)^2 + (c_m^2 - K g h_r)^2 (c_m^2 + K g h_r) = 0`,
  :math:`h_m = c_m^2/(K g)`, :math:`u_m = 2(c_0 - c_m)`, the bore moves at
  :math:`2 c_m^2 (c_0 - c_m)/(c_m^2 - K g h_r)`.
* A sliding slab under Coulomb friction: :math:`u = u_0 - \mu g t` until
  :math:`u_0/(\mu g)`, then exactly 0.
* Zero-momentum rain on a uniform frictionless layer moving at u0: hu is
  constant, so :math:`u = u_0 h_i / (h_i + g t^2/2)` while it rains.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import brentq


def ritter(x, t, h0, x0, gK):
    """Depth and velocity of the dry dam break at time t > 0."""
    x = np.asarray(x, dtype=float)
    c0 = np.sqrt(gK * h0)
    xi = (x - x0) / t
    h = np.where(xi < -c0, h0, np.where(xi > 2 * c0, 0.0, (2 * c0 - xi) ** 2 / (9 * gK)))
    u = np.where(xi < -c0, 0.0, np.where(xi > 2 * c0, 0.0, 2.0 / 3.0 * (xi + c0)))
    return h, u


def stoker_plateau(h0, hr, gK):
    """(h_m, u_m, bore speed, c_m) of the wet dam break."""
    c0 = np.sqrt(gK * h0)
    cr = np.sqrt(gK * hr)

    def f(cm):
        return -8 * gK * hr * cm ** 2 * (c0 - cm) ** 2 + (cm ** 2 - gK * hr) ** 2 * (cm ** 2 + gK * hr)

    cm = brentq(f, cr * (1 + 1e-12), c0 * (1 - 1e-12), xtol=1e-15, rtol=1e-15)
    return cm ** 2 / gK, 2 * (c0 - cm), 2 * cm ** 2 * (c0 - cm) / (cm ** 2 - gK * hr), cm


def stoker(x, t, h0, hr, x0, gK):
    """Depth and velocity of the wet dam break at time t > 0."""
    x = np.asarray(x, dtype=float)
    c0 = np.sqrt(gK * h0)
    hm, um, sbore, cm = stoker_plateau(h0, hr, gK)
    xi = (x - x0) / t
    h = np.full_like(x, hr)
    u = np.zeros_like(x)
    fan = (xi >= -c0) & (xi <= um - cm)
    h[xi < -c0] = h0
    h[fan] = (2 * c0 - xi[fan]) ** 2 / (9 * gK)
    u[fan] = 2.0 / 3.0 * (xi[fan] + c0)
    plateau = (xi > um - cm) & (xi <= sbore)
    h[plateau] = hm
    u[plateau] = um
    return h, u


def sliding_slab_velocity(t, u0, mu, g):
    """u(t) of a uniform slab decelerated by Coulomb friction."""
    return np.maximum(u0 - mu * g * np.asarray(t, dtype=float), 0.0)


def rained_layer_velocity(t, u0, h_i, g):
    """u(t) of a uniform frictionless layer under the rain q = g t."""
    t = np.asarray(t, dtype=float)
    return u0 * h_i / (h_i + 0.5 * g * t ** 2)
