"""Unit tests of the plotting package on small synthetic datasets: each figure function writes its
files, labels its axes, and draws the MD points where the data put them."""
import numpy as np
import pandas as pd
import pytest
import xarray as xr

from granular import closures
from granular.closures import NU_C
from granular.plotting import cooling, eos, style, validation

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def drawn(monkeypatch):
    """The figures the plotting functions save (inspected before they are closed)."""
    figures = []
    save = style.save

    def keep(fig, paths, dpi=150):
        figures.append(fig)
        save(fig, paths, dpi)

    monkeypatch.setattr(style, "save", keep)
    monkeypatch.setattr(validation, "save", keep)  # imported by name there
    return figures


def _dataset(nu, **columns):
    """A collected dataset (dim ``run``) with the coordinates and costs every scene's has."""
    n = len(nu)
    data = {"nu": ("run", np.asarray(nu, float)), "g": ("run", np.zeros(n)),
            "collisions": ("run", np.full(n, 1e6)), "cpu_seconds": ("run", np.ones(n))}
    data.update({k: ("run", np.asarray(v, float)) for k, v in columns.items()})
    return xr.Dataset(data)


def _written(paths):
    for p in paths:
        assert p.exists() and p.stat().st_size > 0, p
    png = [p for p in paths if p.suffix == ".png"]
    assert all(p.read_bytes()[:8] == PNG_MAGIC for p in png)
    assert not list(paths[0].parent.glob("*.tmp*")), "a temporary file was left behind"


def _labelled(ax):
    assert ax.get_xlabel().strip() and ax.get_ylabel().strip()


def test_fig1_on_the_closure_puts_the_md_points_on_the_eq12_curve(tmp_path, drawn):
    nu = np.array([0.80, 0.85, 0.89])
    ds = _dataset(nu, nu_bulk=nu, nu_bulk_err=np.zeros(3), Z=closures.Z(nu), Z_err=0.01 * closures.Z(nu))
    paths = [tmp_path / "fig1.png", tmp_path / "fig1.pdf"]
    pts = eos.plot_fig1(ds, closures, {"width": 4.0, "height": 3.0}, [str(p) for p in paths], dpi=40)
    _written(paths)
    (fig,) = drawn
    (ax,) = fig.axes
    _labelled(ax)
    gap = NU_C - nu
    # the figure's coordinates: ln(nu_c - nu) against P (nu_c - nu) at T = 1; data on Eqs. 1-2 lie on its curve
    assert pts["x"].to_numpy() == pytest.approx(np.log(gap))
    assert pts["y"].to_numpy() == pytest.approx(closures.pressure(nu, 1.0) * gap)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "MD (virial)" in labels and "Eqs. (1)-(2)" in labels


def test_fig2_combines_seeds_and_labels_its_axes(tmp_path, drawn):
    nu = np.array([0.80, 0.80, 0.88])
    i4 = closures.heat_loss_rescaled(nu)
    ds = _dataset(nu, I_haff=i4 * [0.99, 1.01, 1.0], I_haff_err=0.01 * i4, I_direct=i4, I_direct_err=0.01 * i4,
                  r=np.full(3, 0.99999))
    paths = [tmp_path / "fig2.png"]
    haff, direct = cooling.plot_fig2(ds, closures, {}, [str(p) for p in paths], dpi=40)
    _written(paths)
    _labelled(drawn[0].axes[0])
    assert list(haff["nu"]) == [0.80, 0.88] and list(haff["n_replicas"]) == [2, 1]  # seeds of a point combined
    assert haff["y"].iloc[0] == pytest.approx(float(closures.heat_loss_rescaled(0.80)) * (NU_C - 0.80))
    assert "r = 0.99999" in drawn[0].axes[0].get_title()


def test_finite_size_figure_has_two_labelled_log_panels_and_copes_with_no_runs(tmp_path, drawn):
    eos_fs = pd.DataFrame({"nu": [0.88, 0.88], "N": [200, 800], "Z": [10.0, 10.1], "Z_err": [0.05, 0.04],
                           "dev_ref": [-0.01, 0.0]})
    out = validation.plot_finite_size(eos_fs, None, [str(tmp_path / "fs.png")], dpi=40)
    _written([tmp_path / "fs.png"])
    assert out == [str(tmp_path / "fs.png")]
    left, right = drawn[0].axes
    for ax in (left, right):
        _labelled(ax)
        assert ax.get_xscale() == "log"
    assert [int(t) for t in left.get_xticks()] == [200, 800]
    assert "no finite-size runs" in [t.get_text() for t in right.texts]


