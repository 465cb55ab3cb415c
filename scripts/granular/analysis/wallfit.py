"""Thermal conductivity from a conduction run: linear fits of T^1.5 near each wall.

Between the walls the heat flux is q = kappa(nu) sqrt(T) dT/dy = (2/3) kappa(nu) d(T^1.5)/dy
(SPEC: kappa(n, T) = kappa(nu) T^1/2 / d). At each wall the measured flux and the
slope of a straight line fitted to T^1.5(y) over a window next to that wall give

    kappa_wall = |q_wall| / ((2/3) |d T^1.5 / dy|_wall).

Both walls give a value; with weak inelasticity (r = 0.99999) they should agree,
and their spread is reported beside the statistical errors.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from .runio import NU_C


class FitWindowError(ValueError):
    """The fit window holds too few usable bins."""


def weighted_linear_fit(x, y, yerr=None):
    """Weighted least-squares line y = a + b x.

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
    the errors are never smaller than the scatter about the line implies.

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
    if yerr is None or np.any(yerr[ok] <= 0):
        w = np.ones_like(x)
        weighted = False
    else:
        w = 1.0 / yerr[ok] ** 2
        weighted = True
    A = np.vstack([np.ones_like(x), x]).T
    AtW = A.T * w
    cov = np.linalg.inv(AtW @ A)
    a, b = cov @ (AtW @ y)
    resid = y - (a + b * x)
    dof = max(len(x) - 2, 1)
    chi2_red = float(np.sum(w * resid**2) / dof)
    if not weighted:
        cov = cov * chi2_red  # unweighted: errors from the scatter alone
    elif chi2_red > 1.0:
        cov = cov * chi2_red
    return {"slope": float(b), "intercept": float(a),
            "slope_err": float(np.sqrt(cov[1, 1])), "intercept_err": float(np.sqrt(cov[0, 0])),
            "cov": cov, "chi2_red": chi2_red, "n": int(len(x))}


def wall_window(y, height, wall, window, skip):
    """Boolean mask of bins used for the fit at ``wall`` ('bottom' or 'top').

    ``window`` is the width of the fit region as a fraction of the height;
    ``skip`` (in diameters) excludes the layer right at the wall, where the
    wall's layering and temperature jump bend the profile.
    """
    if not 0.0 < window <= 0.5:
        raise ValueError(f"kappa fit window must be in (0, 0.5] of the height, got {window}")
    if skip < 0:
        raise ValueError(f"kappa fit skip must be >= 0 diameters, got {skip}")
    y = np.asarray(y, float)
    width = window * height
    if wall == "bottom":
        return (y >= skip) & (y <= skip + width)
    if wall == "top":
        return (y <= height - skip) & (y >= height - skip - width)
    raise ValueError(f"wall must be 'bottom' or 'top', got {wall!r}")


def kappa_from_flux(flux, flux_err, slope, slope_err):
    """kappa = |q| / ((2/3)|s|) and its error (relative errors added in quadrature).

    The flux (from the wall's energy time series) and the slope (from the
    profile) come from different observables; their covariance is neglected.
    """
    kappa = abs(flux) / (2.0 / 3.0 * abs(slope))
    rel = np.hypot(flux_err / flux if flux else np.inf, slope_err / slope if slope else np.inf)
    return float(kappa), float(kappa * rel)


def dissipation_profile(T15, r, heat_loss_rescaled):
    """Energy lost in collisions per unit area and time, D(y) = (1 - r) I(nu) T^1.5 (Eq. 4's form).

    ``heat_loss_rescaled`` is I / ((1 - r) T^1.5) at the run's area fraction (closures, checked
    against the cooling runs to 0.3%). Empty bins (NaN T^1.5) lose nothing.
    """
    return (1.0 - r) * heat_loss_rescaled * np.nan_to_num(np.asarray(T15, float), nan=0.0)


