#!/usr/bin/env python
"""The validation report: every MD measurement against the paper, independent data and itself.

    python scripts/validation_report.py --eos RUN.nc ... --cooling ... --conduction ... \
        --leidenfrost RUN.nc ... --hydro SOLUTION.nc ... --cases fig5 ... --targets '{"fig5": {...}}' \
        --out results/report/validation.md --tables results/tables/validation [--figure FIG.png]

Reads the run files that ``snakemake validation`` makes, named by check (one option per
input of ``granular.workflow.sweep.validation_inputs``: the sweeps' runs plus the extra
finite-size, TC, restitution, equilibrium and replica runs) and the hydrodynamic solutions
of the Leidenfrost runs, and writes one CSV per check and a Markdown report with a verdict
line per target (docs/validation.md). Each table lists the collisions and CPU seconds of its
runs; the appendix lists the command of every run. The rule's log holds the full command.
The interpretation is in docs/validation.md.
"""
import argparse
import datetime
import json
import os
import sys

import numpy as np

from granular.io import write_csv_atomic, write_text_atomic
from granular.workflow import entry
# ------------------------------------------------------------------ verdict thresholds
# Every number a verdict compares against, in one place (docs/validation.md gives the reasons).
EOS_AHY_BAND = (0.75, 0.905)  # nu where Z is held to the Alder-Hoover-Young solid-branch fit
EOS_AHY_TOL = 0.002  # ... within this relative deviation or one standard error
EOS_MELTING_BAND = (0.70, 0.75)  # nu of the melting region (Engel et al.'s phases), lower edge included
LIU_APART_BELOW = 0.78  # nu under which Liu's refit and AHY differ by more than 0.07% (listed point by point)
EOS_BIG_N_TOL = 0.002  # Z at the biggest N against the hard-disk reference
WALL_VIRIAL_PULL = 3  # the wall box's virial against its walls' pressure
COOLING_BAND = (0.72, 0.90)  # nu where the heat loss is held to Eq. 4
COOLING_HAFF_TOL = 0.03  # ... within this relative deviation
COOLING_AGREE_SIGMAS = 3  # Haff and direct estimates agree within this many of their errors
COOLING_FLUCT_RATIO = 1.25  # homogeneous: cooling density fluctuation below this times the equilibrium one
ENGEL_QUOTED = (0.700, 0.710, 0.720)  # Engel et al.'s pressures quoted in the Fig. 1 section
CONDUCTION_MIN_POINTS = 10  # area fractions of the conduction sweep
CONDUCTION_MAX_CONTRAST = 0.02  # density contrast between the skipped wall layers
CONDUCTION_WALL_PULL = 2  # the two walls' mean kappa ratio agrees with 1 within this many of its errors ...
WALL_PULLS_MIN_P = 0.01  # ... and the runs' pulls from 1 are not too many for chi2 (p-value above this)
HELFAND_PULL = 3  # equilibrium kappa against Eq. 5
HELFAND_SPREAD_SIGMAS = 3  # rms(scatter / claimed) within this many expected spreads of 1
LEIDENFROST_F_TOL = 0.02  # measured F against the paper's
REPLICA_BAND = (0.7, 1.4)  # replicas' scatter over the claimed error ...
REPLICA_BAND_MIN_N = 8  # ... held to the band from this many replicas on
LOCAL_PROFILE_WIDTH = 0.15  # kappa along the height: windows of this fraction of H ...
LOCAL_PROFILE_POINTS = 7  # ... at this many heights
_WORDS = {5: "five", 6: "six", 7: "seven", 8: "eight", 9: "nine"}

#: the named run inputs (sweep.validation_inputs), in the order the report reads them
INPUTS = {
    "eos": "the eos sweep's runs (Fig. 1)",
    "eos_finite_size": "eos runs at other N",
    "eos_walls": "eos runs between elastic walls (the wall-pressure cross-check)",
    "cooling": "the cooling sweep's runs (Fig. 2)",
    "cooling_equilibrium": "effectively elastic cooling runs (the equilibrium density fluctuations)",
    "conduction": "the conduction sweep's runs (Figs. 3-4)",
    "conduction_finite_size": "conduction runs at other N",
    "conduction_restitution": "conduction runs at other r",
    "cooling_restitution": "cooling runs at other r",
    "helfand": "equilibrium-kappa runs (the sweep's, then other N)",
    "leidenfrost": "Leidenfrost runs (the cases', then other N and t_c); --hydro and --cases follow their order",
    "replicas_eos": "independent replicas of the eos replica point",
    "replicas_eos_walls": "independent replicas of the wall measurement",
    "replicas_cooling": "independent replicas of the cooling replica point",
    "replicas_conduction": "independent replicas of the conduction replica point",
    "replicas_leidenfrost": "independent replicas of the Leidenfrost replica case",
}


def _option(name):
    return "--" + name.replace("_", "-")