def _leidenfrost_run(seed=1):
    """A Leidenfrost run's profiles: a dense layer at mid-height in a gas (y in d, H = 40)."""
    y = np.arange(0.5, 40.0, 1.0)
    n = 0.05 + 1.0 * np.exp(-((y - 20.0) / 3.0) ** 2)
    T = 1.0 / (1.0 + 10.0 * np.exp(-((y - 20.0) / 3.0) ** 2))
    return xr.Dataset({"y": ("bin", y), "n": ("bin", n), "n_err": ("bin", 0.02 * n), "T": ("bin", T),
                       "T_err": ("bin", 0.02 * T), "T_b": 1.0, "T_b_err": 0.01, "R": 20.0, "F": 0.3, "f": 0.5},
                      attrs={"Ly": 40.0, "Lx": 10.0, "N": 300, "r": 0.99, "g": 0.0075, "seed": seed, "tc": 0.0})


def test_profiles_of_any_case_name_the_case_and_the_paper_figure_only_when_it_is_one(tmp_path, drawn):
    from granular.plotting import leidenfrost

    hyd = xr.Dataset({"y": ("grid", np.linspace(0, 1, 50)), "T": ("grid", np.linspace(1, 0.1, 50)),
                      "n": ("grid", np.linspace(0.1, 0.5, 50))}, attrs={"converged": 1})
    targets = {"R": "20", "F": "0.3", "f": "0.5"}
    paths = [tmp_path / "leidenfrost_dense.png", tmp_path / "leidenfrost_dense.pdf"]
    leidenfrost.plot_profiles([_leidenfrost_run(1), _leidenfrost_run(2)], [hyd, hyd], "dense", targets, {},
                              [str(p) for p in paths], dpi=40)
    leidenfrost.plot_profiles([_leidenfrost_run()], [hyd], "fig5", targets, {"inset": True},
                              [str(tmp_path / "fig5.png")], dpi=40, fig_label="Fig. 5")
    _written(paths + [tmp_path / "fig5.png"])
    case, paper = drawn
    (inset,) = paper.axes[0].child_axes  # the paper's layout: n(y) inside the T(y) axes
    for ax in case.axes + paper.axes + [inset]:
        _labelled(ax)
    assert len(case.axes) == 2  # T(y) and n(y) side by side

    def box(fig):
        from matplotlib.offsetbox import AnchoredText
        return next(a for a in fig.axes[0].artists if isinstance(a, AnchoredText)).txt.get_text()

    assert box(case).startswith("case 'dense': N = 300") and "requested: $R = 20$" in box(case)
    assert box(paper).startswith("Fig. 5: case 'fig5'")
    # the main run and the further seed, each in the legend
    assert sum("seed" in t.get_text() for t in case.axes[0].get_legend().get_texts()) == 2


def test_fig3_draws_each_wall_fit_over_its_window_above_the_markers(tmp_path, drawn):
    from granular.plotting import conduction

    H = 20.0
    y = np.arange(0.5, H, 1.0)
    t15 = 5.0 - 0.15 * y
    ds = xr.Dataset({"y": (("run", "bin"), y[None]), "T15": (("run", "bin"), t15[None]),
                     "T15_err": (("run", "bin"), np.full((1, y.size), 0.05)), "Ly": ("run", [H]),
                     "nu": ("run", [0.87]), "g": ("run", [1.0]), "r": ("run", [0.99999]), "N": ("run", [300]),
                     "density_contrast": ("run", [0.001])})
    windows = {"bottom": (1.0, 6.0), "top": (14.0, 19.0)}
    walls = xr.Dataset({name.format(w): ("run", [v]) for w, (y0, y1) in windows.items()
                        for name, v in (("slope_{}", -0.15), ("intercept_{}", 5.0), ("kappa_{}", 90.0),
                                        ("kappa_{}_err", 3.0), ("y0_{}", y0), ("y1_{}", y1))},
                       attrs={"fit_window_fraction_of_height": 0.25, "fit_skip_diameters": 1.0})
    shown = conduction.plot_fig3(ds, walls, "0.87", {}, [str(tmp_path / "fig3.png")], dpi=40)
    _written([tmp_path / "fig3.png"])
    assert shown == {"bottom": (90.0, 3.0), "top": (90.0, 3.0)}
    (ax,) = drawn[0].axes
    _labelled(ax)
    lines = [ln for ln in ax.get_lines() if len(ln.get_xdata()) >= 2]
    for y0, y1 in windows.values():
        on = [ln for ln in lines if len(ln.get_xdata()) == 2 and np.allclose(ln.get_xdata(), [y0 / H, y1 / H])]
        assert len(on) == 1 and on[0].get_zorder() > style.MD_STYLE["zorder"] and on[0].get_linestyle() == "-"
    faint = [ln for ln in lines if ln.get_linestyle() == "--"]
    assert len(faint) == 2 and all(ln.get_alpha() < 1 and ln.get_zorder() < style.MD_STYLE["zorder"] for ln in faint)
    assert {t.get_text().split(":")[0] for t in ax.get_legend().get_texts()} >= {"fit at $y=0$", "fit at $y=1$"}
