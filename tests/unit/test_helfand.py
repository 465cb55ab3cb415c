"""Equilibrium kappa from the energy's Einstein-Helfand moment: estimator, kernel moment, dilute limit."""
import numpy as np
import pytest

from granular import closures
from granular.analysis import helfand as HA
from granular.estimators import helfand as H
from granular.engine import Boundaries, HardDiskSystem
from granular.engine.initial import thermal_velocities, triangular
from granular.scenes import ParameterError, make_scene
from granular.scenes.runner import run_scene


def test_msd_by_fft_equals_the_direct_sum():
    rng = np.random.default_rng(0)
    x = np.cumsum(rng.normal(size=(300, 2)), axis=0) + 5.0
    m = H.msd_all_lags(x)
    for lag in (1, 7, 150, 299):
        np.testing.assert_allclose(m[lag], np.mean((x[lag:] - x[:-lag]) ** 2, axis=0), rtol=1e-9)
    assert np.all(m[0] == 0)


def test_window_fit_recovers_a_known_diffusion_coefficient_and_offset():
    """A random walk with correlated steps: MSD = 2 D (tau - tau0) at long lags; the fit finds D."""
    rng = np.random.default_rng(1)
    n, dt = 40000, 0.1
    # AR(1) velocity with correlation time tc: D = var * tc, tau0 = tc for tau >> tc (exponential memory)
    tc = 0.5
    a = np.exp(-dt / tc)
    from scipy.signal import lfilter
    v = lfilter([np.sqrt(1 - a * a)], [1.0, -a], rng.normal(size=(n, 2)), axis=0)
    x = np.cumsum(v * dt, axis=0)
    msd = H.msd_all_lags(x).mean(axis=1)
    D_exact = 0.5 * dt * (1 + a) / (1 - a)  # var(sum of m steps) -> m dt^2 sum_j a^|j| = 2 D m dt
    kappa, tau0 = H.fit_window(msd, np.arange(50, 200), dt, norm=2.0)
    assert kappa == pytest.approx(D_exact, rel=0.1)
    assert 0 < tau0 < 3 * tc  # the intercept is noisy; the offset is of the memory's order


def test_replica_summary_checks_a_claimed_error_against_the_scatter():
    rng = np.random.default_rng(2)
    vals = rng.normal(10.0, 0.5, size=400)
    good = H.replica_summary(vals, np.full(400, 0.5))
    bad = H.replica_summary(vals, np.full(400, 0.1))
    assert good["ratio"] == pytest.approx(1.0, abs=0.1) and bad["ratio"] == pytest.approx(5.0, rel=0.1)
    assert good["err"] == pytest.approx(0.5 / 20, rel=0.1)


def _replica_dataset(kappa, kappa_err, nu=0.8, N=1000):
    """A collected Helfand dataset (one entry per run) holding only what ``points`` reads."""
    import xarray as xr

    n = len(kappa)
    v = {"nu": np.broadcast_to(nu, n), "N": np.full(n, N), "kappa": kappa, "kappa_err": kappa_err}
    for part in ("kinetic", "collisional", "cross"):
        v[f"kappa_{part}"], v[f"kappa_{part}_err"] = np.asarray(kappa) / 3, np.asarray(kappa_err) / 3
    return xr.Dataset({k: ("run", np.asarray(x, float)) for k, x in v.items()})


def test_point_error_of_three_seeds_covers_the_truth():
    """Three seeds with right block errors: the point's 2-sigma bar must hold the true value ~95% of
    the time. Their scatter alone (2 degrees of freedom) covers it only ~82% of the time."""
    rng = np.random.default_rng(5)
    truth, sigma, trials = 30.0, 2.0, 1500
    k = rng.normal(truth, sigma, (trials, 3))
    # block errors from 4 blocks: right on average, scattered as a 3-degree-of-freedom estimate
    e = sigma * np.sqrt(rng.chisquare(3, (trials, 3)) / 3)
    nu = np.repeat(0.5 + 1e-4 * np.arange(trials), 3)  # one point per trial
    p = HA.points(_replica_dataset(k.ravel(), e.ravel(), nu=nu))
    assert len(p) == trials
    assert np.all(p["kappa_err"] >= p["kappa_err_blocks"]) and np.all(p["kappa_err"] >= p["kappa_err_scatter"])
    hits = np.abs(p["kappa"] - truth) < 2 * p["kappa_err"]
    assert hits.mean() > 0.93, hits.mean()


def test_point_error_follows_the_scatter_when_block_errors_are_too_small():
    k = np.array([10.0, 12.0, 14.0])
    p = HA.points(_replica_dataset(k, np.full(3, 0.01))).iloc[0]
    assert p["kappa_err"] == pytest.approx(2.0 / np.sqrt(3))
    one = HA.points(_replica_dataset([10.0], [0.7])).iloc[0]  # one seed: its block error
    assert one["kappa_err"] == pytest.approx(0.7) and one["n_seeds"] == 1


