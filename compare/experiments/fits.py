"""Fits of the saved sweep table against the experimental laws: exponents, ratios, matching mu.

The table (:mod:`compare.experiments.sweeps`) has one row per (geometry,
aspect, mu) with ``runout``, ``duration``, ``final_height`` on the sweep grid and
``fine_<q>`` on twice the cells; the discretisation error of any number X
computed from the table is estimated the way :mod:`compare.accuracy` does,

    err(X) = 2 |X(values) - X(fine values)|        (Richardson, p = 1),

and every interval below is widened by it.

Exponent
    log q = log A + n log a by least squares over the aspects of a range at one
    mu (:func:`infra.fits.fit_power_law`, 95 % Student-t interval).
Ratio to a law
    rho = exp(mean_i [ln q(a_i, mu) - ln law(a_i)]) over the aspects of the
    range, 95 % Student-t interval of the mean log ratio.
Matching mu
    The mu that minimises S(mu) = sum_i [ln R(a_i, mu) - ln law(a_i)]^2 over
    the range (least squares in log runout). ln R(a, mu) between the swept mu
    is a monotone cubic (PCHIP) in ln mu at each aspect. Interval: the profile
    {mu : S(mu) <= S_min (1 + t^2 / (n - 1))}, t the 97.5 % Student-t quantile
    with n - 1 degrees of freedom (one parameter), so a law whose shape the
    model does not follow gets a wide interval; widened by the error of mu.
Friction exponent
    m(a) = -d ln R / d ln mu by least squares over the swept mu at each aspect
    (R ~ mu^-m: the paper's "prefactor varies approximately like 1/mu" is m = 1).
"""
from __future__ import annotations

import numpy as np

from infra.fits import fit_power_law

#: Factor of the error estimate: |Q_N - Q_2N| (1 + 1/(2^p - 1)) at p = 1 (compare.accuracy).
ERROR_FACTOR = 2.0
CONFIDENCE = 0.95


def _t_ppf(q, dof):
    """Student's t quantile; scipy.stats is imported here, not with the module (it costs
    half a second, and a warm report reads these fits' results from its cache)."""
    from scipy import stats

    return stats.t.ppf(q, dof)


def _pchip(x, y):
    """scipy's PchipInterpolator, imported here (a warm report draws from stored fits)."""
    from scipy.interpolate import PchipInterpolator
    return PchipInterpolator(x, y)


def rows(table, geometry, mu=None, a_lo=-np.inf, a_hi=np.inf):
    """The rows of one geometry (at one mu if given) with a_lo <= aspect <= a_hi, by aspect."""
    sel = (table["geometry"] == geometry) & (table["aspect"] >= a_lo - 1e-9) \
        & (table["aspect"] <= a_hi + 1e-9)
    if mu is not None:
        sel &= np.isclose(table["mu"], float(mu), rtol=0, atol=1e-9)
    return table[sel].sort_values("aspect")


def fit_exponent(table, geometry, mu, quantity, a_lo, a_hi) -> dict:
    """Our power law of ``quantity`` at ``mu`` over [a_lo, a_hi], with interval and error.

    Returns
    -------
    dict
        exponent, prefactor, lo, hi (the 95 % interval widened by ``error``),
        error (2 |n - n_fine|), n (points), a_min, a_max.
    """
    sub = rows(table, geometry, mu, a_lo, a_hi)
    fit = fit_power_law(sub["aspect"].to_numpy(), sub[quantity].to_numpy())
    fine = fit_power_law(sub["aspect"].to_numpy(), sub[f"fine_{quantity}"].to_numpy())
    err = ERROR_FACTOR * abs(fit.exponent - fine.exponent)
    return {"exponent": fit.exponent, "prefactor": fit.prefactor,
            "lo": fit.exponent_ci[0] - err, "hi": fit.exponent_ci[1] + err, "error": err,
            "n": fit.n, "a_min": fit.a_min, "a_max": fit.a_max}


def _mean_interval(x, confidence=CONFIDENCE):
    x = np.asarray(x, float)
    if x.size < 2:
        raise ValueError(f"a mean with an interval needs >= 2 points, got {x.size}")
    half = _t_ppf(0.5 + confidence / 2, x.size - 1) * np.std(x, ddof=1) / np.sqrt(x.size)
    return float(np.mean(x)), float(half)


def ratio_to_law(table, geometry, mu, law, quantity=None, a_lo=2.0, a_hi=10.0) -> dict:
    """exp(mean ln(ours / law)) at ``mu`` over the law's range met with [a_lo, a_hi].

    Returns
    -------
    dict
        ratio, lo, hi (95 % interval of the mean log ratio, widened by ``error``),
        error (2 |ratio - ratio_fine|), n, a_min, a_max.
    """
    quantity = quantity or law.quantity
    lo_a, hi_a = law.fit_range(a_lo, a_hi)
    sub = rows(table, geometry, mu, lo_a, hi_a)
    if len(sub) < 2:
        raise ValueError(f"{law.key}: fewer than 2 aspects at mu = {mu:g} in [{lo_a:g}, {hi_a:g}]")
    a = sub["aspect"].to_numpy()
    m, half = _mean_interval(np.log(sub[quantity].to_numpy()) - np.log(law(a)))
    mf, _ = _mean_interval(np.log(sub[f"fine_{quantity}"].to_numpy()) - np.log(law(a)))
    ratio = float(np.exp(m))
    err = ERROR_FACTOR * abs(ratio - float(np.exp(mf)))
    return {"ratio": ratio, "lo": float(np.exp(m - half)) - err,
            "hi": float(np.exp(m + half)) + err,
            "error": err, "n": int(len(sub)), "a_min": float(a.min()), "a_max": float(a.max())}


