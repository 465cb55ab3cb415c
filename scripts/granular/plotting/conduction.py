"""Figs. 3 and 4: thermal conductivity from two thermal walls under gravity.

Fig. 3: T^1.5 against the rescaled height y/H for one run, with the linear
fits next to each wall that give kappa. Fig. 4: kappa (nu_c - nu) against
ln(nu_c - nu): MD, Eq. (5), Enskog, GZB (A3) with alpha = 1.15 and 0.6, and the
free-coefficient fit of Eq. (5)'s form, and (when given) the equilibrium kappa from the
Einstein-Helfand moment; inset: MD against Eq. (5) only.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib import patheffects
from matplotlib.lines import Line2D

from ..analysis.kappa_fit import eq5_form
from ..analysis.combine import combine_points
from ..closures import NU_C
from . import style


def plot_fig3(ds, walls, nu_point, options, paths, dpi=style.DPI):
    """T^1.5(y/H) of the first run at ``nu_point`` with both wall fits (``walls``: ``wallfit.kappa_wall_fits``,
    the estimator Fig. 4 uses). Returns the kappa of each wall shown in the legend, {wall: (kappa, err)}."""
    idx = np.flatnonzero(np.isclose(ds["nu"].values, float(nu_point)))
    if len(idx) == 0:
        raise ValueError(f"no conduction run at nu = {nu_point} in the dataset (have {sorted(set(ds['nu'].values))})")
    i = int(idx[0])
    d, w = ds.isel(run=i), walls.isel(run=i)
    H = float(d["Ly"])
    ok = np.isfinite(d["y"].values)
    y, t15, e15 = d["y"].values[ok], d["T15"].values[ok], d["T15_err"].values[ok]
    fig, ax = style.new_figure(options)
    ax.errorbar(y / H, t15, yerr=e15, label="MD", **style.MD_STYLE)
    shown = {}
    # each fit drawn solid over its window, above the markers it is fitted to (a white edge keeps it
    # readable on them), and faint and dashed where it is only extrapolated
    edge = [patheffects.withStroke(linewidth=4, foreground="white")]
    for wall, color in (("bottom", "tab:red"), ("top", "tab:blue")):
        yy = np.linspace(0, 0.65, 30) if wall == "bottom" else np.linspace(0.35, 1, 30)
        s, a = float(w[f"slope_{wall}"]), float(w[f"intercept_{wall}"])
        k, ke = float(w[f"kappa_{wall}"]), float(w[f"kappa_{wall}_err"])
        shown[wall] = (k, ke)
        y0, y1 = float(w[f"y0_{wall}"]) / H, float(w[f"y1_{wall}"]) / H
        ax.plot(yy, a + s * yy * H, color=color, ls="--", lw=1.0, alpha=0.45, zorder=3)
        yw = np.array([y0, y1])
        ax.plot(yw, a + s * yw * H, color=color, lw=2.2, zorder=7, path_effects=edge,
                label=rf"fit at {'$y=0$' if wall == 'bottom' else '$y=1$'}: $\kappa = {k:.3g} \pm {ke:.2g}$")
        ax.axvspan(y0, y1, color=color, alpha=0.08, lw=0)
    ax.set_xlabel(r"rescaled height $y/H$")
    ax.set_ylabel(r"$T^{3/2}$   [$T_{\rm ref}^{3/2}$]")
    contrast = float(d["density_contrast"]) if "density_contrast" in d else np.nan
    style.param_box(ax, "\n".join([
        rf"$\nu = {float(d['nu']):.3f}$, $g = {float(d['g']):.3g}$, $r = {float(d['r']):g}$",
        rf"$N = {int(d['N'])}$, $H = {H:.1f}$",
        f"density contrast {contrast:.1%}" if np.isfinite(contrast) else "",
        f"fit window {walls.attrs.get('fit_window_fraction_of_height', np.nan):g} H "
        f"(skip {walls.attrs.get('fit_skip_diameters', np.nan):g} d), shaded",
    ]).strip(), loc="upper right")
    style.apply_limits(ax, options)
    ax.legend(loc=options.get("legend_loc", "lower left"))
    style.save(fig, paths, dpi)
    return shown


def kappa_points(walls):
    """Per-point (replicas combined) kappa and each wall's value."""
    df = pd.DataFrame({k: walls[k].values for k in ("nu", "g", "kappa", "kappa_err", "kappa_bottom",
                                                     "kappa_bottom_err", "kappa_top", "kappa_top_err",
                                                     "collisions", "cpu_seconds")})
    pts = combine_points(df, "kappa", "kappa_err")
    for wall in ("bottom", "top"):
        sub = combine_points(df, f"kappa_{wall}", f"kappa_{wall}_err")
        pts[f"kappa_{wall}"] = sub[f"kappa_{wall}"].values
        pts[f"kappa_{wall}_err"] = sub[f"kappa_{wall}_err"].values
    gap = NU_C - pts["nu"]
    pts["x"] = np.log(gap)
    for q in ("kappa", "kappa_bottom", "kappa_top"):
        pts[f"y_{q}"] = pts[q] * gap
        pts[f"y_{q}_err"] = pts[f"{q}_err"] * gap
    return pts