def parser():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    for name, what in INPUTS.items():
        p.add_argument(_option(name), dest=name, nargs="*", default=[], metavar="RUN", help=what)
    p.add_argument("--hydro", nargs="*", default=[], metavar="SOLUTION",
                   help="hydrodynamic solution of each --leidenfrost run (same order)")
    p.add_argument("--replica-hydro", nargs="*", default=[], metavar="SOLUTION",
                   help="hydrodynamic solution of each --replicas-leidenfrost run (same order)")
    p.add_argument("--ecmc-table", help="tables/eos_ecmc.csv: the eos box by event-chain Monte Carlo against the EDMD virial")
    p.add_argument("--cases", nargs="*", default=[], help="case label of each --leidenfrost run (same order)")
    p.add_argument("--targets", default="{}", help="JSON {case: {R, F, f}}: the paper's values")
    p.add_argument("--tc-case", help="the case run at other t_c (validation.tc.case), if any")
    p.add_argument("--replica-points", default="{}", help="JSON {scene: point}: the replica point's label")
    p.add_argument("--window", type=float, required=True, help="wall-fit window, fraction of H (kappa_fit.window)")
    p.add_argument("--skip", type=float, required=True, help="wall layers left out, d (kappa_fit.skip)")
    p.add_argument("--fit-windows", type=float, nargs="*", help="other wall-fit windows to compare (default: --window)")
    p.add_argument("--fit-skips", type=float, nargs="*", help="other skips to compare (default: --skip)")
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


def verdict(ok, text):
    return f"- **{'met' if ok else 'MISSED'}**: {text}"


class Report:
    """What every section shares: the tables' folder, the fit settings, and the runs read so far."""

    def __init__(self, tables, window, skip):
        self.tables, self.window, self.skip = tables, window, skip
        self.used = []  # (file, command, collisions) of every run read, for the appendix

    def load(self, paths):
        from granular.analysis.runio import open_run

        out = []
        for path in paths:
            ds = open_run(path)
            self.used.append((path, ds.attrs.get("command", ""), float(ds.attrs["collisions"])))
            out.append(ds)
        return out

    def save(self, df, name):
        path = os.path.join(self.tables, f"{name}.csv")
        os.makedirs(self.tables, exist_ok=True)
        write_csv_atomic(df, path)
        return path


def header(args):
    return ["# Validation report\n",
            f"Made by `snakemake --cores 2 validation` on {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M}"
            f" UTC (`python scripts/validation_report.py ... --out {args.out} --tables {args.tables}`: the full "
            f"command is in the rule's log). Tables: `{args.tables}/*.csv`. "
            "Errors are one standard error (block averages, 20 blocks; seeds combined where a point has several). "
            "`pull` = difference / its standard error. Interpretation: docs/validation.md.\n"]


