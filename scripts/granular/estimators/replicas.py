"""Replicas (seeds) of one sweep point: combined into one value with an error bar, and their
scatter tested against the errors the runs claim (the one home of both for the analysis, the
validation report and the kappa replicas study, studies/kappa_replicas.md; numpy and scipy only)."""
from __future__ import annotations

import numpy as np


def _finite(values, errors):
    """The replicas with a finite value, as float arrays (values, errors)."""
    v = np.asarray(values, float)
    e = np.asarray(errors, float)
    ok = np.isfinite(v)
    return v[ok], e[ok]


def combine(values, errors):
    """Inverse-variance mean of replicas and its standard error.

    Returns (mean, err, n). With one replica this is the replica's own value and
    block-average error. With several, the error is the larger of the
    inverse-variance error and the replicas' standard error of the mean, so an
    underestimated block error (correlated blocks) cannot shrink the bar.
    Replicas without a finite positive error enter with equal weights.
    """
    v, e = _finite(values, errors)
    n = len(v)
    if n == 0:
        return np.nan, np.nan, 0
    if n == 1:
        return float(v[0]), float(e[0]), 1
    if np.all(np.isfinite(e) & (e > 0)):
        w = 1.0 / e**2
        mean = float(np.sum(w * v) / np.sum(w))
        err_iv = float(np.sqrt(1.0 / np.sum(w)))
    else:
        mean, err_iv = float(np.mean(v)), 0.0
    err_sc = float(np.std(v, ddof=1) / np.sqrt(n))
    return mean, max(err_iv, err_sc), n


def chi2_ratio_interval(n, level=0.95):
    """Central ``level`` interval of (sample std / true std) for n values: ratio^2 (n - 1) ~ chi2(n - 1)."""
    from scipy.stats import chi2

    a = (1 - level) / 2
    return float(np.sqrt(chi2.ppf(a, n - 1) / (n - 1))), float(np.sqrt(chi2.ppf(1 - a, n - 1) / (n - 1)))


def scatter_summary(values, claimed_errors, average="mean"):
    """Mean of independent replicas, its error from their scatter, and a check of the claimed errors.

    Replicas with a non-finite value are left out (their claimed error too); non-finite claimed
    errors are left out of the claimed average. Returns dict(mean, err = scatter / sqrt(n), n,
    scatter (sample std, ddof 1), claimed, ratio = scatter / claimed). ``claimed`` averages the
    per-run errors: ``"mean"`` (the replica check of the validation report) or ``"rms"`` (the
    Helfand points, whose per-run errors vary more from seed to seed). The ratio is ~1 when the
    claimed errors are right; with n replicas its 95% interval is ``chi2_ratio_interval(n)``
    (relative spread about 1 / sqrt(2 (n - 1))). One replica: its value, its claimed error as
    ``err``, NaN scatter and ratio; none: NaN everywhere.
    """
    if average not in ("mean", "rms"):
        raise ValueError(f"average={average!r}: 'mean' or 'rms'")
    v, e = _finite(values, claimed_errors)
    n = len(v)
    if n == 0:
        return dict(mean=np.nan, err=np.nan, n=0, scatter=np.nan, claimed=np.nan, ratio=np.nan)
    mean = float(v.mean())
    if n < 2:
        return dict(mean=mean, err=float(e[0]) if len(e) else np.nan, n=1, scatter=np.nan,
                    claimed=float(e[0]) if len(e) else np.nan, ratio=np.nan)
    scatter = float(v.std(ddof=1))
    if not np.any(np.isfinite(e)):
        claimed = np.nan
    elif average == "rms":
        claimed = float(np.sqrt(np.nanmean(e**2)))
    else:
        claimed = float(np.nanmean(e))
    return dict(mean=mean, err=scatter / np.sqrt(n), n=n, scatter=scatter, claimed=claimed,
                ratio=scatter / claimed if claimed and np.isfinite(claimed) else np.nan)
