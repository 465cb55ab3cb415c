"""The validation report's checks: each MD measurement against the paper's closures,
independent data and itself (finite size, fit windows, restitution, TC model).

One function per check; each takes run files (or opened runs) and returns a
``pandas.DataFrame`` with one row per run or per variant, every value with its
standard error, and the run's collisions and CPU seconds. ``scripts/validation_report.py``
writes the frames as CSV tables and one Markdown report (docs/validation.md).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import closures
from ..closures import NU_C
from ..cluster import cluster_summary, profile_summary
from ..estimators import wallfit
from ..estimators.linefit import line, line_fit
from ..estimators.replicas import chi2_ratio_interval, scatter_summary
from ..leidenfrost_parameters import heat_loss_parameter
from . import kappa_fit
from .combine import combine_points
from .wallfit import wall_kappa_of_run


def _nominal_nu(ds):
    """The sweep point's area fraction (the requested value; ``nu_nominal`` is the box average)."""
    return float(ds.attrs["nu"])


def _cost(ds):
    return {"collisions": float(ds.attrs["collisions"]), "cpu_seconds": float(ds.attrs["cpu_seconds"])}


def _pull(a, ea, b, eb=0.0):
    e = float(np.hypot(ea, eb))
    return (a - b) / e if e > 0 else np.nan


# ------------------------------------------------------------------------------ Fig. 1
def hard_disk_reference(nu):
    """The independent hard-disk Z at area fraction nu and its source: the Alder-Hoover-Young (1968)
    solid-branch fit above Engel et al.'s (2013) hexatic-solid transition (0.720), their tabulated
    pressure (N = 1024^2) from 0.700 to 0.720 inclusive, NaN in the liquid (no reference here)."""
    if nu > closures.ENGEL_HEXATIC_SOLID + 1e-12:
        return float(closures.Z_alder_hoover_young(nu)), "AHY solid branch"
    if nu >= closures.ENGEL_COEXISTENCE[0] - 1e-12:
        return float(closures.Z_engel(nu)), "Engel et al. pressure"
    return np.nan, ""


def eos_check(runs):
    """Z = P/(n T) against the hard-disk references, Eqs. 1-2 and, for wall runs, the walls' pressures.

    ``runs``: opened eos runs (any N, periodic or walls). Rows: nu (nominal), N, boundary,
    nu_bulk (the box's for periodic runs, the measured bulk value between walls), Z +- err,
    the Alder-Hoover-Young solid-branch fit and Liu's (2020) refit of it, Engel et al.'s Z, the reference that
    applies (``Z_ref``) with deviation and pull, Eqs. 1-2, the equilibrium phase (Engel et al.)
    and the run's |psi_6|; for wall runs the two walls' pressures with their pull and the virial
    pressure along x against the walls' mean.
    """
    rows = []
    for ds in runs:
        nu_b = float(ds["nu_bulk"])
        Z, eZ = float(ds["Z"]), float(ds["Z_err"])
        z12, zahy = float(closures.Z(nu_b)), float(closures.Z_alder_hoover_young(nu_b))
        zliu = float(closures.Z_liu_solid(nu_b))
        zref, src = hard_disk_reference(nu_b)
        boundary = str(ds.attrs.get("boundary", "walls"))
        row = {"nu": _nominal_nu(ds), "N": int(ds.attrs["N"]), "seed": int(ds.attrs["seed"]), "boundary": boundary,
               "nu_bulk": nu_b, "nu_bulk_err": float(ds["nu_bulk_err"]), "Z": Z, "Z_err": eZ,
               "Z_ref": zref, "reference": src, "dev_ref": Z / zref - 1, "pull_ref": (Z - zref) / eZ,
               "Z_eq12": z12, "dev_eq12": Z / z12 - 1, "pull_eq12": (Z - z12) / eZ,
               "Z_ahy": zahy, "dev_ahy": Z / zahy - 1, "pull_ahy": (Z - zahy) / eZ,
               "Z_liu": zliu, "dev_liu": Z / zliu - 1, "pull_liu": (Z - zliu) / eZ,
               "Z_engel": float(closures.Z_engel(nu_b)),
               "dev_engel": Z / float(closures.Z_engel(nu_b)) - 1,
               "phase": closures.hard_disk_phase(nu_b),
               "psi6": float(ds["psi6"]) if "psi6" in ds else np.nan,
               "Z_blocking_plateau": int(ds.attrs.get("Z_blocking_plateau", -1)), **_cost(ds)}
        if "pressure_left" in ds:
            pl, pr = float(ds["pressure_left"]), float(ds["pressure_right"])
            epl, epr = float(ds["pressure_left_err"]), float(ds["pressure_right_err"])
            if "block_pressure_left" in ds and "block_pressure_right" in ds:
                # the walls see the same bulk fluctuations: the difference's error comes from the blocks
                diff = ds["block_pressure_left"].values - ds["block_pressure_right"].values
                wall_pull = float(diff.mean() / (diff.std(ddof=1) / np.sqrt(len(diff))))
            else:
                wall_pull = _pull(pl, epl, pr, epr)
            row.update(P_left=pl, P_left_err=epl, P_right=pr, P_right_err=epr,
                       wall_diff_rel=(pl - pr) / (0.5 * (pl + pr)), wall_pull=wall_pull)
            if "pressure_virial_x" in ds:
                pv, epv = float(ds["pressure_virial_x"]), float(ds["pressure_virial_x_err"])
                P, eP = float(ds["pressure"]), float(ds["pressure_err"])
                row.update(P_virial_x=pv, P_virial_x_err=epv, virial_over_wall=pv / P - 1,
                           virial_wall_pull=_pull(pv, epv, P, eP))
        rows.append(row)
    return pd.DataFrame(rows).sort_values(["nu", "N", "seed"], ignore_index=True)


