"""What a measurement's precision costs: its error on growing prefixes, the cost law
err = A t^-alpha, the run length a target error needs, the stopping rule of a run given a
target, and the stationarity test that ends an equilibration.

The error of a stationary measurement whose blocks are longer than its correlation time falls
as t^-1/2 with its length t; a measurement still drifting, or blocks still correlated, fall
more slowly. The curves here are computed with the estimator that fills the run's own table
(``estimate(n)``: value and standard error from the first n samples), so each curve ends at
the run's own error. numpy and scipy only.
"""
from __future__ import annotations

import math

import numpy as np

from .linefit import FitWindowError, weighted_linear_fit


class PrecisionError(ValueError):
    """A precision target or a cost law that cannot be used (the message names it)."""


#: the prefixes of a run whose errors make an error-against-time curve, as fractions of its measurement
#: (the config's ``error_vs_time.fractions``, ``scripts/error_vs_time.py --fractions``)
PREFIX_FRACTIONS = (0.05, 0.08, 0.12, 0.2, 0.3, 0.5, 0.7, 1.0)


def prefix_sizes(n_total, fractions, min_samples=1):
    """Sample counts of the prefixes ``round(phi n_total)`` for each fraction ``phi`` in (0, 1],
    sorted, without repeats and without those under ``min_samples``."""
    out = set()
    for phi in fractions:
        if not 0.0 < float(phi) <= 1.0:
            raise PrecisionError(f"prefix fraction {phi}: must lie in (0, 1]")
        k = int(round(float(phi) * n_total))
        if k >= min_samples:
            out.add(k)
    return sorted(out)


def error_curve(estimate, n_total, fractions, cost_total, min_samples=1):
    """The estimate and its standard error on growing prefixes of a measurement.

    ``estimate(k)`` returns (value, standard error) from the first k samples, computed as the
    run's own output computes it; prefix k costs ``k / n_total * cost_total`` (CPU seconds of
    the measurement). Returns a list of dicts ``fraction``, ``samples``, ``cpu_seconds``,
    ``value``, ``stderr``, ``rel_err`` (prefixes that the estimator refuses, raising
    ValueError, are left out).
    """
    rows = []
    for k in prefix_sizes(n_total, fractions, min_samples):
        try:
            value, err = estimate(k)
        except ValueError:
            continue
        value, err = float(value), float(err)
        rows.append(dict(fraction=k / n_total, samples=int(k), cpu_seconds=cost_total * k / n_total,
                         value=value, stderr=err,
                         rel_err=abs(err / value) if value and math.isfinite(value) else math.nan))
    return rows


def log_error_sd(blocks):
    """Standard deviation of ln(error) for an error from ``blocks`` independent blocks:
    the sample variance of B values has relative sd sqrt(2/(B - 1)), so ln(err) has
    1/sqrt(2 (B - 1))."""
    return 1.0 / math.sqrt(2.0 * max(int(blocks) - 1, 1))


def cost_law(cost, err, blocks=None):
    """Fit err = A cost^-alpha to (cost, error) points: a straight line in log-log.

    Parameters
    ----------
    cost, err : array_like
        Positive CPU seconds and standard errors (relative or absolute: A carries the unit);
        non-finite or non-positive points are left out.
    blocks : int or array_like, optional
        Blocks behind each error: the log error's sd is ``log_error_sd(blocks)``, the fit's
        weights. Without it the points weigh equally and the errors come from their scatter.

    Returns
    -------
    dict with ``A``, ``alpha``, ``alpha_err``, ``lnA_err``, ``cov_lnA_alpha`` and ``n``.

    Failure modes: fewer than 3 usable points raise PrecisionError. Prefixes of one run are
    nested, so their errors are correlated and ``alpha_err`` is a lower bound; points from
    independent replicas, pooled, give an honest one. ``alpha`` near 1/2 means the blocks are
    long enough; well below 1/2 means the error is still dominated by a drift or by
    correlated blocks, and an extrapolation to a smaller target is optimistic.
    """
    c = np.asarray(cost, float).ravel()
    e = np.asarray(err, float).ravel()
    ok = np.isfinite(c) & np.isfinite(e) & (c > 0) & (e > 0)
    sd = None
    if blocks is not None:
        b = np.broadcast_to(np.asarray(blocks, float), c.shape)
        sd = np.array([log_error_sd(x) for x in b])[ok]
    try:
        fit = weighted_linear_fit(np.log(c[ok]), np.log(e[ok]), sd)
    except FitWindowError:
        raise PrecisionError(f"a cost law needs at least 3 points with positive cost and error, got {int(ok.sum())}") from None
    cov = fit["cov"]
    return dict(A=float(math.exp(fit["intercept"])), alpha=-fit["slope"], alpha_err=fit["slope_err"],
                lnA_err=fit["intercept_err"], cov_lnA_alpha=-float(cov[0, 1]), n=fit["n"])


