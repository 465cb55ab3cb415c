"""Thermal conductivity and shear viscosity from Einstein-Helfand moments (equilibrium, periodic box).

The moment G_a(t) (a = x, y) is the time integral of the energy current since the
start; in equilibrium

    kappa = lim_{tau -> inf} <[G_a(t + tau) - G_a(t)]^2> / (2 A T^2 tau)

(k_B = m = d = 1, A the box area, T the kinetic energy per particle). The same analysis gives
the shear viscosity from the time integrals of the two traceless components of the momentum
flux (xy, and (xx - yy)/2): eta = lim <[G(t + tau) - G(t)]^2> / (2 A T tau) (``coefficient="eta"``). The mean-squared
increment MSD(tau) is averaged over every time origin and both axes. At short lags the
increments are correlated (the moment moves ballistically for a few collision times),
so MSD(tau) / (2 A T^2 tau) approaches kappa only as kappa (1 - tau0 / tau); the
estimator here fits the straight line MSD = 2 A T^2 kappa (tau - tau0) in a lag window
where MSD is linear, which removes the 1 / tau approach. The local slope
dMSD/dtau / (2 A T^2) is the running Green-Kubo integral of the current's
autocorrelation: in 2D its kinetic part grows like ln tau (the long-time tail) until
the periodic box cuts the tail off.

The moment splits into a kinetic part (sum_k v_k e_k dt) and a collisional part
(the energy transferred across the contact at each collision); MSD(total) =
MSD(kin) + MSD(col) + 2 <dG_kin dG_col>, so kappa = kappa_kin + kappa_col + kappa_cross
with every term from the same fit. All functions are pure numpy.
"""
from __future__ import annotations

import numpy as np

from .linefit import line
from .replicas import scatter_summary

#: the parts of the moment: G = kinetic + collisional; "cross" is twice their covariance
PARTS = ("total", "kinetic", "collisional", "cross")


def msd_all_lags(x):
    """Mean-squared increment of ``x`` (axis 0 = time) at every lag 0..n-1, over all time origins.

    MSD(m) = mean_k (x[k+m] - x[k])^2 by the FFT (O(n log n)): sum of squares minus twice
    the autocorrelation. Extra axes are independent series.
    """
    x = np.asarray(x, float)
    n = x.shape[0]
    if n < 2:
        raise ValueError(f"need at least 2 samples for a mean-squared increment, got {n}")
    x = x - x.mean(axis=0)  # the MSD does not depend on the offset; centring keeps round-off small
    f = np.fft.rfft(x, n=2 * n, axis=0)
    ac = np.fft.irfft(f * np.conj(f), n=2 * n, axis=0)[:n]
    counts = (n - np.arange(n)).reshape((n,) + (1,) * (x.ndim - 1))
    s2 = ac / counts
    sq = x * x
    csum = np.concatenate([np.zeros((1,) + x.shape[1:]), np.cumsum(sq, axis=0)])
    total = csum[-1]
    m = np.arange(n).reshape((n,) + (1,) * (x.ndim - 1))
    # sum_{k=0}^{n-m-1} x_k^2 + x_{k+m}^2 = csum[n-m] + (total - csum[m])
    s1 = (np.take(csum, n - m.ravel(), axis=0) + total - np.take(csum, m.ravel(), axis=0)) / counts
    out = s1 - 2.0 * s2
    out[0] = 0.0
    return np.maximum(out, 0.0)


def part_msds(kin, col):
    """MSDs of the parts at every lag, averaged over the axes.

    ``kin``, ``col``: arrays (n_samples, n_axes) of the kinetic and collisional parts.
    Returns {part: MSD(lag)} with ``cross`` = MSD(total) - MSD(kin) - MSD(col).
    """
    kin = np.atleast_2d(np.asarray(kin, float).T).T
    col = np.atleast_2d(np.asarray(col, float).T).T
    m_tot = msd_all_lags(kin + col).mean(axis=1)
    m_kin = msd_all_lags(kin).mean(axis=1)
    m_col = msd_all_lags(col).mean(axis=1)
    return {"total": m_tot, "kinetic": m_kin, "collisional": m_col, "cross": m_tot - m_kin - m_col}


def lag_grid(n_max, points=40):
    """About ``points`` log-spaced integer lags 1..n_max (unique)."""
    if n_max < 1:
        raise ValueError(f"n_max={n_max}: need at least one lag")
    return np.unique(np.geomspace(1, n_max, points).round().astype(int))


def window_lags(dt, t_unit, lag_min, lag_max, n_samples):
    """Integer sample lags spanning [lag_min, lag_max] t_unit (every lag in it); raises if unreachable."""
    lo = max(1, int(np.ceil(lag_min * t_unit / dt)))
    hi = int(np.floor(lag_max * t_unit / dt))
    if hi >= n_samples - 1:
        raise ValueError(f"lag window up to {lag_max:g} collision times needs a run longer than "
                         f"{hi * dt / t_unit:.0f} collision times (have {(n_samples - 1) * dt / t_unit:.0f})")
    if hi < lo + 2:
        raise ValueError(f"lag window [{lag_min:g}, {lag_max:g}] collision times holds fewer than 3 samples "
                         f"(sampling interval {dt / t_unit:.3g} collision times)")
    return np.arange(lo, hi + 1)


