"""The validation report's figure: MD over the closures against system size (Z and kappa)."""
from __future__ import annotations


from .style import DPI, MD_STYLE, plt, save


def plot_finite_size(eos_fs, kappa_fs, out, dpi=DPI):
    """Two panels: Z / hard-disk reference and kappa / Eq. 5 against N (log axis), one series per nu, error bars
    from each run's standard error. ``eos_fs``, ``kappa_fs``: the report's finite-size tables (rows per
    (nu, N) with ``Z``/``kappa``, their ``_err`` and ``dev_ref`` (Z over the hard-disk reference)/``dev_eq5``); either may be empty."""
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.0))
    markers = ["s", "o", "^", "D"]
    for ax, df, q, dev, label in ((axes[0], eos_fs, "Z", "dev_ref", r"$Z_{MD} / Z_{hard\ disks}$"),
                                  (axes[1], kappa_fs, "kappa", "dev_eq5", r"$\kappa_{MD} / \kappa_{Eq. 5}$")):
        ax.axhline(1.0, color="k", lw=1.0)
        if df is None or len(df) == 0:
            ax.text(0.5, 0.5, "no finite-size runs", transform=ax.transAxes, ha="center")
        else:
            for i, (nu, grp) in enumerate(df.groupby("nu")):
                grp = grp.groupby("N", as_index=False).first().sort_values("N")
                ratio = 1.0 + grp[dev].values
                err = ratio * grp[f"{q}_err"].values / grp[q].values
                style = dict(MD_STYLE, marker=markers[i % len(markers)], ls="-", lw=0.8)
                ax.errorbar(grp["N"].values, ratio, yerr=err, label=rf"$\nu = {nu:g}$", **style)
        ax.set_xscale("log")
        if df is not None and len(df):
            from matplotlib.ticker import NullFormatter

            ns = sorted(set(int(n) for n in df["N"]))
            ax.set_xticks(ns, [str(n) for n in ns])  # the sizes run, not a log grid's crowded labels
            ax.xaxis.set_minor_formatter(NullFormatter())
            ax.set_xlim(ns[0] / 1.5, ns[-1] * 1.5)
        ax.set_xlabel("number of disks $N$")
        ax.set_ylabel(label)
        if df is not None and len(df):
            ax.legend(loc="best")  # the error bars of few points reach any fixed corner
    axes[0].set_title("equation of state (periodic box, virial)", fontsize=10)
    axes[1].set_title("thermal conductivity (mean of the walls, H/L = 1)", fontsize=10)
    save(fig, out, dpi)
    return out
