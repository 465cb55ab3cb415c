"""Least-squares straight lines: the one line fit of the scenes and the analysis.

Both functions solve the same weighted problem with the same centred sums (x and y about
their weighted means, which keeps the slope accurate when the abscissae are far from 0, as
heights in a tall box are): :func:`line` is the plain unweighted line, :func:`line_fit` returns the line alone (the kappa estimator's
inner loop, called once per jackknife subsample), :func:`weighted_linear_fit` adds the
standard errors, covariance and chi-squared.
"""
from __future__ import annotations

import numpy as np


class FitWindowError(ValueError):
    """The fit window holds too few usable bins."""


def _centred_line(x, t, w):
    """(intercept, slope, weighted mean of x, sum w (x - xm)^2) of the weighted line through (x, t)."""
    xm, tm = np.average(x, weights=w), np.average(t, weights=w)
    sxx = np.sum(w * (x - xm) ** 2)
    slope = float(np.sum(w * (x - xm) * (t - tm)) / sxx)
    return float(tm - slope * xm), slope, float(xm), float(sxx)


def line_fit(y, T15, mask, weights=None, min_bins=3):
    """Least-squares line through T^1.5 over ``mask``: (intercept, slope, weighted centre of the bins).

    ``weights``: per bin, e.g. 1 / variance of the bin's T^1.5; None = unweighted. Bins with a
    non-finite value or weight, or a weight <= 0, are left out; fewer than ``min_bins`` (at least
    2) usable bins raise FitWindowError.
    """
    y = np.asarray(y, float)
    T15 = np.asarray(T15, float)
    mask = np.asarray(mask, bool) & np.isfinite(T15)
    w = np.ones_like(y) if weights is None else np.asarray(weights, float)
    mask &= np.isfinite(w) & (w > 0)
    if mask.sum() < max(min_bins, 2):
        raise FitWindowError(f"a linear fit needs at least {max(min_bins, 2)} finite bins, got {int(mask.sum())}")
    a, b, xm, _ = _centred_line(y[mask], T15[mask], w[mask])
    return a, b, xm


def line(x, y):
    """Unweighted least-squares line through (x, y): (intercept, slope)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    a, b, _, _ = _centred_line(x, y, np.ones_like(x))
    return a, b


def weighted_linear_fit(x, y, yerr=None):
    """Weighted least-squares line y = a + b x with errors.

    Parameters
    ----------
    x, y : array_like
        Abscissae and data (finite values only are used).
    yerr : array_like, optional
        One-sigma errors of ``y``; zero or missing errors fall back to an
        unweighted fit.

    Returns
    -------
    dict with ``slope``, ``intercept``, their one-sigma errors, ``cov`` (2x2),
    ``chi2_red`` and ``n``. When chi2_red > 1 the covariance is scaled by it
    (the bin errors underestimate the scatter, e.g. from correlated bins), so
    the errors are never smaller than the scatter about the line implies;
    unweighted, the errors come from the scatter alone.

    Raises
    ------
    FitWindowError
        Fewer than 3 finite points (a line through 2 points has no error).
    """
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    if yerr is not None:
        yerr = np.asarray(yerr, float)
        ok &= np.isfinite(yerr)
    if ok.sum() < 3:
        raise FitWindowError(f"a linear fit needs at least 3 finite points, got {int(ok.sum())}")
    x, y = x[ok], y[ok]
    weighted = yerr is not None and not np.any(yerr[ok] <= 0)
    w = 1.0 / yerr[ok] ** 2 if weighted else np.ones_like(x)
    a, b, xm, sxx = _centred_line(x, y, w)
    # covariance of (a, b) = (A^T W A)^-1 written with the centred sums
    cov = np.array([[1.0 / np.sum(w) + xm * xm / sxx, -xm / sxx], [-xm / sxx, 1.0 / sxx]])
    resid = y - (a + b * x)
    dof = max(len(x) - 2, 1)
    chi2_red = float(np.sum(w * resid**2) / dof)
    if not weighted or chi2_red > 1.0:
        cov = cov * chi2_red
    return {"slope": b, "intercept": a,
            "slope_err": float(np.sqrt(cov[1, 1])), "intercept_err": float(np.sqrt(cov[0, 0])),
            "cov": cov, "chi2_red": chi2_red, "n": int(len(x))}
