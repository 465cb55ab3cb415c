"""Where the levitating cluster is in an area-fraction profile: the one home of the summaries
shared by the MD analysis, the validation report and the hydrodynamic solver.

The cluster is the density peak; its edges are the heights below and above the peak where the
area fraction falls to half its peak value (linear between samples), its position the centre of
mass of the profile. The same definitions serve MD bins and solver meshes, so that the MD and
hydrodynamic numbers compared in the tables and the validation report mean the same thing.
"""
from __future__ import annotations

import math

import numpy as np


def level_crossing(y, nu, level, a, b):
    """Height where nu = ``level`` on the straight line from sample ``a`` (nu >= level) to ``b`` (nu < level)."""
    return float(y[a] + (level - nu[a]) * (y[b] - y[a]) / (nu[b] - nu[a]))


def half_maximum_heights(y, nu, k):
    """(y_bottom, y_top): the heights below and above the peak sample ``k`` where ``nu`` first falls
    below half of nu[k], linear between the samples on either side; NaN where it never does (a
    cluster touching the wall or the lid). ``y`` increasing, no NaN."""
    half = 0.5 * nu[k]
    above = np.nonzero(nu[k:] < half)[0]
    y_top = level_crossing(y, nu, half, k + int(above[0]) - 1, k + int(above[0])) if len(above) else math.nan
    below = np.nonzero(nu[:k + 1] < half)[0]
    y_bottom = level_crossing(y, nu, half, int(below[-1]) + 1, int(below[-1])) if len(below) else math.nan
    return y_bottom, y_top


def top_or_lid(y_top):
    """The cluster's top in units of H, 1 where the dense phase touches the lid (the profile never
    falls to half its peak above the peak, ``half_maximum_heights`` gives NaN): the convention of
    the solver's ``y_cluster_top`` and of the Leidenfrost sweep's MD and hydrodynamic points."""
    return 1.0 if not np.isfinite(y_top) else float(y_top)


def cluster_summary(y, nu, T):
    """Peak area fraction and its height, the half-maximum heights and the temperature at the peak
    and its minimum.

    ``y`` in units of H, ``T`` in units of T_b; non-finite heights or area fractions are dropped.
    Returns a dict (nu_max, y_max, y_top, y_bottom, T_at_max, T_min); ``y_top`` is NaN when nu
    never falls to half the peak above it (cluster touching the lid), ``y_bottom`` likewise below.
    """
    y, nu, T = (np.asarray(a, float) for a in (y, nu, T))
    ok = np.isfinite(y) & np.isfinite(nu)
    y, nu, T = y[ok], nu[ok], T[ok]
    k = int(np.argmax(nu))
    y_bottom, y_top = half_maximum_heights(y, nu, k)
    Tf = np.where(np.isfinite(T), T, np.inf)
    return {"nu_max": float(nu[k]), "y_max": float(y[k]), "y_top": y_top, "y_bottom": y_bottom,
            "T_at_max": float(T[k]), "T_min": float(np.min(Tf))}


def profile_summary(y, nu, nu_err=None):
    """Centre of mass, peak area fraction and its height of an area-fraction profile.

    Parameters
    ----------
    y : array_like
        Heights in units of H (bin centres for MD, any increasing grid for the solver).
    nu : array_like
        Area fraction at ``y``.
    nu_err : array_like, optional
        One-sigma errors; bins are treated as independent for the centre-of-mass error.

    Returns
    -------
    dict with ``com``, ``nu_peak``, ``y_peak`` and their ``_err`` (NaN without errors; the peak
    height's error is half the local cell width).

    Raises
    ------
    ValueError
        Fewer than 2 finite points.
    """
    y = np.asarray(y, float)
    nu = np.asarray(nu, float)
    ok = np.isfinite(y) & np.isfinite(nu)
    y, nu = y[ok], nu[ok]
    if len(y) < 2:
        raise ValueError("a profile summary needs at least 2 finite points")
    w = np.gradient(y)  # cell widths: exact for uniform MD bins, trapezoid-like for solver grids
    mass = np.sum(nu * w)
    com = float(np.sum(y * nu * w) / mass)
    k = int(np.argmax(nu))
    out = {"com": com, "nu_peak": float(nu[k]), "y_peak": float(y[k]),
           "com_err": np.nan, "nu_peak_err": np.nan, "y_peak_err": float(0.5 * w[k])}
    if nu_err is not None:
        e = np.asarray(nu_err, float)[ok]
        out["com_err"] = float(np.sqrt(np.nansum(((y - com) * w / mass) ** 2 * e**2)))
        out["nu_peak_err"] = float(e[k])
    return out
