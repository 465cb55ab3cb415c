"""The thermal-wall kappa estimator: one function, used by the conduction scene, Figs. 3-4,
the kappa tables, ``scripts/fit_kappa.py`` and the validation report (numpy only; the
collected datasets' side is ``granular.analysis.wallfit``).

Between the walls the upward heat flux is q = -kappa(n, T) dT/dy with kappa(n, T) =
kappa(nu) T^1/2 / d, so q(y) = -(2/3) kappa(nu) d(T^1.5)/dy (lengths in d). Each wall gives
one value (``wall_kappa``):

1. the wall's flux: the slope of the cumulative energy the wall gives to the gas against time,
   per unit wall length, per block (the scene records it);
2. carried to the centre of that wall's fit window through the bulk's collisional loss
   D(y) = (1 - r) I(nu_bulk) T^1.5(y) (Eq. 4's form): q(y_c) = q_bottom - int_0^y_c D at the
   bottom, q(y_c) = |q_top| + int_y_c^H D at the top. A straight line's slope over a window
   is the profile's slope at the window's centre (exactly for a parabola), so flux and slope
   refer to the same height;
3. divided by (2/3) |d(T^1.5)/dy|, the slope of a least-squares line through the block-mean
   T^1.5(y) in a window of ``window`` H next to the wall, the first ``skip`` diameters (wall
   layers and temperature jump) left out; each bin weighted by 1 / (block variance of its
   T^1.5), which cuts the replicas' scatter of kappa by 10% (hot wall) and 25% (cold wall)
   against an unweighted line (docs/validation.md).

Errors: delete-one jackknife over the run's blocks (each block's T^1.5 profile and fluxes
together, so the covariance of flux and slope and the nonlinearity of the ratio are included);
docs/validation.md checks them against the scatter of independent replicas.
"""
from __future__ import annotations

import numpy as np

from .blocks import jackknife_error
from .linefit import FitWindowError, line_fit

#: the fit window's default width, a fraction of the box height H next to each wall (the conduction
#: scene's ``fit_window``, the config's ``kappa_fit.window``, ``fit_kappa.py --window``) ...
FIT_WINDOW = 0.25
#: ... and the diameters next to each wall left out of it (the wall layers and the temperature jump)
FIT_SKIP = 2.0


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


def dissipation_profile(T15, r, heat_loss_rescaled):
    """Energy lost in collisions per unit area and time, D(y) = (1 - r) I(nu) T^1.5 (Eq. 4's form).

    ``heat_loss_rescaled`` is I / ((1 - r) T^1.5) at the run's area fraction (closures, checked
    against the cooling runs to 0.3%). Empty bins (NaN T^1.5) lose nothing.
    """
    return (1.0 - r) * heat_loss_rescaled * np.nan_to_num(np.asarray(T15, float), nan=0.0)


def cumulative_loss(y, D):
    """(edges, int_0^edge D dy') for D on bins centred at ``y`` of uniform width; linear inside a bin."""
    y = np.asarray(y, float)
    dy = float(np.median(np.diff(y)))
    cum = np.concatenate([[0.0], np.cumsum(np.asarray(D, float) * dy)])
    return np.concatenate([[y[0] - dy / 2], y + dy / 2]), cum


def upward_flux(y, D, flux_bottom, flux_top, wall, y_eval, cumulative=None):
    """Upward heat flux at ``y_eval`` from one wall's own measured flux and the bulk loss:
    bottom: |q_bottom| - int_0^y D; top: |q_top| + int_y^H D (energy the gas gives the wall).
    ``cumulative``: ``cumulative_loss(y, D)`` when already at hand."""
    edges, cum = cumulative if cumulative is not None else cumulative_loss(y, D)
    below = float(np.interp(y_eval, edges, cum))
    if wall == "bottom":
        return abs(flux_bottom) - below
    return abs(flux_top) + float(cum[-1]) - below


