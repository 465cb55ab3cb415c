"""Seeds of each sweep point of a per-run table combined into one row (``estimators.replicas.combine``)."""
from __future__ import annotations

import pandas as pd

from ..estimators.replicas import combine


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