def test_mean_over_eq5_error_is_the_noise_not_eq5s_shape():
    """Points whose kappa / Eq. 5 varies with nu (0.9 ... 1.1) plus noise: the mean's error must be
    the spread of that mean over repeated runs of the same points, not the points' scatter."""
    import pandas as pd

    rng = np.random.default_rng(7)
    shape = np.linspace(0.9, 1.1, 7)
    err = np.full(7, 0.02)
    means, errs = [], []
    for _ in range(400):
        pts = pd.DataFrame({"kappa": shape + rng.normal(0, err), "kappa_err": err, "kappa_eq5": np.ones(7)})
        m = HA.mean_over_eq5(pts)
        means.append(m["mean"])
        errs.append(m["err"])
        assert m["points"] == 7 and m["scatter_err"] > 2 * m["err"]  # the shape dominates the scatter
    assert np.std(means) == pytest.approx(np.mean(errs), rel=0.15)
    assert np.mean(means) == pytest.approx(1.0, abs=0.005)


@pytest.mark.parametrize("boundaries", [
    Boundaries(x_low="elastic", x_high="elastic", y_low="elastic", y_high="elastic"),
    Boundaries(x_low="elastic", x_high="elastic"),  # periodic in y: G_x still has no images
])
def test_kernel_moment_is_the_change_of_sum_x_e(boundaries):
    """Between elastic walls (no periodic images along x) G_x(t) - G_x(0) = sum x_k e_k |_0^t exactly:
    kinetic flights plus collisional transfer, computed independently from the positions."""
    lat = triangular(300, 0.5, walls_along="x")
    Lx, Ly = lat.Lx, lat.Ly
    pos = lat.positions.copy()
    if not boundaries.periodic_y:  # keep every centre at least 1/2 from the y walls
        pos[:, 1] = 0.5 + (pos[:, 1] / Ly) * (Ly - 1.0)
    v = thermal_velocities(lat.N, 1.0, np.random.default_rng(3))
    s = HardDiskSystem(pos, v, Lx, Ly, boundaries, moments=True)

    def xe(sys_):
        return float(np.sum(sys_.x * 0.5 * (sys_.vx ** 2 + sys_.vy ** 2)))

    g0, xe0 = s.helfand_moment()[0], xe(s)
    kx0, _, cx0, _ = s.helfand_parts()
    for _ in range(5):
        s.advance_collisions(10 * s.N)
        s.advance_by(0.37)
        g = s.helfand_moment()[0]
        assert g - g0 == pytest.approx(xe(s) - xe0, rel=1e-9, abs=1e-8 * s.N)
    kx, _, cx, _ = s.helfand_parts()
    assert (kx - kx0) + (cx - cx0) == pytest.approx(g - g0, rel=1e-12)
    assert abs(cx - cx0) > 0 and abs(kx - kx0) > 0  # both parts were exercised


def test_kernel_shear_moment_is_the_change_of_sum_x_py():
    """Elastic walls along x, periodic in y (walls turn v_x only, so sum x v_y jumps only at collisions):
    the xy moment G_xy(t) - G_xy(0) = sum x_k v_y,k |_0^t exactly, kinetic flights plus collisional jumps."""
    lat = triangular(300, 0.5, walls_along="x")
    v = thermal_velocities(lat.N, 1.0, np.random.default_rng(4))
    s = HardDiskSystem(lat.positions.copy(), v, lat.Lx, lat.Ly, Boundaries(x_low="elastic", x_high="elastic"),
                       moments=True)

    def xpy(sys_):
        return float(np.sum(sys_.x * sys_.vy))

    k0, _, c0, _ = s.shear_parts()
    g0 = xpy(s)
    for _ in range(5):
        s.advance_collisions(10 * s.N)
        s.advance_by(0.37)
        k, _, c, _ = s.shear_parts()
        assert (k - k0) + (c - c0) == pytest.approx(xpy(s) - g0, rel=1e-9, abs=1e-8 * s.N)
    assert abs(c - c0) > 0 and abs(k - k0) > 0


def test_kernel_shear_moments_of_free_flights():
    """Two disks that never meet: the kinetic moments are sum v_x v_y t and sum (v_x^2 - v_y^2)/2 t, no collisional part."""
    pos = np.array([[5.0, 5.0], [25.0, 25.0]])
    v = np.array([[0.3, 0.7], [-0.2, 0.0]])          # parallel to no line through the other disk's images
    s = HardDiskSystem(pos, v, 40.0, 40.0, Boundaries(), moments=True)
    s.advance_by(11.0)
    kxy, kd, cxy, cd = s.shear_parts()
    assert s.pair_collisions == 0
    assert kxy == pytest.approx(np.sum(v[:, 0] * v[:, 1]) * 11.0, rel=1e-12)
    assert kd == pytest.approx(np.sum(0.5 * (v[:, 0] ** 2 - v[:, 1] ** 2)) * 11.0, rel=1e-12)
    assert cxy == 0.0 and cd == 0.0


