"""Figs. 5-7: the granular Leidenfrost state.

The profiles of a Leidenfrost case (Figs. 5 and 7 are the paper's two; every case of the
config gets one): temperature T(y)/T_b and (inset) density n(y)/n_c from MD
(squares with error bars) against the static hydrodynamic solution (dashed)
computed with the (R, F, f) measured in that run, printed on the figure.
Further runs of the same case (other t_c or seeds) are drawn with small
symbols: if the profiles do not depend on t_c, they fall on the main run's.
Open circles: the main run's profiles in the frame moving with the centre of
mass (the cluster's oscillation removed; granular.analysis.oscillation).
Fig. 6: the final configuration of the Fig. 7 system drawn as disks.
"""
from __future__ import annotations

import numpy as np

from ..closures import NU_C
from . import style

_EXTRA_MARKERS = ["o", "^", "v", "D", "x", "+"]


def _md_profiles(run):
    """y/H, T/T_b, n/n_c and errors of one MD run (contract: n in 1/d^2, T in T_ref)."""
    H = float(run.attrs["Ly"])
    tb = float(run["T_b"])
    n_c = 4.0 * NU_C / np.pi
    y = run["y"].values / H
    T = run["T"].values / tb
    Te = run["T_err"].values / tb if "T_err" in run else np.zeros_like(T)
    n = run["n"].values / n_c
    ne = run["n_err"].values / n_c if "n_err" in run else np.zeros_like(n)
    return y, T, Te, n, ne


#: the co-moving profiles: small open circles, drawn only inside the box
CO_STYLE = dict(marker="o", ms=3, mfc="none", mec="tab:blue", ls="none", zorder=4)


def _comoving_profiles(run):
    """y/H, T/T_b, n/n_c in the frame moving with the centre of mass (None for runs without them)."""
    if "y_co" not in run:
        return None
    H, tb = float(run.attrs["Ly"]), float(run["T_b"])
    y = run["y_co"].values / H
    inside = (y > 0) & (y < 1)
    return y[inside], run["T_co"].values[inside] / tb, run["n_co"].values[inside] / (4.0 * NU_C / np.pi)


def _label(run):
    return rf"$t_c = {float(run.attrs.get('tc', 0)):g}$, seed {int(run.attrs['seed'])}"


def plot_profiles(runs, hydros, case, targets, options, paths, dpi=style.DPI, fig_label=""):
    """The profiles of one case: ``runs`` are its MD datasets (first = main), ``hydros`` their solutions,
    ``targets`` the case's requested R, F, f, ``fig_label`` the paper's figure it is ("Fig. 5"; "" for none).

    With ``inset`` (the paper's layout) n(y) is an inset of the T(y) axes; without it (default,
    easier to read when T spans decades) T(y) and n(y) are side by side.
    """

    main, hyd = runs[0], hydros[0]
    logT = options.get("logT", True)
    inset = options.get("inset", False)
    fig, ax, axn = style.main_and_side(options)
    y, T, Te, n, ne = _md_profiles(main)
    ax.errorbar(y, T, yerr=Te, label=f"MD ({_label(main)})", **{**style.MD_STYLE, "ms": 3.5})
    co = _comoving_profiles(main)
    if co is not None:
        ax.plot(co[0], co[1], label="MD, co-moving with the centre of mass", **CO_STYLE)
    ax.plot(hyd["y"].values, hyd["T"].values, label="hydrodynamics, Eqs. (8)", **style.CURVE["hydro"])
    extra = []
    for k, run in enumerate(runs[1:]):
        yy, TT, _, nn, _ = _md_profiles(run)
        mk = dict(marker=_EXTRA_MARKERS[k % len(_EXTRA_MARKERS)], ms=3, ls="none", color=f"C{k + 1}")
        ax.plot(yy, TT, label=f"MD ({_label(run)})", **mk)
        extra.append((yy, nn, mk))
    if logT:
        ax.set_yscale("log")
    ax.set_xlabel(r"height $y/H$")
    ax.set_ylabel(r"temperature $T/T_b$")
    converged = bool(int(hyd.attrs.get("converged", 0))) if "converged" in hyd.attrs else None
    meas = {q: float(main[q]) for q in ("R", "F", "f")}
    lines = [f"{fig_label + ': ' if fig_label else ''}case '{case}': N = {int(main.attrs['N'])}, r = {float(main.attrs['r']):g}, "
             f"g = {float(main.attrs['g']):g}",
             rf"solved with measured $R = {meas['R']:.4g}$, $F = {meas['F']:.4g}$, $f = {meas['f']:.4g}$"]
    if targets:
        lines.append(rf"requested: $R = {targets['R']}$, $F = {targets['F']}$, $f = {targets['f']}$")
    lines.append(rf"$T_b = {float(main['T_b']):.4g} \pm {float(main['T_b_err']):.2g}$, "
                 rf"$H = {float(main.attrs['Ly']):.2f}$, $L = {float(main.attrs['Lx']):.2f}$")
    if converged is False:
        lines.append("SOLVER DID NOT CONVERGE")
    # the paper's layout: n(y) inset at the upper right, where T(y) has fallen far below the wall's
    # value; the parameters then go above the axes
    style.param_box(ax, "\n".join(lines), loc="above" if inset else "upper right")
    style.apply_limits(ax, options)
    ax.legend(loc=options.get("legend_loc", "lower left"))
    if inset:
        axn = ax.inset_axes([0.56, 0.5, 0.41, 0.46])
        axn.tick_params(labelsize=7)
    axn.errorbar(y, n, yerr=ne, **{**style.MD_STYLE, "ms": 2.5 if inset else 3.5, "capsize": 1.5})
    if co is not None:
        axn.plot(co[0], co[2], **{**CO_STYLE, "ms": 2 if inset else 3})
    axn.plot(hyd["y"].values, hyd["n"].values, **style.CURVE["hydro"])
    for yy, nn, mk in extra:
        axn.plot(yy, nn, **mk)
    axn.set_xlabel(r"height $y/H$", fontsize=7.5 if inset else None, labelpad=1 if inset else None)
    axn.set_ylabel(r"density $n/n_c$", fontsize=7.5 if inset else None, labelpad=1 if inset else None)
    axn.set_ylim(bottom=0)
    if not inset:
        axn.set_title("density", fontsize=10)
        ax.set_title("temperature", fontsize=10)
        fig.tight_layout()
    style.save(fig, paths, dpi)