def eos_walls_against_virial(walls, periodic):
    """Wall runs (``eos_check`` rows) against the periodic virial runs at the same nominal nu (closest N):
    each one's deviation from the hard-disk reference at its own area fraction, their difference
    (``walls_minus_virial``) with its pull, and the wall box's own virial against its walls."""
    rows = []
    for _, w in walls.iterrows():
        ref = periodic[periodic["nu"] == w["nu"]]
        if len(ref) == 0:
            continue
        # the lattices round N differently with and without walls: the periodic run closest in N
        p = ref.iloc[int(np.argmin(np.abs(ref["N"].to_numpy() - w["N"])))]
        rows.append({"nu": w["nu"], "N": int(w["N"]), "N_virial": int(p["N"]), "nu_bulk_walls": w["nu_bulk"], "Z_walls": w["Z"],
                     "Z_walls_err": w["Z_err"], "Z_virial": p["Z"], "Z_virial_err": p["Z_err"],
                     "walls_dev_ref": w["dev_ref"], "virial_dev_ref": p["dev_ref"],
                     # at equal area fraction: each against the reference at its own nu (the wall run's
                     # bulk is a little less dense than the nominal nu, and Z is steep)
                     "walls_minus_virial": w["dev_ref"] - p["dev_ref"],
                     "pull": _pull(w["dev_ref"], w["Z_err"] / w["Z"], p["dev_ref"], p["Z_err"] / p["Z"]),
                     "P_virial_x_over_wall": w.get("virial_over_wall", np.nan),
                     "virial_wall_pull": w.get("virial_wall_pull", np.nan),
                     "collisions": w["collisions"], "cpu_seconds": w["cpu_seconds"]})
    return pd.DataFrame(rows)


