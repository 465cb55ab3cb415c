"""Leidenfrost solver: solution error against solve time for the paper's two cases.

    python benchmarks/hydro_error_vs_time.py [--repeat 3] [--outdir results/benchmarks]

For each case the reference is the tol = 1e-8 solution re-solved on its mesh halved once
more (the last halving changes it by ~1e-12).  Each tolerance is solved ``--repeat`` times
after a warm-up; the median wall time is reported (the machine is shared and noisy).
The error is granular.hydro.profile_difference(...)["error"]: the max of
max |ln T - ln T_ref| and integral |n - n_ref| dy / f at equal height, and the relative
error of the wall heat flux.  Writes hydro_error_vs_time.csv and .png (log-log).
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np

CASES = {"fig5": (289.3066, 0.6793, 0.5543), "fig7": (360.0, 0.1414, 0.433)}
TOLS = [1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8]


def run(repeat, outdir):
    import pandas as pd

    from granular.io import write_csv_atomic

    from granular import hydro as lh

    rows = []
    for case, (R, F, f) in CASES.items():
        lh.solve_leidenfrost(R, F, f)                               # warm-up
        t0 = time.perf_counter()
        ref = lh.refine_solution(lh.solve_leidenfrost(R, F, f, tol=1e-8), 1)
        print(f"{case}: reference {ref.mesh_size} nodes in {time.perf_counter() - t0:.1f} s, "
              f"last halving changed it by {ref.error_estimate:.1e}", flush=True)
        for tol in TOLS:
            times, sol = [], None
            for _ in range(repeat):
                t = time.perf_counter()
                sol = lh.solve_leidenfrost(R, F, f, tol=tol, raise_on_failure=False)
                times.append(time.perf_counter() - t)
            row = dict(case=case, R=R, F=F, f=f, tol=tol, converged=int(sol.converged),
                       solve_seconds=float(np.median(times)), solve_seconds_min=float(np.min(times)),
                       continuation_seconds=sol.continuation.get("seconds"),
                       nodes=sol.mesh_size, continuation_steps=sol.continuation.get("steps"),
                       newton_iterations=sol.continuation.get("newton_iterations"),
                       error_estimate=sol.error_estimate)
            if sol.converged:
                d = lh.profile_difference(sol, ref)
                row.update(error=d["error"], err_log_T=d["log_T"], err_n_L1=d["n_L1"],
                           err_heat_flux=d["heat_flux_wall"], err_y_top=d["y_cluster_top"],
                           err_log_P_lid=d["log_P_lid"])
            rows.append(row)
            print(f"  tol {tol:.0e}: {row['solve_seconds']:.3f} s, {sol.mesh_size} nodes, "
                  f"error {row.get('error', float('nan')):.2e}, estimate {sol.error_estimate:.2e}"
                  + ("" if sol.converged else f"  NOT CONVERGED: {sol.message}"), flush=True)
    df = pd.DataFrame(rows)
    os.makedirs(outdir, exist_ok=True)
    csv = os.path.join(outdir, "hydro_error_vs_time.csv")
    write_csv_atomic(df, csv, float_format="%.4g")
    plot(df, os.path.join(outdir, "hydro_error_vs_time.png"))
    return df


def plot(df, path):
    from granular.plotting import style
    from granular.plotting.style import plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10.5, 4.4))
    for k, (case, g) in enumerate(df[df.converged == 1].groupby("case")):
        c = f"C{k}"
        R, F, f = g.iloc[0][["R", "F", "f"]]
        lab = f"{case}: R={R:g}, F={F:g}, f={f:g}"
        ax.loglog(g.solve_seconds, g.error, "o-", color=c, label=lab + ": error vs reference")
        ax.loglog(g.solve_seconds, g.error_estimate, "x--", color=c, alpha=0.6, label=lab + ": solver's estimate")
        bx.loglog(g.nodes, g.error, "o-", color=c, label=lab)
        bx.loglog(g.nodes, g.error_estimate, "x--", color=c, alpha=0.6)
        seen = set()
        for _, r in g.iterrows():
            if r.nodes in seen:           # loose tolerances that the continuation mesh already meets
                continue
            seen.add(r.nodes)
            bx.annotate(f"tol {r.tol:.0e}", (r.nodes, r.error), textcoords="offset points", xytext=(4, 3),
                        fontsize=6.5, color=c)
    n = df.nodes[df.converged == 1]
    if len(n):
        xs = np.array([n.min(), n.max()], float)
        e0 = df.error[df.nodes == n.min()].max()
        bx.loglog(xs, e0 * (xs / xs[0]) ** -4.0, "k:", lw=1, label="slope -4")
    ax.set_xlabel("solve time (s; median over repeats, wall clock, after warm-up)")
    ax.set_ylabel("error: max(|Δ ln T|, ∫|Δn|dy / f, |Δq₀|/q₀)")
    ax.set_title("error against run time", fontsize=10)
    bx.set_xlabel("mesh nodes of the returned solution")
    bx.set_title("error against mesh size (noise-free)", fontsize=10)
    for a in (ax, bx):
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=6.5)
    fig.suptitle("Leidenfrost solver on the paper's cases (reference: tol 1e-8, mesh halved once more)",
                 fontsize=10)
    fig.tight_layout()
    style.save(fig, [path], dpi=150)  # atomic, closes the figure


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--outdir", default=os.path.join("results", "benchmarks"))
    ap.add_argument("--plot-only", action="store_true", help="redraw the figure from the CSV")
    a = ap.parse_args()
    if a.plot_only:
        import pandas as pd
        df = pd.read_csv(os.path.join(a.outdir, "hydro_error_vs_time.csv"))
        plot(df, os.path.join(a.outdir, "hydro_error_vs_time.png"))
        raise SystemExit(0)
    df = run(a.repeat, a.outdir)
    print(df.to_string(index=False))
