"""The cluster's oscillation against the linear theory: f0 sqrt(H/g) and Q of the centre-of-mass mode
against F along the Leidenfrost sweep (MD with error bars, the theory's curve and its values at the
runs' F), with the paper's cases (other R, f) marked at their own F, and the F where the lid empties.
Where the theory's resonance is lower than its quasi-static response (gain < 1) the curve is dotted.
Green: the theory with each run's temperature jump at the wall following the heat flux.
"""
from __future__ import annotations

import json

import numpy as np

from . import style

PANELS = (("f0_H", r"$f_0 \sqrt{H/g}$"), ("Q", r"quality factor $Q$"))
CASE_MARKERS = ("D", "^", "v", "o", "p")


def plot_modes(ds, options, paths, dpi=style.DPI):
    import matplotlib.pyplot as plt

    w = options.get("width", style.WIDTH)
    fig, axes = plt.subplots(2, 1, figsize=(w, options.get("height", style.HEIGHT) * 1.5), sharex=True)
    have_sweep = "curve_F" in ds
    cases = json.loads(ds.attrs["cases"])
    for ax, (q, label) in zip(axes, PANELS):
        if have_sweep:
            ok = ds["curve_converged"].values.astype(bool)
            F, y, gain = ds["curve_F"].values[ok], ds[f"curve_{q}"].values[ok], ds["curve_gain"].values[ok]
            strong = gain >= 1
            # a weak resonance (below the quasi-static response: the dense phase on the lid) drawn thin
            weak = ~strong | np.concatenate([~strong[1:], [False]]) | np.concatenate([[False], ~strong[:-1]])
            ax.plot(np.where(strong, F, np.nan), y, label="linear theory (sweep)", **style.CURVE["hydro"])
            ax.plot(np.where(weak, F, np.nan), y, color="tab:red", lw=0.8, ls=":",
                    label="theory: resonance below the static response")
            ax.plot(ds["md_F"].values, ds[f"theory_md_{q}"].values, ls="none", marker="x", color="tab:red", ms=5,
                    label="theory at the runs' F")
            if f"theory_jump_md_{q}" in ds:
                ax.plot(ds["md_F"].values, ds[f"theory_jump_md_{q}"].values, ls="none", marker="+", color="tab:green",
                        ms=8, mew=1.5, label="theory, the runs' wall jump")
            ax.errorbar(ds["md_F"].values, ds[f"md_{q}"].values, yerr=ds[f"md_{q}_err"].values,
                        xerr=ds["md_F_err"].values, label="MD (sweep)", **{**style.MD_STYLE, "ms": 4})
            lev = float(ds.attrs.get("levitation_F", np.nan))
            if np.isfinite(lev):
                ax.axvline(lev, color="0.4", ls=":", lw=1, label=f"lid empties: F = {lev:.3g}")
        for i, case in enumerate(cases):
            m = CASE_MARKERS[i % len(CASE_MARKERS)]
            F = float(ds["case_F"].values[i])
            ax.errorbar([F], [float(ds[f"case_md_{q}"].values[i])], yerr=[float(ds[f"case_md_{q}_err"].values[i])],
                        marker=m, ms=6, mfc="white", mec="tab:blue", ecolor="tab:blue", color="tab:blue", ls="none",
                        capsize=2.5, zorder=6, label=f"MD {case}")
            ax.plot([F], [float(ds[f"case_theory_{q}"].values[i])], marker=m, ms=6, color="tab:blue", ls="none",
                    zorder=6, label=f"theory {case}")
            if f"case_theory_jump_{q}" in ds:
                ax.plot([F], [float(ds[f"case_theory_jump_{q}"].values[i])], marker=m, ms=6, color="tab:green",
                        ls="none", zorder=6, label=f"theory {case}, wall jump")
        ax.set_xscale("log")
        style.plain_log_ticks(ax.xaxis)
        ax.set_ylabel(label)
        ax.set_ylim(bottom=0)
    axes[1].axhline(0.5, color="0.6", lw=0.8, ls="-.")  # below: overdamped, no resonance
    axes[-1].set_xlabel(r"$F = m g H / T_b$")
    text = []
    if have_sweep:
        text.append(rf"sweep: $R = {ds.attrs['sweep_R']:g}$, $f = {ds.attrs['sweep_f']:g}$, "
                    rf"$H = {ds.attrs['sweep_H']:.0f}\,d$, N = {int(ds['md_N'].values[0])}")
    text.append(", ".join(rf"{c}: $R = {float(ds['case_R'].values[i]):.4g}$, $f = {float(ds['case_f'].values[i]):.4g}$"
                          for i, c in enumerate(cases)))
    style.param_box(axes[0], "\n".join(text), loc="upper right")
    axes[1].legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=7, ncol=3)
    style.apply_limits(axes[0], options)
    fig.tight_layout()
    style.save(fig, paths, dpi)