# ------------------------------------------------------------------------------ Fig. 2
def cooling_check(runs, equilibrium_runs=()):
    """Haff and direct heat loss against Eq. 4, and homogeneity.

    Homogeneity: the largest relative std of coarse-cell counts over the cooling
    run (``density_fluctuation_max``) against the same statistic over an
    (effectively elastic) equilibrium run at the same nu and N, same number of samples.
    A clustering instability would show as a cooling maximum well above the
    equilibrium one.
    """
    eq = {(_nominal_nu(d), int(d.attrs["N"])): d for d in equilibrium_runs}
    rows = []
    for ds in runs:
        nu = _nominal_nu(ds)
        i4 = float(closures.heat_loss_rescaled(nu))
        ih, eh = float(ds["I_haff"]), float(ds["I_haff_err"])
        idr, ed = float(ds["I_direct"]), float(ds["I_direct_err"])
        fl = ds["density_fluctuation"].values
        row = {"nu": nu, "N": int(ds.attrs["N"]), "r": float(ds.attrs["r"]), "seed": int(ds.attrs["seed"]),
               "I_haff": ih, "I_haff_err": eh, "I_direct": idr, "I_direct_err": ed, "I_eq4": i4,
               "dev_haff": ih / i4 - 1, "pull_haff": (ih - i4) / eh, "dev_direct": idr / i4 - 1,
               "haff_minus_direct_rel": ih / idr - 1, "cooling_fraction": float(ds.attrs.get("cooling_fraction", np.nan)),
               "fluct_mean": float(np.mean(fl)), "fluct_max": float(np.max(fl)), **_cost(ds)}
        ref = eq.get((nu, row["N"]))
        if ref is not None:
            fr = ref["density_fluctuation"].values
            fmax = float(np.max(fr))
            # a crystal whose cells never gain or lose a disk has no fluctuation at all: no ratio then
            row.update(fluct_mean_equilibrium=float(np.mean(fr)), fluct_max_equilibrium=fmax,
                       fluct_max_ratio=row["fluct_max"] / fmax if fmax > 0 else np.nan)
        rows.append(row)
    return pd.DataFrame(rows).sort_values(["nu", "N", "r", "seed"], ignore_index=True)


# ------------------------------------------------------------------------------ Figs. 3-4
def _profile(ds):
    y = ds["y"].values
    ok = np.isfinite(y) & np.isfinite(ds["T15"].values)
    return y[ok], ds["T15"].values[ok], ds["T15_err"].values[ok], ds["n"].values[ok]


def conduction_fit(ds, window, skip):
    """kappa at each wall of one conduction run file: the one estimator, ``wallfit.wall_kappa``."""
    return wall_kappa_of_run(ds, window=window, skip=skip)


def conduction_check(runs, window=wallfit.FIT_WINDOW, skip=wallfit.FIT_SKIP):
    """kappa at each wall and their mean against Eq. 5; wall agreement; density contrast; temperature jumps.

    The temperature jump at a wall is the wall's temperature minus the gas
    temperature extrapolated to the wall from that wall's T^1.5 fit.
    """
    rows = []
    for ds in runs:
        nu = _nominal_nu(ds)
        f = conduction_fit(ds, window, skip)
        k5 = float(closures.kappa(nu))
        H = float(ds.attrs["Ly"])
        T_gas_b = max(f["intercept_bottom"], 0.0) ** (2 / 3)
        T_gas_t = max(f["intercept_top"] + f["slope_top"] * H, 0.0) ** (2 / 3)
        Th, Tc = float(ds.attrs["T_hot"]), float(ds.attrs["T_cold"])
        nu_b = float(ds["nu_fit_bottom"]) if "nu_fit_bottom" in ds else nu
        nu_t = float(ds["nu_fit_top"]) if "nu_fit_top" in ds else nu
        kb5, kt5 = float(closures.kappa(nu_b)), float(closures.kappa(nu_t))
        # the windows' area fractions differ (gravity compresses the hot side): each wall against
        # Eq. 5 at its own window's nu; the nu's errors (~1e-4) are negligible
        asym_local, asym_local_err = f["kappa_asymmetry"] * kb5 / kt5, f["kappa_asymmetry_err"] * kb5 / kt5
        rows.append({"nu": nu, "N": int(ds.attrs["N"]), "r": float(ds.attrs["r"]), "seed": int(ds.attrs["seed"]),
                     "g": float(ds.attrs["g"]), "H": H, "nu_box": float(ds.attrs.get("nu_nominal", nu)),
                     "nu_fit_bottom": nu_b, "nu_fit_top": nu_t,
                     "dev_eq5_local_bottom": f["kappa_bottom"] / kb5 - 1, "dev_eq5_local_top": f["kappa_top"] / kt5 - 1,
                     "dev_eq5_local": 0.5 * (f["kappa_bottom"] / kb5 + f["kappa_top"] / kt5) - 1,
                     "kappa_bottom": f["kappa_bottom"], "kappa_bottom_err": f["kappa_bottom_err"],
                     "kappa_top": f["kappa_top"], "kappa_top_err": f["kappa_top_err"],
                     "kappa": f["kappa"], "kappa_err": f["kappa_err"], "kappa_eq5": k5,
                     "kappa_asymmetry": f["kappa_asymmetry"], "kappa_asymmetry_err": f["kappa_asymmetry_err"],
                     "dev_eq5": f["kappa"] / k5 - 1, "pull_eq5": (f["kappa"] - k5) / f["kappa_err"],
                     # the jackknife's error of top / bottom includes the walls' covariance
                     "wall_pull": (f["kappa_asymmetry"] - 1) / f["kappa_asymmetry_err"],
                     "kappa_asymmetry_local": asym_local, "kappa_asymmetry_local_err": asym_local_err,
                     "wall_pull_local": (asym_local - 1) / asym_local_err,
                     "density_contrast": float(ds["density_contrast"]),
                     "density_contrast_err": float(ds["density_contrast_err"]),
                     "nu_bulk": float(ds["nu_bulk"]),
                     "T_jump_bottom": Th - T_gas_b, "T_jump_top": Tc - T_gas_t,
                     "T_jump_bottom_rel": (Th - T_gas_b) / Th, "T_jump_top_rel": (Tc - T_gas_t) / Tc,
                     "R": heat_loss_parameter(float(ds.attrs["r"]), H),
                     "energy_balance": f["energy_balance"], "flux_correction_bottom": f["flux_correction_bottom"],
                     "flux_correction_top": f["flux_correction_top"], **_cost(ds)})
    return pd.DataFrame(rows).sort_values(["nu", "N", "r", "seed"], ignore_index=True)