# ------------------------------------------------------------------ Fig. 1
def eos_section(rep, main_paths, size_paths, walls_paths):
    """Z against the hard-disk references; the wall cross-check; other N. Returns (lines, finite-size table)."""
    import pandas as pd

    from granular import closures
    from granular.analysis import validation as V, validation_summary as S

    eos_main, eos_size, eos_walls = rep.load(main_paths), rep.load(size_paths), rep.load(walls_paths)
    eos = V.eos_check(eos_main + eos_size)
    rep.save(eos, "eos")
    n0 = int(eos_main[0].attrs["N"])  # the lattice rounds the configured N
    s = S.eos_summary(eos, n0, EOS_AHY_BAND, EOS_AHY_TOL, EOS_MELTING_BAND, LIU_APART_BELOW)
    e0 = s["table"]
    method = str(eos_main[0].attrs.get("pressure_method", ""))
    lo, hi = EOS_AHY_BAND
    md = ["## Fig. 1: equation of state\n",
          f"Z from {method}, N = {n0}. References: the Alder-Hoover-Young (1968) solid-branch fit "
          "Z = 2/a + 1.90 + 0.67 a, a = nu_c/nu - 1 (nu >= 0.72); Engel et al., Phys. Rev. E 87, 042134 (2013): "
          "liquid-hexatic coexistence for 0.700 <= nu <= 0.716 at P d^2/T = 9.185, hexatic up to 0.720; their "
          "tabulated P d^2/T at N = 1024^2 ("
          + ", ".join(f"{float(closures.P_engel(x)):.4f}" for x in ENGEL_QUOTED) + " at "
          + ", ".join(f"{x:.3f}" for x in ENGEL_QUOTED)
          + "), Z = P pi / (4 nu T). psi6 = |global bond order| of the final configuration (1: crystal).\n",
          verdict(s["met"],
                  f"Z within {EOS_AHY_TOL:.1%} of AHY (or within its error bar) for {lo:g} <= nu <= {hi:g}: "
                  f"{s['within']} of {s['points']} points; deviations {s['dev_ahy'][0]:+.3%} to "
                  f"{s['dev_ahy'][1]:+.3%}, pulls {s['pull_ahy'][0]:+.1f} to {s['pull_ahy'][1]:+.1f}."),
          "- against H. Liu's refit of the solid branch to modern data (arXiv:2010.10624, 2020; Z = 2/a + 1.9 + a "
          f"- 5.2 a^2 + 114.48 a^4, the same as AHY within 0.07% for nu >= {LIU_APART_BELOW:g}, 0.52% above it at 0.75): "
          + ", ".join(f"{r.nu:g} {r.dev_liu:+.3%}" for r in s["liu_apart"].itertuples())
          + (f"; {s['dev_liu'][0]:+.3%} to {s['dev_liu'][1]:+.3%} "
             "over the band. Near melting the two references differ by more than 0.2%."),
          f"- Eqs. 1-2 (the paper's closure) over the same points: {s['dev_eq12'][0]:+.2%} to "
          f"{s['dev_eq12'][1]:+.2%}.",
          ]
    if len(s["melting"]):
        md.append("- melting region (Engel et al.'s phase at each nu; Z against their tabulated Z): " + "; ".join(
            f"nu = {r.nu:g} ({r.phase}, psi6 = {r.psi6:.2f}): Z = {r.Z:.4f} +- {r.Z_err:.4f}, "
            f"{r.dev_engel:+.2%} from {r.Z_engel:.4f}" for r in s["melting"].itertuples()) + ".")
    if s["blocking"] is not None:
        md.append(f"- blocking analysis: the 20-block error is on the plateau in "
                  f"{s['blocking'][0]} of {s['blocking'][1]} runs "
                  "(else the error of the longer blocks is reported).")
    md += ["", markdown_table(e0, ["nu", "seed", "nu_bulk", "phase", "psi6", "Z", "Z_err", "reference", "Z_ref",
                                   "dev_ref", "pull_ref", "Z_ahy", "dev_ahy", "dev_liu", "Z_eq12", "dev_eq12",
                                   "collisions", "cpu_seconds"]), ""]
    cross = V.eos_walls_against_virial(V.eos_check(eos_walls), eos) if eos_walls else pd.DataFrame()
    if len(cross):
        rep.save(cross, "eos_walls")
        md += ["### The wall measurement (cross-check)\n",
               "The same disks between two elastic walls (Z from the walls' momentum at the measured bulk "
               "area fraction), against the periodic virial run at the same nu and N. In the wall box the "
               "virial along x, (N T_xx + W_xx/t)/((Lx - 1) Ly), must equal the walls' pressure.\n",
               verdict(S.walls_summary(cross, WALL_VIRIAL_PULL)["met"],
                       "virial and wall pressure agree in the wall box: pulls "
                       + ", ".join(f"{r.nu:g}: {r.virial_wall_pull:+.2f}" for r in cross.itertuples()) + "."),
               "- walls against the periodic virial at equal area fraction (each against the hard-disk "
               "reference at its own nu): " + ", ".join(
                   f"{r.nu:g}: {r.walls_minus_virial:+.2%} (seed {r.seed})" if hasattr(r, "seed") else
                   f"{r.nu:g}: {r.walls_minus_virial:+.2%}" for r in cross.itertuples())
               + " (the wall layers, not N, make the difference).\n", markdown_table(cross), ""]
    eos_fs = None
    if len(eos_size):
        fs = S.eos_finite_size(eos, n0)
        rep.save(fs, "eos_finite_size")
        eos_fs = fs
        big = S.largest_box(eos, EOS_BIG_N_TOL)
        md += ["### Z at other system sizes\n",
               verdict(big["met"],
                       f"at N = {big['N']}: Z within {EOS_BIG_N_TOL:.1%} of the hard-disk reference at nu = "
                       + ", ".join(f"{r.nu:g} ({r.dev_ref:+.3%} +- {r.rel_err:.3%})" for r in big["rows"].itertuples())
                       + ".\n"),
               markdown_table(fs), ""]
    return md, eos_fs


def ecmc_section(rep, table_path):
    """The eos box by event-chain Monte Carlo (``analysis.eos_ecmc.compare``'s table): the two algorithms
    against each other, and ECMC against the references where EDMD misses them."""
    import pandas as pd

    from granular.analysis import validation_summary as S
    from granular.analysis.eos_ecmc import TOLERANCE

    if not table_path:
        return []
    t = pd.read_csv(table_path)
    rep.save(t, "eos_ecmc")
    s = S.ecmc_summary(t)
    both, ref = s["both"], s["references"]
    md = ["### Fig. 1 by a second algorithm: event-chain Monte Carlo in the same box\n",
          "Straight event chains (Bernard, Krauth and Wilson 2009) sample the same periodic box from the same lattice; Z "
          "comes from the chains' lifts (Michel, Kapfer and Krauth 2014), with no velocities, event calendar or virial "
          "(`granular.ecmc`). EDMD's Z is referred to the canonical ensemble first, 1 + (Z - 1)(N - 1)/N (its fixed "
          "total momentum; +0.03-0.05% at N = 2016). ECMC's error is the larger of the seeds' scatter and their "
          "combined block errors; `replica_ratio` = the seeds' scatter over their mean block error.\n"]
    if len(both):
        md.append(verdict(s["met"],
                          f"EDMD and ECMC agree within {TOLERANCE:.1%} or 3 standard errors: "
                          + ", ".join(f"{r.nu:g} {r.md_minus_ecmc:+.3%} (pull {r.pull:+.1f})" for r in both.itertuples())
                          + "."))
    if len(ref):
        md.append("- ECMC against the hard-disk references: " + "; ".join(
            f"{r.nu:g}: {r.dev_reference:+.3%} from {r.reference}" + (f" ({r.dev_liu:+.3%} from Liu's refit)"
                                                                    if np.isfinite(r.dev_liu) else "")
            for r in ref.itertuples()) + ". Where ECMC and EDMD agree and both miss a reference, the miss is the "
            "reference's or N's (a bigger box tests N), not the engine's.")
    md += ["", markdown_table(t, ["nu", "N", "n_seeds", "phase", "Z_ecmc", "Z_ecmc_err", "replica_ratio", "Z_md",
                                  "Z_md_err", "Z_md_canonical", "md_minus_ecmc", "pull", "agree", "reference",
                                  "dev_reference", "dev_ahy", "dev_liu", "lifts", "cpu_seconds"]), ""]
    return md


