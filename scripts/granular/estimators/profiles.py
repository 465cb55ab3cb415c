"""Height profiles n(y), T(y) from binned sums, per block, with block errors.

Per sample (or per group of samples) and bin a scene keeps the count c and the sums of vx,
vy and |v|^2; a block's temperature is T = (1/2) (sum |v|^2 - |sum v|^2 / c) / (c - 1) from
the block's pooled sums over its c disk-samples, so the local mean velocity u is removed as
the 2D definition T = (m/2)<|v - u|^2> asks, without the 1/c bias of the plain mean.
"""
from __future__ import annotations

import numpy as np

FIELDS = ("count", "sum_vx", "sum_vy", "sum_v2")


def group_sums(sums, groups):
    """Each field of ``sums`` (rows = samples or sub-blocks, columns = bins) summed over the rows
    [a, b) of every group (a, b): arrays of shape (n_groups, n_bins)."""
    return {f: np.array([np.asarray(sums[f])[a:b].sum(axis=0) for a, b in groups]) for f in FIELDS}


def temperature(s):
    """T per row of pooled sums ``s`` (Bessel's c - 1: subtracting the bin's own mean velocity removes one
    degree of freedom per component, which biases T low by T/c, i.e. by 3% for the ~30 gas disk-samples
    a block sees in the Leidenfrost state's first bin); NaN where a row holds at most one disk-sample."""
    c = s["count"]
    with np.errstate(invalid="ignore", divide="ignore"):
        T = 0.5 * (s["sum_v2"] - (s["sum_vx"] ** 2 + s["sum_vy"] ** 2) / c) / (c - 1)
    return np.where(c > 1, T, np.nan)


def block_profiles(sums, groups, bin_area, samples=None):
    """Per-block number density and temperature, shape (n_blocks, n_bins).

    ``sums``: fields of FIELDS, one row per sample (or per sub-block); ``groups``: the blocks as row
    ranges [a, b); ``samples``: samples in each block (default b - a: one row per sample);
    ``bin_area``: bin height x box width.
    """
    s = group_sums(sums, groups)
    per = np.array([b - a for a, b in groups], float) if samples is None else np.asarray(samples, float)
    with np.errstate(invalid="ignore", divide="ignore"):
        n = s["count"] / (per[:, None] * bin_area)
    return n, temperature(s)


def nan_block_mean(blk):
    """Mean over blocks (axis 0) and its standard error, each bin from its finite blocks only (a bin
    no disk visited in a block has no temperature there); NaN error where fewer than 2 blocks count."""
    blk = np.asarray(blk)
    good = np.isfinite(blk)
    cnt = good.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.nansum(blk, axis=0) / cnt
        var = np.nansum((blk - mean) ** 2, axis=0) / (cnt - 1)
        err = np.sqrt(var / cnt)
    mean = np.where(cnt > 0, mean, np.nan)
    err = np.where(cnt > 1, err, np.nan)
    return mean, err
