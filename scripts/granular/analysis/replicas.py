"""Combine replicas (seeds) of one sweep point into one value with an error bar."""
from __future__ import annotations

import numpy as np
import pandas as pd


def combine(values, errors):
    """Inverse-variance mean of replicas and its standard error.

    Returns (mean, err, n). With one replica this is the replica's own value and
    block-average error. With several, the error is the larger of the
    inverse-variance error and the replicas' standard error of the mean, so an
    underestimated block error (correlated blocks) cannot shrink the bar.
    Replicas without a finite positive error enter with equal weights.
    """
    v = np.asarray(values, float)
    e = np.asarray(errors, float)
    ok = np.isfinite(v)
    v, e = v[ok], e[ok]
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


def combine_points(df, value, error, keys=("nu", "g")):
    """Group a per-run frame by ``keys`` and combine the seeds of each group.

    Returns a frame with the keys, ``value``, ``error``, ``n_replicas`` and the
    summed ``collisions`` and ``cpu_seconds`` when present.
    """
    rows = []
    for key, grp in df.groupby(list(keys), sort=True):
        mean, err, n = combine(grp[value], grp[error])
        row = dict(zip(keys, key if isinstance(key, tuple) else (key,)))
        row.update({value: mean, error: err, "n_replicas": n})
        for extra in ("collisions", "cpu_seconds"):
            if extra in grp:
                row[extra] = float(grp[extra].sum())
        rows.append(row)
    return pd.DataFrame(rows)
