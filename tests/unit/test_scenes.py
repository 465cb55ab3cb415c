"""The scenes' measurements against closures and limits; run protocol (resume, bits, CLI)."""
import os
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from granular import closures
from granular.scenes import ParameterError, make_scene
from granular.scenes.runner import run_scene

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # tests/unit/ -> repo
SIMULATE = os.path.join(ROOT, "scripts", "simulate.py")


def quiet(scene, **kw):
    return run_scene(scene, progress=False, **kw)


def test_dilute_eos_virial_is_the_virial_series():
    """Periodic box, collisional virial: Z = 1 + 2 nu + 3.128 nu^2 + O(nu^3) (hard-disk virial
    coefficients); at nu = 0.02 the third-order term (4.26 nu^3 = 3e-5) is below the error."""
    ds = quiet(make_scene("eos", nu=0.02, N=400, collisions=300, equilibrate=50))
    assert ds.attrs["boundary"] == "periodic"
    Z, err = float(ds.Z), float(ds.Z_err)
    nu = float(ds.nu_bulk)
    assert nu == pytest.approx(0.02, rel=1e-12)  # the periodic lattice box is exact
    assert 0 < err < 1e-3
    assert abs(Z - (1 + 2 * nu + 3.128 * nu**2)) < 3 * err + 5e-5
    assert abs(float(ds.pressure_anisotropy)) < 3 * float(ds.pressure_anisotropy_err) + 1e-3


def test_wall_pressure_equals_virial_pressure_in_the_wall_box():
    """boundary=walls: the momentum given to the walls and the virial along x are two measurements
    of the same pressure; both walls agree."""
    ds = quiet(make_scene("eos", nu=0.5, N=400, collisions=400, equilibrate=50, boundary="walls"))
    P, eP = float(ds.pressure), float(ds.pressure_err)
    Pv, ePv = float(ds.pressure_virial_x), float(ds.pressure_virial_x_err)
    assert abs(Pv - P) < 3 * np.hypot(eP, ePv)
    assert abs(Pv / P - 1) < 0.01
    assert abs(float(ds.pressure_left) - float(ds.pressure_right)) < 3 * np.hypot(
        float(ds.pressure_left_err), float(ds.pressure_right_err))


@pytest.mark.parametrize("nu", [0.80, 0.88])
def test_dense_eos_matches_alder_hoover_young(nu):
    """The virial Z of a strain-free periodic crystal against the independent solid-branch fit
    (Alder, Hoover, Young 1968): within 0.2% (the fit's own accuracy) plus 3 errors."""
    ds = quiet(make_scene("eos", nu=nu, N=1000, collisions=400, equilibrate=50))
    Z, err = float(ds.Z), float(ds.Z_err)
    ref = float(closures.Z_alder_hoover_young(nu))
    assert abs(Z / ref - 1) < 0.002 + 3 * err / ref
    assert float(ds.psi6) > 0.9  # still a crystal


def test_square_start_melts_to_the_same_fluid_as_the_crystal_start():
    """start=square: a square lattice in the crystal's box (same N, exact nu) melts at once; in the
    fluid (nu = 0.5) both starts give one Z, which is the hard-disk fluid's: Henderson's
    Z = 1 + 2 nu (1 - 7 nu/16) / (1 - nu)^2 = 4.125 (about 0.1% above simulations at nu = 0.5;
    0.5% allowed)."""
    kw = dict(nu=0.5, N=400, collisions=600, equilibrate=50)
    tri = quiet(make_scene("eos", **kw))
    sq = quiet(make_scene("eos", start="square", seed=2, **kw))
    assert (tri.attrs["start"], sq.attrs["start"]) == ("triangular", "square")
    assert (sq.attrs["N"], sq.attrs["Lx"], sq.attrs["Ly"]) == (tri.attrs["N"], tri.attrs["Lx"], tri.attrs["Ly"])
    (z1, e1), (z2, e2) = ((float(d.Z), float(d.Z_err)) for d in (tri, sq))
    assert 0 < e1 < 0.02 and 0 < e2 < 0.02
    assert abs(z1 - z2) < 3 * np.hypot(e1, e2)
    henderson = 1 + 2 * 0.5 * float(closures.g_equilibrium(0.5))
    for z, e in ((z1, e1), (z2, e2)):
        assert abs(z / henderson - 1) < 0.005 + 3 * e / henderson
    assert float(sq.psi6) < 0.3  # a fluid, not a crystal grown from the lattice


