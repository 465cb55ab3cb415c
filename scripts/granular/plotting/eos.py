"""Fig. 1: equation of state of elastic hard disks near close packing.

Vertical axis P (nu_c - nu) at unit temperature, horizontal ln(nu_c - nu)
(paper Sec. II A). MD points are placed at the measured bulk area fraction
(central half between the walls), where Z = P/(n T) was measured.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..analysis.combine import combine_points
from ..closures import NU_C
from . import style


def eos_points(ds):
    """Per-point (replicas combined) bulk area fraction, Z and rescaled pressure with errors."""
    df = pd.DataFrame({"nu": ds["nu"].values, "g": ds["g"].values, "nu_bulk": ds["nu_bulk"].values,
                       "Z": ds["Z"].values, "Z_err": ds["Z_err"].values,
                       "nu_bulk_err": ds["nu_bulk_err"].values if "nu_bulk_err" in ds else np.zeros(ds.sizes["run"]),
                       "collisions": ds["collisions"].values, "cpu_seconds": ds["cpu_seconds"].values})
    pts = combine_points(df, "Z", "Z_err")
    nb = combine_points(df, "nu_bulk", "nu_bulk_err")
    pts["nu_bulk"] = nb["nu_bulk"].values
    pts["nu_bulk_err"] = nb["nu_bulk_err"].values
    n = 4.0 * pts["nu_bulk"] / np.pi
    gap = NU_C - pts["nu_bulk"]
    pts["y"] = pts["Z"] * n * gap          # P (nu_c - nu) at T = 1
    pts["y_err"] = pts["Z_err"] * n * gap
    pts["x"] = np.log(gap)
    pts["x_err"] = pts["nu_bulk_err"] / gap
    return pts


def plot_fig1(ds, closures, options, paths, dpi=style.DPI, ecmc=None):
    """Draw Fig. 1 from the collected eos dataset and save it to ``paths``; ``ecmc``: the table of
    ``analysis.eos_ecmc.compare`` (the same box by event-chain Monte Carlo), drawn beside the MD points."""
    pts = eos_points(ds)
    fig, ax = style.new_figure(options)
    nu = NU_C - np.geomspace(max(NU_C - 0.70, 1e-9), 1.5e-3, 400)
    gap = NU_C - nu
    ax.plot(np.log(gap), closures.pressure(nu, 1.0) * gap, label="Eqs. (1)-(2)", **style.CURVE["paper"])
    n = 4.0 * nu / np.pi
    ax.plot(np.log(gap), n * closures.Z_gzb(nu) * gap, label="GZB [7]: $nT(n_c+n)/(n_c-n)$",
            **{**style.CURVE["gzb"], "ls": "-."})
    # the independent hard-disk references: Alder-Hoover-Young's solid branch and Engel et al.'s
    # tabulated pressure in the melting region (flat at the coexistence value 9.185 for 0.700-0.716)
    solid = nu[nu >= closures.ENGEL_HEXATIC_SOLID]
    ax.plot(np.log(NU_C - solid), 4.0 * solid / np.pi * closures.Z_alder_hoover_young(solid) * (NU_C - solid),
            label="Alder-Hoover-Young (solid)", **style.CURVE["fit"])
    # Liu's later refit of the solid branch: the same as AHY above 0.78, 0.5% higher at 0.75
    ax.plot(np.log(NU_C - solid), 4.0 * solid / np.pi * closures.Z_liu_solid(solid) * (NU_C - solid),
            label="Liu 2020 refit (solid)", color="tab:purple", lw=1.0, ls=":")
    coex = np.asarray(closures.ENGEL_PRESSURE_TABLE[0])
    ax.plot(np.log(NU_C - coex), np.asarray(closures.ENGEL_PRESSURE_TABLE[1]) * (NU_C - coex),
            label="Engel et al. 2013 (melting region)", color="tab:orange", lw=2.0)
    ax.errorbar(pts["x"], pts["y"], yerr=pts["y_err"], xerr=pts["x_err"], label="MD (virial)", **style.MD_STYLE)
    if ecmc is not None and len(ecmc):
        gap_mc = NU_C - ecmc["nu"].values
        scale = 4.0 * ecmc["nu"].values / np.pi * gap_mc
        ax.errorbar(np.log(gap_mc), ecmc["Z_ecmc"].values * scale, yerr=ecmc["Z_ecmc_err"].values * scale,
                    label="event-chain MC, same box", ls="none", marker="D", ms=7, mfc="none", mec="tab:green",
                    ecolor="tab:green", zorder=4)
    ax.set_xlabel(r"$\ln(\nu_c - \nu)$")
    ax.set_ylabel(r"$P\,(\nu_c - \nu)$   [$T = 1$, $d = 1$]")
    ax.set_title("Equation of state, elastic disks", fontsize=10)
    style.apply_limits(ax, options)
    ax.legend(loc=options.get("legend_loc", "best"))
    style.save(fig, paths, dpi)
    return pts