# ------------------------------------------------------------------ Fig. 2
def cooling_section(rep, main_paths, equilibrium_paths):
    """Heat loss against Eq. 4 and homogeneity. Returns (lines, the main runs)."""
    from granular.analysis import validation as V, validation_summary as S

    cool_main, cool_eq = rep.load(main_paths), rep.load(equilibrium_paths)
    cool = V.cooling_check(cool_main, cool_eq)
    rep.save(cool, "cooling")
    # the sweep's r (not the reference runs')
    s = S.cooling_summary(cool, float(cool_main[0].attrs["r"]), COOLING_BAND, COOLING_HAFF_TOL, COOLING_AGREE_SIGMAS,
                          COOLING_FLUCT_RATIO)
    c0 = s["table"]
    eq_r = cool_eq[0].attrs["r"] if cool_eq else None
    lo, hi = COOLING_BAND
    md = ["## Fig. 2: free cooling\n",
          verdict(s["haff_met"],
                  f"I (Haff) within {COOLING_HAFF_TOL:.0%} of Eq. 4 for {lo:.2f} <= nu <= {hi:.2f}: deviations "
                  f"{s['dev_haff'][0]:+.2%} to {s['dev_haff'][1]:+.2%}."),
          verdict(s["agree_met"],
                  f"Haff and direct estimates agree: |I_haff/I_direct - 1| <= "
                  f"{s['haff_minus_direct_max']:.1e} (their errors ~{s['haff_rel_err_median']:.1e})."),
          ]
    if s["fluct"] is not None:
        md.append(verdict(s["fluct"]["met"],
                          f"homogeneous: the largest coarse-cell density fluctuation during cooling is "
                          f"{s['fluct']['ratio'][0]:.2f} to {s['fluct']['ratio'][1]:.2f} times the largest in "
                          f"an equilibrium run (r = {eq_r}) with the same sampling."))
    md += ["", markdown_table(c0, ["nu", "I_haff", "I_haff_err", "I_direct", "I_eq4", "dev_haff", "pull_haff",
                                   "haff_minus_direct_rel", "cooling_fraction", "fluct_max", "fluct_max_equilibrium",
                                   "fluct_max_ratio", "collisions", "cpu_seconds"]), ""]
    return md, cool_main


# ------------------------------------------------------------------ Figs. 3-4
def conduction_data(rep, main_paths, size_paths, restitution_paths):
    """The conduction runs read and checked, what the sections of Figs. 3-4 and the later ones share:
    the runs (``main``, ``size``, ``restitution``), every run's wall fit (``table``), the sweep's N and
    r, kappa along the height (``profiles``) and the finite-size table (None without other N)."""
    from types import SimpleNamespace

    from granular.analysis import validation as V, validation_summary as S

    main, size, restitution = rep.load(main_paths), rep.load(size_paths), rep.load(restitution_paths)
    cond = SimpleNamespace(main=main, size=size, restitution=restitution, N=int(main[0].attrs["N"]),
                           r=float(main[0].attrs["r"]))  # the sweep's r (the restitution runs have others)
    cond.table = V.conduction_check(main + size + restitution, rep.window, rep.skip)
    rep.save(cond.table, "conduction")
    cond.profiles = S.local_profiles(main + size, cond.r, LOCAL_PROFILE_WIDTH, LOCAL_PROFILE_POINTS, rep.skip)
    rep.save(cond.profiles, "kappa_local_profile")
    cond.finite_size = S.kappa_finite_size(cond.table, cond.N, cond.r) if size else None
    if size:
        rep.save(cond.finite_size, "kappa_finite_size")
    return cond


