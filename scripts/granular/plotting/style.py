"""Shared figure set-up: non-interactive backend, sizes from the config, atomic saving."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..io import write_figure_atomic  # noqa: E402

#: a figure's defaults (the config's ``plots.common``): resolution (dots per inch) and size (inches)
DPI = 150
WIDTH = 6.0
HEIGHT = 4.5

NU_C_LABEL = r"\nu_c"
MD_STYLE = dict(marker="s", ms=5, mfc="white", mec="k", ecolor="k", color="k", ls="none", capsize=2.5,
                elinewidth=1, zorder=5)
CURVE = {
    "paper": dict(color="k", lw=1.6, ls="-"),
    "gzb": dict(color="tab:blue", lw=1.4, ls="--"),
    "gzb2": dict(color="tab:red", lw=1.4, ls="--"),
    "enskog": dict(color="0.5", lw=1.2, ls=":"),
    "fit": dict(color="tab:green", lw=1.2, ls="-."),
    "hydro": dict(color="tab:red", lw=1.6, ls="--"),
}

plt.rcParams.update({
    "font.size": 10, "axes.labelsize": 11, "legend.fontsize": 8.5, "legend.frameon": False,
    "xtick.direction": "in", "ytick.direction": "in", "xtick.top": True, "ytick.right": True,
    "savefig.bbox": "tight", "figure.constrained_layout.use": False,
})


def new_figure(options, width=None, height=None):
    """Figure and axes sized by ``plots.common`` (inches), overridable per figure."""
    fig, ax = plt.subplots(figsize=(width or options.get("width", WIDTH), height or options.get("height", HEIGHT)))
    return fig, ax


def main_and_side(options):
    """The layout of Figs. 4, 5 and 7: with ``inset: true`` one axes (the caller adds the inset,
    the paper's layout) and side = None; otherwise the main axes and a second panel beside it."""
    if options.get("inset", False):
        fig, ax = new_figure(options)
        return fig, ax, None
    w = options.get("width", WIDTH)
    fig, (ax, side) = plt.subplots(1, 2, figsize=(w * 1.75, options.get("height", HEIGHT)))
    return fig, ax, side


def apply_limits(ax, options):
    """Apply ``xlim``/``ylim`` plot options when given."""
    if options.get("xlim"):
        ax.set_xlim(*options["xlim"])
    if options.get("ylim"):
        ax.set_ylim(*options["ylim"])


def legend(ax, options, default="below", ncol=2):
    """The legend at ``plots.<figure>.legend_loc`` if given, else at ``default``: "below" puts it under
    the axes and their label, where it cannot hide data (the figure grows to hold it)."""
    loc = options.get("legend_loc") or default
    if loc == "below":
        return ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=ncol, fontsize=8)
    return ax.legend(loc=loc)


def plain_log_ticks(axis):
    """Ticks of a log axis that spans a decade or two at 1, 2, 5 x 10^k, labelled as plain numbers
    (matplotlib labels its minor ticks there too, and they collide)."""
    from matplotlib.ticker import FormatStrFormatter, LogLocator, NullFormatter

    axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(FormatStrFormatter("%g"))
    axis.set_minor_formatter(NullFormatter())


def save(fig, paths, dpi=DPI):
    """Save ``fig`` to every path (format from the extension) through temporary names."""
    for path in paths:
        write_figure_atomic(fig, path, dpi)
    plt.close(fig)


def param_box(ax, text, loc="upper right"):
    """Print run parameters on the axes (e.g. the (R, F, f) used by the solver); ``loc="above"`` puts
    the box over the axes, outside them, where no data can lie under it."""
    from matplotlib.offsetbox import AnchoredText

    if loc == "above":
        box = AnchoredText(text, loc="lower left", prop=dict(size=8), frameon=True, borderpad=0.0,
                           bbox_to_anchor=(0.0, 1.02), bbox_transform=ax.transAxes)
    else:
        box = AnchoredText(text, loc=loc, prop=dict(size=8), frameon=True, borderpad=0.6)
    box.patch.set_boxstyle("round,pad=0.3")
    box.patch.set_alpha(0.85)
    box.set_zorder(20)  # above the data markers, which would otherwise hide the text
    ax.add_artist(box)
