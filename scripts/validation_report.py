#!/usr/bin/env python
"""The validation report: every MD measurement against the paper, independent data and itself.

    python scripts/validation_report.py --results results --config config/config.yaml \
        --out results/report/validation.md --tables results/tables/validation

Reads the run files that ``snakemake validation`` makes (the sweeps' runs plus the
extra finite-size, TC, restitution and equilibrium runs listed by
``granular.analysis.sweep.validation_runs``) and the hydrodynamic solutions, and writes
one CSV per check and a Markdown report with a verdict line per target (docs/validation.md).
Each table lists the collisions and CPU seconds of its runs; the appendix lists
the command of every run. The interpretation is in docs/validation.md.
"""
import argparse
import datetime
import json
import os
import sys

import numpy as np

from granular.io import write_csv_atomic, write_text_atomic


def parser():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--results", required=True, help="results root of the workflow")
    p.add_argument("--config", required=True, help="the workflow's config: a YAML file or an inline JSON object")
    p.add_argument("--out", required=True, help="output Markdown report")
    p.add_argument("--tables", required=True, help="output directory of the CSV tables")
    p.add_argument("--figure", help="output PNG: Z and kappa over the closures against N")
    return p


def fmt(v):
    """Four significant digits; integers as integers; NaN as blank."""
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        if not np.isfinite(v):
            return ""
        if v == int(v) and abs(v) < 1e6:
            return str(int(v))
        return f"{v:.4g}"
    return str(v)


