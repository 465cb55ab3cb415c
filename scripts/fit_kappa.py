"""kappa(nu) from the conduction runs: wall fits, Eq. (5) with free coefficients, residuals.

    python scripts/fit_kappa.py --dataset results/datasets/conduction.nc --window 0.2 --skip 1 \
        --walls results/fits/kappa_walls.nc --fit results/fits/kappa_fit.nc \
        --table results/tables/kappa_fit.csv --html results/tables/kappa_fit.html

1. Each run: kappa at each wall from the one estimator, granular.estimators.wallfit.wall_kappa
   (the wall's flux carried to the centre of a window of ``--window`` H next to the wall, the
   first ``--skip`` diameters left out, over (2/3)|slope of T^1.5| there; jackknife errors).
2. Replicas combined per point; Eq. (5)'s form fitted with its dense-branch
   coefficients free (c1 = a, c2 = a b; the paper has a = 3/2, b = 2), and the
   paper's fixed form compared, with residuals (granular.analysis.kappa_fit).
"""
import argparse
import sys

import numpy as np
import pandas as pd
import xarray as xr

from granular.workflow import entry
from granular.io import write_csv_atomic, write_text_atomic


def parser():
    from granular.estimators.wallfit import FIT_SKIP, FIT_WINDOW

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--dataset", required=True, help="collected conduction dataset")
    p.add_argument("--window", type=float, default=FIT_WINDOW, help="fit window next to each wall, fraction of H")
    p.add_argument("--skip", type=float, default=FIT_SKIP, help="diameters next to each wall left out")
    p.add_argument("--walls", required=True, help="output: per-run wall fits (netCDF)")
    p.add_argument("--fit", required=True, help="output: per-point Eq. (5) comparison and fit (netCDF)")
    p.add_argument("--table", required=True, help="output: CSV of the fit per point")
    p.add_argument("--coefficients", required=True, help="output: CSV of the fitted coefficients")
    p.add_argument("--html", required=True, help="output: HTML of the fit (report)")
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    from granular import closures
    from granular.analysis import collect, kappa_fit, tables, wallfit
    from granular.analysis.combine import combine_points
    from granular.closures import NU_C

    with xr.open_dataset(args.dataset) as ds:
        ds = ds.load()
    walls = wallfit.kappa_wall_fits(ds, window=args.window, skip=args.skip)
    collect.write_atomic(walls, args.walls)

    df = pd.DataFrame({k: walls[k].values for k in ("nu", "g", "kappa", "kappa_err", "collisions", "cpu_seconds")})
    pts = combine_points(df, "kappa", "kappa_err")
    nu, k, e = pts["nu"].values, pts["kappa"].values, pts["kappa_err"].values
    fixed = kappa_fit.fixed_form_residuals(nu, k, e, closures.kappa)
    try:
        free = kappa_fit.fit_eq5(nu, k, e, closures.kappa_enskog, closures.m_interp)
        free_model = kappa_fit.eq5_form(nu, free["c1"], free["c2"], closures.kappa_enskog, closures.m_interp)
        note = ""
    except ValueError as exc:  # too few points (tiny config): report, do not invent a fit
        free = {key: np.nan for key in ("c1", "c2", "c1_err", "c2_err", "cov_c1_c2", "a", "a_err", "b", "b_err",
                                        "chi2", "chi2_red")}
        free.update({"dof": 0, "n": len(nu)})
        free_model = np.full_like(nu, np.nan)
        note = f"free fit not possible: {exc}"
        print(note)

    out = xr.Dataset(coords={"point": np.arange(len(nu))})
    def put(name, vals, units, long_name):
        out[name] = ("point", np.asarray(vals, float), {"units": units, "long_name": long_name})
    put("nu", nu, "1", "nominal area fraction")
    put("g", pts["g"].values, "d / t_ref^2", "gravity")
    put("kappa", k, "1", "measured kappa(nu) (replicas combined)")
    put("kappa_err", e, "1", "standard error of kappa")
    put("kappa_eq5", fixed["model"], "1", "Eq. (5), paper's coefficients")
    put("rel_residual_eq5", fixed["rel_residual"], "1", "(kappa - Eq5)/Eq5")
    put("pull_eq5", fixed["pull"], "1", "(kappa - Eq5)/kappa_err")
    put("kappa_free_fit", free_model, "1", "Eq. (5) form with fitted coefficients")
    put("rel_residual_free", (k - free_model) / free_model, "1", "(kappa - free fit)/free fit")
    put("kappa_enskog", closures.kappa_enskog(nu), "1", "Enskog kappa_E")
    put("nu_c_minus_nu", NU_C - nu, "1", "nu_c - nu")
    out.attrs.update({key: float(v) for key, v in free.items()})
    out.attrs.update({"paper_c1": kappa_fit.PAPER_C1, "paper_c2": kappa_fit.PAPER_C2,
                      "eq5_chi2_per_point": fixed["chi2_per_point"], "note": note,
                      "model": "kappa = kappa_E + m [nu_c (c1 nu_c + c2 nu)/(nu_c - nu) - kappa_E]; "
                               "paper: c1 = 3/2, c2 = 3 (a = c1, b = c2/c1 = 2)",
                      "fit_window_fraction_of_height": args.window, "fit_skip_diameters": args.skip})
    collect.write_atomic(out, args.fit)

    table = out.to_dataframe().reset_index(drop=True)
    table["n_replicas"] = pts["n_replicas"].values
    coef = pd.DataFrame([
        {"coefficient": "a = c1", "paper": 1.5, "fit": free["a"], "stderr": free["a_err"]},
        {"coefficient": "b = c2/c1", "paper": 2.0, "fit": free["b"], "stderr": free["b_err"]},
        # the data (nu >= 0.75, nu/nu_c >= 0.83) fix c1 + c2 nu/nu_c much better than c1, c2 alone
        {"coefficient": "c1 + c2 = a (1 + b)", "paper": 4.5, "fit": free["c1"] + free["c2"],
         "stderr": float(np.sqrt(max(free["c1_err"] ** 2 + free["c2_err"] ** 2 + 2 * free["cov_c1_c2"], 0.0)))
         if np.isfinite(free["c1"]) else np.nan},
        {"coefficient": "chi2/dof (free fit)", "paper": np.nan, "fit": free["chi2_red"], "stderr": np.nan},
        {"coefficient": "chi2/point (paper's form)", "paper": fixed["chi2_per_point"], "fit": np.nan,
         "stderr": np.nan},
    ])
    for frame, path in ((table, args.table), (coef, args.coefficients)):
        write_csv_atomic(frame, path)
    write_text_atomic(args.html, tables.to_html(coef, "Eq. (5): dense-branch coefficients, free fit vs paper",
                                                sections=[("kappa per point: residuals of Eq. (5) and of the "
                                                           "free fit", table)], note=note))
    print(f"kappa: {walls.sizes['run']} runs, {len(nu)} points; free fit a = {free['a']:.4g} +- {free['a_err']:.2g}, "
          f"b = {free['b']:.4g} +- {free['b_err']:.2g}; Eq. 5 chi2/point = {fixed['chi2_per_point']:.3g}")


def from_snakemake(smk):
    return ["--dataset", smk.input.dataset, "--window", smk.params.window, "--skip", smk.params.skip,
            "--walls", smk.output.walls, "--fit", smk.output.fit, "--table", smk.output.table,
            "--coefficients", smk.output.coefficients, "--html", smk.output.html]


if __name__ == "__main__":
    sys.exit(entry.run(main, globals(), from_snakemake))