def _draw_helfand(ax, helfand, closures, small=False):
    """The equilibrium (Einstein-Helfand) kappa, one series per system size, error from the seeds."""
    from ..analysis.helfand import points as helfand_points
    pts = helfand_points(helfand, closures)
    for (n, grp), mk in zip(pts.groupby("N"), ("D", "s", "p", "h")):
        gap = NU_C - grp["nu"].values
        ax.errorbar(np.log(gap), grp["kappa"].values * gap, yerr=grp["kappa_err"].values * gap, marker=mk,
                    ms=3.5 if small else 5, ls="none", color="tab:green", mfc="white", capsize=2, zorder=6,
                    label=f"equilibrium (Helfand), N = {n}")
    return pts


def plot_fig4(walls, fit, closures, options, paths, dpi=style.DPI, helfand=None):
    """Draw Fig. 4 from the wall fits and the Eq. (5) fit (``fit``: dataset with attrs c1, c2);
    ``helfand``: collected equilibrium runs (``granular.analysis.helfand``), drawn beside the MD points.

    The zoom on MD against Eq. (5) is an inset with ``inset: true`` (the paper's layout) and
    a second panel otherwise (default: the curves span a factor 50, the MD points 10 %).
    """

    pts = kappa_points(walls)
    inset = options.get("inset", False)
    fig, ax, zoom = style.main_and_side(options)
    nu = NU_C - np.geomspace(NU_C - 0.70, 1.5e-3, 400)
    gap = NU_C - nu
    x = np.log(gap)
    ax.plot(x, closures.kappa(nu) * gap, label="Eq. (5)", **style.CURVE["paper"])
    ax.plot(x, closures.kappa_enskog(nu) * gap, label=r"Enskog $\kappa_E$", **style.CURVE["enskog"])
    ax.plot(x, closures.kappa_gzb(nu, 1.15) * gap, label=r"GZB [7], (A3), $\alpha = 1.15$", **style.CURVE["gzb2"])
    ax.plot(x, closures.kappa_gzb(nu, 0.6) * gap, label=r"(A3), $\alpha = 0.6$ [5,8]",
            **{**style.CURVE["gzb"], "ls": "-."})
    c1, c2 = fit.attrs.get("c1", np.nan), fit.attrs.get("c2", np.nan)
    free = None
    if np.isfinite(c1) and np.isfinite(c2):
        free = eq5_form(nu, c1, c2, closures.kappa_enskog, closures.m_interp)
        ax.plot(x, free * gap, label=rf"Eq. (5) form, fitted: $a={c1:.2f}$, $b={c2 / c1:.2f}$",
                **style.CURVE["fit"])
    ax.errorbar(pts["x"], pts["y_kappa"], yerr=pts["y_kappa_err"], label="MD (mean of the two walls)",
                **style.MD_STYLE)
    if helfand is not None:
        _draw_helfand(ax, helfand, closures)
    ax.set_xlabel(r"$\ln(\nu_c - \nu)$")
    ax.set_ylabel(r"$\kappa\,(\nu_c - \nu)$,  $\kappa$ in units of $T^{1/2}/d$")
    style.apply_limits(ax, options)
    # Between the curve of (A3) with alpha = 0.6 along the top and the others along the bottom the
    # axes are empty from a third to three quarters of their height: the legend goes there at the left
    # and, in the paper's layout, the zoom at the right; the MD points lie on Eq. (5), below both.
    walls = [Line2D([], [], marker=mk, ms=4, color="0.5", ls="none", label=f"MD, {wall} wall (zoom)")
             for wall, mk in (("bottom", "^"), ("top", "v"))] if len(pts) else []
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=handles + walls, loc=options.get("legend_loc", "center left"), bbox_to_anchor=(0.0, 0.6),
              fontsize=7.5)
    if len(pts) == 0:
        style.save(fig, paths, dpi)
        return pts
    if inset:
        zoom = ax.inset_axes([0.56, 0.33, 0.41, 0.36])
        zoom.set_zorder(10)  # above the main axes' curves
        zoom.tick_params(labelsize=7)
    lo, hi = pts["x"].min(), pts["x"].max()
    pad = 0.1 * (hi - lo) + 0.1
    xx = np.linspace(max(lo - pad, np.log(1.5e-3)), hi + pad, 200)
    nn = NU_C - np.exp(xx)
    zoom.plot(xx, closures.kappa(nn) * np.exp(xx), label="Eq. (5)", **style.CURVE["paper"])
    if free is not None and not inset:
        zoom.plot(xx, eq5_form(nn, c1, c2, closures.kappa_enskog, closures.m_interp) * np.exp(xx),
                  label="Eq. (5) form, fitted", **style.CURVE["fit"])
    zoom.errorbar(pts["x"], pts["y_kappa"], yerr=pts["y_kappa_err"], label="MD, mean of the walls",
                  **{**style.MD_STYLE, "ms": 3.5 if inset else 5})
    if helfand is not None:
        _draw_helfand(zoom, helfand, closures, small=inset)
    for wall, mk in (("bottom", "^"), ("top", "v")):
        zoom.plot(pts["x"], pts[f"y_kappa_{wall}"], mk, ms=3 if inset else 4, color="0.5", ls="none",
                  label=f"MD, {wall} wall")
    if inset:
        zoom.set_title("zoom: MD against Eq. (5)", fontsize=7.5, pad=2)
    else:
        zoom.set_title("MD against Eq. (5) (zoom; symbols as on the left)", fontsize=10)
        zoom.set_xlabel(r"$\ln(\nu_c - \nu)$")
        zoom.set_ylabel(r"$\kappa\,(\nu_c - \nu)$,  $\kappa$ in units of $T^{1/2}/d$")
        fig.tight_layout()
    style.save(fig, paths, dpi)
    return pts