def fit_window(msd, lags, dt, norm):
    """Least-squares line MSD(tau) = norm * kappa * (tau - tau0) over ``lags``; returns (kappa, tau0).

    ``norm`` = 2 A T^2 (times sqrt(T) to report kappa / sqrt(T)).
    """
    tau = lags * dt
    y = msd[lags]
    a, b = line(tau, y)
    kappa = b / norm
    tau0 = -a / b if b != 0 else np.nan
    return float(kappa), float(tau0)


def local_slope(msd, lags, dt, norm):
    """Running Green-Kubo integral dMSD/dtau / norm at the geometric midpoints of ``lags``."""
    tau = lags * dt
    y = msd[lags]
    s = np.diff(y) / np.diff(tau) / norm
    return np.sqrt(tau[1:] * tau[:-1]), s


def growth_law(tau_mid, slope, tau_lo, tau_hi):
    """Slope b of kappa_slope(tau) = a + b ln tau in [tau_lo, tau_hi] (the 2D tail's ln growth); NaN if < 3 points."""
    sel = (tau_mid >= tau_lo) & (tau_mid <= tau_hi) & np.isfinite(slope)
    if sel.sum() < 3:
        return np.nan
    _, b = line(np.log(tau_mid[sel]), slope[sel])
    return float(b)


#: the transport coefficients of :func:`analyse`: the power of T in the MSD's normalisation 2 A T^p
COEFFICIENTS = {"kappa": 2, "eta": 1}


def analyse(kin, col, dt, area, T, t_unit, lag_min, lag_max, blocks=4, curve_points=40, coefficient="kappa"):
    """The whole Einstein-Helfand analysis of one run.

    ``kin``, ``col``: (n_samples, 2) kinetic and collisional parts of G at spacing ``dt``;
    ``t_unit``: the collision time (time per collision per particle, N / pair-collision rate)
    in which the lag window [lag_min, lag_max] is given; ``blocks``: consecutive pieces for the
    run's own error estimate. ``coefficient``: "kappa" (the energy's moments, MSD = 2 A T^2 kappa
    tau) or "eta" (the momentum flux's, MSD = 2 A T eta tau); reported over sqrt(T), the paper's
    kappa(nu) and the closures' eta(nu). The keys below are written for kappa; for eta they
    start with ``eta`` instead.

    Returns a dict: ``kappa_<part>`` and ``tau0_<part>`` from the window fit over the whole run,
    ``kappa_<part>_block`` (the same fit in each block) and ``kappa_<part>_err`` (their standard
    error; NaN when a block is shorter than the window), curves on the lag grid
    (``tau``, ``kappa_msd_<part>`` = MSD / (norm tau), ``tau_mid``, ``kappa_slope_<part>``),
    ``growth_<part>`` (d kappa_slope / d ln tau in the window) and the window in lags.
    """
    kin = np.asarray(kin, float)
    col = np.asarray(col, float)
    n = kin.shape[0]
    if T <= 0 or area <= 0 or dt <= 0 or t_unit <= 0:
        raise ValueError("T, area, dt and t_unit must be positive")
    if coefficient not in COEFFICIENTS:
        raise ValueError(f"coefficient={coefficient!r}: one of {', '.join(COEFFICIENTS)}")
    c = coefficient
    norm = 2.0 * area * T ** COEFFICIENTS[c] * np.sqrt(T)
    win = window_lags(dt, t_unit, lag_min, lag_max, n)
    msds = part_msds(kin, col)
    out = {"lag_window": (int(win[0]), int(win[-1])), "norm": norm}
    for part in PARTS:
        k, t0 = fit_window(msds[part], win, dt, norm)
        out[f"{c}_{part}"], out[f"tau0_{part}"] = k, t0
    grid = lag_grid(max(2, min(n - 1, int(3 * win[-1]), n // 2)), curve_points)
    out["tau"] = grid * dt
    for part in PARTS:
        out[f"{c}_msd_{part}"] = msds[part][grid] / (norm * grid * dt)
        mid, s = local_slope(msds[part], grid, dt, norm)
        out[f"{c}_slope_{part}"] = s
        out[f"growth_{part}"] = growth_law(mid, s, win[0] * dt, win[-1] * dt)
    out["tau_mid"] = mid
    # the run's own error: the same fit in each of `blocks` consecutive pieces (each must hold the window)
    size = n // blocks if blocks >= 1 else 0
    kb = {part: [] for part in PARTS}
    if blocks >= 2 and size - 1 > win[-1]:
        for b in range(blocks):
            sl = slice(b * size, (b + 1) * size)
            mb = part_msds(kin[sl], col[sl])
            for part in PARTS:
                kb[part].append(fit_window(mb[part], win, dt, norm)[0])
    for part in PARTS:
        v = np.array(kb[part])
        out[f"{c}_{part}_block"] = v
        out[f"{c}_{part}_err"] = float(v.std(ddof=1) / np.sqrt(len(v))) if len(v) >= 2 else np.nan
    return out


def replica_summary(values, claimed_errors):
    """``replicas.scatter_summary`` with the rms of the claimed per-run errors (see there)."""
    return scatter_summary(values, claimed_errors, average="rms")