def conduction_section(rep, cond):
    """kappa at the walls against Eq. 5: the sweep's points, the walls against each other, the balance."""
    from granular.analysis import validation_summary as S

    window, skip = rep.window, rep.skip
    s = S.conduction_summary(cond.table, cond.N, cond.r, CONDUCTION_MIN_POINTS, CONDUCTION_MAX_CONTRAST,
                             CONDUCTION_WALL_PULL, WALL_PULLS_MIN_P)
    local_mean, local_err = s["asymmetry_local"]
    return ["## Figs. 3-4: thermal conductivity\n",
            f"kappa at each wall from `wallfit.wall_kappa`, the estimator of Figs. 3-4 and the tables: the wall's "
            f"flux carried to the centre of a window of {window:g} H next to the wall (after skipping {skip:g} d; "
            "kappa_fit in the config) over (2/3) |d T^1.5/dy| of a line fitted there; errors by jackknife over "
            "the run's blocks; kappa = mean of the walls.\n",
            verdict(s["points_met"], f"{s['points']} area fractions from {s['nu'][0]:g} to {s['nu'][1]:g}, N = {cond.N}."),
            verdict(s["contrast_met"],
                    f"density contrast under {CONDUCTION_MAX_CONTRAST:.0%}: largest {s['contrast_max']:.2%}."),
            verdict(s["walls_met"],
                    f"both walls agree, each against Eq. 5 at its own window's area fraction: "
                    f"(kappa_top/Eq5(nu_top))/(kappa_bottom/Eq5(nu_bottom)) = {local_mean:.3f} +- {local_err:.3f} "
                    f"(mean over {s['runs']} runs, its standard error; within {CONDUCTION_WALL_PULL} of it from 1), "
                    f"the runs' pulls from 1 give chi2 = {s['pulls_chi2']:.1f} for {s['runs']} (p = {s['pulls_p']:.2f}, "
                    f"required > {WALL_PULLS_MIN_P}); pulls {s['wall_pull_local'][0]:+.1f} to "
                    f"{s['wall_pull_local'][1]:+.1f}."),
            f"- at the nominal area fraction kappa_top/kappa_bottom = {s['asymmetry'][0]:.3f} +- {s['asymmetry'][1]:.3f} "
            f"(pulls {s['wall_pull'][0]:+.1f} to {s['wall_pull'][1]:+.1f}): the hot window is denser than the cold "
            f"one by {s['hot_denser_by'][0]:.4f}-{s['hot_denser_by'][1]:.4f}, "
            "and Eq. 5 rises steeply towards close packing.",
            f"- energy balance (q_bottom - q_top) / bulk loss (Eq. 4 with the measured T^1.5): "
            f"{s['energy_balance'][0]:.2f} to {s['energy_balance'][1]:.2f}; fluxes are carried to the "
            "fit windows' centres through that loss.",
            f"- deviation from Eq. 5: {s['dev_eq5'][0]:+.1%} to {s['dev_eq5'][1]:+.1%} "
            f"(mean {s['dev_eq5_mean']:+.1%}); temperature jumps: hot wall {s['T_jump_bottom_rel'][0]:.1%}"
            f" to {s['T_jump_bottom_rel'][1]:.1%} of T_hot, cold wall {s['T_jump_top_rel'][0]:.1%} to "
            f"{s['T_jump_top_rel'][1]:.1%} of T_cold.\n",
            markdown_table(s["table"], ["nu", "seed", "g", "kappa_bottom", "kappa_bottom_err", "kappa_top",
                                        "kappa_top_err", "kappa", "kappa_err", "kappa_eq5", "dev_eq5", "pull_eq5",
                                        "dev_eq5_local", "wall_pull", "wall_pull_local", "density_contrast",
                                        "energy_balance", "T_jump_bottom", "T_jump_top", "collisions", "cpu_seconds"]),
            ""]


def dense_coefficient_section(rep, cond):
    """Eq. 5's dense coefficients fitted to the sweep's points (and the prefactor at bigger N)."""
    from granular.analysis import validation_summary as S

    fit = S.dense_coefficient_fits(cond.table, cond.N, cond.r)
    rep.save(fit, "kappa_dense_coefficient")
    return ["### Eq. 5's dense coefficient fitted to these points\n", markdown_table(fit), ""]


def fit_window_section(rep, cond, fit_windows, fit_skips):
    """kappa at each wall for other fit windows and skips, against the configured ones."""
    from granular.analysis import validation as V, validation_summary as S

    window, skip = rep.window, rep.skip
    sweep = S.sweep_rows(cond.table, cond.N, cond.r)
    sens, summ = S.fit_window_summary(
        V.fit_window_sensitivity(cond.main, fit_windows or [window], fit_skips or [skip], window, skip), sweep)
    rep.save(sens, "kappa_fit_windows")
    return ["### Wall-fit window\n",
            f"kappa at each wall for other windows (fraction of H) and skips (d), as the ratio to the "
            f"default ({window:g}, {skip:g}); mean, min and max over the {len(sweep)} runs "
            f"(per run: `{rep.tables}/kappa_fit_windows.csv`).\n", markdown_table(summ), ""]


def local_profile_section(rep, cond):
    """kappa / Eq. 5 along the height, per system size."""
    from granular.analysis import validation_summary as S

    pos = S.local_profile_by_height(cond.profiles)
    return ["### kappa along the height\n",
            f"Slopes of T^1.5 in windows of {LOCAL_PROFILE_WIDTH:g} H at "
            f"{_WORDS.get(LOCAL_PROFILE_POINTS, LOCAL_PROFILE_POINTS)} heights, flux there (the nearer wall's flux "
            "carried through the bulk loss), over Eq. 5 at the smoothed local area fraction; mean and scatter over the "
            f"runs of each size (per run: `{rep.tables}/kappa_local_profile.csv`). The wall fits use the end windows.\n",
            markdown_table(pos[["N", "y_over_H_mean", "kappa_over_eq5_mean", "kappa_over_eq5_stderr",
                                "kappa_over_eq5_std", "kappa_over_eq5_count"]]), ""]


def kappa_finite_size_section(rep, cond):
    """kappa at several system sizes: the sweep's N over the largest, and the largest against Eq. 5."""
    from granular.analysis import validation_summary as S

    if cond.finite_size is None:
        return []
    fs = cond.finite_size
    s = S.kappa_finite_size_summary(fs, cond.N)
    nmax = s["N_max"]
    return ["### Finite size: kappa at several system sizes\n",
            f"- kappa(N = {cond.N}) / kappa(N = {nmax}): "
            + ", ".join(f"{r.nu:g}: {r.ratio:.3f}" for r in s["ratios"].itertuples())
            + f"; at N = {nmax} against Eq. 5: "
            + ", ".join(f"{r.nu:g}: {r.dev_eq5:+.1%} +- {r.rel_err:.1%}" for r in s["largest"].itertuples())
            + ".\n", markdown_table(fs), ""]