def test_square_start_is_a_square_lattice_without_overlaps():
    from granular.engine.initial import square_in_box

    scene = make_scene("eos", nu=0.72, N=2016, start="square")
    pos = scene.start_positions
    assert pos.shape == (scene.lattice.N, 2)
    assert pos.min() >= 0 and pos[:, 0].max() < scene.Lx and pos[:, 1].max() < scene.Ly
    d = pos[:, None, :] - pos[None, :, :]
    d -= np.array([scene.Lx, scene.Ly]) * np.round(d / np.array([scene.Lx, scene.Ly]))
    r = np.sqrt((d ** 2).sum(-1)) + 10 * np.eye(len(pos))
    assert r.min() > 1.0  # the periodic images included
    # a different seed moves the vacancies only
    other = square_in_box(len(pos), scene.Lx, scene.Ly, np.random.default_rng(5))
    both = np.r_[pos, other]
    assert not np.array_equal(other, pos)
    for axis in (0, 1):  # one grid of sites: about sqrt(N) distinct coordinates per axis
        assert len(np.unique(np.round(both[:, axis], 9))) < 1.2 * np.sqrt(len(pos))
    with pytest.raises(ValueError, match="nu=0.79"):
        square_in_box(400, 20.0, 400 * np.pi / 4 / 0.79 / 20.0, np.random.default_rng(1))


def test_dilute_cooling_follows_haff_with_eq4():
    ds = quiet(make_scene("cooling", nu=0.05, N=600, r=0.999, collisions=300, equilibrate=30))
    expected = float(closures.heat_loss_rescaled(0.05))
    for name in ("I_haff", "I_direct"):
        val, err = float(ds[name]), float(ds[name + "_err"])
        assert abs(val - expected) < 3 * err + 0.02 * expected, name
    assert float(ds.I_haff) == pytest.approx(float(ds.I_direct), rel=1e-3)
    # Haff time from the same fit: t0 = 2 / (A sqrt(T0)), A = I (1 - r) T^1.5 / (n T^1.5)
    n = 4 * 0.05 / np.pi
    A = float(ds.I_haff) * (1 - 0.999) / n
    assert float(ds.t0) == pytest.approx(2 / (A * np.sqrt(float(ds.T0))), rel=1e-6)


def test_dense_cooling_matches_eq4():
    ds = quiet(make_scene("cooling", nu=0.8, N=1000, collisions=200, equilibrate=20))
    expected = float(closures.heat_loss_rescaled(0.8))
    assert float(ds.I_haff) == pytest.approx(expected, rel=0.02)
    assert float(ds.density_fluctuation_max) < 2 * float(ds.density_fluctuation_equilibrium) + 0.05


def test_conduction_scene_gives_kappa_near_eq5():
    ds = quiet(make_scene("conduction", nu=0.8, N=1000, collisions=400, equilibrate=200))
    assert ds.attrs["g"] == pytest.approx(float(closures.Z(0.8)) * 2.0 / ds.attrs["Ly"], rel=1e-12)
    assert float(ds.heat_flux_bottom) > 0 > float(ds.heat_flux_top)
    k, kerr = float(ds.kappa), float(ds.kappa_err)
    expected = float(closures.kappa(float(ds.nu_bulk)))
    assert abs(k - expected) < 4 * kerr + 0.25 * expected  # small, short run: a loose check
    assert float(ds.density_contrast) < 0.1
    for v in ("n", "T", "T15"):
        assert ds[v].dims == ("y",) and np.isfinite(ds[v].values[1:-1]).all()


def test_leidenfrost_scene_outputs():
    ds = quiet(make_scene("leidenfrost", N=300, nu=0.3, r=0.99, g=0.02, T_wall=1.0, aspect=3.0,
                          collisions=30, equilibrate=30, tc=1e-4))
    H = ds.attrs["Ly"]
    assert float(ds.R) == pytest.approx(0.01 * H * H)
    assert float(ds.F) == pytest.approx(0.02 * H / float(ds.T_b))
    assert float(ds.f) == pytest.approx(0.3 / closures.NU_C)
    assert ds.snapshot_x.size == 300 and ds.attrs["tc"] == 1e-4
    assert np.isfinite(float(ds.com_amplitude))


