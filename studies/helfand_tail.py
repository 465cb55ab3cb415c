"""The equilibrium (Einstein-Helfand) kappa's lag-window tail: the running Green-Kubo integral to long lags, per box.

Make long runs (samples every 0.25 collisions per particle: lags from 1 collision per particle up),
e.g. nu = 0.80 at N = 1000, 4000, 16000 (two at a time; run files stay out of git):

    for s in 1 2 3 4 5 6; do
      PYTHONPATH=$PWD/scripts nice -n 19 python scripts/simulate.py helfand --nu 0.800 --N 4000 \
        --blocks 4 --samples 10000 --lag-min 10 --lag-max 50 --collisions 10000 --equilibrate 200 \
        --seed $s --quiet --out runs/new/nu0.800_N4000_c10000_s$s.nc
    done

(``--samples`` = collisions / (4 x 0.25)); the old engine's runs the same way from its own worktree
with its own PYTHONPATH. Then

    PYTHONPATH=$PWD/scripts python studies/helfand_tail.py --set new 'runs/new/*.nc' --set old 'runs/old/*.nc' [--markdown]

(a set may be given several times: its globs are pooled; ``--markdown`` prints the tables of
studies/helfand_tail.md).

Re-analyses every run's stored moment series (no MD). Runs are grouped by (set, N); per group:

* the running Green-Kubo integral (local slope of the MSD, ``helfand_replicas.slope_at``) / Eq. 5
  at lags of 1 to 2000 collisions per particle, total and its kinetic / collisional / cross parts:
  mean over the seeds weighted by run length (a run's variance ~ 1 / length; a set may mix lengths)
  and its standard error from their scatter; the lag also in time units and in
  sound-crossing times L / c (``closures.sound_speed``; L the box side);
* its rise since 10 collisions per particle, per run then averaged (the lags of one run are
  correlated, so the rise's error comes from the runs' rises);
* window fits (``estimators.helfand.analyse``) for windows 10-50 ... 200-1000 collisions per particle;
* the 4-block errors at the 10-50 window checked against replicas: every run cut into pieces of
  ``--piece`` collisions per particle (the workflow's run length, 5000), each piece analysed like a
  workflow run (4 blocks): the pieces' scatter over the rms of their block errors.
"""
import argparse
import glob
import os
import sys

import numpy as np
import pandas as pd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from helfand_replicas import run_series, slope_at  # noqa: E402

from granular import closures  # noqa: E402
from granular.estimators import helfand as H  # noqa: E402
from granular.estimators import replicas  # noqa: E402
from granular.io import write_csv_atomic  # noqa: E402

LAGS = (1, 2, 5, 10, 20, 50, 100, 200, 300, 500, 1000, 2000)  # collisions per particle
WINDOWS = ((10, 50), (20, 100), (50, 250), (100, 500), (200, 1000))
PARTS = ("total", "kinetic", "collisional", "cross")


