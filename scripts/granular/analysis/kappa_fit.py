"""Fit of the measured kappa(nu) by the form of Eq. (5) with its coefficients free.

Eq. (5): kappa = kappa_E + m [ (3 nu_c / 2) (nu_c + 2 nu) / (nu_c - nu) - kappa_E ].
With the dense branch written as nu_c (c1 nu_c + c2 nu) / (nu_c - nu), the paper's
form is c1 = 3/2, c2 = 3 (i.e. a = c1 = 3/2 and b = c2 / c1 = 2), and the model
is *linear* in (c1, c2):

    kappa - (1 - m) kappa_E = m nu_c / (nu_c - nu) * (c1 nu_c + c2 nu),

so a weighted linear least-squares solve gives the unique minimum and an exact
covariance; no iterative optimiser, no starting guess, no convergence failure.
"""
from __future__ import annotations

import numpy as np

from ..closures import NU_C

PAPER_C1 = 1.5
PAPER_C2 = 3.0


def dense_branch(nu, c1=PAPER_C1, c2=PAPER_C2):
    """nu_c (c1 nu_c + c2 nu) / (nu_c - nu); the paper's (3 nu_c/2)(nu_c + 2 nu)/(nu_c - nu) at defaults."""
    nu = np.asarray(nu, float)
    return NU_C * (c1 * NU_C + c2 * nu) / (NU_C - nu)


def eq5_form(nu, c1, c2, kappa_enskog, m_interp):
    """Eq. (5)'s interpolation with dense-branch coefficients (c1, c2)."""
    ke = kappa_enskog(nu)
    m = m_interp(nu)
    return ke + m * (dense_branch(nu, c1, c2) - ke)


def fit_eq5(nu, kappa, kappa_err, kappa_enskog, m_interp):
    """Weighted least-squares fit of (c1, c2) in Eq. (5)'s form.

    Parameters
    ----------
    nu, kappa, kappa_err : array_like
        Sweep points (nominal area fraction), measured kappa(nu) and one-sigma errors.
    kappa_enskog, m_interp : callables
        The closures' Enskog conductivity and interpolation function m(nu).

    Returns
    -------
    dict: ``c1``, ``c2``, their errors and covariance, ``a`` = c1 and ``b`` = c2/c1
    with propagated errors, ``chi2_red`` (NaN with no degrees of freedom) and
    ``n``. As in ``linefit.weighted_linear_fit``, the covariance is scaled by
    chi2_red when that exceeds 1.

    Raises
    ------
    ValueError
        Fewer than 2 usable points, or points where m(nu) ~ 0 only (the dense
        coefficients are then not constrained by the data).
    """
    nu = np.asarray(nu, float)
    k = np.asarray(kappa, float)
    e = np.asarray(kappa_err, float)
    ok = np.isfinite(nu) & np.isfinite(k) & np.isfinite(e) & (e > 0) & (nu < NU_C)
    nu, k, e = nu[ok], k[ok], e[ok]
    if len(nu) < 2:
        raise ValueError(f"the free Eq. (5) fit needs >= 2 points with finite errors, got {len(nu)}")
    m = m_interp(nu)
    if np.max(m) < 1e-3:
        raise ValueError("all kappa points lie where m(nu) ~ 0: the dense coefficients are unconstrained")
    ke = kappa_enskog(nu)
    ydata = k - (1.0 - m) * ke
    pref = m * NU_C / (NU_C - nu)
    A = np.vstack([pref * NU_C, pref * nu]).T
    w = 1.0 / e**2
    AtW = A.T * w
    cov = np.linalg.inv(AtW @ A)
    c1, c2 = cov @ (AtW @ ydata)
    model = eq5_form(nu, c1, c2, kappa_enskog, m_interp)
    dof = len(nu) - 2
    chi2 = float(np.sum(((k - model) / e) ** 2))
    chi2_red = chi2 / dof if dof > 0 else np.nan
    if dof > 0 and chi2_red > 1.0:
        cov = cov * chi2_red
    c1_err, c2_err = np.sqrt(np.diag(cov))
    b = c2 / c1
    # b = c2/c1: first-order propagation with the covariance
    grad = np.array([-c2 / c1**2, 1.0 / c1])
    b_err = float(np.sqrt(grad @ cov @ grad))
    return {"c1": float(c1), "c2": float(c2), "c1_err": float(c1_err), "c2_err": float(c2_err),
            "cov_c1_c2": float(cov[0, 1]), "a": float(c1), "a_err": float(c1_err), "b": float(b),
            "b_err": b_err, "chi2": chi2, "chi2_red": float(chi2_red), "dof": int(dof), "n": int(len(nu))}


def fixed_form_residuals(nu, kappa, kappa_err, kappa_eq5):
    """Relative residuals (kappa - Eq5)/Eq5, normalised residuals, and chi^2 per point of the paper's form."""
    nu = np.asarray(nu, float)
    model = np.asarray(kappa_eq5(nu), float)
    k = np.asarray(kappa, float)
    e = np.asarray(kappa_err, float)
    rel = (k - model) / model
    pull = (k - model) / e
    ok = np.isfinite(pull)
    chi2_pp = float(np.mean(pull[ok] ** 2)) if ok.any() else np.nan
    return {"model": model, "rel_residual": rel, "pull": pull, "chi2_per_point": chi2_pp}


def fit_dense_prefactor(nu, kappa, kappa_err, kappa_enskog, m_interp):
    """Weighted least-squares fit of the dense prefactor A in Eq. (5) (the paper's A = 3/2).

    The dense branch keeps the paper's shape, A nu_c (nu_c + 2 nu) / (nu_c - nu), i.e.
    c1 = A and c2 = 2 A; only its size is fitted. The model is linear in A:

        kappa - (1 - m) kappa_E = A m nu_c (nu_c + 2 nu) / (nu_c - nu),

    so the solve is exact. The two-parameter ``fit_eq5`` is poorly conditioned
    on a sweep over nu in [0.75, 0.904] (the two dense terms differ only by the
    factor nu / nu_c, which varies by 20%); this one-parameter fit is the
    measurement of "the dense coefficient".

    Returns
    -------
    dict: ``A``, ``A_err`` (scaled by sqrt(chi2_red) when that exceeds 1), ``chi2_red``,
    ``dof`` and ``n``.

    Raises
    ------
    ValueError
        No point with a finite positive error and m(nu) > 1e-3.
    """
    nu = np.asarray(nu, float)
    k = np.asarray(kappa, float)
    e = np.asarray(kappa_err, float)
    ok = np.isfinite(nu) & np.isfinite(k) & np.isfinite(e) & (e > 0) & (nu < NU_C)
    nu, k, e = nu[ok], k[ok], e[ok]
    m = m_interp(nu) if len(nu) else np.zeros(0)
    if len(nu) == 0 or np.max(m) < 1e-3:
        raise ValueError("the dense-prefactor fit needs points with finite errors where m(nu) > 1e-3")
    basis = m * dense_branch(nu, 1.0, 2.0)
    ydata = k - (1.0 - m) * kappa_enskog(nu)
    w = 1.0 / e**2
    var = 1.0 / np.sum(w * basis**2)
    A = var * np.sum(w * basis * ydata)
    dof = len(nu) - 1
    chi2 = float(np.sum(w * (ydata - A * basis) ** 2))
    chi2_red = chi2 / dof if dof > 0 else np.nan
    scale = chi2_red if dof > 0 and chi2_red > 1.0 else 1.0
    return {"A": float(A), "A_err": float(np.sqrt(var * scale)), "chi2_red": float(chi2_red),
            "dof": int(dof), "n": int(len(nu))}
