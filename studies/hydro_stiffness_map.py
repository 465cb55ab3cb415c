"""Leidenfrost solver on a grid of extreme parameters: converged or not, time, error estimate.

    python studies/hydro_stiffness_map.py [--workers 2] [--time-limit 120] [--quick]
                                             [--outdir results/benchmarks]

Grid: R in {1e-3, 1e-2, 0.1, 1, 10, 100, 1e3, 1e4}, F in {1e-3, 1e-2, 0.1, 1, 10},
f in {0.01, 0.1, 0.3, 0.5, 0.7, 0.95} (240 cases; --quick: R in {1e-3, 1, 1e4},
F in {1e-3, 10}, f in {0.01, 0.95}).  Each case is solved at tol = 1e-6 with a time
limit, never raising: failures are recorded with the solver's message.  Rows already in
the CSV are kept (rerun to resume).  Writes hydro_stiffness_map.csv and .png
(one column per f; rows: solve time and error estimate over (R, F); failures as red X).
"""
from __future__ import annotations

import argparse
import itertools
import json
import os
import time
from multiprocessing import get_context

import numpy as np

RS = [1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0, 1e3, 1e4]
FS = [1e-3, 1e-2, 0.1, 1.0, 10.0]
FILL = [0.01, 0.1, 0.3, 0.5, 0.7, 0.95]
QUICK = ([1e-3, 1.0, 1e4], [1e-3, 10.0], [0.01, 0.95])


def _solve(args):
    R, F, f, time_limit = args
    from granular import hydro as lh
    t0 = time.perf_counter()
    try:
        s = lh.solve_leidenfrost(R, F, f, tol=1e-6, time_limit=time_limit, raise_on_failure=False)
    except Exception as exc:                          # a crash is a failure too, recorded as such
        return dict(R=R, F=F, f=f, converged=0, message=f"exception: {exc!r}"[:300],
                    seconds=time.perf_counter() - t0)
    c = s.continuation or {}
    return dict(R=R, F=F, f=f, converged=int(s.converged), message=s.message[:300],
                seconds=time.perf_counter() - t0, error_estimate=s.error_estimate,
                nodes=s.mesh_size, T_min=s.T_min, gap_min=s.gap_min, nu_max=s.nu_max,
                y_cluster_top=s.y_cluster_top, log_P_lid=s.log_P_lid, heat_flux_wall=s.heat_flux_wall,
                continuation_steps=c.get("steps"), continuation_failed_steps=c.get("failed_steps"),
                newton_iterations=c.get("newton_iterations"), folds=json.dumps(c.get("folds", [])),
                warnings=json.dumps(s.warnings), R_reached=c.get("R_reached"),
                ver_mass=s.verification.get("mass"), ver_hydrostatics=s.verification.get("hydrostatics"),
                ver_heat=s.verification.get("heat"), ver_collocation=s.verification.get("collocation"))


def run(grid, workers, time_limit, outdir):
    import pandas as pd

    from granular.io import write_csv_atomic

    os.makedirs(outdir, exist_ok=True)
    csv = os.path.join(outdir, "hydro_stiffness_map.csv")
    done = pd.read_csv(csv) if os.path.exists(csv) else pd.DataFrame(columns=["R", "F", "f"])
    have = {(float(r.R), float(r.F), float(r.f)) for r in done.itertuples()}
    todo = [(R, F, f, time_limit) for R, F, f in itertools.product(*grid) if (R, F, f) not in have]
    rows = done.to_dict("records")
    t0 = time.perf_counter()
    print(f"{len(todo)} cases to solve ({len(have)} already in {csv})", flush=True)
    with get_context("spawn").Pool(workers) as pool:
        for k, row in enumerate(pool.imap_unordered(_solve, todo), 1):
            rows.append(row)
            el = time.perf_counter() - t0
            print(f"[{k}/{len(todo)}, {el:.0f} s, ETA {el / k * (len(todo) - k):.0f} s] "
                  f"R={row['R']:g} F={row['F']:g} f={row['f']:g}: "
                  f"{'ok' if row['converged'] else 'FAILED'} in {row['seconds']:.2f} s"
                  + ("" if row["converged"] else f" -- {row['message']}"), flush=True)
            if k % 10 == 0 or k == len(todo):
                _save(pd.DataFrame(rows), csv)
    df = pd.DataFrame(rows).sort_values(["f", "F", "R"]).reset_index(drop=True)
    _save(df, csv)
    plot(df, os.path.join(outdir, "hydro_stiffness_map.png"))
    return df


def _save(df, csv):
    write_csv_atomic(df, csv)


def plot(df, path):
    from granular.plotting import style
    from granular.plotting.style import plt
    from matplotlib.colors import LogNorm

    fills = sorted(df.f.unique())
    fig, axes = plt.subplots(2, len(fills), figsize=(2.6 * len(fills) + 1.2, 5.6), sharex=True,
                             sharey=True, squeeze=False)
    tnorm = LogNorm(vmin=max(df.seconds.min(), 1e-2), vmax=max(df.seconds.max(), 1.0))
    ok = df[df.converged == 1]
    est = ok.error_estimate[ok.error_estimate > 0]
    enorm = LogNorm(vmin=max(est.min(), 1e-16) if len(est) else 1e-12, vmax=est.max() if len(est) else 1e-6)
    for j, fv in enumerate(fills):
        d = df[df.f == fv]
        good, bad = d[d.converged == 1], d[d.converged != 1]
        for i, (col, norm, label) in enumerate([("seconds", tnorm, "solve time (s)"),
                                                ("error_estimate", enorm, "error estimate")]):
            ax = axes[i, j]
            sc = ax.scatter(good.R, good.F, c=np.maximum(good[col], norm.vmin), norm=norm, cmap="viridis",
                            s=70, marker="s", edgecolors="k", linewidths=0.3)
            warn = good[good.warnings.astype(str).str.contains("close packing")]
            ax.scatter(warn.R, warn.F, s=12, marker=".", color="w")
            ax.scatter(bad.R, bad.F, s=80, marker="X", color="red", label="not converged")
            ax.set_xscale("log")
            ax.set_yscale("log")
            if i == 0:
                ax.set_title(f"f = {fv:g}", fontsize=9)
            if i == 1:
                ax.set_xlabel("R")
            if j == 0:
                ax.set_ylabel("F")
            if j == len(fills) - 1:
                fig.colorbar(sc, ax=axes[i, :].tolist(), label=label, fraction=0.02, pad=0.01)
    n_bad = int((df.converged != 1).sum())
    fig.suptitle(f"Leidenfrost solver at tol 1e-6: {len(df) - n_bad}/{len(df)} converged "
                 "(red X: not converged; white dot: gap to close packing < 1e-12)", fontsize=10)
    style.save(fig, [path], dpi=140)  # atomic, closes the figure


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--time-limit", type=float, default=120.0)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--outdir", default=os.path.join("results", "benchmarks"))
    a = ap.parse_args()
    grid = QUICK if a.quick else (RS, FS, FILL)
    out = run(grid, a.workers, a.time_limit, a.outdir if not a.quick else os.path.join(a.outdir, "quick"))
    bad = out[out.converged != 1]
    print(f"\n{len(out) - len(bad)}/{len(out)} converged; median time {out.seconds.median():.2f} s, "
          f"max {out.seconds.max():.1f} s")
    if len(bad):
        print(bad[["R", "F", "f", "seconds", "message"]].to_string(index=False))