def one_run(path, set_name, piece):
    """Per-run row: identity, cost, box, running integral per part and lag, window fits, pieces."""
    kin, col, dt, area, T, t_coll, a = run_series(path)
    nu, N = float(a["nu"]), int(a["N"])
    k5 = float(closures.kappa(nu))
    L = float(np.sqrt(area))
    c = float(closures.sound_speed(nu, T))
    n = kin.shape[0]
    row = {"set": set_name, "file": path, "seed": int(a["seed"]), "nu": nu, "N": N, "L": L,
           "collisions": float(a["collisions"]), "collisions_per_particle": float(a["collisions_per_particle_measured"]),
           "cpu_seconds": float(a["cpu_seconds"]), "t_coll": t_coll, "T": T, "sound_speed": c,
           "crossing_collisions": L / c / t_coll, "kappa_eq5": k5}
    norm = 2.0 * area * T**2 * np.sqrt(T)
    msds = H.part_msds(kin, col)
    for part in PARTS:
        m = msds[part][: n // 2]
        for lag in LAGS:
            row[f"{part}_{lag}"] = slope_at(m, lag * t_coll / dt, dt, norm) / k5
    for lo, hi in WINDOWS:
        try:
            r = H.analyse(kin, col, dt, area, T, t_coll, lo, hi, blocks=4)
        except ValueError:
            continue
        row[f"w_{lo}_{hi}"] = r["kappa_total"] / k5
        row[f"w_{lo}_{hi}_err"] = r["kappa_total_err"] / k5
    # replicas of the workflow's run length: consecutive pieces, each analysed with 4 blocks
    per_piece = int(round(piece * t_coll / dt))
    pieces = []
    for s in range(0, n - per_piece + 1, per_piece):
        sl = slice(s, s + per_piece + 1)
        r = H.analyse(kin[sl], col[sl], dt, area, T, t_coll, 10, 50, blocks=4)
        pieces.append((r["kappa_total"] / k5, r["kappa_total_err"] / k5))
    return row, pieces


def mean_se(v, w=None):
    """Mean of runs weighted by ``w`` (their lengths: a run's variance ~ 1 / length; None: equal)
    and its standard error from the runs' scatter, sqrt(sum w^2 (v - mean)^2 n / (n - 1)) / sum w."""
    v = np.asarray(v, float)
    w = np.ones_like(v) if w is None else np.asarray(w, float)
    ok = np.isfinite(v)
    v, w = v[ok], w[ok]
    if len(v) == 0:
        return np.nan, np.nan, 0
    m = float(np.sum(w * v) / np.sum(w))
    if len(v) < 2:
        return m, np.nan, 1
    return m, float(np.sqrt(np.sum(w**2 * (v - m) ** 2) * len(v) / (len(v) - 1)) / np.sum(w)), len(v)


def integral_table(df, part="total", ref=10):
    """Running integral of ``part`` per (set, N) and lag: mean, standard error, rise since ``ref``, lag units."""
    rows = []
    for (s, N), g in df.groupby(["set", "N"]):
        for lag in LAGS:
            w = g.collisions_per_particle
            m, e, k = mean_se(g[f"{part}_{lag}"], w)
            if k < 1:
                continue
            rm, re, _ = mean_se(g[f"total_{lag}"] - g[f"total_{ref}"], w) if part == "total" else (np.nan, np.nan, 0)
            rows.append({"set": s, "N": N, "lag_collisions": lag, "lag_tau": lag * g.t_coll.mean(),
                         "lag_over_crossing": lag / g.crossing_collisions.mean(), f"{part}_over_eq5": m, "err": e,
                         f"rise_since_{ref}": rm, "rise_err": re, "n": k})
    return pd.DataFrame(rows)


def window_table(df):
    rows = []
    for (s, N), g in df.groupby(["set", "N"]):
        row = {"set": s, "N": N, "n": len(g)}
        for lo, hi in WINDOWS:
            if f"w_{lo}_{hi}" in g:
                row[f"{lo}-{hi}"], row[f"{lo}-{hi}_err"], _ = mean_se(g[f"w_{lo}_{hi}"], g.collisions_per_particle)
        rows.append(row)
    return pd.DataFrame(rows)


def growth_table(df, ranges=((10, 100), (10, 300), (100, 1000))):
    """d(running integral / Eq. 5) / d ln(lag) per run over each lag range, mean over runs."""
    rows = []
    for (s, N), g in df.groupby(["set", "N"]):
        row = {"set": s, "N": N}
        for lo, hi in ranges:
            lags = [lag for lag in LAGS if lo <= lag <= hi]
            b = [(r.collisions_per_particle, np.polyfit(np.log(lags), [r[f"total_{lag}"] for lag in lags], 1)[0])
                 for _, r in g.iterrows() if np.all(np.isfinite([r[f"total_{lag}"] for lag in lags]))]
            w, b = np.array(b).T if b else (None, [])
            row[f"b_{lo}_{hi}"], row[f"b_{lo}_{hi}_err"], _ = mean_se(b, w)
        rows.append(row)
    return pd.DataFrame(rows)


def piece_table(pieces):
    """Workflow-length pieces per (set, N): mean, scatter over the rms claimed 4-block error, its 95% interval."""
    rows = []
    for (s, N), pcs in pieces.items():
        v, e = np.array(pcs).T
        r = replicas.scatter_summary(v, e, average="rms")
        lo, hi = replicas.chi2_ratio_interval(r["n"]) if r["n"] >= 2 else (np.nan, np.nan)
        rows.append({"set": s, "N": N, "pieces": r["n"], "kappa_10_50": r["mean"], "err": r["err"],
                     "scatter": r["scatter"], "claimed_4blocks": r["claimed"], "ratio": r["ratio"],
                     "ratio_lo95": lo, "ratio_hi95": hi})
    return pd.DataFrame(rows)


def cost_table(df):
    return df.groupby(["set", "N"]).agg(seeds=("seed", "count"), collisions_per_particle=("collisions_per_particle", "mean"),
                                        collisions=("collisions", "sum"), cpu_seconds=("cpu_seconds", "sum"),
                                        L=("L", "mean"), t_coll=("t_coll", "mean"), c=("sound_speed", "mean"),
                                        crossing_collisions=("crossing_collisions", "mean")).reset_index()


def _pm(m, e, fmt="{:.3f}"):
    efmt = fmt.replace("+", "")
    return (fmt.format(m) + (" +- " + efmt.format(e) if np.isfinite(e) else "")) if np.isfinite(m) else "-"


def markdown(df, pieces):
    """The tables of studies/helfand_tail.md as markdown rows."""
    out = ["| set | N | runs | collisions per particle | collisions | CPU s | L (d) | t_coll | L/c (collisions per particle) |",
           "|---|---|---|---|---|---|---|---|---|"]
    for _, r in cost_table(df).iterrows():
        out.append(f"| {r.set} | {r.N} | {r.seeds} | {r.collisions_per_particle:.0f} (mean) | {r.collisions:.3g} | "
                   f"{r.cpu_seconds:.0f} | {r.L:.2f} | {r.t_coll:.4f} | {r.crossing_collisions:.1f} |")
    shown = (10, 20, 50, 100, 200, 300, 500, 1000)
    out += ["", "| set, N | " + " | ".join(map(str, shown)) + " collisions per particle | rise 10 -> 200 |",
            "|---" * (len(shown) + 2) + "|"]
    t = integral_table(df, "total")
    for (s, N), g in t.groupby(["set", "N"]):
        g = g.set_index("lag_collisions")
        cells = [_pm(g.loc[lag, "total_over_eq5"], g.loc[lag, "err"], "{:.2f}") if lag in g.index else "-" for lag in shown]
        out.append(f"| {s}, {N} | " + " | ".join(cells) + f" | {_pm(g.loc[200, 'rise_since_10'], g.loc[200, 'rise_err'], '{:+.2f}')} |")
    out += ["", "| set, N | " + " | ".join(f"{lo}-{hi}" for lo, hi in WINDOWS) + " |", "|---" * (len(WINDOWS) + 1) + "|"]
    for _, r in window_table(df).iterrows():
        out.append(f"| {r.set}, {r.N} | " + " | ".join(_pm(r[f"{lo}-{hi}"], r[f"{lo}-{hi}_err"]) for lo, hi in WINDOWS) + " |")
    out += ["", "| set, N | kinetic 10 / 200 / 1000 | collisional 10 / 200 / 1000 | cross 10 / 200 / 1000 |", "|---|---|---|---|"]
    tabs = {p: integral_table(df, p) for p in ("kinetic", "collisional", "cross")}
    for (s, N), _ in df.groupby(["set", "N"]):
        cells = []
        for p, fmt in (("kinetic", "{:.4f}"), ("collisional", "{:.2f}"), ("cross", "{:.3f}")):
            g = tabs[p][(tabs[p].set == s) & (tabs[p].N == N)].set_index("lag_collisions")
            cells.append(" / ".join(_pm(g.loc[lag, f"{p}_over_eq5"], g.loc[lag, "err"], fmt) for lag in (10, 200, 1000)))
        out.append(f"| {s}, {N} | " + " | ".join(cells) + " |")
    out += ["", "| set, N | pieces | kappa (10-50) / Eq. 5 | scatter | claimed (4 blocks, rms) | ratio (95% interval) |",
            "|---|---|---|---|---|---|"]
    for _, r in piece_table(pieces).iterrows():
        out.append(f"| {r.set}, {r.N} | {r.pieces} | {_pm(r.kappa_10_50, r.err)} | {r.scatter:.3f} | {r.claimed_4blocks:.3f} | "
                   f"{r.ratio:.2f} ({r.ratio_lo95:.2f}-{r.ratio_hi95:.2f}) |")
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", nargs=2, action="append", metavar=("NAME", "GLOB"), required=True,
                    help="a named set of run files (glob, quoted); repeat for each engine")
    ap.add_argument("--piece", type=float, default=5000.0, help="replica piece length, collisions per particle")
    ap.add_argument("--csv", help="write the per-run table here")
    ap.add_argument("--markdown", action="store_true", help="also print the tables as markdown (studies/helfand_tail.md)")
    args = ap.parse_args(argv)
    rows, pieces = [], {}
    for name, pattern in args.set:
        files = sorted(glob.glob(pattern))
        if not files:
            raise SystemExit(f"--set {name}: no files match {pattern!r}")
        for f in files:
            row, pcs = one_run(f, name, args.piece)
            rows.append(row)
            pieces.setdefault((name, row["N"]), []).extend(pcs)
    df = pd.DataFrame(rows)
    pd.set_option("display.width", 250)
    pd.set_option("display.max_columns", 40)
    ff = "%.4g"
    print("runs:")
    print(cost_table(df).to_string(index=False, float_format=ff))
    for part in PARTS:
        print(f"\nrunning Green-Kubo integral, {part} part / Eq. 5 (mean over seeds +- their standard error):")
        print(integral_table(df, part).to_string(index=False, float_format=ff))
    print("\nwindow fits / Eq. 5 (mean over seeds +- standard error):")
    print(window_table(df).to_string(index=False, float_format=ff))
    print("\ngrowth d(integral / Eq. 5) / d ln(lag):")
    print(growth_table(df).to_string(index=False, float_format=ff))
    print(f"\n4-block errors at the 10-50 window against pieces of {args.piece:g} collisions per particle:")
    print(piece_table(pieces).to_string(index=False, float_format=ff))
    if args.markdown:
        print("\n" + markdown(df, pieces))
    if args.csv:
        write_csv_atomic(df, args.csv)


if __name__ == "__main__":
    main()