def fit_window_sensitivity(runs, windows, skips, window=wallfit.FIT_WINDOW, skip=wallfit.FIT_SKIP):
    """kappa at each wall for every (window, skip), relative to the default (window, skip).

    Rows: nu, N, window, skip, kappa_<wall> +- err, ratio_<wall> to the default fit.
    A fit that fails (too few bins) gives NaN and the reason.
    """
    rows = []
    for ds in runs:
        ref = conduction_fit(ds, window, skip)
        for w in windows:
            for s in skips:
                row = {"nu": _nominal_nu(ds), "N": int(ds.attrs["N"]), "seed": int(ds.attrs["seed"]),
                       "window": float(w), "skip": float(s)}
                try:
                    f = conduction_fit(ds, w, s)
                except (wallfit.FitWindowError, ValueError) as exc:
                    row["failure"] = str(exc)
                    rows.append(row)
                    continue
                for wall in ("bottom", "top"):
                    row[f"kappa_{wall}"] = f[f"kappa_{wall}"]
                    row[f"kappa_{wall}_err"] = f[f"kappa_{wall}_err"]
                    row[f"ratio_{wall}"] = f[f"kappa_{wall}"] / ref[f"kappa_{wall}"]
                rows.append(row)
    return pd.DataFrame(rows)


