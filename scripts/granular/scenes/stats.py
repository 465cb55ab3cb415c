"""Block statistics and small fits used by the scenes' measurements."""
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


def add_scalar(variables, name, per_block, units, long_name):
    """Put the block mean of ``per_block`` and its standard error into ``variables`` as Q and Q_err."""
    mean, err = block_mean(per_block)
    variables[name] = ((), float(mean), dict(units=units, long_name=long_name))
    variables[name + "_err"] = ((), float(err), dict(units=units, long_name="standard error of " + long_name))
    return mean, err


def split_blocks(n_samples, n_blocks):
    """Index ranges [start, stop) of n_blocks consecutive equal blocks of samples."""
    if n_blocks < 1 or n_samples < n_blocks:
        raise ValueError(f"cannot split {n_samples} samples into {n_blocks} blocks")
    edges = np.linspace(0, n_samples, n_blocks + 1).round().astype(int)
    return list(zip(edges[:-1], edges[1:]))


def linear_fit(x, y):
    """Least-squares line y = a + b x; returns (a, b)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    xm, ym = x.mean(), y.mean()
    sxx = np.sum((x - xm) ** 2)
    b = np.sum((x - xm) * (y - ym)) / sxx
    return ym - b * xm, b


def rate_per_block(times, cumulative, blocks):
    """Slope of a cumulative counter over each block: (c[stop-1] - c[start-1]) / (t[stop-1] - t[start-1]).

    ``times`` and ``cumulative`` include the value at the start of measurement as element 0,
    so block k spans samples (start, stop] of the measurement.
    """
    out = []
    for a, b in blocks:
        out.append((cumulative[b] - cumulative[a]) / (times[b] - times[a]))
    return np.array(out)
