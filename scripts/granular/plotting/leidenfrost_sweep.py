"""Leidenfrost states along a sweep of F (fixed R, f) or R (fixed F, f): four panels against the
swept parameter (the cluster's top, its peak area fraction, the temperature at the peak, the gas
temperature jump at the wall), MD with error bars against the hydrodynamic solutions, and the
values where the dense phase detaches from the lid and where the density inversion vanishes.
"""
from __future__ import annotations

import json

import numpy as np

from . import style

PANELS = (("y_top", r"cluster top $y_{1/2}/H$", False),
          ("nu_max", r"peak area fraction $\nu_{max}$", False),
          ("T_at_max", r"$T$ at the peak $/\,T_b$", True),
          ("T_jump", r"wall jump $1 - T_b/T_{wall}$", False))


def plot_sweep(ds, options, paths, dpi=style.DPI):
    import matplotlib.pyplot as plt

    p = str(ds.attrs["sweep"])
    fixed = json.loads(ds.attrs["fixed"])
    w = options.get("width", style.WIDTH)
    fig, axes = plt.subplots(2, 2, figsize=(w * 1.5, options.get("height", style.HEIGHT) * 1.4), sharex=True)
    x_md = ds["md_F"].values if p == "F" else ds["md_R"].values
    xerr = ds["md_F_err"].values if p == "F" else None
    xh = ds[f"hydro_{p}"].values
    ok = ds["hydro_converged"].values.astype(bool)
    thr = [(key, float(ds.attrs.get(f"{key}_{p}", np.nan))) for key in ("levitation", "inversion")]
    brackets = {key: json.loads(ds.attrs.get(f"{key}_bracket", "null")) for key, _ in thr}
    for ax, (q, label, logy) in zip(axes.ravel(), PANELS):
        if f"hydro_{q}" in ds:
            ax.plot(xh[ok], ds[f"hydro_{q}"].values[ok], label="hydrodynamics, Eqs. (8)", **style.CURVE["hydro"])
        ax.errorbar(x_md, ds[f"md_{q}"].values, yerr=ds[f"md_{q}_err"].values, xerr=xerr,
                    label="MD", **{**style.MD_STYLE, "ms": 4})
        for (key, x), ls in zip(thr, (":", "-.")):
            if np.isfinite(x):
                ax.axvline(x, color="0.4", ls=ls, lw=1,
                           label=f"{'lid empties' if key == 'levitation' else 'inversion vanishes'}: "
                                 f"{p} = {x:.3g}")
                br = brackets.get(key)
                if br and br[1] / br[0] > 1.02:  # solves failed next to it: the bracket is its uncertainty
                    ax.axvspan(br[0], br[1], color="0.85", zorder=0)
        ax.set_xscale("log")
        style.plain_log_ticks(ax.xaxis)  # a sweep spans about a decade
        if logy:
            ax.set_yscale("log")
        if q == "y_top":  # a height in the box: show at least its top tenth, up to the lid
            lo, hi = ax.get_ylim()
            ax.set_ylim(min(lo, 0.9), max(hi, 1.02))
        ax.set_ylabel(label)
    for ax in axes[1]:
        ax.set_xlabel(rf"${p}$" + (r" $= m g H / T_b$" if p == "F" else r" $= (1 - r) H^2 / d^2$"))
    other = "R" if p == "F" else "F"
    missing = [key for key, x in thr if not np.isfinite(x)]
    text = [rf"sweep over ${p}$ at ${other} = {fixed[other]:g}$, $f = {fixed['f']:g}$",
            f"MD: N = {int(ds['md_N'].values[0]) if ds.sizes['run'] else 0}, {ds.sizes['run']} runs"]
    if missing:
        span = json.loads(ds.attrs["span"])
        text.append(", ".join(missing) + f": none for {p} in [{span[0]:.3g}, {span[1]:.3g}] (x100 beyond)")
    style.param_box(axes[0, 0], "\n".join(text), loc="lower left")
    axes[0, 1].legend(loc="best", fontsize=7)
    style.apply_limits(axes[0, 0], options)
    fig.tight_layout()
    style.save(fig, paths, dpi)