def local_kappa_profile(ds, width, points, skip):
    """kappa along the height: straight-line slopes of T^1.5 in windows of ``width`` H centred at
    ``points`` heights between the skipped wall layers, the flux there (the nearer wall's flux
    carried through the bulk loss, bins weighted as in ``wallfit.wall_kappa``, kappa from the two by
    ``wallfit.kappa_from_flux``: the wall estimator applied to interior windows), and Eq. 5 at the
    smoothed local area fraction.

    Returns rows (y_c / H, kappa, kappa / Eq. 5(local nu), local nu). The wall fits are the two
    end windows of this profile; the profile shows whether the layers next to the walls conduct
    like the bulk. Slopes from the run-mean profile, no error bars (neighbouring windows overlap).
    """
    y, T15, T15e, _ = _profile(ds)
    H = float(ds.attrs["Ly"])
    with np.errstate(divide="ignore"):
        weights = 1.0 / T15e**2 if np.all(T15e > 0) else None  # as wall_kappa: 1 / block variance
    nu_s = np.interp(y, ds["y"].values, ds["n_smooth"].values * np.pi / 4) if "n_smooth" in ds else None
    D = wallfit.loss_rate(ds.attrs["r"], float(ds["nu_bulk"])) * T15
    q_b, q_t = float(ds["heat_flux_bottom"]), float(ds["heat_flux_top"])
    w = width * H
    rows = []
    for yc in np.linspace(skip + w / 2, H - skip - w / 2, points):
        _, slope, centre = line_fit(y, T15, (y >= yc - w / 2) & (y <= yc + w / 2), weights,
                                    min_bins=2)  # a small box's narrow windows: no error needed
        q = wallfit.upward_flux(y, D, q_b, q_t, "bottom" if centre < H / 2 else "top", centre)
        k = wallfit.kappa_from_flux(q, slope)
        nu_l = float(np.interp(yc, y, nu_s)) if nu_s is not None else float(ds["nu_bulk"])
        rows.append({"nu": _nominal_nu(ds), "N": int(ds.attrs["N"]), "seed": int(ds.attrs["seed"]),
                     "y_over_H": yc / H, "kappa": k, "kappa_over_eq5": k / float(closures.kappa(nu_l)),
                     "nu_local": nu_l})
    return pd.DataFrame(rows)


def dense_coefficient_fit(table):
    """Eq. 5's dense prefactor (paper: 3/2) and the free (c1, c2) fit, from ``conduction_check`` rows
    (one system size; seeds of a point combined first)."""
    pts = combine_points(table, "kappa", "kappa_err", keys=("nu",))
    nu, k, e = pts["nu"].values, pts["kappa"].values, pts["kappa_err"].values
    one = kappa_fit.fit_dense_prefactor(nu, k, e, closures.kappa_enskog, closures.m_interp)
    two = kappa_fit.fit_eq5(nu, k, e, closures.kappa_enskog, closures.m_interp)
    rows = [{"fit": "dense prefactor A (c1 = A, c2 = 2 A)", "paper": 1.5, "value": one["A"], "stderr": one["A_err"],
             "chi2_red": one["chi2_red"], "points": one["n"]},
            {"fit": "free c1", "paper": 1.5, "value": two["c1"], "stderr": two["c1_err"], "chi2_red": two["chi2_red"],
             "points": two["n"]},
            {"fit": "free c2", "paper": 3.0, "value": two["c2"], "stderr": two["c2_err"], "chi2_red": two["chi2_red"],
             "points": two["n"]},
            {"fit": "free c1 + c2 (dense limit 4.5 nu_c^2/(nu_c - nu) -> (c1 + c2) nu_c^2)", "paper": 4.5,
             "value": two["c1"] + two["c2"],
             "stderr": float(np.sqrt(two["c1_err"] ** 2 + two["c2_err"] ** 2 + 2 * two["cov_c1_c2"])),
             "chi2_red": two["chi2_red"], "points": two["n"]}]
    for r in rows:
        r["pull_paper"] = (r["value"] - r["paper"]) / r["stderr"] if r["stderr"] > 0 else np.nan
    return pd.DataFrame(rows)


def finite_size(table, quantity, reference_N=None):
    """Rows of ``table`` (eos_check or conduction_check) grouped by nu: ``quantity`` at each N and its
    ratio to the largest N's (or ``reference_N``'s) value, with the pull of the difference."""
    rows = []
    err = f"{quantity}_err"
    for nu, grp in table.groupby("nu"):
        ref_n = reference_N if reference_N is not None else grp["N"].max()
        ref = grp[grp["N"] == ref_n].iloc[0]
        for _, r in grp.sort_values("N").iterrows():
            rows.append({"nu": nu, "N": int(r["N"]), quantity: r[quantity], err: r[err],
                         f"ratio_to_N{int(ref_n)}": r[quantity] / ref[quantity],
                         "pull_vs_ref": _pull(r[quantity], r[err], ref[quantity], ref[err]) if r["N"] != ref_n else np.nan,
                         "collisions": r["collisions"], "cpu_seconds": r["cpu_seconds"]})
    return pd.DataFrame(rows)


