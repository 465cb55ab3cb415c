"""kappa's error bars against the scatter of independent replicas (docs/validation.md).

Make the replicas (the default conduction point, seeds 101..108; two at a time):

    for s in 101 102 103 104 105 106 107 108; do
      PYTHONPATH=$PWD/scripts nice -n 5 python scripts/simulate.py conduction --nu 0.870 --N 4000 \
        --r 0.99999 --T-hot 3 --T-cold 1 --aspect 1 --bin-width 1.0 --equilibrate 2000 --collisions 8000 \
        --blocks 20 --samples 10 --seed $s --quiet --out replicas/s$s.nc
    done

then compare:

    PYTHONPATH=$PWD/scripts python benchmarks/kappa_replicas.py replicas/s1*.nc [--csv out.csv]

For kappa_bottom, kappa_top, their mean and ratio (and the flux and slope they are made of):
the replicas' standard deviation over the mean claimed (jackknife) error, with the 95% interval
of that ratio for n - 1 degrees of freedom if the errors were right (sqrt(chi2_{n-1}/(n - 1))),
for the jackknife over every block and over 10, 5 and 4 groups of blocks (a blocking analysis:
a ratio that falls with fewer, longer groups means the blocks are correlated). Also the replicas'
mean with its standard error, against Eq. 5 at the nominal and at the measured bulk area fraction.
"""
import argparse

import numpy as np
import pandas as pd
import xarray as xr

from granular import closures
from granular.analysis.wallfit import wall_kappa_of_run
from granular.estimators import replicas
from granular.io import write_csv_atomic

QUANTITIES = ("kappa_bottom", "kappa_top", "kappa", "kappa_asymmetry", "flux_bottom", "flux_top",
              "slope_bottom", "slope_top")
GROUPS = (20, 10, 5, 4)


def per_run(paths, window, skip):
    rows = []
    for p in paths:
        with xr.open_dataset(p) as d:
            d = d.load()
        row = {"file": p, "seed": int(d.attrs["seed"]), "nu": float(d.attrs["nu"]), "N": int(d.attrs["N"]),
               "nu_bulk": float(d["nu_bulk"]), "collisions": float(d.attrs["collisions"]),
               "cpu_seconds": float(d.attrs["cpu_seconds"])}
        nb = int(d.sizes["block"])
        for g in [g for g in GROUPS if g <= nb]:
            r = wall_kappa_of_run(d, window, skip, groups=g)
            for q in QUANTITIES:
                row[q] = r[q]
                row[f"{q}_err_g{g}"] = r[q + "_err"]
            row["energy_balance"] = r["energy_balance"]
        rows.append(row)
    return pd.DataFrame(rows)


def replica_check(df):
    """Rows per quantity: replicas' mean, its standard error, scatter, mean claimed error per grouping,
    ratio scatter / claimed and the 95% interval of that ratio for correct errors
    (granular.estimators.replicas, as the validation report's replica check)."""
    n = len(df)
    lo, hi = replicas.chi2_ratio_interval(n)
    out = []
    for q in QUANTITIES:
        row = {"quantity": q, "n_replicas": n, "mean": np.nan, "mean_err": np.nan, "scatter": np.nan,
               "ratio_95_low": lo, "ratio_95_high": hi}
        for g in GROUPS:
            if f"{q}_err_g{g}" in df:
                s = replicas.scatter_summary(df[q], df[f"{q}_err_g{g}"], average="mean")
                row.update(mean=s["mean"], mean_err=s["err"], scatter=s["scatter"])
                row[f"claimed_g{g}"] = s["claimed"]
                row[f"ratio_g{g}"] = s["ratio"]
        out.append(row)
    return pd.DataFrame(out)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", help="conduction run files of one point (independent seeds)")
    p.add_argument("--window", type=float, default=0.25)
    p.add_argument("--skip", type=float, default=2.0)
    p.add_argument("--csv", help="write the per-run values here")
    args = p.parse_args(argv)
    if len(args.runs) < 3:
        raise SystemExit(f"runs: {len(args.runs)} files; a scatter needs at least 3 replicas")
    df = per_run(args.runs, args.window, args.skip)
    if df[["nu", "N"]].drop_duplicates().shape[0] != 1:
        raise SystemExit("runs: the files are not replicas of one (nu, N) point")
    if args.csv:
        write_csv_atomic(df, args.csv, float_format=None)
    pd.set_option("display.width", 250)
    cols = ["seed", "kappa_bottom", "kappa_bottom_err_g20", "kappa_top", "kappa_top_err_g20", "kappa_asymmetry",
            "kappa_asymmetry_err_g20", "energy_balance", "nu_bulk", "collisions", "cpu_seconds"]
    print(df[cols].to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    print()
    print(replica_check(df).to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    nu, nub = float(df["nu"].iloc[0]), float(df["nu_bulk"].mean())
    k = df["kappa"]
    print(f"\nkappa (mean of walls and replicas) = {k.mean():.4g} +- {k.std(ddof=1) / np.sqrt(len(k)):.2g}; "
          f"Eq. 5: {float(closures.kappa(nu)):.4g} at nu = {nu:g} ({k.mean() / float(closures.kappa(nu)) - 1:+.1%}), "
          f"{float(closures.kappa(nub)):.4g} at nu_bulk = {nub:.4f} ({k.mean() / float(closures.kappa(nub)) - 1:+.1%}); "
          f"CPU {df['cpu_seconds'].sum():.0f} s, {df['collisions'].sum():.3g} collisions in all")


if __name__ == "__main__":
    main()
