"""Standard error against CPU time for each scene's representative point, and the
solver's error against solve time; each panel with the expected t^-1/2 line
(for the solver: the fitted convergence slope)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..analysis.error_time import loglog_slope
from . import style

_TITLES = {"eos": "eos: Z (virial)", "cooling": r"cooling: Haff time $t_0$",
           "conduction": r"conduction: bottom heat flux; $\kappa$", "leidenfrost": "Leidenfrost: c.o.m. height"}


def plot_error_vs_time(md, solver, options, paths, dpi=150):
    """``md``: frame from scripts/error_vs_time.py; ``solver``: frame from scripts/solver_convergence.py."""
    import matplotlib.pyplot as plt

    scenes = [s for s in ("eos", "cooling", "conduction", "leidenfrost") if s in set(md["scene"])]
    npanel = len(scenes) + 1
    ncol = 3
    nrow = int(np.ceil(npanel / ncol))
    w = options.get("width", 6.0)
    from matplotlib.ticker import LogLocator, NullFormatter

    fig, axes = plt.subplots(nrow, ncol, figsize=(w * 1.8, w * 0.6 * nrow + 0.6), squeeze=False)
    for ax in axes.flat[npanel:]:
        ax.set_visible(False)
    for ax, scene in zip(axes.flat, scenes):
        sub = md[md["scene"] == scene]
        blocks = sub[sub["method"] == "blocks"]
        for k, (seed, grp) in enumerate(blocks.groupby("seed")):
            ax.loglog(grp["cpu_seconds"], grp["rel_err"], "s-" if k == 0 else ".-", ms=4 if k == 0 else 3,
                      color="k" if k == 0 else "0.6", lw=0.8,
                      label=f"{grp['quantity'].iloc[0]}: block averages" if k == 0 else None)
        first = blocks[blocks["seed"] == blocks["seed"].min()]
        if len(first):
            t1, e1 = first["cpu_seconds"].iloc[-1], first["rel_err"].iloc[-1]
            tt = np.geomspace(first["cpu_seconds"].min(), max(first["cpu_seconds"].max(),
                              sub["cpu_seconds"].max()), 20)
            ax.loglog(tt, e1 * (tt / t1) ** -0.5, "--", color="tab:red", lw=1, label=r"$\propto t^{-1/2}$")
            slope = loglog_slope(first["cpu_seconds"], first["rel_err"])
            ax.text(0.04, 0.06, f"slope {slope:.2f}", transform=ax.transAxes, fontsize=7.5)
        run = sub[sub["method"] == "run"]
        if len(run):
            ax.loglog(run["cpu_seconds"], run["rel_err"], "^", mfc="none", mec="tab:green", ms=6,
                      label=f"{run['quantity'].iloc[0]}: run's own error")
        rep = sub[sub["method"] == "replicas"]
        if len(rep):
            ax.loglog(rep["cpu_seconds"], rep["rel_err"], "o", mfc="tab:blue", mec="tab:blue", ms=6,
                      label=f"{rep['quantity'].iloc[0]}: {int(rep['n_replicas'].iloc[0])} replicas")
        else:  # one run only: say where its error bar is checked
            ax.text(0.04, 0.13, "no replicas here: the validation\nreport checks this error", ha="left",
                    transform=ax.transAxes, fontsize=7, color="0.35")
        ax.set_title(f"{_TITLES.get(scene, scene)} (" + str(sub["point"].iloc[0]) + ")", fontsize=8.5)
        ax.set_xlabel("CPU time [s]", fontsize=8)
        ax.set_ylabel("relative standard error", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=6.5)
    ax = axes.flat[len(scenes)]
    if solver is not None and len(solver):
        ok = solver["error"] > 0
        ax.loglog(solver.loc[ok, "solve_seconds"], solver.loc[ok, "error"], "D-", color="tab:purple", ms=4,
                  lw=0.8, label="solver vs finest solve")
        for _, row in solver[ok].iterrows():
            ax.annotate(f"tol {row['tol']:.0e}, {int(row['nodes'])} nodes", (row["solve_seconds"], row["error"]),
                        textcoords="offset points", xytext=(4, 2), fontsize=6)
        t = solver.loc[ok, "solve_seconds"]
        flat = bool(len(t)) and t.max() < 3 * t.min()
        if flat:  # a log axis over less than a factor 3 has no labels: show the time linearly
            ax.set_xscale("linear")
            ax.set_xlim(0, 1.35 * t.max())
            ax.text(0.04, 0.42, "solve time ~ flat: the continuation\nfrom the isothermal profile dominates",
                    transform=ax.transAxes, fontsize=6.5)
        else:
            slope = loglog_slope(t, solver.loc[ok, "error"])
            ax.text(0.04, 0.06, f"slope {slope:.2f}", transform=ax.transAxes, fontsize=7.5)
        ax.set_title("hydrodynamic solver (" + str(solver["case"].iloc[0]) + ")", fontsize=8.5)
        ax.legend(fontsize=6.5)
    else:
        ax.text(0.5, 0.5, "no solver data", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("solve time [s]", fontsize=8)
    ax.set_ylabel("error vs finest solve (ln T, n, heat flux)", fontsize=8)
    ax.tick_params(labelsize=7)
    for ax in axes.flat[:npanel]:
        for axis in (ax.xaxis, ax.yaxis):
            if axis.get_scale() == "log":
                axis.set_minor_formatter(NullFormatter())
                axis.set_major_locator(LogLocator(base=10, numticks=6))
    fig.tight_layout()
    style.save(fig, paths, dpi)


def read_frames(md_csv, solver_csv):
    md = pd.read_csv(md_csv)
    solver = pd.read_csv(solver_csv) if solver_csv else None
    return md, solver