def restitution_section(rep, cond, cool_main, cooling_restitution_paths):
    """kappa and the heat loss at other r against the sweep's r (the quasi-elastic limit)."""
    from granular.analysis import validation_summary as S

    if not cond.restitution:
        return []
    rr, ir = S.restitution_checks(cond.table, cond.N, cond.restitution, cool_main,
                                  rep.load(cooling_restitution_paths))
    rep.save(rr, "restitution_kappa")
    rep.save(ir, "restitution_cooling")
    return ["### Restitution: the quasi-elastic limit\n", markdown_table(rr), "", markdown_table(ir), ""]


# ------------------------------------------------------------------ Fig. 4, second method
def helfand_section(rep, paths, walls, prof):
    """Equilibrium kappa (Einstein-Helfand) against Eq. 5 and the thermal walls; the split of the walls' deficit."""
    from granular import closures
    from granular.analysis import collect, helfand as HF, validation_summary as S

    if not paths:
        return []
    runs = rep.load(paths)
    ds = collect.collect_runs(paths, "helfand")
    pts = HF.points(ds, closures)
    rep.save(pts, "kappa_helfand")
    chk = HF.error_check(pts)
    mean = HF.mean_over_eq5(pts)
    s = S.helfand_summary(pts, chk, HELFAND_PULL, HELFAND_SPREAD_SIGMAS)
    lag_min, lag_max = float(runs[0].attrs["lag_min_collisions"]), float(runs[0].attrs["lag_max_collisions"])
    n_seeds = len({int(d.attrs["seed"]) for d in runs})
    md = ["## Fig. 4, second method: equilibrium kappa (Einstein-Helfand moment)\n",
          f"Elastic periodic box, no walls, no gravity; kappa / sqrt(T) from the slope of the energy moment's "
          f"mean-squared increment in lags of {lag_min:g}-{lag_max:g} collisions per particle; "
          f"error: the larger of the {n_seeds} seeds' scatter and their block errors, each / sqrt(n) "
          f"(`{rep.tables}/kappa_helfand.csv`).\n",
          verdict(s["pull_met"],
                  f"against Eq. 5 within {HELFAND_PULL} sigma at every point: deviations "
                  f"{s['dev_eq5'][0]:+.1%} to {s['dev_eq5'][1]:+.1%}, pulls {s['pull_eq5'][0]:+.1f} "
                  f"to {s['pull_eq5'][1]:+.1f}." if len(pts) else "no runs."),
          verdict(s["spread_met"],
                  f"block errors against the replicas' scatter: rms(scatter / claimed) = {chk['ratio_rms']:.2f} over "
                  f"{chk['points']} points (1 +- {chk['expected_spread']:.2f} expected if the block errors are right)."),
          f"- mean kappa / Eq. 5 over the {mean['points']} points: {mean['mean']:.3f} +- {mean['err']:.3f} (from the "
          f"points' errors; the points' scatter / sqrt(n), which also holds Eq. 5's shape in nu: "
          f"{mean['scatter_err']:.3f}).\n",
          markdown_table(pts, ["nu", "N", "n_seeds", "kappa", "kappa_err", "kappa_err_scatter", "kappa_err_blocks",
                               "kappa_eq5", "dev_eq5", "pull_eq5",
                               "kappa_enskog", "scatter_over_claimed", "kappa_kinetic", "kappa_collisional",
                               "kappa_cross", "growth_kinetic", "growth_kinetic_err", "tau0_collisional",
                               "collisions", "cpu_seconds"]), ""]
    if "eta" in pts:
        md += ["### The shear viscosity of the same runs against its closure\n",
               "eta / sqrt(T) from the moments of the two traceless components of the momentum flux (xy and "
               "(xx - yy)/2), in the same lag window, errors likewise; eta_closure: `closures.shear_viscosity` "
               "(Enskog for disks, switched by m(nu) to Enskog with Eq. 2's dense contact value), eta_enskog: "
               "Enskog with Henderson's g throughout (docs/hydrodynamics.md). Informational: the closure is a "
               "choice of the modes' analysis (docs/leidenfrost.md), not a claim of the paper.\n",
               "- eta / closure: " + ", ".join(f"{r.eta / r.eta_closure:.3f} +- {r.eta_err / r.eta_closure:.3f} "
                                              f"at nu = {r.nu:g}" for r in pts.itertuples()) + ".\n",
               markdown_table(pts, ["nu", "N", "n_seeds", "eta", "eta_err", "eta_closure", "dev_eta_closure",
                                    "pull_eta_closure", "eta_enskog", "eta_scatter_over_claimed", "eta_kinetic",
                                    "eta_collisional", "eta_cross", "collisions", "cpu_seconds"]), ""]
    # the thermal walls' own error bars against their replicas (the representative point has several seeds)
    rows = S.wall_replicas(walls)
    if rows:
        md += ["- thermal walls, points with several seeds: " + "; ".join(
            f"nu = {r['nu']:g}, N = {r['N']}: scatter / claimed = {r['ratio']:.2f} over {r['n']} seeds" for r in rows)
            + " (the replicas' combined error takes the larger of the two).\n"]
    split = HF.split_of_deficit(walls, prof, pts)
    rep.save(split, "kappa_split")
    md += ["### Where the thermal walls' deficit comes from\n",
           "All over Eq. 5 at the run's area fraction: the wall fit (mean of the walls), the end and interior "
           f"{LOCAL_PROFILE_WIDTH:g} H windows of the local slope profile, the equilibrium kappa at the nearest and the "
           "largest equilibrium size. wall_layers = interior - wall fit; gradient_gravity = equilibrium (nearest N) - "
           "interior; finite_size_bulk = equilibrium (largest N) - equilibrium (nearest N).\n",
           markdown_table(split), ""]
    return md


