"""Height profiles n(y), T(y) from binned sums over samples, with block errors.

Per sample and bin we keep the count, the sums of vx and vy, and the sum of
|v - u_s|^2 about that sample's own bin mean u_s. The 2D definition
T = (m/2)<|v - u|^2> takes u as the local, instantaneous mean velocity: a block
mean of u would count a collective motion (the Leidenfrost cluster oscillates
up and down) as heat. Removing u_s costs one degree of freedom per sample and
bin (E sum |v - u_s|^2 = 2 (n_s - 1) T in 2D), so T = sum |v - u_s|^2 / (2 sum (n_s - 1)),
unbiased for any count; bins holding fewer than two particles in a sample carry
no temperature information for that sample.
"""
import numpy as np

from .stats import block_mean

FIELDS = ("count", "sum_vx", "sum_vy", "sum_dv2", "dof")


def allocate(n_samples, n_bins):
    return {f: np.zeros((n_samples + 1, n_bins)) for f in FIELDS}


def record(m, k, y, vx, vy, edges):
    nb = len(edges) - 1
    idx = np.clip(np.searchsorted(edges, y, side="right") - 1, 0, nb - 1)
    m["count"][k] = np.bincount(idx, minlength=nb)
    m["sum_vx"][k] = np.bincount(idx, weights=vx, minlength=nb)
    m["sum_vy"][k] = np.bincount(idx, weights=vy, minlength=nb)
    c = m["count"][k]
    with np.errstate(invalid="ignore", divide="ignore"):
        ux = np.where(c > 0, m["sum_vx"][k] / c, 0.0)
        uy = np.where(c > 0, m["sum_vy"][k] / c, 0.0)
    m["sum_dv2"][k] = np.bincount(idx, weights=(vx - ux[idx]) ** 2 + (vy - uy[idx]) ** 2, minlength=nb)
    m["dof"][k] = np.maximum(c - 1, 0)


def block_profiles(m, blocks, bin_area):
    """Per-block n (number density) and T arrays of shape (n_blocks, n_bins)."""
    n_blk, T_blk = [], []
    for a, b in blocks:
        s = {f: m[f][a + 1:b + 1].sum(axis=0) for f in FIELDS}
        c = s["count"]
        with np.errstate(invalid="ignore", divide="ignore"):
            # each particle carries two velocity components, each sample and bin loses one
            # particle's worth (two components) to its own mean: 2 T (n - 1) = sum |v - u|^2
            T = 0.5 * s["sum_dv2"] / s["dof"]
        n_blk.append(c / ((b - a) * bin_area))
        T_blk.append(np.where(s["dof"] > 0, T, np.nan))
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
