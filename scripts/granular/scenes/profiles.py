"""Height profiles n(y), T(y) from binned sums over samples, with block errors.

Per sample and bin we keep the count and the sums of vx, vy and |v|^2; a block's
temperature is T = (1/2) (<|v|^2> - |<v>|^2) from the block's pooled sums, so the
local mean velocity u is removed as the 2D definition T = (m/2)<|v - u|^2> asks.
"""
import numpy as np

from .stats import block_mean

FIELDS = ("count", "sum_vx", "sum_vy", "sum_v2")


def allocate(n_samples, n_bins):
    return {f: np.zeros((n_samples + 1, n_bins)) for f in FIELDS}


def record(m, k, y, vx, vy, edges):
    nb = len(edges) - 1
    idx = np.clip(np.searchsorted(edges, y, side="right") - 1, 0, nb - 1)
    m["count"][k] = np.bincount(idx, minlength=nb)
    m["sum_vx"][k] = np.bincount(idx, weights=vx, minlength=nb)
    m["sum_vy"][k] = np.bincount(idx, weights=vy, minlength=nb)
    m["sum_v2"][k] = np.bincount(idx, weights=vx * vx + vy * vy, minlength=nb)


def block_profiles(m, blocks, bin_area):
    """Per-block n (number density) and T arrays of shape (n_blocks, n_bins)."""
    n_blk, T_blk = [], []
    for a, b in blocks:
        s = {f: m[f][a + 1:b + 1].sum(axis=0) for f in FIELDS}
        c = s["count"]
        with np.errstate(invalid="ignore", divide="ignore"):
            ux, uy = s["sum_vx"] / c, s["sum_vy"] / c
            T = 0.5 * (s["sum_v2"] / c - ux * ux - uy * uy)
        n_blk.append(c / ((b - a) * bin_area))
        T_blk.append(np.where(c > 1, T, np.nan))
    return np.array(n_blk), np.array(T_blk)


def profile_vars(edges, n_blk, T_blk, extra=None):
    """netCDF variables for binned profiles with block standard errors."""
    centres = 0.5 * (edges[1:] + edges[:-1])
    n, n_err = block_mean(n_blk)
    T, T_err = _nanblock(T_blk)
    nu = n * np.pi / 4
    v = {
        "y": (("y",), centres, dict(units="d", long_name="height of the bin centre")),
        "y_edges": (("y_edge",), edges, dict(units="d", long_name="bin edges")),
        "n": (("y",), n, dict(units="d^-2", long_name="number density")),
        "n_err": (("y",), n_err, dict(units="d^-2", long_name="standard error of the number density")),
        "nu_profile": (("y",), nu, dict(units="1", long_name="area fraction n pi d^2 / 4")),
        "T": (("y",), T, dict(units="m d^2 / tau^2", long_name="granular temperature (m/2)<|v - u|^2>")),
        "T_err": (("y",), T_err, dict(units="m d^2 / tau^2", long_name="standard error of the temperature")),
    }
    if extra:
        v.update(extra)
    return v


def _nanblock(blk):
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