def window_line(y, T15, height, wall, window, skip, weights=None):
    """``line_fit`` in ``wall``'s window: (intercept, slope, y_centre, mask)."""
    mask = wall_window(y, height, wall, window, skip) & np.isfinite(np.asarray(T15, float))
    try:
        a, b, yc = line_fit(y, T15, mask, weights)
    except FitWindowError as exc:
        raise FitWindowError(f"{wall} wall: {exc} in window={window} H, skip={skip} d "
                             f"(height {height:.3g}, {len(y)} bins); widen the fit window (the analysis's kappa_fit.window, "
                             "a run's --fit-window) or use narrower bins") from None
    return a, b, yc, mask


def loss_rate(r, nu_bulk):
    """(1 - r) I(nu_bulk): the bulk loss is D(y) = loss_rate T^1.5(y) (Eq. 4)."""
    from .. import closures

    return (1.0 - float(r)) * float(closures.heat_loss_rescaled(float(nu_bulk)))


def kappa_from_flux(q, slope):
    """kappa = q / ((2/3) |d(T^1.5)/dy|): the heat flux q = -kappa(nu) T^1/2 dT/dy at the height where
    the slope of T^1.5 is taken (lengths in d). NaN for a flat profile (slope 0)."""
    return q / (2.0 / 3.0 * abs(slope)) if slope else np.nan


def kappa_point(y, T15, flux_bottom, flux_top, height, loss_rate, window=FIT_WINDOW, skip=FIT_SKIP, weights=None):
    """Both walls' kappa from one mean profile and one pair of fluxes (no errors), see the module doc.

    ``loss_rate`` = (1 - r) I(nu_bulk): D(y) = loss_rate T^1.5(y). Returns a flat dict.
    """
    D = loss_rate * np.nan_to_num(np.asarray(T15, float), nan=0.0)
    cumulative = cumulative_loss(y, D)
    total = float(cumulative[1][-1])
    out = {"bulk_loss": total,
           # energy balance: in - out = lost in collisions (a check of the fluxes and of Eq. 4's D)
           "energy_balance": (abs(flux_bottom) - abs(flux_top)) / total if total > 0 else np.nan}
    for wall, flux in (("bottom", flux_bottom), ("top", flux_top)):
        a, b, yc, mask = window_line(y, T15, height, wall, window, skip, weights)
        q_c = upward_flux(y, D, flux_bottom, flux_top, wall, yc, cumulative)
        out.update({f"slope_{wall}": b, f"intercept_{wall}": a, f"y_centre_{wall}": yc,
                    f"y0_{wall}": float(np.min(np.asarray(y)[mask])), f"y1_{wall}": float(np.max(np.asarray(y)[mask])),
                    f"flux_{wall}": float(flux), f"flux_centre_{wall}": q_c,
                    f"flux_correction_{wall}": q_c / abs(flux) - 1 if flux else np.nan,
                    f"kappa_{wall}": kappa_from_flux(q_c, b),
                    f"nbins_{wall}": int(mask.sum())})
    # heat must run down the gradient at both walls: into the gas at the bottom, out at the top,
    # T^1.5 falling upwards in both windows
    out["sign_ok"] = bool(flux_bottom > 0 and flux_top < 0 and out["slope_bottom"] < 0 and out["slope_top"] < 0)
    kb, kt = out["kappa_bottom"], out["kappa_top"]
    out["kappa"] = 0.5 * (kb + kt)
    out["kappa_asymmetry"] = kt / kb
    out["kappa_spread"] = abs(kb - kt) / out["kappa"] if out["kappa"] else np.nan
    return out


#: quantities of ``kappa_point`` that get a jackknife error
_WITH_ERRORS = ("kappa_bottom", "kappa_top", "kappa", "kappa_asymmetry", "slope_bottom", "slope_top",
                "intercept_bottom", "intercept_top", "flux_bottom", "flux_top", "flux_centre_bottom",
                "flux_centre_top", "energy_balance")