@pytest.mark.parametrize("scene,params", [
    ("cooling", dict(nu=0.5, N=200, r=0.99, collisions=20, equilibrate=10, blocks=4, samples=3)),
    ("conduction", dict(nu=0.8, N=300, collisions=20, equilibrate=10, blocks=4, samples=3)),
    ("eos", dict(nu=0.8, N=200, collisions=20, equilibrate=10, blocks=4, samples=4)),  # the virial survives
    # the Helfand moment lives in the engine state: a resumed run must rebuild the moment kernel
    ("helfand", dict(nu=0.6, N=200, collisions=24, equilibrate=10, blocks=4, samples=6, lag_min=1, lag_max=4)),
])
def test_resume_after_kill_equals_uninterrupted_run(tmp_path, scene, params):
    ref = quiet(make_scene(scene, **params))
    out = str(tmp_path / "run.nc")
    with pytest.raises(KeyboardInterrupt):
        quiet(make_scene(scene, **params), out=out, abort_after_steps=7)
    assert os.path.exists(out + ".ckpt.npz") and not os.path.exists(out)
    with pytest.raises(KeyboardInterrupt):
        quiet(make_scene(scene, **params), out=out, abort_after_steps=5)
    quiet(make_scene(scene, **params), out=out)
    assert not os.path.exists(out + ".ckpt.npz")
    got = xr.open_dataset(out)
    for name in ref.data_vars:
        np.testing.assert_array_equal(got[name].values, ref[name].values, err_msg=name)
    assert got.attrs["collisions"] == ref.attrs["collisions"]


def test_same_seed_same_bits_thermal_scene():
    kw = dict(nu=0.7, N=300, collisions=20, equilibrate=10, blocks=4, samples=2)
    a = quiet(make_scene("conduction", seed=3, **kw))
    b = quiet(make_scene("conduction", seed=3, **kw))
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


@pytest.mark.parametrize("scene, params, word", [
    ("eos", dict(nu=0.95), "nu="), ("eos", dict(nu=0.0), "nu="), ("eos", dict(nu=0.5, N=-5), "N="),
    ("cooling", dict(nu=0.5, r=1.5), "r="), ("cooling", dict(nu=0.5, r=0.0), "r="),
    ("conduction", dict(nu=0.5, T_hot=1.0, T_cold=2.0), "T_hot="),
    ("conduction", dict(nu=0.5, T_cold=-1.0), "T_cold="),
    ("leidenfrost", dict(nu=0.3, r=0.99, g=0.1), "T_wall"), ("eos", dict(nu=0.5, bogus=1), "bogus"), ("eos", dict(nu=0.5, boundary="wall"), "boundary="),
    ("eos", dict(nu=0.5, start="hexagonal"), "start="), ("eos", dict(nu=0.5, start="square", boundary="walls"), "start="),
    ("eos", dict(nu=0.8, start="square"), "start=square: nu=0.8"),
    ("nonsense", dict(), "nonsense"),
])
def test_bad_input_named(scene, params, word):
    with pytest.raises(ParameterError, match=word):
        make_scene(scene, **params)


