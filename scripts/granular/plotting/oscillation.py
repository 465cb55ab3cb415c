"""The levitating cluster's oscillation: per case, the power spectrum of the centre-of-mass height
with the damped-oscillator fit, and the density at the cluster's top in the laboratory frame, in
the frame moving with the centre of mass, and from the hydrodynamics.
"""
from __future__ import annotations

import numpy as np

from ..analysis import oscillation as osc
from ..closures import NU_C
from . import style


def plot_oscillation(runs, hydros, cases, segments, options, paths, dpi=style.DPI):
    import matplotlib.pyplot as plt

    w = options.get("width", style.WIDTH)
    fig, axes = plt.subplots(len(runs), 2, figsize=(w * 1.6, options.get("height", style.HEIGHT) * 0.8 * len(runs)),
                             squeeze=False)
    n_c = 4.0 * NU_C / np.pi
    for row, (ds, hyd, case) in enumerate(zip(runs, hydros, cases)):
        summary, spec = osc.run_summary(ds, hyd, segments)
        ax = axes[row, 0]
        f, S, Se = spec["f"], spec["S"], spec["S_err"]
        ax.errorbar(f, S, yerr=Se, **{**style.MD_STYLE, "ms": 3, "capsize": 1})
        ax.plot(f, spec["S_fit"], color="tab:blue", lw=1.4,
                label=(rf"damped oscillator: $f_0 = {spec['f0']:.3g} \pm {spec['f0_err']:.1g}$, "
                       rf"$Q = {spec['Q']:.2g} \pm {spec['Q_err']:.1g}$" "\n"
                       rf"rms amplitude ${spec['amplitude']:.3g} \pm {spec['amplitude_err']:.1g}\,d$"))
        ax.set_xscale("log")
        ax.set_yscale("log")
        style.plain_log_ticks(ax.xaxis)
        ax.set_xlabel(r"frequency $[\tau^{-1}]$")
        ax.set_ylabel(r"PSD of $y_{cm}$ $[d^2 \tau]$")
        ax.set_title(f"{case}: centre-of-mass height, {summary['periods_measured']:.0f} periods measured", fontsize=9)
        ax.legend(loc="lower left", fontsize=7)
        ax = axes[row, 1]
        H = float(ds.attrs["Ly"])
        y = ds["y"].values
        yc = ds["y_co"].values
        inside = (yc > 0) & (yc < H)
        ax.errorbar(y / H, ds["n"].values / n_c, yerr=ds["n_err"].values / n_c, label="MD, laboratory frame",
                    **{**style.MD_STYLE, "ms": 3})
        ax.errorbar(yc[inside] / H, ds["n_co"].values[inside] / n_c, yerr=ds["n_co_err"].values[inside] / n_c,
                    marker="o", ms=3, ls="none", color="tab:blue", capsize=1.5,
                    label="MD, co-moving with the centre of mass")
        if hyd is not None and "y" in hyd:
            ax.plot(hyd["y"].values, hyd["n"].values, label="hydrodynamics", **style.CURVE["hydro"])
        top = summary["y_top_lab"]
        found = np.isfinite(top) and np.isfinite(summary["w_lab"])
        if found:
            ax.set_xlim((top - 12 * max(summary["w_lab"], 1.0)) / H, min(top + 8 * max(summary["w_lab"], 1.0), H) / H)
        else:
            ax.set_xlim(0, 1)
        ax.set_xlabel(r"height $y/H$")
        ax.set_ylabel(r"density $n/n_c$")
        ax.set_ylim(bottom=0)
        if found:
            txt = (rf"top width: lab ${summary['w_lab']:.2f} \pm {summary['w_lab_err']:.2f}\,d$, "
                   rf"co-moving ${summary['w_co']:.2f} \pm {summary['w_co_err']:.2f}\,d$" "\n"
                   rf"oscillation explains ${100 * summary['explained_width']:.0f} \pm "
                   rf"{100 * summary['explained_width_err']:.0f}\%$ of $w^2$")
        else:
            txt = "no cluster top: the density does not fall\nto half its peak above the peak"
        # a cluster's top: dense at the left, empty at the upper right; without one the profile rises
        style.param_box(ax, txt, loc="upper right" if found else "lower right")
        ax.legend(loc="lower left" if found else "upper left", fontsize=7)
    fig.tight_layout()
    style.save(fig, paths, dpi)
