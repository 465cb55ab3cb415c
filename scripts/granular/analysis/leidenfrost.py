"""Summaries of Leidenfrost profiles for the comparison of MD with hydrodynamics.

The full profiles are compared in Figs. 5 and 7; the table needs a few numbers
with error bars: the centre-of-mass height of the density profile (where the
cluster floats), the peak area fraction and the height of the peak.
"""
from __future__ import annotations

import numpy as np

from ..closures import NU_C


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
    dict with ``com``, ``nu_peak``, ``y_peak`` and their ``_err`` (NaN without errors).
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


def hydro_parameters(H, r, g, T_b, nu_mean):
    """(R, F, f) of a run: R = (1 - r) H^2, F = g H / T_b, f = nu_mean / nu_c (d = m = 1)."""
    return {"R": (1.0 - r) * H**2, "F": g * H / T_b, "f": nu_mean / NU_C}


def box_for_case(R, f, r, N):
    """Box of a Leidenfrost case keeping the paper's R and f at any N.

    H follows from R = (1 - r) H^2 and the mean area fraction from f; the width
    L = N (pi/4) / (nu H) then absorbs a smaller N (a narrower column), so (R, F, f)
    stay the paper's. Returns dict with H, L, nu, aspect = H / L.
    """
    if not 0 < r < 1:
        raise ValueError(f"Leidenfrost restitution r must be in (0, 1), got {r}")
    if not 0 < f < 1:
        raise ValueError(f"Leidenfrost f = nu_mean/nu_c must be in (0, 1), got {f}")
    H = np.sqrt(R / (1.0 - r))
    nu = f * NU_C
    L = N * np.pi / 4.0 / (nu * H)
    return {"H": float(H), "L": float(L), "nu": float(nu), "aspect": float(H / L)}