class RunoutSurface:
    """ln q(a, mu) of one geometry: the swept values, monotone-cubic in ln mu at each aspect.

    Parameters
    ----------
    table : DataFrame
    geometry : str
    aspects : sequence of float
        The aspects used (each needs >= 3 swept mu).
    column : str
        'runout' or 'fine_runout' (the same on twice the cells).
    """

    def __init__(self, table, geometry, aspects, column="runout"):
        self.aspects = np.asarray(aspects, float)
        self._splines = []
        lo, hi = -np.inf, np.inf
        for a in self.aspects:
            sub = rows(table, geometry, None, a, a).sort_values("mu")
            sub = sub.drop_duplicates("mu")
            if len(sub) < 3:
                raise ValueError(f"{geometry} a = {a:g}: fewer than 3 swept mu")
            x = np.log(sub["mu"].to_numpy())
            self._splines.append(_pchip(x, np.log(sub[column].to_numpy())))
            lo, hi = max(lo, x.min()), min(hi, x.max())
        self.mu_range = (float(np.exp(lo)), float(np.exp(hi)))

    def __call__(self, mu) -> np.ndarray:
        """ln q at every aspect, at friction ``mu`` (inside :attr:`mu_range`)."""
        x = np.log(float(mu))
        return np.array([float(s(x)) for s in self._splines])


def _fit_mu_on(surface, target, n):
    def S(mu):
        return float(np.sum((surface(mu) - target) ** 2))
    lo, hi = surface.mu_range
    grid = np.exp(np.linspace(np.log(lo), np.log(hi), 81))
    values = np.array([S(m) for m in grid])
    k = int(np.argmin(values))
    bounds = (grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)])
    from scipy.optimize import minimize_scalar    # here, as scipy.stats: a warm report fits nothing
    res = minimize_scalar(S, bounds=bounds, method="bounded", options={"xatol": 1e-6})
    mu, s_min = float(res.x), float(res.fun)
    tq = _t_ppf(0.5 + CONFIDENCE / 2, n - 1)
    threshold = s_min * (1.0 + tq ** 2 / (n - 1))

    def edge(a, b):
        if S(b) <= threshold:
            return None          # the interval reaches past the swept mu
        from scipy.optimize import brentq
        return float(brentq(lambda m: S(m) - threshold, a, b, xtol=1e-7))
    return mu, s_min, edge(mu, lo) if mu > lo else None, edge(mu, hi) if mu < hi else None


def fit_mu(table, law, a_lo=2.0, a_hi=10.0) -> dict:
    """The mu matching a runout law over its range met with [a_lo, a_hi] (module docstring).

    Returns
    -------
    dict
        mu, lo, hi (profile interval widened by ``error``; None where it reaches past
        the swept mu, with ``open_low``/``open_high``), error (2 |mu - mu_fine|),
        rms_log_misfit sqrt(S_min/n), n, a_min, a_max, law.
    """
    if law.prefactor is None:
        raise ValueError(f"{law.key}: no prefactor, no mu matches it")
    lo_a, hi_a = law.fit_range(a_lo, a_hi)
    aspects = sorted(set(rows(table, law.geometry, None, lo_a, hi_a)["aspect"]))
    if len(aspects) < 3:
        raise ValueError(f"{law.key}: fewer than 3 aspects in [{lo_a:g}, {hi_a:g}]")
    target = np.log(law(np.asarray(aspects)))
    n = len(aspects)
    mu, s_min, lo, hi = _fit_mu_on(RunoutSurface(table, law.geometry, aspects, law.quantity),
                                   target, n)
    mu_f = _fit_mu_on(RunoutSurface(table, law.geometry, aspects, "fine_" + law.quantity),
                      target, n)[0]
    err = ERROR_FACTOR * abs(mu - mu_f)
    return {"law": law.key, "geometry": law.geometry, "mu": mu,
            "lo": None if lo is None else lo - err, "hi": None if hi is None else hi + err,
            "open_low": lo is None, "open_high": hi is None, "error": err,
            "rms_log_misfit": float(np.sqrt(s_min / n)), "n": n,
            "a_min": float(min(aspects)), "a_max": float(max(aspects))}


def friction_exponent(table, geometry, mus, a_lo=2.0, a_hi=10.0, quantity="runout") -> dict:
    """m(a) = -d ln q / d ln mu over ``mus`` at each aspect of [a_lo, a_hi].

    Returns
    -------
    dict
        mean, lo, hi (smallest and largest m over the aspects, widened by ``error``),
        error (largest 2 |m - m_fine|), per_aspect {a: m}, mus.
    """
    mus = np.asarray(sorted(mus), float)
    per, errs = {}, []
    for a in sorted(set(rows(table, geometry, None, a_lo, a_hi)["aspect"])):
        sub = rows(table, geometry, None, a, a)
        sub = sub[np.isin(np.round(sub["mu"], 9), np.round(mus, 9))].drop_duplicates("mu")
        if len(sub) < 3:
            continue
        x = np.log(sub["mu"].to_numpy())
        m = -np.polyfit(x, np.log(sub[quantity].to_numpy()), 1)[0]
        mf = -np.polyfit(x, np.log(sub[f"fine_{quantity}"].to_numpy()), 1)[0]
        per[float(a)] = float(m)
        errs.append(ERROR_FACTOR * abs(m - mf))
    if len(per) < 2:
        raise ValueError(f"{geometry}: fewer than 2 aspects with >= 3 of the mu {list(mus)}")
    values = np.array(list(per.values()))
    err = float(max(errs))
    return {"mean": float(values.mean()), "lo": float(values.min()) - err,
            "hi": float(values.max()) + err, "error": err, "per_aspect": per,
            "mus": [float(m) for m in mus]}