def cost_for(target, law):
    """CPU seconds at which the cost law ``law`` (``cost_law``) reaches error ``target``, and the
    standard error of that time from the law's covariance (delta method on ln t = (ln A - ln target) / alpha).

    Raises PrecisionError for a non-positive target, a law that does not fall (alpha <= 0), or one
    that falls so slowly that the time is beyond any float (a short run's law fitted to noise can
    give alpha near 0).
    """
    if not (math.isfinite(target) and target > 0):
        raise PrecisionError(f"target error {target}: must be a positive number")
    A, alpha = law["A"], law["alpha"]
    if not alpha > 0:
        raise PrecisionError(f"the error does not fall with run time (alpha = {alpha:.3g}): no run length reaches a target")
    ln_t = (math.log(A) - math.log(target)) / alpha
    if ln_t > math.log(np.finfo(float).max):
        raise PrecisionError(f"the error falls too slowly (alpha = {alpha:.3g}): the target {target:g} lies beyond "
                             "any run length")
    d_lnA, d_alpha = 1.0 / alpha, -ln_t / alpha
    var = (d_lnA ** 2 * law["lnA_err"] ** 2 + d_alpha ** 2 * law["alpha_err"] ** 2
           + 2 * d_lnA * d_alpha * law["cov_lnA_alpha"])
    t = math.exp(ln_t)
    return t, t * math.sqrt(max(var, 0.0))


def length_for(target, err_now, length_now, alpha=0.5):
    """Run length that brings a measured error ``err_now`` at ``length_now`` down to ``target``,
    err ~ length^-alpha (collisions per particle, seconds, any unit of length)."""
    if not (target > 0 and err_now > 0 and length_now > 0 and alpha > 0):
        raise PrecisionError(f"length_for: target={target}, error={err_now}, length={length_now}, alpha={alpha}: "
                             "all must be positive")
    return length_now * (err_now / target) ** (1.0 / alpha)


def reached(rel_err, target):
    """The stopping rule of a run with a target relative error: stop once the validated error
    is finite and at most the target. (A run also needs its minimum number of blocks first:
    the runner checks that before it asks.)"""
    return bool(math.isfinite(rel_err) and rel_err <= target)


def drift_test(values, errors=None, z=3.0):
    """Is a series of chunk estimates stationary? A straight line through ``values`` against their
    index; the series drifts when the fitted change over the series, |slope| (k - 1), exceeds
    ``z`` times its standard error.

    ``errors`` (per value) weight the fit; the covariance is scaled up by chi^2 per degree of
    freedom when the values scatter more than their errors say (so wrong errors cannot make a
    drift significant), and without errors it comes from the scatter alone. Chunks must be
    longer than the quantity's correlation time (the test treats them as independent).

    Returns dict(stationary, drift, drift_err, t = drift / drift_err, mean, n). Fewer than
    4 values: PrecisionError (a slope from 3 points has one degree of freedom).
    """
    x = np.asarray(values, float).ravel()
    e = None if errors is None else np.asarray(errors, float).ravel()
    k = np.arange(len(x), dtype=float)
    ok = np.isfinite(x) if e is None else np.isfinite(x) & np.isfinite(e) & (e > 0)
    if ok.sum() < 4:
        raise PrecisionError(f"a drift test needs at least 4 finite chunk values, got {int(ok.sum())}")
    fit = weighted_linear_fit(k[ok], x[ok], None if e is None else e[ok])
    span = float(k[ok].max() - k[ok].min())
    drift, drift_err = fit["slope"] * span, fit["slope_err"] * span
    t = drift / drift_err if drift_err > 0 else (0.0 if drift == 0 else math.inf)
    return dict(stationary=bool(abs(t) <= z), drift=float(drift), drift_err=float(drift_err), t=float(t),
                mean=float(np.mean(x[ok])), n=int(ok.sum()))


def balance_test(residuals, z=3.0):
    """Is the mean of chunk residuals (e.g. heat in - heat out - loss, per chunk) zero within
    ``z`` standard errors of the mean? Returns dict(balanced, mean, err, t, n); fewer than
    3 values: PrecisionError."""
    r = np.asarray(residuals, float).ravel()
    r = r[np.isfinite(r)]
    if len(r) < 3:
        raise PrecisionError(f"a balance test needs at least 3 finite chunk values, got {len(r)}")
    mean = float(r.mean())
    err = float(r.std(ddof=1) / math.sqrt(len(r)))
    t = mean / err if err > 0 else (0.0 if mean == 0 else math.inf)
    return dict(balanced=bool(abs(t) <= z), mean=mean, err=err, t=float(t), n=len(r))


def stationary_since(values, min_chunks=4, z=3.0, errors=None):
    """The equilibration rule: the last half of the chunks so far (at least ``min_chunks``)
    show no drift (``drift_test``). Returns (stationary, the test's dict or None when there are
    too few chunks yet)."""
    v = list(values)
    n = len(v)
    if n < 2 * min_chunks:
        return False, None
    half = n // 2
    e = None if errors is None else list(errors)[half:]
    res = drift_test(v[half:], e, z)
    return res["stationary"], res