# ------------------------------------------------------------------ Figs. 5 and 7
def leidenfrost_section(rep, paths, hydro_paths, cases, targets, tc_case):
    """Each Leidenfrost run against the hydrodynamic solution for its measured (R, F, f)."""
    from granular.analysis import validation as V, validation_summary as S
    from granular.analysis.runio import open_run

    if not (len(paths) == len(hydro_paths) == len(cases)):
        raise entry.BadInput(f"{len(paths)} --leidenfrost runs need as many --hydro solutions "
                         f"({len(hydro_paths)}) and --cases labels ({len(cases)})")
    lf = rep.load(paths)
    hy = [open_run(p) for p in hydro_paths]
    targets = {c: {k: float(v[k]) for k in ("R", "F", "f")} for c, v in targets.items()}
    lt = V.leidenfrost_check(lf, hy, targets, cases)
    rep.save(lt, "leidenfrost")
    md = ["## Figs. 5 and 7: the Leidenfrost state, MD against hydrodynamics\n",
          "Hydrodynamic solution for each run's measured (R, F, f). Heights in units of H, T in units of T_b; "
          "cluster top/bottom = height where nu falls to half its maximum.\n"]
    for case in sorted(set(cases)):
        F = S.leidenfrost_F(lt, case, int(lf[cases.index(case)].attrs["N"]), targets[case]["F"], LEIDENFROST_F_TOL)
        if F is None:
            continue
        md.append(verdict(F["met"], f"{case}: F = {F['F']:.4f} +- {F['F_err']:.4f} over {F['runs']} run(s) against the "
                                    f"paper's {targets[case]['F']:g} ({F['dev']:+.1%})."))
    if tc_case:
        n_case = int(lf[cases.index(tc_case)].attrs["N"])
        sub = lt[(lt["case"] == tc_case) & (lt["N"] == n_case)]
        md.append(f"- TC model ({tc_case}): " + "; ".join(
            f"t_c = {r.tc:g}, seed {r.seed} (elastic fraction {r.tc_elastic_fraction:.1e}): nu_max {r.nu_max_md:.4f}, "
            f"top {r.y_top_md:.3f} H, T_at_max {r.T_at_max_md:.2e} T_b, F {r.F:.4f} +- {r.F_err:.4f}"
            for r in sub.itertuples()))
    md += ["", markdown_table(lt, ["case", "N", "tc", "seed", "T_wall", "T_b", "T_jump_rel", "F", "F_err", "dev_F",
                                   "nu_max_md", "nu_max_hydro", "dnu_max_rel", "y_top_md", "y_top_hydro", "dy_top",
                                   "y_bottom_md", "y_bottom_hydro", "T_at_max_md", "T_at_max_hydro", "T_min_md",
                                   "T_min_hydro", "gap_ratio", "six_fold_fraction", "com_md", "com_hydro",
                                   "com_amplitude_d", "collisions",
                                   "cpu_seconds"]), ""]
    return md