def plot_snapshot(run, options, paths, dpi=style.DPI):
    """Fig. 6: disks (d = 1) at the run's final positions, thermal wall in red, gravity arrow."""
    from matplotlib.collections import EllipseCollection

    x = run["snapshot_x"].values
    y = run["snapshot_y"].values
    L, H = float(run.attrs["Lx"]), float(run.attrs["Ly"])
    top = float(options.get("max_height") or H)
    # periodic in x: draw the images of disks crossing x = 0 or x = L, clipped to the box
    x = np.concatenate([x, x[x > L - 0.5] - L, x[x < 0.5] + L])
    y = np.concatenate([y, y[run["snapshot_x"].values > L - 0.5], y[run["snapshot_x"].values < 0.5]])
    keep = y <= top + 1
    height = min(max(options.get("height", style.HEIGHT) * 1.8, 6.0), 11.0)
    width = max(height * L / top * 1.05, 1.6)
    fig, ax = style.new_figure(options, width=width + 1.2, height=height)
    coll = EllipseCollection(np.ones(keep.sum()), np.ones(keep.sum()), np.zeros(keep.sum()), units="xy",
                             offsets=np.column_stack([x[keep], y[keep]]), offset_transform=ax.transData,
                             facecolors="0.55", edgecolors="0.15", linewidths=0.15)
    ax.add_collection(coll)
    from matplotlib.patches import Rectangle
    clip = Rectangle((0, -1), L, top + 2, transform=ax.transData, facecolor="none", edgecolor="none")
    ax.add_patch(clip)
    coll.set_clip_path(clip)
    ax.plot([0, L], [0, 0], color="red", lw=3, solid_capstyle="butt", label="thermal wall")
    if top >= H:
        ax.plot([0, L], [H, H], color="k", lw=1.5, label="elastic lid")
    ax.plot([0, 0], [0, top], color="0.6", lw=0.6, ls=":")
    ax.plot([L, L], [0, top], color="0.6", lw=0.6, ls=":")
    ax.annotate("", xy=(L * 1.15, 0.55 * top), xytext=(L * 1.15, 0.7 * top),
                arrowprops=dict(arrowstyle="-|>", color="k"), annotation_clip=False)
    ax.text(L * 1.2, 0.625 * top, r"$g$", va="center", fontsize=11)
    ax.set_xlim(-0.5, L * 1.3)
    ax.set_ylim(-1.5, top + 1)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$x$ [$d$]")
    ax.set_ylabel(r"$y$ [$d$]")
    ax.set_title(f"N = {int(run.attrs['N'])}, r = {float(run.attrs['r']):g}, g = {float(run.attrs['g']):g},\n"
                 f"H/L = {H / L:.3g} (periodic in x)", fontsize=8)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.06), fontsize=7)
    style.save(fig, paths, dpi)