def markdown_table(df, columns=None):
    cols = list(columns or df.columns)
    cols = [c for c in cols if c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, row in df.iterrows():
        lines.append("| " + " | ".join(fmt(row[c]) for c in cols) + " |")
    return "\n".join(lines)


def write_atomic(path, text):
    write_text_atomic(path, text)


def save(df, tables, name):
    path = os.path.join(tables, f"{name}.csv")
    write_csv_atomic(df, path)
    return path


def verdict(ok, text):
    return f"- **{'met' if ok else 'MISSED'}**: {text}"


def main(argv=None):
    args = parser().parse_args(argv)
    import pandas as pd

    from granular.analysis import sweep, validation as V
    from granular.analysis.runio import open_run

    if args.config.lstrip().startswith("{"):
        config = json.loads(args.config)
        config_name = "the workflow's config"
    else:
        from granular.analysis import configs
        config = configs.load(args.config)  # with its extends: chain
        config_name = args.config
    R = args.results
    val = config.get("validation") or {}
    extra = sweep.validation_runs(config)
    path = lambda rel: os.path.join(R, rel)  # noqa: E731
    used = []  # (file, command) of every run read

    def load(rels):
        out = []
        for rel in rels:
            ds = open_run(path(rel))
            used.append((rel, ds.attrs.get("command", ""), float(ds.attrs["collisions"])))
            out.append(ds)
        return out

    window = float(config["kappa_fit"].get("window", 0.25))
    skip = float(config["kappa_fit"].get("skip", 2.0))
    md = ["# Validation report\n",
          f"Made by `snakemake --cores 2 validation` (this file: `python scripts/validation_report.py "
          f"--results {R} --config {config_name} --out {args.out} --tables {args.tables}`) on "
          f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC. Tables: `{args.tables}/*.csv`. "
          "Errors are one standard error (block averages, 20 blocks; seeds combined where a point has several). "
          "`pull` = difference / its standard error. Interpretation: docs/validation.md.\n"]

    eos_fs = kappa_fs = None
    # ------------------------------------------------------------------ eos
    eos_main = load(sweep.run_paths(config, "eos"))
    eos_size = load(extra["finite_size_eos"])
    eos_walls = load(extra.get("eos_walls", []))
    eos = V.eos_check(eos_main + eos_size)
    save(eos, args.tables, "eos")
    n0 = int(eos_main[0].attrs["N"])  # the lattice rounds the configured N
    e0 = eos[eos["N"] == n0]
    band = e0[(e0["nu"] >= 0.75 - 1e-9) & (e0["nu"] <= 0.905 + 1e-9)]
    within = (band["dev_ahy"].abs() <= 0.002) | (band["pull_ahy"].abs() <= 1.0)
    trans = e0[(e0["nu"] >= 0.70 - 1e-9) & (e0["nu"] < 0.75 - 1e-9)]
    method = str(eos_main[0].attrs.get("pressure_method", ""))
    md += ["## Fig. 1: equation of state\n",
           f"Z from {method}, N = {n0}. References: the Alder-Hoover-Young (1968) solid-branch fit "
           "Z = 2/a + 1.90 + 0.67 a, a = nu_c/nu - 1 (nu >= 0.72); Engel et al., Phys. Rev. E 87, 042134 (2013): "
           "liquid-hexatic coexistence for 0.700 <= nu <= 0.716 at P d^2/T = 9.185, i.e. Z = 9.185 pi / (4 nu), "
           "hexatic up to 0.720. psi6 = |global bond order| of the final configuration (1: crystal).\n",
           verdict(bool(within.all()),
                   f"Z within 0.2% of AHY (or within its error bar) for 0.75 <= nu <= 0.905: "
                   f"{int(within.sum())} of {len(band)} points; deviations {band['dev_ahy'].min():+.3%} to "
                   f"{band['dev_ahy'].max():+.3%}, pulls {band['pull_ahy'].min():+.1f} to {band['pull_ahy'].max():+.1f}."),
           f"- Eqs. 1-2 (the paper's closure) over the same points: {band['dev_eq12'].min():+.2%} to "
           f"{band['dev_eq12'].max():+.2%}.",
           ]
    if len(trans):
        md.append("- melting region (Engel et al.'s phase at each nu; Z against their coexistence Z): " + "; ".join(
            f"nu = {r.nu:g} ({r.phase}, psi6 = {r.psi6:.2f}): Z = {r.Z:.4f} +- {r.Z_err:.4f}, "
            f"{r.dev_engel:+.2%} from {r.Z_engel:.4f}" for r in trans.itertuples()) + ".")
    if "Z_blocking_plateau" in e0 and (e0["Z_blocking_plateau"] >= 0).any():
        md.append(f"- blocking analysis: the 20-block error is on the plateau in "
                  f"{int((e0['Z_blocking_plateau'] == 1).sum())} of {int((e0['Z_blocking_plateau'] >= 0).sum())} runs "
                  "(else the error of the longer blocks is reported).")
    md += ["", markdown_table(e0, ["nu", "seed", "nu_bulk", "phase", "psi6", "Z", "Z_err", "reference", "Z_ref",
                                   "dev_ref", "pull_ref", "Z_ahy", "dev_ahy", "Z_eq12", "dev_eq12",
                                   "collisions", "cpu_seconds"]), ""]
    cross = V.eos_walls_against_virial(V.eos_check(eos_walls), eos) if eos_walls else pd.DataFrame()
    if len(cross):
        save(cross, args.tables, "eos_walls")
        md += ["### The wall measurement (cross-check)\n",
               "The same disks between two elastic walls (Z from the walls' momentum at the measured bulk "
               "area fraction), against the periodic virial run at the same nu and N. In the wall box the "
               "virial along x, (N T_xx + W_xx/t)/((Lx - 1) Ly), must equal the walls' pressure.\n",
               verdict(bool((cross["virial_wall_pull"].abs() < 3).all()),
                       "virial and wall pressure agree in the wall box: pulls "
                       + ", ".join(f"{r.nu:g}: {r.virial_wall_pull:+.2f}" for r in cross.itertuples()) + "."),
               "- walls against the periodic virial at equal area fraction (each against the hard-disk "
               "reference at its own nu): " + ", ".join(
                   f"{r.nu:g}: {r.walls_minus_virial:+.2%} (seed {r.seed})" if hasattr(r, "seed") else
                   f"{r.nu:g}: {r.walls_minus_virial:+.2%}" for r in cross.itertuples())
               + " (the wall layers, not N, make the difference).\n", markdown_table(cross), ""]
    if len(eos_size):
        fs = V.finite_size(eos[eos["nu"].isin(eos[eos["N"] != n0]["nu"])], "Z")
        fs = fs.merge(eos[["nu", "N", "seed", "dev_ref", "dev_eq12"]].drop_duplicates(["nu", "N"]), on=["nu", "N"])
        save(fs, args.tables, "eos_finite_size")
        eos_fs = fs
        big = eos[eos["N"] == eos["N"].max()]
        md += ["### Z at other system sizes\n",
               verdict(bool((big["dev_ref"].abs() <= 0.002).all()),
                       f"at N = {int(big['N'].iloc[0])}: Z within 0.2% of the hard-disk reference at nu = "
                       + ", ".join(f"{r.nu:g} ({r.dev_ref:+.3%} +- {r.Z_err / r.Z_ref:.3%})" for r in big.itertuples())
                       + ".\n"),
               markdown_table(fs), ""]

    # ------------------------------------------------------------------ cooling
    cool_main = load(sweep.run_paths(config, "cooling"))
    cool_eq = load(extra["equilibrium"])
    cool = V.cooling_check(cool_main, cool_eq)
    save(cool, args.tables, "cooling")
    c0 = cool[cool["r"] == float(config["cooling"].get("r", "0.99999"))]
    band = c0[(c0["nu"] >= 0.72 - 1e-9) & (c0["nu"] <= 0.90 + 1e-9)]
    md += ["## Fig. 2: free cooling\n",
           verdict(bool((band["dev_haff"].abs() <= 0.03).all()),
                   f"I (Haff) within 3% of Eq. 4 for 0.72 <= nu <= 0.90: deviations {band['dev_haff'].min():+.2%} "
                   f"to {band['dev_haff'].max():+.2%}."),
           verdict(bool((band["haff_minus_direct_rel"].abs() < 3 * band["I_haff_err"] / band["I_haff"]).all()),
                   f"Haff and direct estimates agree: |I_haff/I_direct - 1| <= "
                   f"{band['haff_minus_direct_rel'].abs().max():.1e} (their errors ~{band['I_haff_err'].div(band['I_haff']).median():.1e})."),
           ]
    if "fluct_max_ratio" in c0:
        md.append(verdict(bool((c0["fluct_max_ratio"] < 1.25).all()),
                          f"homogeneous: the largest coarse-cell density fluctuation during cooling is "
                          f"{c0['fluct_max_ratio'].min():.2f} to {c0['fluct_max_ratio'].max():.2f} times the largest in "
                          f"an equilibrium run (r = {val.get('equilibrium_r')}) with the same sampling."))
    md += ["", markdown_table(c0, ["nu", "I_haff", "I_haff_err", "I_direct", "I_eq4", "dev_haff", "pull_haff",
                                   "haff_minus_direct_rel", "cooling_fraction", "fluct_max", "fluct_max_equilibrium",
                                   "fluct_max_ratio", "collisions", "cpu_seconds"]), ""]

    # ------------------------------------------------------------------ conduction
    cond_main = load(sweep.run_paths(config, "conduction"))
    cond_size = load(extra["finite_size_conduction"])
    resti = [p for p in extra["restitution"] if "/conduction_" in p]
    cool_resti = [p for p in extra["restitution"] if "/cooling_" in p]
    cond_r = load(resti)
    cond = V.conduction_check(cond_main + cond_size + cond_r, window, skip)
    save(cond, args.tables, "conduction")
    n0 = int(cond_main[0].attrs["N"])
    r0 = float(config["conduction"].get("r", "0.99999"))
    k0 = cond[(cond["N"] == n0) & (cond["r"] == r0)]
    ratios = k0["kappa_top"] / k0["kappa_bottom"]
    ratio_mean, ratio_err = float(ratios.mean()), float(ratios.std(ddof=1) / np.sqrt(len(ratios)))
    md += ["## Figs. 3-4: thermal conductivity\n",
           f"kappa at each wall from `wallfit.wall_kappa`, the estimator of Figs. 3-4 and the tables: the wall's "
           f"flux carried to the centre of a window of {window:g} H next to the wall (after skipping {skip:g} d; "
           "kappa_fit in the config) over (2/3) |d T^1.5/dy| of a line fitted there; errors by jackknife over "
           "the run's blocks; kappa = mean of the walls.\n",
           verdict(len(k0["nu"].unique()) >= 10, f"{len(k0['nu'].unique())} area fractions from "
                   f"{k0['nu'].min():g} to {k0['nu'].max():g}, N = {n0}."),
           verdict(bool((k0["density_contrast"] < 0.02).all()),
                   f"density contrast under 2%: largest {k0['density_contrast'].max():.2%}."),
           verdict(bool((k0["wall_pull"].abs() < 2).all()),
                   f"both walls agree within 2 sigma: pulls {k0['wall_pull'].min():+.1f} to {k0['wall_pull'].max():+.1f};"
                   f" kappa_top/kappa_bottom = {ratio_mean:.3f} +- {ratio_err:.3f} (mean over runs, its standard error)."),
           f"- energy balance (q_bottom - q_top) / bulk loss (Eq. 4 with the measured T^1.5): "
           f"{k0['energy_balance'].min():.2f} to {k0['energy_balance'].max():.2f}; fluxes are carried to the "
           "fit windows' centres through that loss.",
           f"- deviation from Eq. 5: {k0['dev_eq5'].min():+.1%} to {k0['dev_eq5'].max():+.1%} "
           f"(mean {k0['dev_eq5'].mean():+.1%}); temperature jumps: hot wall {k0['T_jump_bottom_rel'].min():.1%}"
           f" to {k0['T_jump_bottom_rel'].max():.1%} of T_hot, cold wall {k0['T_jump_top_rel'].min():.1%} to "
           f"{k0['T_jump_top_rel'].max():.1%} of T_cold.\n",
           markdown_table(k0, ["nu", "seed", "g", "kappa_bottom", "kappa_bottom_err", "kappa_top", "kappa_top_err",
                               "kappa", "kappa_err", "kappa_eq5", "dev_eq5", "pull_eq5", "dev_eq5_local", "wall_pull",
                               "density_contrast", "energy_balance", "T_jump_bottom", "T_jump_top", "collisions",
                               "cpu_seconds"]), ""]
    fit = V.dense_coefficient_fit(k0).assign(N=n0)
    for n_big in sorted(set(cond["N"]) - {n0}):
        big = cond[(cond["N"] == n_big) & (cond["r"] == r0)]
        if big["nu"].nunique() >= 2:  # the bigger boxes: the dense prefactor alone (one parameter)
            fit = pd.concat([fit, V.dense_coefficient_fit(big).iloc[:1].assign(N=n_big)], ignore_index=True)
    save(fit, args.tables, "kappa_dense_coefficient")
    md += ["### Eq. 5's dense coefficient fitted to these points\n", markdown_table(fit), ""]
    windows = val.get("fit_windows") or [window]
    skips = val.get("fit_skips") or [skip]
    sens = V.fit_window_sensitivity(cond_main, windows, skips, window, skip)
    sens = sens.merge(k0[["nu", "seed"]], on=["nu", "seed"])
    save(sens, args.tables, "kappa_fit_windows")
    summ = (sens.groupby(["window", "skip"])[["ratio_bottom", "ratio_top"]]
            .agg(["mean", "min", "max"]).reset_index())
    summ.columns = ["_".join(c).strip("_") for c in summ.columns]
    md += ["### Wall-fit window\n",
           f"kappa at each wall for other windows (fraction of H) and skips (d), as the ratio to the "
           f"default ({window:g}, {skip:g}); mean, min and max over the {len(k0)} runs "
           f"(per run: `{args.tables}/kappa_fit_windows.csv`).\n", markdown_table(summ), ""]
    prof = pd.concat([V.local_kappa_profile(d) for d in cond_main + cond_size
                      if float(d.attrs["r"]) == r0], ignore_index=True)
    save(prof, args.tables, "kappa_local_profile")
    pos = (prof.assign(position=prof.groupby(["nu", "N", "seed"]).cumcount())
           .groupby(["N", "position"])[["y_over_H", "kappa_over_eq5"]].agg(["mean", "std", "count"]).reset_index())
    pos.columns = ["_".join(c).strip("_") for c in pos.columns]
    pos["kappa_over_eq5_stderr"] = pos["kappa_over_eq5_std"] / np.sqrt(pos["kappa_over_eq5_count"])
    md += ["### kappa along the height\n",
           "Slopes of T^1.5 in windows of 0.15 H at seven heights, flux there (the nearer wall's flux carried "
           "through the bulk loss), over Eq. 5 at the smoothed local area fraction; mean and scatter over the runs of "
           f"each size (per run: `{args.tables}/kappa_local_profile.csv`). The wall fits use the end windows.\n",
           markdown_table(pos[["N", "y_over_H_mean", "kappa_over_eq5_mean", "kappa_over_eq5_stderr",
                               "kappa_over_eq5_std", "kappa_over_eq5_count"]]), ""]
    if len(cond_size):
        sized_nu = cond[(cond["N"] != n0)]["nu"].unique()
        fs = V.finite_size(cond[cond["nu"].isin(sized_nu) & (cond["r"] == r0)], "kappa")
        fs = fs.merge(cond[["nu", "N", "kappa_eq5", "dev_eq5", "density_contrast", "H"]].drop_duplicates(["nu", "N"]),
                      on=["nu", "N"])
        save(fs, args.tables, "kappa_finite_size")
        kappa_fs = fs
        nmax = int(fs["N"].max())
        top = fs[fs["N"] == nmax]
        md += ["### Finite size: kappa at several system sizes\n",
               f"- kappa(N = {n0}) / kappa(N = {nmax}): "
               + ", ".join(f"{r.nu:g}: {getattr(r, f'ratio_to_N{nmax}'):.3f}" for r in fs[fs['N'] == n0].itertuples())
               + f"; at N = {nmax} against Eq. 5: "
               + ", ".join(f"{r.nu:g}: {r.dev_eq5:+.1%} +- {r.kappa_err / r.kappa_eq5:.1%}" for r in top.itertuples())
               + ".\n", markdown_table(fs), ""]
    if len(cond_r):
        rr = V.restitution(cond[(cond["N"] == n0) & cond["nu"].isin([float(val["restitution"]["conduction"])])
                                & (cond["seed"] == int(config["conduction"]["seeds"][0]))], "kappa")
        cr = V.cooling_check(load(cool_resti) + [d for d in cool_main if abs(float(d.attrs["nu"]) -
                                                  float(val["restitution"]["cooling"])) < 1e-9
                                                  and int(d.attrs["seed"]) == int(config["cooling"]["seeds"][0])])
        ir = V.restitution(cr, "I_haff")
        save(rr, args.tables, "restitution_kappa")
        save(ir, args.tables, "restitution_cooling")
        md += ["### Restitution: the quasi-elastic limit\n", markdown_table(rr), "", markdown_table(ir), ""]

    # ------------------------------------------------------------------ equilibrium kappa
    if config.get("helfand"):
        md += helfand_section(config, extra, load, cond[cond["r"] == r0], prof, args.tables, R)

    # ------------------------------------------------------------------ leidenfrost
    lf_rel = sweep.run_paths(config, "leidenfrost") + extra["finite_size_leidenfrost"] + extra["tc"]
    lf = load(lf_rel)
    hydro_rel = [p.replace("runs/leidenfrost/", "hydro/") for p in lf_rel]
    hy = [open_run(path(p)) for p in hydro_rel]
    cases = [os.path.basename(p).split("_")[0] for p in lf_rel]
    targets = {c: {k: float(v[k]) for k in ("R", "F", "f")} for c, v in config["leidenfrost"]["cases"].items()}
    lt = V.leidenfrost_check(lf, hy, targets, cases)
    save(lt, args.tables, "leidenfrost")
    md += ["## Figs. 5 and 7: the Leidenfrost state, MD against hydrodynamics\n",
           "Hydrodynamic solution for each run's measured (R, F, f). Heights in units of H, T in units of T_b; "
           "cluster top/bottom = height where nu falls to half its maximum.\n"]
    for case in sorted(set(cases)):
        sub = lt[(lt["case"] == case) & (lt["tc"] == 0)
                 & (lt["N"] == int(lf[cases.index(case)].attrs["N"]))]
        if len(sub) == 0:
            continue
        w = 1 / sub["F_err"] ** 2
        Fm, eF = float((w * sub["F"]).sum() / w.sum()), float(w.sum() ** -0.5)
        md.append(verdict(abs(Fm / targets[case]["F"] - 1) <= 0.02,
                          f"{case}: F = {Fm:.4f} +- {eF:.4f} over {len(sub)} run(s) against the paper's "
                          f"{targets[case]['F']:g} ({Fm / targets[case]['F'] - 1:+.1%})."))
    if extra["tc"]:
        case = val["tc"]["case"]
        n_case = int(lf[cases.index(case)].attrs["N"])
        sub = lt[(lt["case"] == case) & (lt["N"] == n_case)]
        md.append(f"- TC model ({case}): " + "; ".join(
            f"t_c = {r.tc:g}, seed {r.seed} (elastic fraction {r.tc_elastic_fraction:.1e}): nu_max {r.nu_max_md:.4f}, "
            f"top {r.y_top_md:.3f} H, T_at_max {r.T_at_max_md:.2e} T_b, F {r.F:.4f} +- {r.F_err:.4f}"
            for r in sub.itertuples()))
    md += ["", markdown_table(lt, ["case", "N", "tc", "seed", "T_wall", "T_b", "T_jump_rel", "F", "F_err", "dev_F",
                                   "nu_max_md", "nu_max_hydro", "dnu_max_rel", "y_top_md", "y_top_hydro", "dy_top",
                                   "y_bottom_md", "y_bottom_hydro", "T_at_max_md", "T_at_max_hydro", "T_min_md",
                                   "T_min_hydro", "gap_ratio", "six_fold_fraction", "com_md", "com_hydro",
                                   "com_amplitude_d", "collisions",
                                   "cpu_seconds"]), ""]

    # ------------------------------------------------------------------ error bars against replicas
    rep_tables = []
    for scene in sweep.REPLICA_SCENES:
        rels = extra.get(f"replicas_{scene}", [])
        if not rels:
            continue
        vals = V.replica_values(scene, load(rels), window, skip)
        chk = V.replica_check(scene, vals)
        chk.insert(1, "point", sweep.replica_spec(config, scene)[0])
        save(vals, args.tables, f"replicas_{scene}")
        rep_tables.append(chk)
    if rep_tables:
        rep = pd.concat(rep_tables, ignore_index=True)
        save(rep, args.tables, "replica_ratios")
        md += ["## Error bars against independent replicas\n",
               "At one point per scene, n independent runs (different seeds: other velocities, for fluids other "
               "configurations after equilibration). ratio = the replicas' sample standard deviation over the "
               "mean of their claimed standard errors; if the claimed errors are right, ratio^2 (n - 1) ~ "
               "chi2(n - 1), and the 95% interval of the ratio is [ratio_lo95, ratio_hi95]. met: "
               "the ratio lies inside that interval and, with n >= 8, inside 0.7-1.4. kappa per wall from "
               "the wall fit above.\n"]
        for r in rep.itertuples():
            md.append(verdict(bool(r.met), f"{r.scene} {r.quantity} at {r.point}: ratio = {r.ratio:.2f} over "
                              f"{r.n} replicas (95% interval if right: {r.ratio_lo95:.2f}-{r.ratio_hi95:.2f}); "
                              f"scatter {r.scatter:.4g}, mean claimed error {r.mean_claimed_err:.4g}."))
        md += ["", markdown_table(rep, ["scene", "point", "quantity", "n", "mean", "scatter", "mean_claimed_err",
                                        "ratio", "ratio_lo95", "ratio_hi95", "consistent", "met", "collisions",
                                        "cpu_seconds"]), ""]

    if args.figure:
        from granular.plotting.validation import plot_finite_size

        plot_finite_size(eos_fs, kappa_fs, [args.figure])
        md += [f"Finite-size figure: `{args.figure}`.\n"]

    # ------------------------------------------------------------------ appendix
    total_c = sum(c for _, _, c in used)
    md += ["## Appendix: the runs and their commands\n",
           f"{len(used)} runs, {total_c:.3g} collisions in all.\n", "```"]
    md += [cmd or f"(no command recorded: {f})" for f, cmd, _ in used]
    md += ["```", ""]
    write_atomic(args.out, "\n".join(md))
    print(f"wrote {args.out} and {args.tables}/*.csv", file=sys.stderr)
    return 0


def helfand_section(config, extra, load, walls, prof, tables, root):
    """Equilibrium kappa (Einstein-Helfand) against Eq. 5 and the thermal walls; the split of the walls' deficit."""
    import xarray as xr

    from granular import closures
    from granular.analysis import collect, helfand as HF
    from granular.analysis import sweep

    rels = sweep.run_paths(config, "helfand") + extra.get("finite_size_helfand", [])
    runs = load(rels)
    paths = [os.path.join(root, r) for r in rels]
    ds = collect.collect_runs(paths, "helfand") if runs else xr.Dataset()
    pts = HF.points(ds, closures)
    save(pts, tables, "kappa_helfand")
    chk = HF.error_check(pts)
    h = config["helfand"]
    md = ["## Fig. 4, second method: equilibrium kappa (Einstein-Helfand moment)\n",
          f"Elastic periodic box, no walls, no gravity; kappa / sqrt(T) from the slope of the energy moment's "
          f"mean-squared increment in lags of {h.get('lag_min', 10)}-{h.get('lag_max', 50)} collisions per particle; "
          f"error from the scatter of {len(h['seeds'])} seeds (`{tables}/kappa_helfand.csv`).\n",
          verdict(bool(np.all(np.abs(pts["pull_eq5"]) < 3)) if len(pts) else False,
                  f"against Eq. 5 within 3 sigma at every point: deviations "
                  f"{pts['dev_eq5'].min():+.1%} to {pts['dev_eq5'].max():+.1%}, pulls {pts['pull_eq5'].min():+.1f} "
                  f"to {pts['pull_eq5'].max():+.1f}." if len(pts) else "no runs."),
          verdict(abs(chk["ratio_rms"] - 1) < 3 * chk["expected_spread"] if chk["points"] else False,
                  f"block errors against the replicas' scatter: rms(scatter / claimed) = {chk['ratio_rms']:.2f} over "
                  f"{chk['points']} points (1 +- {chk['expected_spread']:.2f} expected if the block errors are right)."),
          markdown_table(pts, ["nu", "N", "n_seeds", "kappa", "kappa_err", "kappa_eq5", "dev_eq5", "pull_eq5",
                               "kappa_enskog", "scatter_over_claimed", "kappa_kinetic", "kappa_collisional",
                               "kappa_cross", "growth_kinetic", "growth_kinetic_err", "tau0_collisional",
                               "collisions", "cpu_seconds"]), ""]
    # the thermal walls' own error bars against their replicas (the representative point has several seeds)
    rep = walls.groupby(["nu", "N"]).filter(lambda g: len(g) >= 2)
    if len(rep):
        rows = [HF.replica_summary(g["kappa"], g["kappa_err"]) | {"nu": nu, "N": n}
                for (nu, n), g in rep.groupby(["nu", "N"])]
        md += ["- thermal walls, points with several seeds: " + "; ".join(
            f"nu = {r['nu']:g}, N = {r['N']}: scatter / claimed = {r['ratio']:.2f} over {r['n']} seeds" for r in rows)
            + " (the replicas' combined error takes the larger of the two).\n"]
    split = HF.split_of_deficit(walls, prof, pts)
    save(split, tables, "kappa_split")
    md += ["### Where the thermal walls' deficit comes from\n",
           "All over Eq. 5 at the run's area fraction: the wall fit (mean of the walls), the end and interior "
           "0.15 H windows of the local slope profile, the equilibrium kappa at the nearest and the largest "
           "equilibrium size. wall_layers = interior - wall fit; gradient_gravity = equilibrium (nearest N) - "
           "interior; finite_size_bulk = equilibrium (largest N) - equilibrium (nearest N).\n",
           markdown_table(split), ""]
    return md


if __name__ == "__main__":
    from granular.analysis import entry

    # the results root is the report's grandparent (<results>/report/validation.md)
    entry.run(main, globals(), lambda smk: ["--results", os.path.dirname(os.path.dirname(smk.output.report)),
                                            "--config", smk.params.config,
                                            "--out", smk.output.report, "--tables", smk.params.tables,
                                            "--figure", smk.output.figure])