# ------------------------------------------------------------------ error bars against replicas
def replicas_section(rep, paths_by_scene, points, leidenfrost_hydro=()):
    """Each scene's replicas' scatter against their claimed standard errors (``leidenfrost_hydro``:
    the Leidenfrost replicas' hydrodynamic solutions, same order, or none)."""
    import pandas as pd

    from granular.analysis import validation as V
    from granular.workflow import sweep
    from granular.analysis.runio import open_run

    rep_tables = []
    for scene in sweep.REPLICA_SCENES:
        paths = paths_by_scene.get(scene) or []
        if not paths:
            continue
        hydros = None
        if scene == "leidenfrost" and leidenfrost_hydro:
            if len(leidenfrost_hydro) != len(paths):
                raise entry.BadInput(f"{len(paths)} --replicas-leidenfrost runs need as many "
                                 f"--replica-hydro solutions ({len(leidenfrost_hydro)})")
            hydros = [open_run(h) for h in leidenfrost_hydro]
        vals = V.replica_values(scene, rep.load(paths), rep.window, rep.skip, hydros=hydros)
        chk = V.replica_check(scene, vals, band=REPLICA_BAND, band_min_n=REPLICA_BAND_MIN_N)
        chk.insert(1, "point", points[scene])
        rep.save(vals, f"replicas_{scene}")
        rep_tables.append(chk)
    if not rep_tables:
        return []
    table = pd.concat(rep_tables, ignore_index=True)
    rep.save(table, "replica_ratios")
    md = ["## Error bars against independent replicas\n",
          "At one point per scene, n independent runs (different seeds: other velocities, for fluids other "
          "configurations after equilibration). ratio = the replicas' sample standard deviation over the "
          "mean of their claimed standard errors; if the claimed errors are right, ratio^2 (n - 1) ~ "
          "chi2(n - 1), and the 95% interval of the ratio is [ratio_lo95, ratio_hi95]. met: "
          f"the ratio lies inside that interval and, with n >= {REPLICA_BAND_MIN_N}, inside "
          f"{REPLICA_BAND[0]:g}-{REPLICA_BAND[1]:g}. kappa per wall from the wall fit above.\n"]
    if "leidenfrost" in set(table["scene"]):
        md.append("Leidenfrost replicas with the wall-temperature feedback each settle on their own T_wall, so they "
                  "are replicas of slightly different states: F, T_b and com_mean then scatter with T_wall as well "
                  "as with noise. T_b_over_T_wall and com_mean_at_mean_T_wall (the centre of mass moved to the "
                  "replicas' mean T_wall along the hydrodynamic slope dcom/dF) are the quantities whose scatter "
                  "tests the claimed errors (`granular.analysis.validation.leidenfrost_at_mean_wall`). f0_H = f0 "
                  "sqrt(H/g) and Q: the centre of mass's oscillation, fitted to its spectrum with errors by the "
                  "jackknife over segments (`granular.analysis.oscillation`); their T_wall dependence is below "
                  "their errors.\n")
    for r in table.itertuples():
        md.append(verdict(bool(r.met), f"{r.scene} {r.quantity} at {r.point}: ratio = {r.ratio:.2f} over "
                          f"{r.n} replicas (95% interval if right: {r.ratio_lo95:.2f}-{r.ratio_hi95:.2f}); "
                          f"scatter {r.scatter:.4g}, mean claimed error {r.mean_claimed_err:.4g}."))
    md += ["", markdown_table(table, ["scene", "point", "quantity", "n", "mean", "scatter", "mean_claimed_err",
                                      "ratio", "ratio_lo95", "ratio_hi95", "consistent", "met", "collisions",
                                      "cpu_seconds"]), ""]
    return md


def appendix(rep):
    total_c = sum(c for _, _, c in rep.used)
    return (["## Appendix: the runs and their commands\n",
             f"{len(rep.used)} runs, {total_c:.3g} collisions in all.\n", "```"]
            + [cmd or f"(no command recorded: {f})" for f, cmd, _ in rep.used] + ["```", ""])


def main(argv=None):
    args = parser().parse_args(argv)
    for name in ("eos", "cooling", "conduction"):
        if not getattr(args, name):
            raise entry.BadInput(f"{_option(name)} needs at least one run file")
    rep = Report(args.tables, args.window, args.skip)
    md = header(args)
    lines, eos_fs = eos_section(rep, args.eos, args.eos_finite_size, args.eos_walls)
    md += lines
    md += ecmc_section(rep, args.ecmc_table)
    lines, cool_main = cooling_section(rep, args.cooling, args.cooling_equilibrium)
    md += lines
    cond = conduction_data(rep, args.conduction, args.conduction_finite_size, args.conduction_restitution)
    md += conduction_section(rep, cond)
    md += dense_coefficient_section(rep, cond)
    md += fit_window_section(rep, cond, args.fit_windows, args.fit_skips)
    md += local_profile_section(rep, cond)
    md += kappa_finite_size_section(rep, cond)
    md += restitution_section(rep, cond, cool_main, args.cooling_restitution)
    md += helfand_section(rep, args.helfand, cond.table[cond.table["r"] == cond.r], cond.profiles)
    md += leidenfrost_section(rep, args.leidenfrost, args.hydro, args.cases, json.loads(args.targets), args.tc_case)
    md += replicas_section(rep, {scene: getattr(args, f"replicas_{scene}") for scene in
                                 ("eos", "eos_walls", "cooling", "conduction", "leidenfrost")},
                           json.loads(args.replica_points), args.replica_hydro)
    if args.figure:
        from granular.plotting.validation import plot_finite_size

        plot_finite_size(eos_fs, cond.finite_size, [args.figure])
        md += [f"Finite-size figure: `{args.figure}`.\n"]
    md += appendix(rep)
    write_atomic(args.out, "\n".join(md))
    print(f"wrote {args.out} and {args.tables}/*.csv", file=sys.stderr)
    return 0


def from_snakemake(smk):
    """The command line of the rule ``validation_report`` (workflow/rules/validation.smk)."""
    p = smk.params
    argv = []
    for name in INPUTS:
        argv += [_option(name), *getattr(smk.input, name)]
    argv += ["--hydro", *smk.input.hydro, "--replica-hydro", *smk.input.replica_hydro, "--cases", *p.cases, "--targets", json.dumps(p.targets),
             "--replica-points", json.dumps(p.replica_points), "--window", p.window, "--skip", p.skip]
    if p.tc_case:
        argv += ["--tc-case", p.tc_case]
    ecmc_table = getattr(smk.input, "ecmc_table", [])  # empty without eos.ecmc in the config
    if len(ecmc_table):
        argv += ["--ecmc-table", ecmc_table[0]]
    if p.fit_windows:
        argv += ["--fit-windows", *p.fit_windows]
    if p.fit_skips:
        argv += ["--fit-skips", *p.fit_skips]
    return argv + ["--out", smk.output.report, "--tables", p.tables, "--figure", smk.output.figure]


if __name__ == "__main__":
    sys.exit(entry.run(main, globals(), from_snakemake))