def test_cli_bad_input_exits_before_work(tmp_path):
    out = tmp_path / "x.nc"
    p = subprocess.run([sys.executable, SIMULATE, "eos", "--nu", "0.91", "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "nu=0.91" in p.stderr and not out.exists()


def test_cli_writes_netcdf_with_units_and_provenance(tmp_path):
    out = tmp_path / "eos.nc"
    p = subprocess.run([sys.executable, SIMULATE, "eos", "--nu", "0.7", "--N", "200", "--collisions", "10",
                        "--equilibrate", "5", "--seed", "4", "--out", str(out), "--progress-every", "0"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "coll/s" in p.stderr and "ETA" in p.stderr
    ds = xr.open_dataset(out)
    for key in ("seed", "package_version", "collisions", "cpu_seconds", "wall_seconds", "parameters",
                "command", "t_equilibration", "t_measurement", "tc"):
        assert key in ds.attrs, key
    for name, var in ds.data_vars.items():
        assert "units" in var.attrs and "long_name" in var.attrs, name
    assert ds.attrs["seed"] == 4


def test_bin_temperature_is_unbiased_with_few_disks_per_bin():
    """T from pooled bin sums removes the bin's mean velocity; with c disk-samples per block the plain
    mean is low by T/c (3% at c = 30): the estimator must not be."""
    from granular.estimators.profiles import block_profiles
    from granular.scenes import profiles

    rng = np.random.default_rng(5)
    T_true, n_samples, n_bins = 2.0, 6, 4000
    edges = np.linspace(0.0, n_bins, n_bins + 1)
    m = profiles.allocate(n_samples, n_bins)
    for k in range(n_samples + 1):
        y = rng.uniform(0.0, n_bins, size=5 * n_bins)  # ~5 disks per bin per sample
        v = rng.normal(scale=np.sqrt(T_true), size=(y.size, 2)) + 0.3  # a drift the estimator removes
        profiles.record(m, k, y, v[:, 0], v[:, 1], edges)
    _, T_blk = block_profiles({f: m[f][1:] for f in profiles.FIELDS}, [(0, n_samples)], bin_area=1.0)
    T_mean = np.nanmean(T_blk)
    assert T_mean == pytest.approx(T_true, rel=0.01)  # plain mean: 2.0 * (1 - 1/30) = 1.93


def test_compiled_bin_sums_equal_numpys_to_the_last_bit():
    """profiles.bin_sums against the numpy binning it replaced (searchsorted, clip, bincount), on disks
    below, above and exactly on the edges, with the strided columns a system's arrays are."""
    from granular.scenes import profiles

    rng = np.random.default_rng(11)
    uneven = np.concatenate(([0.0], np.sort(rng.uniform(0.0, 50.0, size=24)), [50.0]))
    for edges in (np.linspace(0.0, 50.0, 26), uneven):
        kin = rng.normal(size=(3000, 8))
        kin[:, 0] = rng.uniform(-3.0, 53.0, size=3000)
        kin[:40, 0] = edges[rng.integers(0, 26, size=40)]  # on an edge: the bin above it, as numpy's "right"
        kin[40:43, 0] = (np.nan, np.inf, -np.inf)  # numpy's search puts NaN after the last edge
        y, vx, vy = kin[:, 0], kin[:, 1], kin[:, 2]
        idx = np.clip(np.searchsorted(edges, y, side="right") - 1, 0, len(edges) - 2)
        numpy_sums = [np.bincount(idx, minlength=25), np.bincount(idx, weights=vx, minlength=25),
                      np.bincount(idx, weights=vy, minlength=25),
                      np.bincount(idx, weights=vx * vx + vy * vy, minlength=25)]
        got = profiles.bin_sums(y, vx, vy, edges)
        for row, ref in zip(got, numpy_sums):
            np.testing.assert_array_equal(row, ref)
    m = profiles.allocate(2, 25)
    profiles.add_to_block(m, 1, y, vx, vy, edges, prefix="")
    profiles.add_to_block(m, 1, y, vx, vy, edges, prefix="")
    np.testing.assert_array_equal(m["sum_v2"][1], numpy_sums[3] + numpy_sums[3])


def test_smooth_window_removes_layer_aliasing():
    """A crystal-like layered density (period 0.87 d, strong peaks): a box window's mean depends on
    where its edges cut the layers; the sin^2 window's mean is the true mean to < 1e-3."""
    from granular.scenes import profiles

    edges = profiles.fine_edges(60.0)
    yc = 0.5 * (edges[1:] + edges[:-1])
    period = 0.866
    layered = 1.0 + 0.9 * np.cos(2 * np.pi * yc / period)  # true mean 1
    box, smooth = [], []
    for a in np.linspace(2.0, 2.8, 9):
        b = a + 15.0
        inside = (yc >= a) & (yc <= b)
        box.append(layered[inside].mean())
        smooth.append(profiles.hann_window_mean(yc, layered, a, b))
    assert np.ptp(box) > 5e-3  # the box window aliases
    np.testing.assert_allclose(smooth, 1.0, atol=1e-3)
    sm = profiles.gaussian_smooth(layered, edges[1] - edges[0], 2.0)
    inner = (yc > 10) & (yc < 50)
    np.testing.assert_allclose(sm[inner], 1.0, atol=1e-4)  # kernel cut at 4 sigma


def test_jackknife_error_of_a_mean_is_the_standard_error():
    from granular.estimators.blocks import jackknife_error

    x = np.random.default_rng(4).normal(size=20)
    loo = [(x.sum() - xi) / 19 for xi in x]
    assert jackknife_error(loo) == pytest.approx(x.std(ddof=1) / np.sqrt(20), rel=1e-12)


def _script(name):
    """scripts/NAME.py as a module (its main() in this process: no interpreter start-up per call)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, os.path.join(ROOT, "scripts", f"{name}.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_one_kappa_for_one_run_in_scene_figures_tables_and_report(tmp_path, capsys):
    """The thermal-wall kappa of one run is the same number wherever it is shown: the scene's own
    record, the wall fits of scripts/fit_kappa.py, Fig. 3's legend, Fig. 4's points, the kappa
    table and the validation report (one estimator, granular.estimators.wallfit.wall_kappa)."""
    import re

    from granular.analysis import collect, tables, validation

    run = str(tmp_path / "run.nc")
    quiet(make_scene("conduction", nu=0.85, N=400, collisions=150, equilibrate=50, seed=5), out=run)
    collect.write_atomic(collect.collect_runs([run], "conduction"), str(tmp_path / "conduction.nc"))
    f = {k: str(tmp_path / k) for k in ("walls.nc", "fit.nc", "table.csv", "coef.csv", "k.html")}
    _script("fit_kappa").main(["--dataset", str(tmp_path / "conduction.nc"), "--walls", f["walls.nc"], "--fit",
                               f["fit.nc"], "--table", f["table.csv"], "--coefficients", f["coef.csv"],
                               "--html", f["k.html"]])
    plot = _script("plot_figure")
    shown = {}
    for fig, extra in (("fig3", ["--runs", run, "--nu", "0.85"]), ("fig4", ["--walls", f["walls.nc"], "--fit", f["fit.nc"]])):
        capsys.readouterr()
        plot.main([fig, *extra, "--out", str(tmp_path / f"{fig}.png")])
        shown[fig] = {k: float(v) for k, v in re.findall(r"(kappa_(?:bottom|top)) = ([-+0-9.eE]+)", capsys.readouterr().out)}
    scene = xr.open_dataset(run)
    with xr.open_dataset(f["walls.nc"]) as w:
        walls = w.load()
    table = tables.conduction_table(walls, closures).set_index("quantity")["value"]
    report = validation.conduction_check([scene]).iloc[0]
    # the walls compared at their own windows' area fractions: Eq. 5's ratio between them divided out
    eq5_ratio = closures.kappa(float(scene["nu_fit_top"])) / closures.kappa(float(scene["nu_fit_bottom"]))
    assert report["kappa_asymmetry_local"] == pytest.approx(report["kappa_asymmetry"] / eq5_ratio, rel=1e-12)
    assert report["wall_pull_local"] == pytest.approx((report["kappa_asymmetry_local"] - 1)
                                                      / report["kappa_asymmetry_local_err"], rel=1e-12)
    for wall in ("bottom", "top"):
        k = float(scene[f"kappa_{wall}"])
        assert np.isfinite(k) and k > 0
        for where, value in (("fit_kappa", float(walls[f"kappa_{wall}"][0])), ("Fig. 3", shown["fig3"][f"kappa_{wall}"]),
                             ("Fig. 4", shown["fig4"][f"kappa_{wall}"]), ("table", table[f"kappa_{wall}"]),
                             ("report", report[f"kappa_{wall}"])):
            assert value == pytest.approx(k, rel=1e-9), (wall, where)
        assert float(scene[f"kappa_{wall}_err"]) == pytest.approx(float(walls[f"kappa_{wall}_err"][0]), rel=1e-9)
