"""Fig. 2: inelastic heat losses near close packing, I (nu_c - nu) against nu.

I is the rescaled loss I / ((1 - r) T^1.5) as the run file defines it
(dimensionless, to compare with (32/pi^1.5) nu^2 g_l, Eq. 4). Two MD
estimates per point: from Haff's cooling time t0 and from the energy
dissipated per unit time directly.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..analysis.combine import combine_points
from ..closures import NU_C
from . import style


def cooling_points(ds, which):
    """Per-point (replicas combined) rescaled heat loss ``which`` ('I_haff' or 'I_direct')."""
    df = pd.DataFrame({"nu": ds["nu"].values, "g": ds["g"].values, which: ds[which].values,
                       f"{which}_err": ds[f"{which}_err"].values,
                       "collisions": ds["collisions"].values, "cpu_seconds": ds["cpu_seconds"].values})
    pts = combine_points(df, which, f"{which}_err")
    gap = NU_C - pts["nu"]
    pts["y"] = pts[which] * gap
    pts["y_err"] = pts[f"{which}_err"] * gap
    return pts


def plot_fig2(ds, closures, options, paths, dpi=style.DPI):
    """Draw Fig. 2 from the collected cooling dataset."""
    fig, ax = style.new_figure(options)
    nu = np.linspace(0.68, NU_C - 1e-4, 600)
    gap = NU_C - nu
    ax.plot(nu, closures.heat_loss_rescaled(nu) * gap, label=r"Eq. (4): $(32/\pi^{3/2})\nu^2 g_l$",
            **style.CURVE["paper"])
    ax.plot(nu, closures.heat_loss_gzb_rescaled(nu) * gap, label="GZB [7], Eq. (A1)", **style.CURVE["gzb"])
    ax.axvline(NU_C, color="tab:red", ls=":", lw=1.2, label=r"$\nu_c$")
    haff = cooling_points(ds, "I_haff")
    ax.errorbar(haff["nu"], haff["y"], yerr=haff["y_err"], label=r"MD, Haff time $t_0$", **style.MD_STYLE)
    direct = cooling_points(ds, "I_direct")
    ax.errorbar(direct["nu"] + 0.0015, direct["y"], yerr=direct["y_err"], label=r"MD, dissipated energy (drawn at $\nu + 0.0015$)",
                **{**style.MD_STYLE, "marker": "o", "mfc": "tab:orange", "mec": "tab:orange",
                   "ecolor": "tab:orange", "ms": 3.5})
    r = float(np.nanmean(ds["r"].values)) if "r" in ds else np.nan
    ax.set_xlabel(r"area fraction $\nu$")
    ax.set_ylabel(r"$I\,(\nu_c - \nu)\,/\,[(1-r)\,T^{3/2}]$   [$d = m = 1$]")
    ax.set_title(f"Inelastic heat losses, r = {r:g}" if np.isfinite(r) else "Inelastic heat losses", fontsize=10)
    style.apply_limits(ax, options)
    # Eq. (4) and the MD points run along the top, GZB along the bottom: no corner is free at every r
    style.legend(ax, options)
    style.save(fig, paths, dpi)
    return haff, direct
