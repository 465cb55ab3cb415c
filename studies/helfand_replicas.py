"""The equilibrium (Einstein-Helfand) kappa's error bars and lag window, against independent replicas.

Make replicas of one point (e.g. nu = 0.80, N = 4012, the validation's lengths; two at a time):

    for s in 1 2 3 4 5 6 7 8 9 10 11; do
      PYTHONPATH=$PWD/scripts nice -n 19 python scripts/simulate.py helfand --nu 0.800 --N 4000 \
        --blocks 4 --samples 1250 --lag-min 10 --lag-max 50 --collisions 5000 --equilibrate 100 \
        --seed $s --quiet --out replicas/nu0.800_N4000_s$s.nc
    done

then compare (files of one point only):

    PYTHONPATH=$PWD/scripts python studies/helfand_replicas.py replicas/*.nc [--csv out.csv]

Re-analyses every run's stored moment series (no MD): kappa / Eq. 5 for several lag windows
(collisions per particle), and for each window the replicas' standard deviation over the rms of
the runs' own block errors for 4 and 8 blocks, with the 95% interval of that ratio if the errors
were right (sqrt(chi2_{n-1}/(n - 1))). Also the running Green-Kubo integral (local slope of the
MSD) at a few lags, mean over the replicas with its standard error: a slope still growing at the
window's end would bias the window fit low. For runs long enough to follow that integral to its
plateau (and per box size, with the kinetic / collisional / cross split) see helfand_tail.py.
"""
import argparse

import numpy as np
import pandas as pd
import xarray as xr

from granular import closures
from granular.estimators import helfand as H
from granular.estimators import replicas
from granular.io import write_csv_atomic

WINDOWS = ((5, 20), (10, 50), (20, 100), (30, 150), (50, 250), (100, 500))
BLOCKS = (4, 8)
SLOPE_LAGS = (2, 5, 10, 20, 50, 100, 200)  # collisions per particle


def run_series(path):
    """(kin, col, dt, area, T, t_coll, attrs) of one helfand run file."""
    with xr.open_dataset(path) as d:
        d = d.load()
    a = d.attrs
    t = d["time"].values
    return (d["helfand_kinetic"].values, d["helfand_collisional"].values, float(t[1] - t[0]),
            float(a["Lx"]) * float(a["Ly"]), float(d["temperature"]), float(d["t_collision"]), a)


def slope_at(msd, lag, dt, norm, half_width=0.25):
    """dMSD/dtau / norm from a line over lags within +-half_width (relative) of ``lag`` samples."""
    lo, hi = max(1, int(lag * (1 - half_width))), int(np.ceil(lag * (1 + half_width)))
    if hi >= len(msd) - 1 or hi < lo + 2:
        return np.nan
    lags = np.arange(lo, hi + 1)
    return np.polyfit(lags * dt, msd[lags], 1)[0] / norm


def per_run(paths):
    rows = []
    for p in paths:
        kin, col, dt, area, T, t_coll, a = run_series(p)
        nu = float(a["nu"])
        k5 = float(closures.kappa(nu))
        row = {"file": p, "seed": int(a["seed"]), "nu": nu, "N": int(a["N"]),
               "collisions": float(a["collisions"]), "cpu_seconds": float(a["cpu_seconds"]), "kappa_eq5": k5}
        n = kin.shape[0]
        for lo, hi in WINDOWS:
            for b in BLOCKS:
                try:
                    r = H.analyse(kin, col, dt, area, T, t_coll, lo, hi, blocks=b)
                except ValueError:
                    continue
                row[f"k_{lo}_{hi}"] = r["kappa_total"] / k5
                row[f"e_{lo}_{hi}_b{b}"] = r["kappa_total_err"] / k5
        norm = 2.0 * area * T**2 * np.sqrt(T)
        msd = H.part_msds(kin, col)["total"][: n // 2]
        for L in SLOPE_LAGS:
            row[f"slope_{L}"] = slope_at(msd, L * t_coll / dt, dt, norm) / k5
        rows.append(row)
    return pd.DataFrame(rows)


def replica_check(df):
    """One row per lag window: replicas' mean kappa / Eq. 5, its standard error, and scatter / claimed."""
    n = len(df)
    lo95, hi95 = replicas.chi2_ratio_interval(n) if n >= 2 else (np.nan, np.nan)
    rows = []
    for lo, hi in WINDOWS:
        col = f"k_{lo}_{hi}"
        if col not in df or df[col].isna().all():
            continue
        row = {"window": f"{lo}-{hi}", "n": n}
        for b in BLOCKS:
            s = replicas.scatter_summary(df[col], df[f"e_{lo}_{hi}_b{b}"], average="rms")
            row.update(kappa_over_eq5=s["mean"], err=s["err"], scatter=s["scatter"])
            row[f"claimed_b{b}"] = s["claimed"]
            row[f"ratio_b{b}"] = s["ratio"]
        row.update(ratio_lo95=lo95, ratio_hi95=hi95)
        rows.append(row)
    return pd.DataFrame(rows)


def slope_table(df, ref=10):
    """Mean running Green-Kubo integral per lag, and its rise since lag ``ref`` (per run, then averaged:
    the lags of one run are correlated, so the rise's error comes from the runs' rises)."""
    rows = []
    for L in SLOPE_LAGS:
        v = df[f"slope_{L}"].dropna()
        if len(v) >= 2:
            rise = (df[f"slope_{L}"] - df[f"slope_{ref}"]).dropna()
            rows.append({"lag_collisions": L, "slope_over_eq5": v.mean(), "err": v.std(ddof=1) / np.sqrt(len(v)),
                         f"rise_since_{ref}": rise.mean(), "rise_err": rise.std(ddof=1) / np.sqrt(len(rise)),
                         "n": len(v)})
    return pd.DataFrame(rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+", help="helfand run files of one (nu, N)")
    ap.add_argument("--csv", help="write the per-run table here")
    args = ap.parse_args(argv)
    df = per_run(args.files)
    if df[["nu", "N"]].drop_duplicates().shape[0] != 1:
        raise SystemExit("files: give the replicas of one (nu, N) only")
    pd.set_option("display.width", 200)
    print(f"nu = {df.nu.iloc[0]}, N = {df.N.iloc[0]}, {len(df)} replicas (seeds {sorted(df.seed)}), "
          f"{df.collisions.sum():.3g} collisions, {df.cpu_seconds.sum():.0f} CPU s")
    print(df[["seed", "k_10_50", "e_10_50_b4", "e_10_50_b8"]].to_string(index=False, float_format="%.4f"))
    print(replica_check(df).to_string(index=False, float_format="%.4f"))
    print("running Green-Kubo integral (local MSD slope) / Eq. 5:")
    print(slope_table(df).to_string(index=False, float_format="%.4f"))
    if args.csv:
        write_csv_atomic(df, args.csv)


if __name__ == "__main__":
    main()