def restitution(table, quantity, group=("nu",)):
    """``quantity`` at each r (rows of cooling_check or conduction_check) and its ratio to the r closest to 1."""
    rows = []
    for key, grp in table.groupby(list(group)):
        ref = grp.loc[grp["r"].idxmax()]
        for _, r in grp.sort_values("r").iterrows():
            rows.append({"nu": r["nu"], "N": int(r["N"]), "r": r["r"], quantity: r[quantity],
                         f"{quantity}_err": r[f"{quantity}_err"], "ratio_to_r_max": r[quantity] / ref[quantity],
                         "pull_vs_r_max": _pull(r[quantity], r[f"{quantity}_err"], ref[quantity], ref[f"{quantity}_err"])
                         if r["r"] != ref["r"] else np.nan, "collisions": r["collisions"],
                         "cpu_seconds": r["cpu_seconds"]})
    return pd.DataFrame(rows)


# ------------------------------------------------------------------------------ Figs. 5, 7
def six_fold_fraction(x, y, Lx, y_lo, y_hi, cutoff=1.15):
    """Fraction of the disks with y in [y_lo, y_hi] that have exactly six neighbours closer than
    ``cutoff`` (d), periodic in x. A perfect triangular crystal above nu = 0.69 gives 1 (its
    nearest-neighbour distance is d sqrt(nu_c/nu) < 1.15 d); vacancies, grain boundaries and
    surface disks lower it."""
    from scipy.spatial import cKDTree

    x = np.mod(np.asarray(x, float), Lx)
    y = np.asarray(y, float)
    sel = (y >= y_lo) & (y <= y_hi)
    if not sel.any():
        return np.nan
    pts = np.c_[x, y]
    tree = cKDTree(pts, boxsize=[Lx, 1e12])
    counts = tree.query_ball_point(pts[sel], cutoff, return_length=True) - 1  # minus the disk itself
    return float(np.mean(counts == 6))


def leidenfrost_check(runs, hydros, targets, cases=None):
    """Measured (R, F, f) against the paper's, and MD profiles against the hydrodynamic solution
    for the measured (R, F, f): peak density, cluster top and bottom (half-maximum heights),
    temperature in the cluster, centre of mass and its oscillation.

    ``hydros``: solution datasets (scripts/solve_leidenfrost.py), one per run, same order;
    ``targets``: {case: {"R", "F", "f"}}; ``cases``: each run's case (default: the target nearest in R).
    """
    rows = []
    for i, (ds, h) in enumerate(zip(runs, hydros)):
        case = cases[i] if cases is not None else _case_of(ds, targets)
        H, Tb = float(ds.attrs["Ly"]), float(ds["T_b"])
        y = ds["y"].values / H
        md = cluster_summary(y, ds["nu_profile"].values, ds["T"].values / Tb)
        hs = cluster_summary(h["y"].values, h["nu"].values, h["T"].values)
        pm = profile_summary(h["y"].values, h["nu"].values)
        F, eF = float(ds["F"]), float(ds["F_err"])
        tgt = targets.get(case, {})
        row = {"case": case, "N": int(ds.attrs["N"]), "tc": float(ds.attrs["tc"]), "seed": int(ds.attrs["seed"]),
               "T_wall": float(ds.attrs.get("T_wall", np.nan)), "T_b": Tb, "T_b_err": float(ds["T_b_err"]),
               "T_jump_rel": 1 - Tb / float(ds.attrs.get("T_wall", np.nan)),
               "F": F, "F_err": eF, "F_paper": tgt.get("F", np.nan), "dev_F": F / tgt.get("F", np.nan) - 1,
               "R": float(ds["R"]), "f": float(ds["f"]),
               "tc_elastic_fraction": float(ds.attrs.get("tc_elastic_collisions", 0)) / float(ds.attrs["collisions"]),
               "com_md": float(ds["com_mean"]) / H, "com_md_err": float(ds["com_mean_err"]) / H,
               "com_hydro": pm["com"], "com_amplitude_d": float(ds["com_amplitude"]),
               "com_amplitude_H": float(ds["com_amplitude"]) / H}
        for q in ("nu_max", "y_max", "y_top", "y_bottom", "T_at_max", "T_min"):
            row[f"{q}_md"] = md[q]
            row[f"{q}_hydro"] = hs[q]
        row["dnu_max_rel"] = md["nu_max"] / hs["nu_max"] - 1
        # the cluster's crystal quality in the final snapshot, inside its half-maximum heights
        # shrunk by 0.05 H so that surface disks do not count
        if np.isfinite(md["y_top"]) and np.isfinite(md["y_bottom"]) and "snapshot_x" in ds:
            row["six_fold_fraction"] = six_fold_fraction(ds["snapshot_x"].values, ds["snapshot_y"].values,
                                                         float(ds.attrs["Lx"]), (md["y_bottom"] + 0.05) * H,
                                                         (md["y_top"] - 0.05) * H)
        row["gap_ratio"] = (NU_C - md["nu_max"]) / (NU_C - hs["nu_max"])
        row["dy_top"] = md["y_top"] - hs["y_top"]
        row["T_at_max_ratio"] = md["T_at_max"] / hs["T_at_max"]
        row.update(_cost(ds))
        rows.append(row)
    return pd.DataFrame(rows)


