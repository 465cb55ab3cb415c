"""The validation report's numbers: each section's statistics and verdicts, computed from the
checks' tables (``granular.analysis.validation``) as plain dicts and frames, so that
``scripts/validation_report.py`` only lays them out.

Every verdict takes its thresholds as arguments (the report names them all in one place); a
``(min, max)`` pair is a column's range over the rows of the section's selection.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import validation as V

#: the bands' edges are decimal strings read as floats: a point on an edge is inside
NU_SLACK = 1e-9


def in_band(series, band, upper_open=False):
    """Rows of ``series`` inside ``band`` = (lo, hi), edges included (the upper one excluded with
    ``upper_open``), to ``NU_SLACK``."""
    lo, hi = band
    upper = (series < hi - NU_SLACK) if upper_open else (series <= hi + NU_SLACK)
    return (series >= lo - NU_SLACK) & upper


def _range(series):
    return float(series.min()), float(series.max())


def _mean_and_error(series):
    """Mean of the rows and its standard error (the rows' std / sqrt(n))."""
    return float(series.mean()), float(series.std(ddof=1) / np.sqrt(len(series)))


# ------------------------------------------------------------------------------ Fig. 1
def eos_summary(eos, N, ahy_band, ahy_tol, melting_band, liu_from):
    """The sweep's runs (``eos_check`` rows at ``N``) against the Alder-Hoover-Young fit in
    ``ahy_band``: met when every point is within ``ahy_tol`` of it or within its error bar; Liu's
    refit where it differs from AHY (nu below ``liu_from``), Eqs. 1-2, the melting region's rows
    (``melting_band``, upper edge out) and the blocking analysis's plateau count (None without)."""
    e0 = eos[eos["N"] == N]
    band = e0[in_band(e0["nu"], ahy_band)]
    within = (band["dev_ahy"].abs() <= ahy_tol) | (band["pull_ahy"].abs() <= 1.0)
    blocking = None
    if "Z_blocking_plateau" in e0 and (e0["Z_blocking_plateau"] >= 0).any():
        blocking = (int((e0["Z_blocking_plateau"] == 1).sum()), int((e0["Z_blocking_plateau"] >= 0).sum()))
    return {"table": e0, "met": bool(within.all()), "within": int(within.sum()), "points": len(band),
            "dev_ahy": _range(band["dev_ahy"]), "pull_ahy": _range(band["pull_ahy"]),
            "liu_apart": band.loc[band["nu"] < liu_from, ["nu", "dev_liu"]].reset_index(drop=True),
            "dev_liu": _range(band["dev_liu"]), "dev_eq12": _range(band["dev_eq12"]),
            "melting": e0[in_band(e0["nu"], melting_band, upper_open=True)], "blocking": blocking}


def walls_summary(cross, pull):
    """The wall box's virial against its walls' pressure (``eos_walls_against_virial`` rows): met when
    every |pull| is below ``pull``."""
    return {"met": bool((cross["virial_wall_pull"].abs() < pull).all())}


def eos_finite_size(eos, N):
    """Z at every N of the area fractions run at other sizes than ``N`` (``finite_size``), with each
    size's deviations from the hard-disk reference and from Eqs. 1-2."""
    fs = V.finite_size(eos[eos["nu"].isin(eos[eos["N"] != N]["nu"])], "Z")
    return fs.merge(eos[["nu", "N", "seed", "dev_ref", "dev_eq12"]].drop_duplicates(["nu", "N"]), on=["nu", "N"])


def largest_box(eos, tol):
    """Z in the largest box against the hard-disk reference: met when every |deviation| <= ``tol``;
    the rows' nu, deviation and relative error."""
    big = eos[eos["N"] == eos["N"].max()]
    rows = pd.DataFrame({"nu": big["nu"], "dev_ref": big["dev_ref"], "rel_err": big["Z_err"] / big["Z_ref"]})
    return {"N": int(big["N"].iloc[0]), "met": bool((big["dev_ref"].abs() <= tol).all()),
            "rows": rows.reset_index(drop=True)}


def ecmc_summary(table):
    """The ECMC table's points with an EDMD value (``both``; met when all agree, None without any) and
    with a hard-disk reference (``references``)."""
    both = table[table["Z_md"].notna()] if "Z_md" in table else table.iloc[:0]
    refs = table[table["reference"].notna() & (table["reference"] != "")] if "reference" in table else table.iloc[:0]
    return {"both": both, "met": bool(both["agree"].astype(bool).all()) if len(both) else None, "references": refs}


# ------------------------------------------------------------------------------ Fig. 2
def cooling_summary(cool, r, band, haff_tol, agree_sigmas, fluct_ratio):
    """The sweep's runs (``cooling_check`` rows at restitution ``r``) in ``band``: Haff's I against Eq. 4
    (met within ``haff_tol``), Haff against the direct estimate (met within ``agree_sigmas`` of
    Haff's relative error), and homogeneity (met when every cooling/equilibrium fluctuation ratio is
    under ``fluct_ratio``; None without equilibrium runs)."""
    c0 = cool[cool["r"] == r]
    b = c0[in_band(c0["nu"], band)]
    fluct = None
    if "fluct_max_ratio" in c0:
        fluct = {"met": bool((c0["fluct_max_ratio"] < fluct_ratio).all()), "ratio": _range(c0["fluct_max_ratio"])}
    return {"table": c0, "haff_met": bool((b["dev_haff"].abs() <= haff_tol).all()), "dev_haff": _range(b["dev_haff"]),
            "agree_met": bool((b["haff_minus_direct_rel"].abs() < agree_sigmas * b["I_haff_err"] / b["I_haff"]).all()),
            "haff_minus_direct_max": float(b["haff_minus_direct_rel"].abs().max()),
            "haff_rel_err_median": float(b["I_haff_err"].div(b["I_haff"]).median()), "fluct": fluct}


# ------------------------------------------------------------------------------ Figs. 3-4
def sweep_rows(table, N, r):
    """Rows of a ``conduction_check`` (or ``cooling_check``) table at system size ``N`` and restitution ``r``."""
    return table[(table["N"] == N) & (table["r"] == r)]


def conduction_summary(cond, N, r, min_points, max_contrast, wall_pull, pulls_min_p):
    """The sweep's runs (``conduction_check`` rows at ``N`` and restitution ``r``): enough area fractions
    (met from ``min_points``), density contrast (met under ``max_contrast``), the two walls against
    each other at their own windows' area fractions (met when the mean ratio is within ``wall_pull``
    of its errors from 1 and the runs' pulls give a chi2 p-value above ``pulls_min_p``), and the
    ranges the section quotes (asymmetry at the nominal nu, energy balance, Eq. 5, temperature jumps)."""
    from scipy.stats import chi2

    k0 = sweep_rows(cond, N, r)
    local = _mean_and_error(k0["kappa_asymmetry_local"])
    pulls_chi2 = float((k0["wall_pull_local"] ** 2).sum())
    pulls_p = float(chi2.sf(pulls_chi2, len(k0)))
    points = len(k0["nu"].unique())
    return {"table": k0, "runs": len(k0), "points": points, "nu": _range(k0["nu"]),
            "points_met": points >= min_points,
            "contrast_met": bool((k0["density_contrast"] < max_contrast).all()),
            "contrast_max": float(k0["density_contrast"].max()),
            "asymmetry_local": local, "pulls_chi2": pulls_chi2, "pulls_p": pulls_p,
            "walls_met": bool(abs(local[0] - 1) < wall_pull * local[1] and pulls_p > pulls_min_p),
            "wall_pull_local": _range(k0["wall_pull_local"]),
            "asymmetry": _mean_and_error(k0["kappa_top"] / k0["kappa_bottom"]), "wall_pull": _range(k0["wall_pull"]),
            "hot_denser_by": _range(k0["nu_fit_bottom"] - k0["nu_fit_top"]),
            "energy_balance": _range(k0["energy_balance"]),
            "dev_eq5": _range(k0["dev_eq5"]), "dev_eq5_mean": float(k0["dev_eq5"].mean()),
            "T_jump_bottom_rel": _range(k0["T_jump_bottom_rel"]), "T_jump_top_rel": _range(k0["T_jump_top_rel"])}


def dense_coefficient_fits(cond, N, r):
    """Eq. 5's dense coefficients (``dense_coefficient_fit``) at the sweep's ``N`` and, the prefactor
    alone, at every bigger N with at least two area fractions; column N added."""
    fit = V.dense_coefficient_fit(sweep_rows(cond, N, r)).assign(N=N)
    for n_big in sorted(set(cond["N"]) - {N}):
        big = sweep_rows(cond, n_big, r)
        if big["nu"].nunique() >= 2:  # the bigger boxes: the dense prefactor alone (one parameter)
            fit = pd.concat([fit, V.dense_coefficient_fit(big).iloc[:1].assign(N=n_big)], ignore_index=True)
    return fit


def fit_window_summary(sensitivity, sweep):
    """``fit_window_sensitivity`` rows of the sweep's runs (those whose (nu, seed) are rows of
    ``sweep``), and their summary: mean, min and max of each wall's ratio to the default fit per
    (window, skip). Returns (the runs' rows, the summary)."""
    sens = sensitivity.merge(sweep[["nu", "seed"]], on=["nu", "seed"])
    summ = sens.groupby(["window", "skip"])[["ratio_bottom", "ratio_top"]].agg(["mean", "min", "max"]).reset_index()
    summ.columns = ["_".join(c).strip("_") for c in summ.columns]
    return sens, summ


def local_profiles(runs, r, width, points, skip):
    """``local_kappa_profile`` of every run at restitution ``r``, one frame."""
    return pd.concat([V.local_kappa_profile(d, width=width, points=points, skip=skip)
                      for d in runs if float(d.attrs["r"]) == r], ignore_index=True)


def local_profile_by_height(prof):
    """kappa / Eq. 5 along the height per system size: the mean height (fraction of H), the mean,
    std, count and standard error of kappa / Eq. 5 over the runs at each window position."""
    pos = (prof.assign(position=prof.groupby(["nu", "N", "seed"]).cumcount())
           .groupby(["N", "position"])[["y_over_H", "kappa_over_eq5"]].agg(["mean", "std", "count"]).reset_index())
    pos.columns = ["_".join(c).strip("_") for c in pos.columns]
    pos["kappa_over_eq5_stderr"] = pos["kappa_over_eq5_std"] / np.sqrt(pos["kappa_over_eq5_count"])
    return pos


def kappa_finite_size(cond, N, r):
    """kappa at every N of the area fractions run at other sizes than ``N`` (restitution ``r``), with
    each size's Eq. 5, deviation, density contrast and height."""
    sized_nu = cond[(cond["N"] != N)]["nu"].unique()
    fs = V.finite_size(cond[cond["nu"].isin(sized_nu) & (cond["r"] == r)], "kappa")
    return fs.merge(cond[["nu", "N", "kappa_eq5", "dev_eq5", "density_contrast", "H"]].drop_duplicates(["nu", "N"]),
                    on=["nu", "N"])


def kappa_finite_size_summary(fs, N):
    """The largest size ``N_max``; kappa(N) / kappa(N_max) per nu (``ratios``); at N_max each nu's
    deviation from Eq. 5 and relative error (``largest``)."""
    nmax = int(fs["N"].max())
    at_n, top = fs[fs["N"] == N], fs[fs["N"] == nmax]
    return {"N_max": nmax,
            "ratios": pd.DataFrame({"nu": at_n["nu"], "ratio": at_n[f"ratio_to_N{nmax}"]}).reset_index(drop=True),
            "largest": pd.DataFrame({"nu": top["nu"], "dev_eq5": top["dev_eq5"],
                                     "rel_err": top["kappa_err"] / top["kappa_eq5"]}).reset_index(drop=True)}


def restitution_checks(cond, N, conduction_runs, cooling_sweep_runs, cooling_runs):
    """kappa and Haff's I at other r against the sweep's run at the same point: each study's point is
    its restitution runs' own (nu, seed) (the first run's); returns the two ``restitution`` frames."""
    nu_k, seed_k = float(conduction_runs[0].attrs["nu"]), int(conduction_runs[0].attrs["seed"])
    rr = V.restitution(cond[(cond["N"] == N) & cond["nu"].isin([nu_k]) & (cond["seed"] == seed_k)], "kappa")
    nu_c, seed_c = float(cooling_runs[0].attrs["nu"]), int(cooling_runs[0].attrs["seed"])
    same_point = [d for d in cooling_sweep_runs if abs(float(d.attrs["nu"]) - nu_c) < NU_SLACK
                  and int(d.attrs["seed"]) == seed_c]
    return rr, V.restitution(V.cooling_check(list(cooling_runs) + same_point), "I_haff")


# ------------------------------------------------------------------------------ Fig. 4, second method
def helfand_summary(pts, check, pull, spread_sigmas):
    """Equilibrium kappa (``analysis.helfand.points``) against Eq. 5: met when every |pull| is under
    ``pull`` (not met without points); the block errors against the replicas (``error_check``): met
    when rms(scatter / claimed) is within ``spread_sigmas`` expected spreads of 1."""
    some = len(pts) > 0
    return {"pull_met": bool(np.all(np.abs(pts["pull_eq5"]) < pull)) if some else False,
            "dev_eq5": _range(pts["dev_eq5"]) if some else None, "pull_eq5": _range(pts["pull_eq5"]) if some else None,
            "spread_met": bool(abs(check["ratio_rms"] - 1) < spread_sigmas * check["expected_spread"])
            if check["points"] else False}


def wall_replicas(walls):
    """The thermal walls' error bars against their replicas: ``analysis.helfand.replica_summary`` of
    every (nu, N) with at least two seeds, with its nu and N."""
    from .helfand import replica_summary

    several = walls.groupby(["nu", "N"]).filter(lambda g: len(g) >= 2)
    return [replica_summary(g["kappa"], g["kappa_err"]) | {"nu": nu, "N": n}
            for (nu, n), g in several.groupby(["nu", "N"])]


# ------------------------------------------------------------------------------ Figs. 5 and 7
def leidenfrost_F(table, case, N, F_target, tol):
    """A case's F over its runs at ``N`` without TC model (``leidenfrost_check`` rows): the
    inverse-variance mean and its error, against the paper's ``F_target`` (met within ``tol``);
    None without such runs."""
    sub = table[(table["case"] == case) & (table["tc"] == 0) & (table["N"] == N)]
    if len(sub) == 0:
        return None
    w = 1 / sub["F_err"] ** 2
    F, err = float((w * sub["F"]).sum() / w.sum()), float(w.sum() ** -0.5)
    return {"F": F, "F_err": err, "runs": len(sub), "dev": F / F_target - 1, "met": abs(F / F_target - 1) <= tol}
