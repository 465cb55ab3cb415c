"""What precision costs: each scene's headline relative errors against CPU time at its representative
point (the tables' own estimators on growing prefixes of every seed's run), the seeds' true error
at several lengths with its chi-squared range, the fitted cost law, and the solver's error against
solve time."""
from __future__ import annotations

import numpy as np

from . import style

_TITLES = {"eos": "eos (virial)", "cooling": "cooling (Haff)", "conduction": r"conduction ($\kappa$ at the walls)",
           "helfand": r"Einstein-Helfand $\kappa$", "leidenfrost": "Leidenfrost", "ecmc": "event-chain Monte Carlo"}
_LABELS = {"Z": "$Z$", "I_haff": r"$I$ (Haff)", "t0": "$t_0$", "I_direct": r"$I$ (direct)", "kappa": r"$\kappa$",
           "kappa_bottom": r"$\kappa$ bottom", "kappa_top": r"$\kappa$ top", "T_b": "$T_b$, $F$", "F": "$F$",
           "com_mean": "c.o.m.", "nu_peak": r"$\nu_{peak}$", "y_top": "cluster top"}
#: quantities whose relative error equals another's (F = g H / T_b), or nearly (t0 and I_haff from one
#: slope; in a homogeneous box the dissipated energy is the kinetic energy lost, so the direct I follows
#: Haff's to a few parts in 1e6): the table keeps every one, the figure one of each
_SAME_AS = {"F": "T_b", "t0": "I_haff", "I_direct": "I_haff"}
_COLOURS = ("k", "tab:blue", "tab:orange", "tab:green", "tab:purple")


def _panel(ax, scene, md, replicas, laws):
    sub = md[md["scene"] == scene]
    qs = [q for q in dict.fromkeys(sub["quantity"]) if q not in _SAME_AS or _SAME_AS[q] not in set(sub["quantity"])]
    head = sub.loc[sub["headline"].astype(bool), "quantity"]
    qs = sorted(qs, key=lambda q: (q != (head.iloc[0] if len(head) else q), qs.index(q)))
    for colour, q in zip(_COLOURS, qs):
        rows = sub[sub["quantity"] == q]
        main_seed = rows["seed"].min()
        for seed, grp in rows.groupby("seed"):
            grp = grp.sort_values("cpu_seconds")
            ax.loglog(grp["cpu_seconds"], grp["rel_err"], "--" if q == "I_direct" else "-", color=colour, lw=1.4 if seed == main_seed else 0.6,
                      alpha=1.0 if seed == main_seed else 0.45,
                      label=f"{_LABELS.get(q, q)}: run's error" if seed == main_seed else None)
        last = rows[rows["seed"] == main_seed].sort_values("cpu_seconds").iloc[-1]
        ax.plot([last["cpu_seconds"]], [last["rel_err"]], "s", color=colour, ms=4)
        rep = replicas[(replicas["scene"] == scene) & (replicas["quantity"] == q)] if len(replicas) else replicas
        if len(rep) and (q == qs[0] or len(qs) <= 3):  # a crowded panel shows the headline's seeds only
            true = rep["rel_err_replicas"].values
            # the seeds' scatter s estimates sigma within [s / hi, s / lo] (95%)
            lo, hi = true / rep["hi"].values, true / rep["lo"].values
            ax.errorbar(rep["cpu_seconds"], true, yerr=[true - lo, hi - true], fmt="o", mfc="white", mec=colour,
                        ecolor=colour, ms=5, lw=0.8, capsize=2,
                        label=f"{int(rep['n'].max())} seeds' scatter (95%)" if q == qs[0] else None)
        law = laws[(laws["scene"] == scene) & (laws["quantity"] == q)] if len(laws) else laws
        if len(law) and np.isfinite(law["alpha"].iloc[0]):
            L = law.iloc[0]
            t = np.geomspace(rows["cpu_seconds"].min(), rows["cpu_seconds"].max() * 3, 30)
            ax.loglog(t, L["A"] * t ** -L["alpha"], ":", color=colour, lw=1.0)
            if q == qs[0]:
                # what a tenfold smaller error would cost, and the scene's own target: the law extrapolated
                tenth = (L["A"] / (0.1 * L["rel_err_run"])) ** (1.0 / L["alpha"]) if L["alpha"] > 0 else np.nan
                txt = rf"err $\propto t^{{-\alpha}}$, $\alpha$ = {L['alpha']:.2f} $\pm$ {L['alpha_err']:.2f}" + \
                      f"\nerror / 10: {tenth:.3g} CPU s"
                if np.isfinite(L.get("cpu_to_own", np.nan)):
                    txt += f"\ntarget {L['target_own']:.2g}: {L['cpu_to_own']:.3g} CPU s"
                ax.text(0.03, 0.04, txt, transform=ax.transAxes, fontsize=6.5, va="bottom")
    if scene == "leidenfrost" and "T_b" in qs:
        fb = sub[(sub["quantity"] == "T_b")]
        if "feedback_rel_err" in fb and np.isfinite(fb["feedback_rel_err"]).any():
            floor = float(np.nanmean(fb["feedback_rel_err"]))
            ax.axhline(floor, color="0.5", ls="--", lw=0.8, label="feedback's floor on $T_b$, $F$")
            main = fb[fb["seed"] == fb["seed"].min()].sort_values("cpu_seconds")
            ax.loglog(main["cpu_seconds"], np.hypot(main["rel_err"], floor), "-", color="0.5", lw=1.0,
                      label="$T_b$, $F$: with the feedback's")
    point = str(sub["point"].iloc[0]) if len(sub) else ""
    ax.set_title(f"{_TITLES.get(scene, scene)}\n{point}", fontsize=8)
    ax.set_xlabel("CPU time of the measurement [s]", fontsize=8)
    ax.set_ylabel("relative standard error", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=6, loc="upper right", framealpha=0.85)