def _case_of(ds, targets):
    R = float(ds["R"])
    return min(targets, key=lambda c: abs(targets[c]["R"] - R)) if targets else ""


# ------------------------------------------------------------------------------ error bars
#: the quantities whose claimed standard errors the replica check tests, per scene
REPLICA_QUANTITIES = {
    "eos": ("Z",),
    "eos_walls": ("Z",),
    "cooling": ("I_haff", "I_direct", "t0"),
    "conduction": ("kappa_bottom", "kappa_top"),
    "leidenfrost": ("F", "T_b", "com_mean", "T_b_over_T_wall", "com_mean_at_mean_T_wall", "f0_H", "Q"),
}


def kappa_per_wall(ds, window, skip):
    """kappa at each wall of one conduction run with its standard errors: the one place where the
    replica check gets kappa (the report's wall fit)."""
    f = conduction_fit(ds, window, skip)
    return {k: f[k] for k in ("kappa_bottom", "kappa_bottom_err", "kappa_top", "kappa_top_err")}


def replica_values(scene, runs, window=wallfit.FIT_WINDOW, skip=wallfit.FIT_SKIP, hydros=None):
    """One row per replica run of ``scene``: each quantity of ``REPLICA_QUANTITIES`` and its claimed error.

    ``hydros``: the Leidenfrost replicas' hydrodynamic solutions (same order), for the
    centre of mass referred to the replicas' mean wall temperature (``leidenfrost_at_mean_wall``).
    """
    if scene == "leidenfrost":
        return leidenfrost_at_mean_wall(runs, hydros)
    rows = []
    for ds in runs:
        row = {"seed": int(ds.attrs["seed"]), **_cost(ds)}
        if scene == "conduction":
            row.update(kappa_per_wall(ds, window, skip))
        else:
            for q in REPLICA_QUANTITIES[scene]:
                row[q], row[q + "_err"] = float(ds[q]), float(ds[q + "_err"])
        rows.append(row)
    return pd.DataFrame(rows)


