"""Every figure of a results folder against the paper's statements, and against a second folder.

    python scripts/paper_comparison.py results/paper --other results --out results/paper/report/paper_comparison.md

Reads the tables the workflow writes (tables/eos.csv, cooling.csv, conduction.csv, leidenfrost.csv,
kappa_fit.csv) and the run cost (report/run_cost.md when present), and writes one markdown page: per
figure the MD value of every point with its validated standard error against the closure the paper
draws (Eqs. 1-2, Eq. 4, Eq. 5) or the paper's stated parameters (Figs. 5, 7), the deviation in
per cent and in standard errors, and, with ``--other``, the same point of the other folder (e.g.
the default, reduced size). The seeds of a point are combined as in the figures
(granular.analysis.combine).
"""
import argparse
import os
import sys

import numpy as np
import pandas as pd

from granular.io import write_text_atomic
from granular.workflow import entry

#: figure -> (table, quantity, what the paper draws)
FIGURES = {
    "Fig. 1": ("eos", "Z", "Eqs. 1-2"),
    "Fig. 2": ("cooling", "I_haff", "Eq. 4"),
    "Fig. 4 (both walls' mean)": ("conduction", "kappa", "Eq. 5"),
    "Fig. 4 (bottom wall)": ("conduction", "kappa_bottom", "Eq. 5"),
    "Fig. 4 (top wall)": ("conduction", "kappa_top", "Eq. 5"),
}


def parser():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("results", help="the results folder to compare (e.g. results/paper)")
    p.add_argument("--other", help="a second results folder (e.g. results, the default sizes)")
    p.add_argument("--out", required=True, help="markdown file")
    return p


def points(folder, table, quantity):
    """One row per nu: the seeds combined (inverse-variance mean, the larger of the two errors)."""
    from granular.analysis.combine import combine_points

    path = os.path.join(folder, "tables", f"{table}.csv")
    if not os.path.exists(path):
        return pd.DataFrame()
    df = pd.read_csv(path)
    df = df[df["quantity"] == quantity]
    if df.empty:
        return df
    pts = combine_points(df, "value", "stderr", keys=("nu",))
    closure = df.groupby("nu")["closure"].first()
    N = df.groupby("nu")["collisions"].sum()
    pts = pts.set_index("nu")
    pts["closure"] = closure
    pts["dev_pct"] = 100 * (pts["value"] / pts["closure"] - 1)
    pts["pull"] = (pts["value"] - pts["closure"]) / pts["stderr"]
    pts["rel_err_pct"] = 100 * pts["stderr"] / pts["value"].abs()
    pts["collisions"] = N
    return pts.reset_index()


def figure_section(name, table, quantity, closure_name, folder, other):
    mine = points(folder, table, quantity)
    if mine.empty:
        return [f"### {name}", "", f"(no {table} table in {folder})", ""]
    theirs = points(other, table, quantity) if other else pd.DataFrame()
    head = f"| nu | MD {quantity} | rel. error % | {closure_name} | MD / {closure_name} - 1 (%) | in errors |"
    rule = "|---|---|---|---|---|---|"
    if len(theirs):
        head += " other folder: MD | its rel. error % | its dev. (%) |"
        rule += "---|---|---|"
    lines = [f"### {name}", "", head, rule]
    for _, r in mine.iterrows():
        row = (f"| {r['nu']:.3f} | {r['value']:.6g} +- {r['stderr']:.2g} | {r['rel_err_pct']:.3g} | {r['closure']:.6g} | "
               f"{r['dev_pct']:+.2f} | {r['pull']:+.1f} |")
        if len(theirs):
            t = theirs[np.isclose(theirs["nu"], r["nu"])]
            row += (f" {t['value'].iloc[0]:.6g} +- {t['stderr'].iloc[0]:.2g} | {t['rel_err_pct'].iloc[0]:.3g} | "
                    f"{t['dev_pct'].iloc[0]:+.2f} |" if len(t) else " | | |")
        lines.append(row)
    dev = mine["dev_pct"]
    lines += ["", f"{len(mine)} points; MD / {closure_name} - 1 from {dev.min():+.2f}% to {dev.max():+.2f}%, "
                  f"median |deviation| {dev.abs().median():.2f}%; relative errors {mine['rel_err_pct'].min():.3g}-"
                  f"{mine['rel_err_pct'].max():.3g}%.", ""]
    return lines


def leidenfrost_section(folder, other):
    path = os.path.join(folder, "tables", "leidenfrost.csv")
    if not os.path.exists(path):
        return ["### Figs. 5 and 7", "", f"(no leidenfrost table in {folder})", ""]
    df = pd.read_csv(path)
    other_df = pd.read_csv(os.path.join(other, "tables", "leidenfrost.csv")) if other and os.path.exists(
        os.path.join(other, "tables", "leidenfrost.csv")) else pd.DataFrame()
    lines = ["### Figs. 5 and 7: the Leidenfrost state", "",
             "R, F, f against the paper's parameters; the profile summaries (centre of mass, peak area fraction and "
             "its height, in H) against the hydrodynamic solution at the run's measured (R, F, f).", "",
             "| case | quantity | MD | reference | MD / reference - 1 (%) | in errors |" +
             (" other folder: MD |" if len(other_df) else ""),
             "|---|---|---|---|---|---|" + ("---|" if len(other_df) else "")]
    for _, r in df.iterrows():
        ref = r["closure"]
        dev = 100 * (r["value"] / ref - 1) if np.isfinite(ref) and ref else np.nan
        err = r["stderr"]
        pull = (r["value"] - ref) / err if np.isfinite(err) and err > 0 and np.isfinite(ref) else np.nan
        md = f"{r['value']:.5g}" + (f" +- {err:.2g}" if np.isfinite(err) else "")
        pull_s = f"{pull:+.1f}" if np.isfinite(pull) else ""
        row = (f"| {r['case']} | {r['quantity']} | {md} | {ref:.5g} ({r['closure_name']}) | {dev:+.2f} | {pull_s} |"
               if np.isfinite(ref) else f"| {r['case']} | {r['quantity']} | {md} | | | |")
        if len(other_df):
            o = other_df[(other_df["case"] == r["case"]) & (other_df["quantity"] == r["quantity"])]
            if len(o):  # a parameter the run is given (R, f) has no error
                o_err = o["stderr"].iloc[0]
                row += f" {o['value'].iloc[0]:.5g}" + (f" +- {o_err:.2g}" if np.isfinite(o_err) else "") + " |"
            else:
                row += " |"
        lines.append(row)
    return lines + [""]


def cost_lines(folder):
    path = os.path.join(folder, "report", "run_cost.md")
    if not os.path.exists(path):
        return []
    text = open(path).read().strip().splitlines()
    return ["## What the run cost", ""] + [line for line in text if not line.startswith("# ")] + [""]


def main(argv=None):
    args = parser().parse_args(argv)
    lines = [f"# {args.results} against the paper" + (f" and against {args.other}" if args.other else ""), ""]
    for name, (table, q, closure) in FIGURES.items():
        lines += figure_section(name, table, q, closure, args.results, args.other)
    lines += leidenfrost_section(args.results, args.other)
    lines += cost_lines(args.results)
    write_text_atomic(args.out, "\n".join(lines) + "\n")
    print(f"paper comparison -> {args.out}")
    return 0


def from_snakemake(smk):
    return [smk.params.results, "--out", smk.output[0]]


if __name__ == "__main__":
    sys.exit(entry.run(main, globals(), from_snakemake) or 0)