def wall_kappa(y, block_T15, block_flux_bottom, block_flux_top, height, r, nu_bulk, window=FIT_WINDOW, skip=FIT_SKIP,
               n=None, groups=None, weighted=True):
    """THE thermal-wall kappa estimator (module doc): kappa at each wall, their mean and ratio, with
    delete-one jackknife errors over the run's blocks.

    Parameters
    ----------
    y : (nbins,) bin centres (d).
    block_T15 : (nblocks, nbins) T^1.5 per block; the profile is the block mean (NaN bins skipped).
    block_flux_bottom, block_flux_top : (nblocks,) energy per unit time and wall length given to the
        gas by each wall in each block (signed: bottom > 0, top < 0).
    height : box height H (d).  r : restitution coefficient.  nu_bulk : bulk area fraction (Eq. 4's I).
    window, skip : fit window (fraction of H) and the diameters next to each wall left out.
    n : optional (nbins,) number density, for the area fraction in each window.
    groups : jackknife over this many contiguous groups of blocks (default: every block its own);
        fewer, longer groups test whether the blocks are independent (a blocking analysis).
    weighted : weight the bins by 1 / (block variance of T^1.5) (default; recomputed in each jackknife subsample).

    Returns a flat dict: ``kappa_<wall>``, ``kappa`` (mean of the walls), ``kappa_asymmetry``
    (top / bottom), slopes, intercepts, window ends and centres, fluxes at the wall and at the
    window centre, ``flux_correction_<wall>``, ``energy_balance``, ``bulk_loss``, ``sign_ok``,
    ``kappa_spread``, ``n_blocks``, each of ``_WITH_ERRORS`` with ``_err``.
    """
    y = np.asarray(y, float)
    T = np.atleast_2d(np.asarray(block_T15, float))
    qb = np.asarray(block_flux_bottom, float).ravel()
    qt = np.asarray(block_flux_top, float).ravel()
    keep = np.isfinite(qb) & np.isfinite(qt) & np.any(np.isfinite(T), axis=1)  # padded blocks are NaN
    T, qb, qt = T[keep], qb[keep], qt[keep]
    nb = len(qb)
    if T.shape != (nb, len(y)):
        raise ValueError(f"block_T15 has shape {T.shape}, expected ({nb}, {len(y)}) blocks x bins")
    if nb < 2:
        raise ValueError(f"kappa needs at least 2 blocks for its error, got {nb}")
    rate = loss_rate(r, nu_bulk)
    noiseless = np.any(np.nanvar(T, axis=0) == 0)  # identical blocks somewhere: fit unweighted

    def estimate(sel):
        weights = None
        with np.errstate(invalid="ignore", divide="ignore"):  # a bin empty in every selected block stays NaN
            prof = np.nanmean(T[sel], axis=0)
            if weighted and not noiseless:
                # 1 / (block variance of the bin's T^1.5) from the same blocks: the jackknife sees the
                # weights' own noise (NaN for a bin seen by one block: left out)
                weights = 1.0 / np.nanvar(T[sel], axis=0, ddof=1)
        return kappa_point(y, prof, qb[sel].mean(), qt[sel].mean(), height, rate, window, skip, weights)

    out = estimate(np.ones(nb, bool))
    ng = nb if groups is None else int(groups)
    if not 2 <= ng <= nb:
        raise ValueError(f"groups={groups}: between 2 and the number of blocks ({nb})")
    label = np.minimum((np.arange(nb) * ng) // nb, ng - 1)  # contiguous, near-equal groups
    loo = [estimate(label != j) for j in range(ng)]
    for key in _WITH_ERRORS:
        out[f"{key}_err"] = jackknife_error([e[key] for e in loo])
    out["n_blocks"] = nb
    out["jackknife_groups"] = ng
    if n is not None:
        n = np.asarray(n, float)
        for wall in ("bottom", "top"):
            m = wall_window(y, height, wall, window, skip)
            out[f"nu_{wall}"] = float(np.nanmean(n[m]) * np.pi / 4.0)
    return out