def _helfand(nu, seed, **kw):
    # a dilute gas forgets its current within a few collisions: a short window keeps the noise down
    p = dict(nu=nu, N=150, seed=seed, collisions=1000, equilibrate=20, blocks=4, samples=250, lag_min=2, lag_max=8)
    p.update(kw)
    return run_scene(make_scene("helfand", **p), progress=False)


@pytest.fixture(scope="module")
def dilute_runs():
    """Three seeds at nu = 0.1: each run measures kappa and eta alike."""
    return [_helfand(0.1, seed) for seed in (1, 2, 3)]


def _seeds_mean_and_sigma(runs, name):
    """The seeds' mean of ``name`` and its sigma from their scatter, never smaller than the mean block error."""
    k = np.array([float(r[name]) for r in runs])
    e = np.array([float(r[name + "_err"]) for r in runs])
    s = H.replica_summary(k, e)
    return s, max(s["err"], float(np.sqrt(np.mean(e ** 2)) / np.sqrt(len(k))))


@pytest.mark.slow
def test_dilute_elastic_gas_helfand_kappa_matches_enskog(dilute_runs):
    """nu = 0.1: kappa / sqrt(T) -> 2 / sqrt(pi) (1 + O(nu)); within 3 sigma of Enskog at that nu,
    sigma from the scatter of independent seeds (never smaller than the mean block error)."""
    s, sigma = _seeds_mean_and_sigma(dilute_runs, "kappa")
    target = float(closures.kappa_enskog(0.1))
    assert abs(s["mean"] - target) < 3 * sigma, (s, target)
    assert sigma < 0.15 * target  # the test has power: a 50% error would fail


@pytest.mark.slow
def test_dilute_elastic_gas_helfand_eta_matches_chapman_enskog(dilute_runs):
    """nu = 0.1: eta / sqrt(T) -> 1 / (2 sqrt(pi)) (1 + (7/16) nu + ...); within 3 sigma of Enskog's at that
    nu, from both traceless components of the momentum flux, sigma as for kappa."""
    s, sigma = _seeds_mean_and_sigma(dilute_runs, "eta")
    target = float(closures.shear_viscosity_enskog(0.1))
    assert abs(s["mean"] - target) < 3 * sigma, (s, target)
    assert sigma < 0.15 * target


def test_collisional_part_vanishes_in_the_dilute_limit():
    """Collisional transfer / kinetic transport is O(nu^2): small in a dilute gas, dominant when dense."""
    dilute = _helfand(0.03, 1, collisions=200, samples=50)
    dense = _helfand(0.6, 1, collisions=200, samples=50)
    r_dilute = float(dilute["kappa_collisional"]) / float(dilute["kappa_kinetic"])
    r_dense = float(dense["kappa_collisional"]) / float(dense["kappa_kinetic"])
    assert r_dilute < 0.02
    assert r_dense > 2.0


@pytest.mark.parametrize("params, word", [
    (dict(nu=0.5, r=0.9), "r="), (dict(), "nu"), (dict(nu=0.5, lag_min=10, lag_max=12), "lag_max="),
    (dict(nu=0.5, collisions=100, blocks=4, lag_max=30, lag_min=5), "collisions="),
    (dict(nu=0.5, collisions=400, blocks=4, samples=2, lag_min=10, lag_max=50), "samples="),
])
def test_helfand_bad_input_named(params, word):
    with pytest.raises(ParameterError, match=word):
        make_scene("helfand", **params)


def test_sweep_makes_helfand_runs_only_when_configured():
    import copy
    import os

    from granular.workflow import config_check, configs, sweep
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # tests/unit/ -> repo
    c = configs.load(os.path.join(root, "config", "config.yaml"))  # with the schema's defaults
    h = c["helfand"]
    paths = sweep.run_paths(c, "helfand")
    assert len(paths) == len(h["nu"]) * len(h["seeds"]) and paths[0].startswith("runs/helfand/nu")
    opts = sweep.cli_options(c, "helfand", {"nu": h["nu"][0], "N": str(h["N"]), "seed": "1"})
    assert f"--blocks {h['blocks']} " in opts and f"--lag-max {h['lag_max']}" in opts
    # every finite-size run of the validation has all the seeds (the error comes from their scatter)
    fs = sweep.validation_runs(c)["finite_size_helfand"]
    spec = c["validation"]["finite_size"]["helfand"]
    assert len(fs) == len(spec["nu"]) * len(spec["N"]) * len(h["seeds"])
    bare = copy.deepcopy(c)
    del bare["helfand"], bare["validation"]["finite_size"]["helfand"]
    assert sweep.run_paths(bare, "helfand") == []
    bad = copy.deepcopy(c)
    bad["helfand"]["lag_max"] = 2000  # longer than a block
    with pytest.raises(config_check.ConfigError, match="helfand.collisions"):
        config_check.check(bad)