def leidenfrost_at_mean_wall(runs, hydros=None):
    """Leidenfrost replicas' F, T_b and centre of mass, and the two of them that are comparable
    between replicas whose wall-temperature feedback settled on different T_wall.

    With the feedback on, each replica fixes its own T_wall (e.g. 1.453-1.493 for four replicas of
    the default Fig. 7 case), so they are replicas of slightly different states: their F and centre
    of mass differ by more than noise. Two quantities undo that to first order without using a
    noisy measured quantity as the regressor:

    * ``T_b_over_T_wall``: the gas temperature next to the wall in units of the wall's (the relative
      temperature jump varies little over a few % of T_wall); error T_b_err / T_wall.
    * ``com_mean_at_mean_T_wall``: com_i - (dcom/dF) (dF/dT_wall) (T_wall_i - mean T_wall), with
      dcom/dF the slope of the replicas' hydrodynamic centres of mass against their F (exact up to
      the solver's tolerance) and dF/dT_wall = -mean F / mean T_wall (T_b proportional to T_wall);
      error com_mean_err (T_wall is exact). Regressing on the measured F instead would add
      (dcom/dF) F_err of noise (about 0.5 d at the default Fig. 7 case, as large as com's own error).

    Without hydrodynamic solutions, or with fewer than two distinct F among them, the slope is
    unknown: the corrected centre of mass is NaN unless every replica has the same T_wall (then it
    is com itself). Returns one row per run (distances in d).

    Also the centre of mass's oscillation, ``f0_H`` = f0 sqrt(H/g) and ``Q``, with the segment
    jackknife's errors (``oscillation.oscillation_summary``): their dependence on T_wall is left
    out (in the linear theory at the Fig. 7 case d ln f0 / d ln F = 0.49 and Q does not change, so
    the replicas' +-1.6% of F move f0 by 0.8%, against its errors of 5-10%).
    """
    from .oscillation import run_oscillation

    rows = []
    for i, ds in enumerate(runs):
        row = {"seed": int(ds.attrs["seed"]), **_cost(ds), "T_wall": float(ds.attrs["T_wall"])}
        for q in ("F", "T_b", "com_mean"):
            row[q], row[q + "_err"] = float(ds[q]), float(ds[q + "_err"])
        osc = run_oscillation(ds)
        row.update({k: osc[k] for k in ("f0_H", "f0_H_err", "Q", "Q_err")})
        row["T_b_over_T_wall"] = row["T_b"] / row["T_wall"]
        row["T_b_over_T_wall_err"] = row["T_b_err"] / row["T_wall"]
        if hydros is not None:
            H = float(ds.attrs["Ly"])
            row["com_hydro"] = profile_summary(hydros[i]["y"].values, hydros[i]["nu"].values)["com"] * H
        rows.append(row)
    df = pd.DataFrame(rows)
    if df.empty:
        return df
    Tw, F = df["T_wall"].to_numpy(float), df["F"].to_numpy(float)
    spread = np.ptp(Tw)
    slope = np.nan
    if "com_hydro" in df and np.ptp(F) > 0:
        slope = line(F, df["com_hydro"].to_numpy(float))[1]
    dF_dTw = -F.mean() / Tw.mean()
    shift = 0.0 if spread == 0 else slope * dF_dTw * (Tw - Tw.mean())
    df["dcom_dF_hydro"] = slope
    df["com_mean_at_mean_T_wall"] = df["com_mean"] - shift
    df["com_mean_at_mean_T_wall_err"] = df["com_mean_err"]
    return df


def replica_check(scene, values, band, band_min_n):
    """Replica scatter against the claimed standard errors, per quantity.

    ``values``: ``replica_values`` rows (independent replicas of one point). For each
    quantity: n, mean, the replicas' sample std (``scatter``), the mean claimed error,
    their ratio, the 95% interval of the ratio if the claimed errors were right
    (``chi2_ratio_interval``), ``consistent`` (1 inside it) and ``met``: consistent and,
    with at least ``band_min_n`` replicas, the ratio inside ``band`` (lo, hi): the report's
    thresholds (``scripts/validation_report.py``).
    """
    rows = []
    for q in REPLICA_QUANTITIES[scene]:
        v = values[q].to_numpy(float)
        e = values[q + "_err"].to_numpy(float)
        ok = np.isfinite(v) & np.isfinite(e)
        k = int(ok.sum())
        row = {"scene": scene, "quantity": q, "n": k, "mean": np.nan, "scatter": np.nan, "mean_claimed_err": np.nan,
               "ratio": np.nan, "ratio_lo95": np.nan, "ratio_hi95": np.nan, "consistent": False, "met": False,
               "collisions": float(values["collisions"].sum()), "cpu_seconds": float(values["cpu_seconds"].sum())}
        if k >= 2:
            lo, hi = chi2_ratio_interval(k)
            s = scatter_summary(v[ok], e[ok], average="mean")
            ratio = s["ratio"]
            consistent = bool(lo <= ratio <= hi)
            in_band = (band[0] <= ratio <= band[1]) if k >= band_min_n else True
            row.update(mean=s["mean"], scatter=s["scatter"], mean_claimed_err=s["claimed"], ratio=ratio,
                       ratio_lo95=lo, ratio_hi95=hi, consistent=consistent, met=bool(consistent and in_band))
        rows.append(row)
    return pd.DataFrame(rows)
