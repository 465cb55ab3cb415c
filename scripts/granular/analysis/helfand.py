"""Equilibrium (Einstein-Helfand) kappa and shear viscosity of a collected Helfand dataset: seeds combined,
their scatter against the runs' errors, and the split of the thermal-wall deficit
(the estimator itself: ``granular.estimators.helfand``)."""
from __future__ import annotations

import numpy as np

from ..estimators.helfand import replica_summary


def _larger(a, b):
    """The larger of two errors, ignoring a NaN one (NaN if both are)."""
    finite = [x for x in (a, b) if np.isfinite(x)]
    return float(max(finite)) if finite else np.nan


def _coefficient_row(ds, sel, name):
    """Seeds of one point combined for the coefficient ``name`` (kappa or eta): see :func:`points`."""
    s = replica_summary(ds[name].values[sel], ds[f"{name}_err"].values[sel])
    err_blocks = s["claimed"] / np.sqrt(s["n"]) if s["n"] >= 1 else np.nan
    err_scatter = s["err"] if s["n"] >= 2 else np.nan
    prefix = "" if name == "kappa" else f"{name}_"
    row = {"n_seeds": s["n"], name: s["mean"], f"{name}_err": _larger(err_scatter, err_blocks),
           f"{name}_err_scatter": err_scatter, f"{name}_err_blocks": err_blocks,
           f"{prefix}scatter": s["scatter"], f"{prefix}claimed_block_err": s["claimed"],
           f"{prefix}scatter_over_claimed": s["ratio"]}
    for part in ("kinetic", "collisional", "cross"):
        r = replica_summary(ds[f"{name}_{part}"].values[sel], ds[f"{name}_{part}_err"].values[sel])
        row[f"{name}_{part}"], row[f"{name}_{part}_err"] = r["mean"], r["err"]
    return row


def points(ds, closures=None):
    """One row per (nu, N) of a collected Helfand dataset: replicas combined, errors checked.

    ``kappa`` is the mean over seeds and ``kappa_err`` the larger of two errors of that mean:
    the seeds' scatter / sqrt(n) (``kappa_err_scatter``) and the rms of the runs' own block
    errors / sqrt(n) (``kappa_err_blocks``); one seed: its block error. Three seeds' scatter
    alone is itself uncertain by ~50% (2 degrees of freedom): seeds that agree by chance give
    an error several times too small, and a spurious pull. ``scatter_over_claimed`` compares the
    replicas' spread with the rms of the runs' block errors. The parts, the kinetic part's ln-tau growth and the collisional part's
    lag offset are means over seeds. With ``closures`` (the module), Eq. 5 and Enskog.
    Runs that also measured the shear viscosity give the same columns for ``eta`` (prefixed
    ``eta_``), and with ``closures`` its closure (``eta_closure``, ``dev_eta_closure``,
    ``pull_eta_closure``) and Enskog value (``eta_enskog``).
    """
    import pandas as pd

    nu = np.asarray(ds["nu"].values, float)
    N = np.asarray(ds["N"].values, float)
    rows = []
    for key in sorted(set(zip(nu.round(6), N.astype(int)))):
        sel = np.flatnonzero((np.abs(nu - key[0]) < 1e-9) & (N.astype(int) == key[1]))
        row = {"nu": key[0], "N": key[1], **_coefficient_row(ds, sel, "kappa")}
        if "eta" in ds:
            row.update(_coefficient_row(ds, sel, "eta"))
        for q in ("growth_kinetic", "growth_total", "tau0_collisional"):
            if q in ds:
                r = replica_summary(ds[q].values[sel], np.full(len(sel), np.nan))
                row[q], row[f"{q}_err"] = r["mean"], r["err"]
        if "t_collision" in ds:
            row["t_collision"] = float(np.mean(ds["t_collision"].values[sel]))
        for extra in ("collisions", "cpu_seconds"):
            if extra in ds:
                row[extra] = float(np.sum(ds[extra].values[sel]))
        if closures is not None:
            k5, ke = float(closures.kappa(key[0])), float(closures.kappa_enskog(key[0]))
            row.update(kappa_eq5=k5, dev_eq5=row["kappa"] / k5 - 1.0, pull_eq5=(row["kappa"] - k5) / row["kappa_err"],
                       kappa_enskog=ke)
            if "eta" in row:
                ec = float(closures.shear_viscosity(key[0]))
                row.update(eta_closure=ec, dev_eta_closure=row["eta"] / ec - 1.0,
                           pull_eta_closure=(row["eta"] - ec) / row["eta_err"],
                           eta_enskog=float(closures.shear_viscosity_enskog(key[0])))
        rows.append(row)
    return pd.DataFrame(rows)