def flux_at(y, D, flux_bottom, y_eval):
    """Heat flux at height ``y_eval`` from the bottom wall's flux minus what dissipates below:
    q(y) = q_bottom - int_0^y D dy' (D on bins centred at ``y``, uniform width)."""
    y = np.asarray(y, float)
    dy = float(np.median(np.diff(y)))
    cum = np.concatenate([[0.0], np.cumsum(D * dy)])
    edges = np.concatenate([[y[0] - dy / 2], y + dy / 2])
    return flux_bottom - float(np.interp(y_eval, edges, cum))


def fit_run(y, T15, T15_err, n, height, flux_bottom, flux_bottom_err, flux_top, flux_top_err,
            window=0.25, skip=2.0, dissipation=None):
    """Both wall fits of one run; returns a flat dict of results (see ``kappa_wall_fits``).

    With ``dissipation`` (D(y) on the bins, see ``dissipation_profile``) each wall's flux is carried
    to the centre of its fit window, where a straight line's slope is the profile's slope (exactly
    for a quadratic profile): q(y_c) = q_bottom - int_0^y_c D. At r = 0.99999 and H = 190 d a
    third of the heat is lost in the bulk, so the wall's own flux overstates kappa at the hot
    wall and understates it at the cold one. Without it the wall's flux is used (R << 1).
    """
    out = {}
    total_loss = None
    if dissipation is not None:
        D = np.asarray(dissipation, float)
        total_loss = float(np.sum(D) * np.median(np.diff(np.asarray(y, float))))
        out["bulk_loss"] = total_loss
        # energy balance: in - out = lost in collisions (a check of the flux and of D)
        out["energy_balance"] = (abs(flux_bottom) - abs(flux_top)) / total_loss if total_loss > 0 else np.nan
    for wall, flux, flux_err in (("bottom", flux_bottom, flux_bottom_err), ("top", flux_top, flux_top_err)):
        mask = wall_window(y, height, wall, window, skip)
        try:
            fit = weighted_linear_fit(np.asarray(y)[mask], np.asarray(T15)[mask], np.asarray(T15_err)[mask])
        except FitWindowError as exc:
            raise FitWindowError(f"{wall} wall: {exc} in window={window} H, skip={skip} d "
                                 f"(height {height:.3g}, {len(y)} bins); widen kappa_fit.window") from None
        if dissipation is not None:
            yc = float(np.mean(np.asarray(y)[mask]))
            q_c = flux_at(y, D, abs(flux_bottom), yc)
            out[f"flux_correction_{wall}"] = q_c / abs(flux) - 1
            flux = np.sign(flux) * q_c
        kappa, kappa_err = kappa_from_flux(flux, flux_err, fit["slope"], fit["slope_err"])
        nwin = np.asarray(n)[mask]
        out.update({
            f"slope_{wall}": fit["slope"], f"slope_{wall}_err": fit["slope_err"],
            f"intercept_{wall}": fit["intercept"], f"intercept_{wall}_err": fit["intercept_err"],
            f"chi2_red_{wall}": fit["chi2_red"], f"nbins_{wall}": fit["n"],
            f"y0_{wall}": float(np.nanmin(np.asarray(y)[mask])), f"y1_{wall}": float(np.nanmax(np.asarray(y)[mask])),
            f"kappa_{wall}": kappa, f"kappa_{wall}_err": kappa_err,
            f"nu_{wall}": float(np.nanmean(nwin) * np.pi / 4.0),
            f"flux_{wall}": float(flux), f"flux_{wall}_err": float(flux_err),
        })
    # heat must run down the gradient at both walls: flux into the gas where T^1.5 falls away from the wall
    out["sign_ok"] = bool(flux_bottom * out["slope_bottom"] < 0 and flux_top * out["slope_top"] > 0)
    kb, kt = out["kappa_bottom"], out["kappa_top"]
    eb, et = out["kappa_bottom_err"], out["kappa_top_err"]
    out["kappa"] = 0.5 * (kb + kt)
    out["kappa_err"] = 0.5 * float(np.hypot(eb, et))
    out["kappa_spread"] = abs(kb - kt) / out["kappa"] if out["kappa"] else np.nan
    return out