def _solver_panel(ax, solver):
    if solver is None or not len(solver):
        ax.text(0.5, 0.5, "no solver data", ha="center", va="center", transform=ax.transAxes)
        return
    ok = solver["error"] > 0
    t = solver.loc[ok, "solve_seconds"]
    ax.plot(t, solver.loc[ok, "error"], "D-", color="tab:purple", ms=4, lw=0.8, label="against the finest solve")
    ax.set_yscale("log")
    if len(t) and t.max() > 3 * t.min():
        ax.set_xscale("log")
    for _, row in solver[ok].iterrows():
        ax.annotate(f"tol {row['tol']:.0e}", (row["solve_seconds"], row["error"]), textcoords="offset points",
                    xytext=(4, 2), fontsize=6)
    ax.set_title(f"hydrodynamic solver\n{solver['case'].iloc[0]}", fontsize=8)
    ax.set_xlabel("solve time [s]", fontsize=8)
    ax.set_ylabel(r"max($|\delta \ln T|$, $L_1(\delta n)/f$, $\delta q/q$)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=6, loc="upper right")


def plot_error_vs_time(md, replicas, laws, solver, options, paths, dpi=style.DPI):
    """``md``, ``replicas``, ``laws``: the frames of scripts/error_vs_time.py; ``solver``: the frame of
    scripts/solver_convergence.py (or None)."""
    import matplotlib.pyplot as plt

    scenes = [s for s in _TITLES if len(md) and s in set(md["scene"])]
    npanel = len(scenes) + 1
    ncol = min(npanel, 4)
    nrow = int(np.ceil(npanel / ncol))
    w = options.get("width", style.WIDTH)
    fig, axes = plt.subplots(nrow, ncol, figsize=(w * 0.62 * ncol, w * 0.6 * nrow + 0.4), squeeze=False)
    for ax in axes.flat[npanel:]:
        ax.set_visible(False)
    for ax, scene in zip(axes.flat, scenes):
        _panel(ax, scene, md, replicas, laws)
    _solver_panel(axes.flat[len(scenes)], solver)
    from matplotlib.ticker import LogLocator, NullFormatter

    for ax in axes.flat[:npanel]:
        for axis in (ax.xaxis, ax.yaxis):
            if axis.get_scale() == "log":
                axis.set_minor_formatter(NullFormatter())
                axis.set_major_locator(LogLocator(base=10, numticks=6))
    fig.tight_layout()
    style.save(fig, paths, dpi)