def mean_over_eq5(pts):
    """Unweighted mean of kappa / Eq. 5 over the points, and its error from the points' own errors.

    Returns dict(points, mean, err = sqrt(sum err_i^2) / n, scatter_err = std / sqrt(n)). The points
    lie at different nu, where kappa / Eq. 5 need not be the same, so their scatter measures
    Eq. 5's shape as well as the noise; two runs of the same points differ only by the noise,
    whose size is ``err``.
    """
    r = np.asarray(pts["kappa"], float) / np.asarray(pts["kappa_eq5"], float)
    e = np.asarray(pts["kappa_err"], float) / np.asarray(pts["kappa_eq5"], float)
    ok = np.isfinite(r) & np.isfinite(e)
    r, e = r[ok], e[ok]
    n = len(r)
    if n == 0:
        return dict(points=0, mean=np.nan, err=np.nan, scatter_err=np.nan)
    return dict(points=n, mean=float(r.mean()), err=float(np.sqrt(np.sum(e**2)) / n),
                scatter_err=float(r.std(ddof=1) / np.sqrt(n)) if n >= 2 else np.nan)


def error_check(pts):
    """Pooled check of the runs' block errors against the replicas' scatter over every point.

    Returns dict(points, ratio_rms = sqrt(mean (scatter / claimed)^2), expected_spread): with
    correct block errors ratio_rms ~ 1, within about 1 / sqrt(2 sum (n - 1)).
    """
    ok = pts[np.isfinite(pts["scatter_over_claimed"])]
    if len(ok) == 0:
        return dict(points=0, ratio_rms=np.nan, expected_spread=np.nan)
    dof = float(np.sum(ok["n_seeds"] - 1))
    return dict(points=len(ok), ratio_rms=float(np.sqrt(np.mean(ok["scatter_over_claimed"] ** 2))),
                expected_spread=float(1.0 / np.sqrt(2.0 * dof)))


def split_of_deficit(walls, profile, pts):
    """Thermal-wall kappa against the equilibrium one, per (nu, wall-run size), all over Eq. 5.

    ``walls``: rows of ``validation.conduction_check`` (kappa, kappa_err, kappa_eq5, nu, N, seed);
    ``profile``: rows of ``validation.local_kappa_profile`` (kappa_over_eq5 per window, seven heights);
    ``pts``: rows of ``points`` (equilibrium kappa per (nu, N), with kappa_eq5).
    Returns one row per (nu, N) of the walls: wall fit / Eq. 5, end and interior windows / Eq. 5,
    the equilibrium value / Eq. 5 at the nearest and the largest equilibrium size, and the split:
    ``wall_layers`` = interior - wall fit, ``gradient_gravity`` = equilibrium (nearest N) - interior,
    ``finite_size_bulk`` = equilibrium (largest N) - equilibrium (nearest N).
    """
    import pandas as pd

    rows = []
    for (nu, N), grp in walls.groupby(["nu", "N"]):
        k5 = float(grp["kappa_eq5"].iloc[0])
        wall = float(grp["kappa"].mean()) / k5
        wall_err = float(np.sqrt(np.sum(grp["kappa_err"] ** 2)) / len(grp)) / k5
        pr = profile[(np.abs(profile["nu"] - nu) < 1e-9) & (profile["N"] == N)]
        if len(pr):
            pos = pr.groupby("seed").cumcount()
            last = pos.max()
            end = float(pr[(pos == 0) | (pos == last)]["kappa_over_eq5"].mean())
            interior = float(pr[(pos > 0) & (pos < last)]["kappa_over_eq5"].mean())
        else:
            end = interior = np.nan
        eq = pts[np.abs(pts["nu"] - nu) < 1e-9]
        row = {"nu": nu, "N_walls": int(N), "walls_over_eq5": wall, "walls_over_eq5_err": wall_err,
               "end_windows_over_eq5": end, "interior_windows_over_eq5": interior}
        if len(eq):
            near = eq.iloc[int(np.argmin(np.abs(np.log(eq["N"].values / N))))]
            big = eq.iloc[int(np.argmax(eq["N"].values))]
            row.update(N_equilibrium=int(near["N"]), equilibrium_over_eq5=near["kappa"] / near["kappa_eq5"],
                       equilibrium_over_eq5_err=near["kappa_err"] / near["kappa_eq5"],
                       N_equilibrium_max=int(big["N"]), equilibrium_max_over_eq5=big["kappa"] / big["kappa_eq5"],
                       equilibrium_max_over_eq5_err=big["kappa_err"] / big["kappa_eq5"])
            row["wall_layers"] = interior - wall
            row["gradient_gravity"] = row["equilibrium_over_eq5"] - interior
            row["finite_size_bulk"] = row["equilibrium_max_over_eq5"] - row["equilibrium_over_eq5"]
        rows.append(row)
    return pd.DataFrame(rows)