_UNITS = {
    "slope": ("d^-1 T_ref^1.5", "slope of T^1.5 in the fit window"),
    "intercept": ("T_ref^1.5", "intercept of the T^1.5 fit at y = 0"),
    "chi2_red": ("1", "reduced chi^2 of the T^1.5 fit"),
    "nbins": ("1", "bins in the fit window"),
    "y0": ("d", "lower end of the fit window (bin centres)"),
    "y1": ("d", "upper end of the fit window (bin centres)"),
    "kappa": ("1", "rescaled thermal conductivity kappa(nu) = kappa d / T^1/2"),
    "nu": ("1", "area fraction in the fit window"),
    "flux": ("T_ref^1.5 / d^2", "heat flux given to the gas by the wall"),
}


def kappa_wall_fits(ds, window=0.25, skip=2.0, heat_loss_rescaled=None):
    """Wall fits for every run of a collected conduction dataset.

    Returns a dataset on ``run`` (same coords as ``ds``) with, per wall
    (``bottom``, ``top``): slope and intercept of T^1.5(y) with errors, window
    ends, reduced chi^2, area fraction in the window, the wall's flux and
    ``kappa_<wall>`` with ``_err``; and ``kappa`` (mean of the walls) with
    ``kappa_err``, ``kappa_spread`` = |k_bottom - k_top| / kappa and ``sign_ok``.
    With ``heat_loss_rescaled`` (closures.heat_loss_rescaled) the fluxes are carried to the fit
    windows' centres through the bulk's dissipation (``fit_run``); the dataset needs ``r`` and ``nu_bulk``.
    """
    rows = []
    for i in range(ds.sizes["run"]):
        d = ds.isel(run=i)
        ok = np.isfinite(d["y"].values)
        height = float(d["Ly"].values)
        D = None
        if heat_loss_rescaled is not None and "r" in d and "nu_bulk" in d:
            D = dissipation_profile(d["T15"].values[ok], float(d["r"]), heat_loss_rescaled(float(d["nu_bulk"])))
        rows.append(fit_run(d["y"].values[ok], d["T15"].values[ok], d["T15_err"].values[ok],
                            d["n"].values[ok], height,
                            float(d["heat_flux_bottom"]), float(d.get("heat_flux_bottom_err", np.nan)),
                            float(d["heat_flux_top"]), float(d.get("heat_flux_top_err", np.nan)),
                            window=window, skip=skip, dissipation=D))
    out = xr.Dataset(coords={k: ds.coords[k] for k in ds.coords if ds.coords[k].dims == ("run",)})
    for key in rows[0]:
        vals = np.array([r[key] for r in rows])
        base = key.replace("_err", "")
        stem = base.rsplit("_", 1)[0] if base.endswith(("_bottom", "_top")) else base
        units, long_name = _UNITS.get(stem, ("1", key.replace("_", " ")))
        if key.endswith("_err"):
            long_name = "standard error of " + long_name
        if base.endswith(("_bottom", "_top")):
            long_name += f" ({base.rsplit('_', 1)[1]} wall)"
        if key == "kappa_spread":
            units, long_name = "1", "|kappa_bottom - kappa_top| / kappa"
        if key == "sign_ok":
            vals = vals.astype("i1")
            units, long_name = "1", "1 if both fluxes run down the fitted gradients"
        out[key] = ("run", vals, {"units": units, "long_name": long_name})
    for name in ("kappa", "kappa_err", "kappa_bottom", "kappa_top"):
        if name in ds:  # the engine's own estimate, kept for comparison
            out[f"engine_{name}"] = ("run", ds[name].values,
                                     {"units": "1", "long_name": f"{name} as computed by the engine"})
    for name in ("density_contrast", "cpu_seconds", "collisions", "Ly", "T_jump_bottom", "T_jump_top"):
        if name in ds:
            out[name] = ds[name].copy()
    out["nu_c_minus_nu"] = ("run", NU_C - ds["nu"].values, {"units": "1", "long_name": "nu_c - nu"})
    out.attrs.update({"title": "kappa from linear fits of T^1.5 near each wall",
                      "fit_window_fraction_of_height": float(window), "fit_skip_diameters": float(skip),
                      "formula": "kappa = |q_wall| / ((2/3) |d T^1.5/dy|) at each wall"})
    return out
