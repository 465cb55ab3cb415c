"""Block statistics of a run's measurement: block means and their errors, rates of cumulative
counters, the blocking analysis and the increment-variance error of a rate (numpy and scipy only)."""
import numpy as np


def block_mean(values):
    """Mean and standard error of the mean of per-block estimates (axis 0 = blocks).

    Blocks must be long compared with the correlation time of the quantity; the
    standard error is the sample standard deviation over sqrt(number of blocks).
    With fewer than two blocks the error is NaN (unknown), never zero.
    """
    v = np.asarray(values, dtype=float)
    nb = v.shape[0]
    mean = v.mean(axis=0)
    if nb < 2:
        return mean, np.full_like(mean, np.nan)
    return mean, v.std(axis=0, ddof=1) / np.sqrt(nb)


def jackknife_error(leave_one_out):
    """Standard error from leave-one-out estimates: sqrt((n - 1)/n sum (x_j - mean)^2)."""
    x = np.asarray(leave_one_out, float)
    n = len(x)
    return float(np.sqrt((n - 1) / n * np.sum((x - x.mean()) ** 2))) if n > 1 else float("nan")


def split_blocks(n_samples, n_blocks):
    """Index ranges [start, stop) of n_blocks consecutive equal blocks of samples."""
    if n_blocks < 1 or n_samples < n_blocks:
        raise ValueError(f"cannot split {n_samples} samples into {n_blocks} blocks")
    edges = np.linspace(0, n_samples, n_blocks + 1).round().astype(int)
    return list(zip(edges[:-1], edges[1:]))


def rate_per_block(times, cumulative, blocks, per=1.0):
    """Slope of a cumulative counter over each block, per unit ``per`` (e.g. a wall's length):
    (c[stop] - c[start]) / ((t[stop] - t[start]) per) for block (start, stop).

    ``times`` and ``cumulative`` include the value at the start of measurement as element 0,
    so block k spans samples (start, stop] of the measurement.
    """
    return np.array([(cumulative[b] - cumulative[a]) / ((times[b] - times[a]) * per) for a, b in blocks])


def blocking_analysis(series, min_blocks=4, levels=14):
    """Standard error of the mean of a sampled series against the block length (Flyvbjerg-Petersen).

    The series is cut into blocks of m consecutive samples (the last partial block
    dropped) for m from 1 up to len/min_blocks (about ``levels`` values, geometric); at
    each m the error is the block means' sample std over sqrt(number of blocks), and
    that error is itself uncertain by err / sqrt(2 (blocks - 1)). Correlated samples
    make the error grow with m until the blocks are longer than the correlation
    time; beyond that it stays on a plateau. Returns a dict of arrays
    ``block_size``, ``blocks``, ``err``, ``err_err``.
    """
    x = np.asarray(series, float)
    n = len(x)
    if n < 2 * min_blocks:
        raise ValueError(f"{n} samples are too few for a blocking analysis ({min_blocks} blocks of >= 2)")
    sizes = np.unique(np.round(np.geomspace(1, n // min_blocks, levels)).astype(int))
    out = {"block_size": [], "blocks": [], "err": [], "err_err": []}
    for m in sizes:
        nb = n // m
        means = x[:nb * m].reshape(nb, m).mean(axis=1)
        err = means.std(ddof=1) / np.sqrt(nb)
        out["block_size"].append(int(m))
        out["blocks"].append(int(nb))
        out["err"].append(float(err))
        out["err_err"].append(float(err / np.sqrt(2 * (nb - 1))))
    return {k: np.array(v) for k, v in out.items()}


def plateau_test(blocking, block_size, ref_err=None, min_blocks=8, sigmas=2.0):
    """Is the error at ``block_size`` (``ref_err``; default: interpolated from ``blocking``) on the plateau?

    It is when no longer block (with at least ``min_blocks`` blocks) gives an error
    larger by more than ``sigmas`` times that longer block's own uncertainty (a
    rising error means the blocks are still correlated). Returns (on_plateau,
    plateau_error): the latter is the error at ``block_size`` when on the plateau,
    else the largest error among the longer blocks (blocks long enough to be
    independent give at least that).
    """
    m = blocking["block_size"]
    err = blocking["err"]
    ee = blocking["err_err"]
    ref = float(np.interp(block_size, m, err)) if ref_err is None else float(ref_err)
    longer = (m > block_size) & (blocking["blocks"] >= min_blocks)
    if not longer.any():
        return True, ref
    rising = err[longer] > ref + sigmas * ee[longer]
    if not rising.any():
        return True, ref
    return False, float(err[longer].max())


def rate_error(times, cumulative, max_lag_fraction=0.25):
    """Standard error of the mean rate (c_n - c_0) / (t_n - t_0) of a cumulative counter, from the
    variance of its increments against the lag.

    A counter such as the collisional virial or a wall's impulse is a random walk (diffusion
    coefficient D: the rate's statistical noise) plus a bounded part that oscillates (the crystal's
    collective vibrations): Var[c(t + tau) - c(t)] = 2 D tau + 2 s^2. Block means assume the first
    term alone; the second telescopes between consecutive blocks (anticorrelated block means), so
    when it dominates the block error is far too large. Here both terms are fitted (non-negative
    least squares) to the variance of the overlapping increments at lags up to
    ``max_lag_fraction`` of the run, with the drift removed (for a random walk that leaves
    2 D tau (1 - tau/t)), and the error of the whole run's rate is sqrt(2 D t + 2 s^2) / t.
    Returns (error, 2 D, 2 s^2). Samples must be equally spaced in time.
    """
    from scipy.optimize import nnls

    t = np.asarray(times, float) - float(times[0])
    c = np.asarray(cumulative, float) - float(cumulative[0])
    n = len(t) - 1
    if n < 8:
        raise ValueError(f"{n} sample intervals are too few for the increment variance (need >= 8)")
    T = t[-1]
    resid = c - c[-1] / T * t
    lags = np.arange(1, max(2, int(n * max_lag_fraction)) + 1)
    v = np.array([np.mean((resid[k:] - resid[:-k]) ** 2) for k in lags])
    tau = t[lags]
    A = np.c_[tau * (1.0 - tau / T), np.ones_like(tau)]
    (two_d, two_s2), _ = nnls(A, v)
    return float(np.sqrt(two_d * T + two_s2) / T), float(two_d), float(two_s2)
