"""Height profiles n(y), T(y) recorded by the scenes: one sample's binned sums (compiled), and the
output variables of block profiles (the block profiles themselves: ``granular.estimators.profiles``)."""
import numba as nb
import numpy as np

from ..estimators.blocks import block_mean
from ..estimators.profiles import FIELDS, nan_block_mean

def allocate(n_samples, n_bins):
    return {f: np.zeros((n_samples + 1, n_bins)) for f in FIELDS}


@nb.njit(cache=True)
def bin_sums(y, vx, vy, edges):
    """One sample's count and sums of vx, vy and |v|^2 per bin, as rows 0-3 of a (4, n_bins) array.

    A disk falls in the bin of the last edge <= y (numpy's ``searchsorted(edges, y, "right") - 1``),
    clipped to the first and last bin (found in one step for evenly spaced edges, by a walk from
    that guess for any sorted ones). The sums run over the disks in their order, as
    ``np.bincount`` adds its weights, so the result is the same to the last bit; one compiled pass
    instead of a dozen numpy calls, whose fixed cost made the sampling of a small Leidenfrost box
    (N = 800) a fifth of its run time.
    """
    n_bins = edges.shape[0] - 1
    out = np.zeros((4, n_bins))
    e0 = edges[0]
    per_width = n_bins / (edges[-1] - e0)
    for k in range(y.shape[0]):
        # a first guess from evenly spaced edges, then the exact rule: edges[b] <= y < edges[b + 1]
        g = (y[k] - e0) * per_width
        # a NaN height goes to the last bin, as numpy's search puts it (and never to an index outside)
        b = n_bins - 1 if g != g else int(min(max(g, 0.0), n_bins - 1.0))
        while b > 0 and edges[b] > y[k]:
            b -= 1
        while b < n_bins - 1 and edges[b + 1] <= y[k]:
            b += 1
        out[0, b] += 1.0
        out[1, b] += vx[k]
        out[2, b] += vy[k]
        out[3, b] += vx[k] * vx[k] + vy[k] * vy[k]
    return out


def record(m, k, y, vx, vy, edges):
    sums = bin_sums(y, vx, vy, np.asarray(edges, float))
    for f, row in zip(FIELDS, sums):
        m[f][k] = row


def add_to_block(m, b, y, vx, vy, edges, prefix=""):
    """Add one sample's binned sums to block row ``b`` (profiles kept per block, not per sample:
    a run may then take many more samples than it could store)."""
    sums = bin_sums(y, vx, vy, np.asarray(edges, float))
    for f, row in zip(FIELDS, sums):
        m[prefix + f][b] += row


def profile_vars(edges, n_blk, T_blk, extra=None):
    """netCDF variables for binned profiles with block standard errors."""
    centres = 0.5 * (edges[1:] + edges[:-1])
    n, n_err = block_mean(n_blk)
    T, T_err = nan_block_mean(T_blk)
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


# ----------------------------------------------------------------------------- smooth densities
#: fine bin (d) for densities: far below the layer spacing (0.87 d), so window weights
#: and kernels evaluated at fine-bin centres do not alias with the crystal's layers
FINE_BIN = 0.05


def fine_edges(height):
    nb = max(1, int(np.ceil(height / FINE_BIN)))
    return np.linspace(0.0, height, nb + 1)


def record_counts(counts_row, y, edges):
    nb = len(edges) - 1
    idx = np.clip(np.searchsorted(edges, y, side="right") - 1, 0, nb - 1)
    counts_row[:] = np.bincount(idx, minlength=nb)


def hann_window_mean(centres, values, a, b):
    """Mean of ``values`` over [a, b] weighted by sin^2(pi (y - a)/(b - a)).

    A box window's sharp edges cut through crystal layers (period ~0.87 d), so the
    mean area fraction in it jumps with where the edges fall (errors of several %
    at nu ~ 0.9); the smooth window's weight vanishes at both edges, which removes
    that aliasing to O((layer spacing / width)^2).
    """
    s = (centres - a) / (b - a)
    w = np.where((s >= 0) & (s <= 1), np.sin(np.pi * s) ** 2, 0.0)
    return float(np.sum(w * values) / np.sum(w))


def gaussian_smooth(values, dy, sigma):
    """Convolution with a normalised Gaussian of width ``sigma`` (same length; edges zero-padded)."""
    half = int(np.ceil(4 * sigma / dy))
    x = np.arange(-half, half + 1) * dy
    kernel = np.exp(-0.5 * (x / sigma) ** 2)
    kernel /= kernel.sum()
    # the centred slice of the full convolution: mode="same" would return the kernel's length
    # when the profile is shorter than the kernel (a box under ~8 sigma high)
    return np.convolve(values, kernel, mode="full")[half:half + len(values)]
