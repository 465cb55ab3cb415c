"""Unit tests of the workflow's analysis package (granular.analysis): every
estimator against a case with a known answer. Fast; no MD, no Snakemake."""
import json

import netCDF4

import numpy as np
import pytest
import xarray as xr
import yaml

from granular import cluster
from granular.analysis import collect, error_time, kappa_fit, runio
from granular.analysis.wallfit import wall_kappa_of_run
from granular.estimators import linefit, replicas, wallfit
from granular.workflow import config_check, configs, sweep

NU_C = np.pi / (2 * np.sqrt(3))


def test_nu_c_matches_closures():
    from granular import closures
    from granular.engine import initial

    # one definition (closures.NU_C) that the engine and the analysis share
    assert initial.NU_C is closures.NU_C
    assert closures.NU_C == pytest.approx(NU_C, rel=1e-15)


# ---------------------------------------------------------------- wall fits
def test_weighted_linear_fit_recovers_line_and_textbook_errors():
    x = np.linspace(0, 10, 11)
    sigma = 0.1 * np.ones_like(x)
    fit = linefit.weighted_linear_fit(x, 2.0 - 0.3 * x, sigma)
    assert fit["slope"] == pytest.approx(-0.3, abs=1e-12)
    assert fit["intercept"] == pytest.approx(2.0, abs=1e-12)
    # exact data: chi2 = 0 < 1, so the errors are the textbook sigma / sqrt(sum (x - xbar)^2)
    assert fit["slope_err"] == pytest.approx(0.1 / np.sqrt(np.sum((x - x.mean()) ** 2)), rel=1e-10)


def test_weighted_linear_fit_error_covers_scatter():
    rng = np.random.default_rng(3)
    x = np.linspace(0, 1, 40)
    slopes, errs = [], []
    for _ in range(400):
        y = 1 + 2 * x + rng.normal(0, 0.05, x.size)
        f = linefit.weighted_linear_fit(x, y, np.full(x.size, 0.05))
        slopes.append(f["slope"])
        errs.append(f["slope_err"])
    # the quoted error matches the spread of the estimate (within the sampling noise of 400 trials)
    assert np.std(slopes) == pytest.approx(np.mean(errs), rel=0.15)


def test_weighted_linear_fit_needs_three_points():
    with pytest.raises(linefit.FitWindowError):
        linefit.weighted_linear_fit([0, 1], [0, 1], [1, 1])


def _blocks(profile, q_b, q_t, nb=20):
    """``nb`` identical blocks: a noiseless run."""
    return np.tile(profile, (nb, 1)), np.full(nb, q_b), np.full(nb, q_t)


def test_wall_kappa_recovers_kappa_from_exact_profile():
    H, kappa = 40.0, 97.5
    y = np.linspace(0.5, H - 0.5, 40)
    q = 2.0 / 3.0 * kappa * 0.08
    res = wallfit.wall_kappa(y, *_blocks(5.0 - 0.08 * y, q, -q), H, 1.0, 0.8, window=0.25, skip=2.0,
                             n=np.full_like(y, 1.1))
    assert res["kappa_bottom"] == pytest.approx(kappa, rel=1e-10)
    assert res["kappa_top"] == pytest.approx(kappa, rel=1e-10)
    assert res["kappa_asymmetry"] == pytest.approx(1.0, rel=1e-10)
    assert res["sign_ok"] and res["n_blocks"] == 20
    assert res["kappa_bottom_err"] == pytest.approx(0.0, abs=1e-9)  # identical blocks: no scatter
    assert res["y0_bottom"] >= 2.0 and res["y1_bottom"] <= 2.0 + 0.25 * H
    assert res["y1_top"] <= H - 2.0
    assert res["nu_bottom"] == pytest.approx(1.1 * np.pi / 4)


def test_wall_kappa_carries_each_walls_flux_through_the_bulk_loss():
    """D = (1 - r) I(nu) T^1.5 and (2/3) kappa (T^1.5)'' = D: T^1.5 = a e^(l y) + b e^(-l y),
    l^2 = 3 (1 - r) I / (2 kappa). Each wall's own flux, carried to its window's centre, gives
    kappa at both walls up to the line's slope over the window, S = 3 (x cosh x - sinh x) / x^3
    (x = l h, h the half-width) times the slope at the centre; the wall's own flux alone misstates
    it (hot wall high, cold wall low); the energy balance closes."""
    from granular import closures

    H, kappa, nu, r = 60.0, 97.5, 0.8, 0.9995
    rate = (1 - r) * float(closures.heat_loss_rescaled(nu))
    lam = np.sqrt(1.5 * rate / kappa)
    y = np.arange(0.5, H, 1.0)
    a, b = 0.2, 8.0
    t15 = a * np.exp(lam * y) + b * np.exp(-lam * y)
    q = lambda x: -2.0 / 3.0 * kappa * lam * (a * np.exp(lam * x) - b * np.exp(-lam * x))  # upward flux
    q_b, q_t = q(0.0), q(H)
    assert 0 < q_t < 0.5 * q_b  # the bulk loss matters here
    res = wallfit.wall_kappa(y, *_blocks(t15, q_b, -q_t), H, r, nu)
    for wall in ("bottom", "top"):
        x = lam * ((res[f"y1_{wall}"] - res[f"y0_{wall}"]) / 2 + 0.5)  # bins of 1 d: half a bin beyond
        S = 3 * (x * np.cosh(x) - np.sinh(x)) / x**3
        assert res[f"kappa_{wall}"] == pytest.approx(kappa / S, rel=2e-4), wall
        assert S - 1 < 2e-3  # the curvature's bias is small
    assert res["energy_balance"] == pytest.approx(1.0, rel=1e-4)
    plain = wallfit.wall_kappa(y, *_blocks(t15, q_b, -q_t), H, 1.0, nu)  # r = 1: no loss carried
    assert plain["kappa_bottom"] > 1.1 * kappa and plain["kappa_top"] < 0.9 * kappa
    # D from Eq. 4's form is (1 - r) I T^1.5, zero in empty bins
    np.testing.assert_allclose(wallfit.dissipation_profile([8.0, np.nan], 0.99999, 120.0), [1e-5 * 120 * 8.0, 0.0])


def test_wall_kappa_jackknife_error_matches_the_scatter_of_independent_runs():
    """Blocks with independent noise in every bin and in both fluxes: the claimed jackknife error of
    kappa at each wall and of their ratio matches the spread over 200 independent 'runs' (the ratio's
    sampling error is 5%)."""
    rng = np.random.default_rng(11)
    H, kappa, nb = 40.0, 97.5, 10
    y = np.linspace(0.5, H - 0.5, 40)
    q = 2.0 / 3.0 * kappa * 0.08
    vals, errs = {k: [] for k in ("kappa_bottom", "kappa_top", "kappa_asymmetry")}, {}
    for _ in range(200):
        T = 5.0 - 0.08 * y + rng.normal(0, 0.08, (nb, y.size))
        res = wallfit.wall_kappa(y, T, q * (1 + 0.1 * rng.normal(size=nb)), -q * (1 + 0.1 * rng.normal(size=nb)),
                                 H, 1.0, 0.8)
        for k in vals:
            vals[k].append(res[k])
            errs.setdefault(k, []).append(res[k + "_err"])
    for k in vals:
        assert np.std(vals[k], ddof=1) / np.mean(errs[k]) == pytest.approx(1.0, abs=0.15), k
        assert np.mean(vals[k]) == pytest.approx(1.0 if k == "kappa_asymmetry" else kappa, rel=0.01), k


def test_wall_kappa_jackknife_groups():
    rng = np.random.default_rng(2)
    y = np.linspace(0.5, 39.5, 40)
    T = 5.0 - 0.08 * y + rng.normal(0, 0.05, (20, y.size))
    args = (y, T, 5.0 + rng.normal(0, 0.1, 20), -5.0 + rng.normal(0, 0.1, 20), 40.0, 1.0, 0.8)
    every = wallfit.wall_kappa(*args)
    assert wallfit.wall_kappa(*args, groups=20)["kappa_bottom_err"] == every["kappa_bottom_err"]
    five = wallfit.wall_kappa(*args, groups=5)
    assert five["kappa_bottom"] == every["kappa_bottom"] and five["jackknife_groups"] == 5
    with pytest.raises(ValueError, match="groups"):
        wallfit.wall_kappa(*args, groups=1)
    # padded (NaN) blocks of a collected dataset are dropped
    padded = wallfit.wall_kappa(y, np.vstack([T, np.full((3, y.size), np.nan)]),
                                np.concatenate([args[2], [np.nan] * 3]), np.concatenate([args[3], [np.nan] * 3]),
                                40.0, 1.0, 0.8)
    assert padded["kappa_bottom"] == every["kappa_bottom"] and padded["n_blocks"] == 20


def test_wall_kappa_of_run_without_blocks_names_what_is_missing():
    ds = xr.Dataset({"T15": ("y", np.ones(5)), "heat_flux_bottom": ((), 1.0)}, coords={"y": np.arange(5.0)})
    with pytest.raises(ValueError, match="block_T15"):
        wall_kappa_of_run(ds)


def test_wall_kappa_flags_heat_flowing_up_the_gradient():
    y = np.linspace(0.5, 39.5, 40)
    res = wallfit.wall_kappa(y, *_blocks(5.0 - 0.08 * y, -1.0, 1.0), 40.0, 1.0, 0.8)
    assert not res["sign_ok"]


def test_wall_window_rejects_bad_window():
    with pytest.raises(ValueError, match="window"):
        wallfit.wall_window(np.arange(10.0), 10.0, "bottom", 0.7, 1.0)


# ---------------------------------------------------------------- Eq. (5) fit
def test_eq5_form_with_paper_coefficients_is_closures_kappa():
    from granular import closures

    nu = np.linspace(0.3, 0.905, 50)
    model = kappa_fit.eq5_form(nu, kappa_fit.PAPER_C1, kappa_fit.PAPER_C2, closures.kappa_enskog, closures.m_interp)
    np.testing.assert_allclose(model, closures.kappa(nu), rtol=1e-12)


def test_eq5_free_fit_recovers_known_coefficients():
    from granular import closures

    nu = np.array([0.75, 0.8, 0.84, 0.86, 0.87, 0.88, 0.89, 0.898, 0.904])
    c1, c2 = 1.3, 3.4
    k = kappa_fit.eq5_form(nu, c1, c2, closures.kappa_enskog, closures.m_interp)
    res = kappa_fit.fit_eq5(nu, k, 0.01 * k, closures.kappa_enskog, closures.m_interp)
    assert res["c1"] == pytest.approx(c1, rel=1e-8)
    assert res["c2"] == pytest.approx(c2, rel=1e-8)
    assert res["b"] == pytest.approx(c2 / c1, rel=1e-8)
    assert res["dof"] == len(nu) - 2


def test_eq5_free_fit_errors_are_calibrated():
    from granular import closures

    rng = np.random.default_rng(7)
    nu = np.array([0.75, 0.8, 0.84, 0.86, 0.87, 0.88, 0.89, 0.898, 0.904])
    k0 = closures.kappa(nu)
    pulls = []
    for _ in range(300):
        k = k0 * (1 + 0.02 * rng.normal(size=nu.size))
        res = kappa_fit.fit_eq5(nu, k, 0.02 * k0, closures.kappa_enskog, closures.m_interp)
        pulls.append((res["a"] - 1.5) / res["a_err"])
    assert np.std(pulls) == pytest.approx(1.0, abs=0.15)
    assert abs(np.mean(pulls)) < 0.2


def test_eq5_fit_refuses_too_few_points():
    from granular import closures

    with pytest.raises(ValueError, match=">= 2"):
        kappa_fit.fit_eq5([0.87], [97.0], [1.0], closures.kappa_enskog, closures.m_interp)


def test_dense_prefactor_fit_recovers_prefactor_and_calibrated_error():
    from granular import closures

    nu = np.array([0.75, 0.8, 0.82, 0.84, 0.86, 0.87, 0.88, 0.89, 0.898, 0.904])
    exact = kappa_fit.eq5_form(nu, 1.7, 3.4, closures.kappa_enskog, closures.m_interp)
    res = kappa_fit.fit_dense_prefactor(nu, exact, 0.01 * exact, closures.kappa_enskog, closures.m_interp)
    assert res["A"] == pytest.approx(1.7, rel=1e-10) and res["dof"] == len(nu) - 1
    # the paper's Eq. (5) is A = 3/2; 3% noise: pulls of unit width
    rng = np.random.default_rng(3)
    k0 = closures.kappa(nu)
    pulls = [(kappa_fit.fit_dense_prefactor(nu, k0 * (1 + 0.03 * rng.normal(size=nu.size)), 0.03 * k0,
                                            closures.kappa_enskog, closures.m_interp)["A"] - 1.5) for _ in range(300)]
    err = kappa_fit.fit_dense_prefactor(nu, k0, 0.03 * k0, closures.kappa_enskog, closures.m_interp)["A_err"]
    assert np.std(pulls) / err == pytest.approx(1.0, abs=0.12)
    with pytest.raises(ValueError, match="m\\(nu\\)"):
        kappa_fit.fit_dense_prefactor([0.2], [3.0], [0.1], closures.kappa_enskog, closures.m_interp)


# ---------------------------------------------------------------- error vs time
def test_error_curves_end_at_the_runs_own_errors(tmp_path):
    """The error-against-time curves use the tables' estimators: at the full length each equals the
    error the run file reports (eos Z from the virial's increment variance, cooling's Haff I and t0,
    conduction's wall kappa), and shorter prefixes have larger errors on the whole."""
    from granular.scenes import make_scene
    from granular.scenes.runner import run_scene

    runs = {"eos": make_scene("eos", nu=0.85, N=200, equilibrate=10, collisions=100, seed=2),
            "cooling": make_scene("cooling", nu=0.8, N=200, equilibrate=10, collisions=100, seed=2),
            "conduction": make_scene("conduction", nu=0.85, N=400, equilibrate=20, collisions=60, seed=2)}
    for scene, sc in runs.items():
        ds = run_scene(sc, out=str(tmp_path / f"{scene}.nc"), progress=False)
        rows = error_time.run_curves(scene, ds, (0.2, 0.5, 1.0), "p", "f")
        for q in {r["quantity"] for r in rows}:
            mine = [r for r in rows if r["quantity"] == q]
            last = max(mine, key=lambda r: r["fraction"])
            assert last["fraction"] == 1.0 and last["value"] == float(ds[q])
            assert last["stderr"] == pytest.approx(float(ds[f"{q}_err"]), rel=1e-12), (scene, q)
            assert last["cpu_seconds"] == pytest.approx(runio.measurement_cpu_seconds(ds))
        head = [r for r in rows if r["headline"]]
        assert head and {r["quantity"] for r in head} == {error_time.measures.HEADLINE[scene][0]}


def test_replica_points_check_the_claimed_errors_along_the_curve():
    """Seeds whose claimed errors are right: the ratio lies in its interval at every length; claimed
    errors four times too small: outside."""
    rng = np.random.default_rng(3)
    rows = []
    for seed in range(12):
        for frac, sigma in ((0.25, 0.04), (0.5, 0.02), (1.0, 0.01)):
            for q, claim in (("good", sigma), ("bad", sigma / 4)):
                rows.append(dict(scene="eos", point="p", seed=seed, quantity=q, headline=q == "good", fraction=frac,
                                 samples=int(frac * 100), cpu_seconds=frac * 10, value=1 + sigma * rng.normal(),
                                 stderr=claim, rel_err=claim))
    rep = error_time.replica_points(rows)
    good, bad = rep[rep["quantity"] == "good"], rep[rep["quantity"] == "bad"]
    assert len(good) == 3 and good["inside"].all() and (good["n"] == 12).all()
    assert not bad["inside"].any()
    laws = error_time.cost_laws([r for r in rows if r["quantity"] == "good"], targets={"eos": 1e-3})
    row = laws.iloc[0]
    assert row["cpu_to_own"] > row["cpu_seconds_run"] and row["seeds"] == 12


# ---------------------------------------------------------------- replicas
def test_replica_combination():
    m, e, n = replicas.combine([1.0, 1.0], [0.1, 0.1])
    assert (m, n) == (1.0, 2)
    assert e == pytest.approx(0.1 / np.sqrt(2))
    # replicas scattered far beyond their errors: the scatter sets the bar
    m, e, n = replicas.combine([1.0, 2.0], [0.01, 0.01])
    assert e == pytest.approx(0.5)
    assert replicas.combine([3.0], [0.2]) == (3.0, 0.2, 1)


def test_profile_summary_of_a_uniform_profile():
    y = (np.arange(50) + 0.5) / 50
    s = cluster.profile_summary(y, np.full(50, 0.4), np.full(50, 0.01))
    assert s["com"] == pytest.approx(0.5)
    assert s["nu_peak"] == pytest.approx(0.4)
    assert s["com_err"] > 0


# ---------------------------------------------------------------- config
def _config(name="config"):
    return configs.load(f"config/{name}.yaml")  # with its extends: chain resolved


@pytest.mark.parametrize("name", ["config", "paper", "tiny"])
def test_shipped_configs_pass_the_schema_and_the_physical_checks(name):
    import jsonschema

    with open("workflow/schemas/config.schema.yaml") as fh:
        schema = yaml.safe_load(fh)
    c = _config(name)
    jsonschema.validate(c, schema)
    config_check.check(c)
    for case in c["leidenfrost"]["cases"].values():
        assert {"R", "F", "f", "r", "N"} <= set(case)


def test_config_inheritance_merges_mappings_replaces_lists_and_null_removes():
    base = {"a": {"x": 1, "y": [1, 2]}, "b": 2, "c": {"d": 1}}
    over = {"a": {"y": [3]}, "b": None, "c": {"e": 2}}
    assert configs.merge(base, over) == {"a": {"x": 1, "y": [3]}, "c": {"d": 1, "e": 2}}
    assert base["a"]["y"] == [1, 2]  # the base is not modified


def test_paper_config_states_only_what_differs_and_inherits_the_rest(tmp_path):
    with open("config/paper.yaml") as fh:
        raw = yaml.safe_load(fh)
    assert raw["extends"] == "config.yaml" and "kappa_fit" not in raw  # inherited, not restated
    paper, default = _config("paper"), _config("config")
    assert paper["leidenfrost"]["cases"]["fig5"]["N"] == 10000 and paper["leidenfrost"]["cases"]["fig7"]["N"] == 7500
    assert paper["leidenfrost"]["cases"]["fig7"]["R"] == default["leidenfrost"]["cases"]["fig7"]["R"]
    assert paper["kappa_fit"] == default["kappa_fit"] and "validation" not in paper
    assert "lengths_by_N" not in paper["conduction"]
    loop = tmp_path / "a.yaml"
    loop.write_text("extends: a.yaml\n")
    with pytest.raises(configs.ConfigInheritanceError, match="loops"):
        configs.load(str(loop))
    missing = tmp_path / "b.yaml"
    missing.write_text("extends: nowhere.yaml\n")
    with pytest.raises(configs.ConfigInheritanceError, match="nowhere.yaml"):
        configs.load(str(missing))


@pytest.mark.parametrize("mutate,message", [
    (lambda c: c["eos"]["nu"].append("0.9070"), "eos.nu[14] = '0.9070' must satisfy 0 < nu < nu_c"),
    (lambda c: c["cooling"].update(r="1.0"), "cooling.r"),
    (lambda c: c["conduction"].update(T_hot="0.5"), "conduction.T_hot"),
    (lambda c: c["conduction"]["g"].update({"0.999": "1"}), "conduction.g has an entry for nu = '0.999'"),
    (lambda c: c["conduction"].update(fig3_nu="0.861"), "conduction.fig3_nu"),
    (lambda c: c["leidenfrost"]["cases"]["fig7"].update(f="1.2"), "leidenfrost.cases.fig7.f"),
    (lambda c: c["leidenfrost"].update(snapshot_case="fig9"), "leidenfrost.snapshot_case"),
    (lambda c: c["eos"]["nu"].append("0.72"), "the same value twice"),
])
def test_config_check_names_the_bad_entry(mutate, message):
    c = _config()
    mutate(c)
    with pytest.raises(config_check.ConfigError) as exc:
        config_check.check(c)
    assert message in str(exc.value)


def test_schema_rejects_typo_and_negative_N():
    import jsonschema

    with open("workflow/schemas/config.schema.yaml") as fh:
        schema = yaml.safe_load(fh)
    c = _config()
    jsonschema.validate(c, schema)
    bad = _config()
    bad["eos"]["colisions"] = 5
    with pytest.raises(jsonschema.ValidationError, match="colisions"):
        jsonschema.validate(bad, schema)
    bad = _config()
    bad["conduction"]["N"] = -4
    with pytest.raises(jsonschema.ValidationError, match="-4"):
        jsonschema.validate(bad, schema)


# ---------------------------------------------------------------- sweep expansion
def test_sweep_runs_and_options():
    c = _config()
    eos = sweep.runs(c, "eos")
    rep = c["error_vs_time"]["points"]["eos"]
    # one run per point, the representative point's replicas, and the melting points' own seeds (eos.by_nu)
    own = sum(len(v.get("seeds", c["eos"]["seeds"])) - len(c["eos"]["seeds"]) for v in c["eos"]["by_nu"].values())
    assert len(eos) == len(c["eos"]["nu"]) + sweep.replicas_for(c, "eos") - 1 + own
    assert [w["seed"] for w in eos if w["nu"] == "0.710"] == ["1", "2", "3", "4"]
    assert [w["seed"] for w in eos if w["nu"] == rep] == ["1", "2", "3"]
    cond = sweep.runs(c, "conduction")
    assert all(w["g"] == sweep.G_RULE for w in cond)
    assert "--g" not in sweep.cli_options(c, "conduction", cond[0])
    c["conduction"]["g"] = {"0.750": "0.114"}
    w = sweep.runs(c, "conduction")[0]
    assert w["g"] == "0.114" and "--g 0.114" in sweep.cli_options(c, "conduction", w)
    assert sweep.PATTERNS["conduction"].format(**w) == "runs/conduction/nu0.750_g0.114_N4000_s1.nc"
    lf = sweep.runs(c, "leidenfrost")
    opts = sweep.cli_options(c, "leidenfrost", lf[0])
    assert "--R 289.3066 --F 0.6793 --f 0.5543 --r 0.98815 --tc 0" in opts and "--N 3000" in opts
    assert "--T-wall" not in opts and "--F-tol 0.01" in opts  # the run finds its wall temperature
    c["leidenfrost"]["cases"]["fig5"]["T_wall"] = "367"  # a fixed wall temperature overrides the feedback
    opts = sweep.cli_options(c, "leidenfrost", lf[0])
    assert "--T-wall 367" in opts and "--F-tol" not in opts


def test_leidenfrost_sweep_runs_and_options():
    c = _config()
    runs = sweep.runs(c, "leidenfrost_sweep")
    sw = c["leidenfrost"]["sweeps"]["F"]
    assert list(dict.fromkeys(w["value"] for w in runs)) == sw["values"] and {w["sweep"] for w in runs} == {"F"}
    opts = sweep.cli_options(c, "leidenfrost_sweep", runs[0])
    assert f"--R {sw['R']} --F {sw['values'][0]} --f {sw['f']}" in opts and f"--N {sw['N']}" in opts
    assert f"--collisions {sw['collisions']} --equilibrate {sw['equilibrate']}" in opts
    assert sweep.PATTERNS["leidenfrost_sweep"].format(**runs[0]).startswith("runs/leidenfrost_sweep/F")
    c["leidenfrost"]["sweeps"]["R"]["values"] = ["50", "100"]
    r_runs = [w for w in sweep.runs(c, "leidenfrost_sweep") if w["sweep"] == "R"]
    assert "--R 50 --F 0.4" in sweep.cli_options(c, "leidenfrost_sweep", r_runs[0])
    assert sweep.budget(c)["leidenfrost_sweep"]["runs"] == len(runs) + 2
    # the representative point of the error-against-time study (F=0.4) has the replicas' seeds
    assert [w["seed"] for w in runs if w["value"] == "0.4"] == ["1", "2", "3"]


def test_run_lengths_by_size_and_validation_runs():
    c = _config()
    c["conduction"]["lengths_by_N"] = {"40000": {"equilibrate": 6000, "collisions": 10000}}
    big = {"nu": "0.890", "N": "40000", "seed": "1", "g": sweep.G_RULE}
    assert sweep.run_lengths(c["conduction"], 40000) == (6000, 10000)
    assert "--collisions 10000 --equilibrate 6000" in sweep.cli_options(c, "conduction", big)
    assert sweep.collisions(c, "conduction", big) == 40000 * 16000
    small = dict(big, N=str(c["conduction"]["N"]))
    # the default box is measured to a precision: a target, its bounds, and the detected equilibration
    assert sweep.run_lengths(c["conduction"], small["N"]) == (c["conduction"]["equilibrate"], None)
    s = c["conduction"]
    assert (f"--target-error {s['target_error']} --max-collisions {s['max_collisions']} --min-collisions "
            f"{s['min_collisions']} --equilibrate {s['equilibrate']} --equilibration detect") in sweep.cli_options(c, "conduction", small)
    # priced by the cost law (budget.precision_laws), within the run's bounds; the cap without a law
    law = c["budget"]["precision_laws"]["conduction"]
    need = min(s["max_collisions"], max(s["min_collisions"], (law["A"] / s["target_error"]) ** (1 / law["alpha"]) / int(small["N"])))
    assert sweep.collisions(c, "conduction", small) == pytest.approx(int(small["N"]) * (s["equilibrate"] + need))
    del c["budget"]["precision_laws"]["conduction"]
    assert sweep.collisions(c, "conduction", small) == int(small["N"]) * (s["equilibrate"] + s["max_collisions"])
    c["validation"] = {"finite_size": {"conduction": {"nu": ["0.870"], "N": [40000]}},
                       "restitution": {"r": ["0.9999"], "cooling": "0.875", "conduction": "0.870"},
                       "equilibrium_r": "0.999999999", "tc": {"case": "fig7", "tc": ["0.001"]}}
    v = sweep.validation_runs(c)
    assert v["finite_size_conduction"] == ["runs/conduction/nu0.870_grule_N40000_s1.nc"]
    assert "runs/restitution/conduction_nu0.870_r0.9999_N4000_s1.nc" in v["restitution"]
    assert len(v["equilibrium"]) == len(c["cooling"]["nu"]) and v["tc"][0].startswith("runs/leidenfrost/fig7_")
    opts = sweep.cli_options(c, "cooling", {"nu": "0.875", "N": "2000", "seed": "1"}, r="0.9999")
    assert "--r 0.9999 " in opts
    assert sweep.validation_collisions(c) > 40000 * 16000


def test_eos_start_and_by_nu():
    c = _config()
    c["eos"]["by_nu"] = {"0.710": {"equilibrate": 20000, "collisions": 900}}
    wc = {"nu": "0.710", "N": "2000", "seed": "1"}
    opts = sweep.cli_options(c, "eos", wc)
    assert "--start triangular --collisions 900 --equilibrate 20000" in opts  # the point's own length wins
    other = sweep.cli_options(c, "eos", dict(wc, nu="0.810"))
    assert f"--equilibrate {c['eos']['equilibrate']}" in other
    assert "--start" not in sweep.cli_options(c, "eos_walls", dict(wc, nu="0.810"))  # walls start from the crystal
    assert sweep.collisions(c, "eos", wc) == 2000 * (20000 + 900)
    assert "--target-error" in other and "--collisions" not in other
    c["eos"]["by_nu"]["0.710"]["seeds"] = [4, 7]
    assert [w["seed"] for w in sweep.runs(c, "eos") if w["nu"] == "0.710"] == ["4", "7"]
    assert [w["seed"] for w in sweep.runs(c, "eos") if w["nu"] == "0.810"] == [str(s) for s in c["eos"]["seeds"]]
    c["eos"]["by_nu"] = {"0.71": {"equilibrate": 20000}}
    with pytest.raises(config_check.ConfigError, match="eos.by_nu .*0.71"):
        config_check.check(c)


def test_default_budget_fits_the_machine():
    """The default config at its measured rates, with the workflow's start-up and plotting jobs:
    <= 2 cores x 30 min, with 5% for what the estimate leaves out (it came out 4% under a cold-cache
    default run's wall time): a sweep added to the default must pay for itself."""
    c = _config()
    b = sweep.budget(c)
    md = sum(v["cpu_seconds"] for v in b.values())
    total = md + sweep.overhead_cpu_seconds(c, sum(v["runs"] for v in b.values()))
    assert total > md + 60  # the overhead is counted
    assert 1.05 * total < 2 * 30 * 60


def test_measured_scene_rates_replace_the_common_rate(tmp_path):
    c = _config()
    base = sweep.budget(c)
    rates = c["budget"]["scene_collisions_per_cpu_second"]
    rates["leidenfrost"] = 0.25 * base["leidenfrost"]["rate"]
    got = sweep.budget(c)
    assert got["leidenfrost"]["cpu_seconds"] == pytest.approx(4 * base["leidenfrost"]["cpu_seconds"])
    assert got["eos"]["cpu_seconds"] == base["eos"]["cpu_seconds"]
    # a kind without its own rate takes its scene's, then the common one
    del rates["leidenfrost_sweep"]
    assert sweep.scene_rate(c, "leidenfrost_sweep") == rates["leidenfrost"]
    del rates["helfand"]
    assert sweep.scene_rate(c, "helfand") == float(c["budget"]["collisions_per_cpu_second"])
    wc = sweep.runs(c, "leidenfrost")[0]
    assert sweep.runtime_minutes(c, "leidenfrost", wc) > sweep.runtime_minutes(_config(), "leidenfrost", wc)
    # the validation target's runs at their kinds' rates: a uniform rate gives collisions / rate
    uniform = {k: 2e5 for k in sweep.SWEEP_SCENES}
    assert sweep.validation_cpu_seconds(c, uniform) == pytest.approx(sweep.validation_collisions(c) / 2e5)
    assert sweep.validation_cpu_seconds(c, {**uniform, "leidenfrost": 1e5}) > sweep.validation_cpu_seconds(c, uniform)
    # the estimate can also take the rates of a benchmark run
    import estimate_budget
    bench = tmp_path / "engine_speed.json"
    bench.write_text(json.dumps({"scene_rates": {"paper": {"conduction": 5e5}}}))
    assert estimate_budget.benchmark_rates(str(bench), "paper") == {"conduction": 5e5}
    from granular.workflow.entry import BadInput

    with pytest.raises(BadInput, match="--size default"):  # one line and the status of bad input
        estimate_budget.benchmark_rates(str(bench), "default")


def test_engine_benchmark_times_every_run_kind_of_the_paper_config():
    """benchmarks/engine_speed.py plans a point of every MD run kind the estimate prices (the Helfand
    runs and each Leidenfrost sweep at its first, middle and last value too), with the workflow's
    arguments, so that `estimate_budget.py --from-benchmark` needs no assumed rate."""
    import argparse
    import os
    import sys
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "benchmarks"))
    import engine_speed
    plan = engine_speed.scene_specs("config/paper.yaml", argparse.Namespace(equilibrate=None, repeats=1,
                                                                            collisions=1e6))
    assert {s["run_kind"] for s in plan} == set(sweep.SWEEP_SCENES)
    assert [s["label"] for s in plan if s["run_kind"] == "leidenfrost_sweep"] == [
        f"leidenfrost sweep {v}" for v in ("F=0.06", "F=0.2", "F=0.8")]  # the paper config runs no R sweep
    point = next(s for s in plan if s["label"] == "leidenfrost sweep F=0.8")
    assert point["scene"] == "leidenfrost"
    assert (point["params"]["F"], point["params"]["R"], point["params"]["N"]) == (0.8, 360.0, 3000)
    assert point["equilibrate"] == 15000.0  # the sweep's own equilibration, as the workflow runs it


def test_budget_from_several_benchmarks_names_each_rate(tmp_path, capsys):
    """A later benchmark file's rate of a kind replaces an earlier one's; each row says where its rate came from."""
    import estimate_budget
    first, second = tmp_path / "a.json", tmp_path / "b.json"
    first.write_text(json.dumps({"scene_rates": {"paper": {"conduction": 5e5, "eos": 1e6}}}))
    second.write_text(json.dumps({"scene_rates": {"paper": {"conduction": 2.5e5}}}))
    estimate_budget.main(["config/paper.yaml", "--from-benchmark", str(first), str(second)])
    rows = {line.split()[0]: line.split() for line in capsys.readouterr().out.splitlines()[1:7]}
    assert rows["conduction"][3:] == ["2.5e+05", rows["conduction"][4], "benchmark"]
    assert rows["eos"][-1] == "benchmark" and rows["helfand"][-1] == "config"
    conduction = sweep.budget(_config("paper"))["conduction"]["collisions"]
    assert float(rows["conduction"][4]) == pytest.approx(conduction / 2.5e5, abs=1)


def test_rates_and_startup_measured_from_finished_runs(tmp_path):
    """--from-runs reads every run kind (helfand and the Leidenfrost sweep too, which once fell back
    to the assumed rate) and the start-up as job wall time minus engine CPU time."""
    import estimate_budget
    runs = tmp_path / "results" / "runs"
    for kind, stem, cpu, wall in (("eos", "a", 2.0, 9.0), ("helfand", "b", 4.0, 10.0),
                                  ("leidenfrost_sweep", "c", 8.0, 13.0)):
        (runs / kind).mkdir(parents=True)
        _fake_eos_run(runs / kind / f"{stem}.nc", 0.8, 1)
        with netCDF4.Dataset(runs / kind / f"{stem}.nc", "a") as nc:
            nc.cpu_seconds = cpu
        bench = tmp_path / "results" / "benchmarks" / f"run_{kind}"
        bench.mkdir(parents=True)
        (bench / f"{stem}.tsv").write_text(f"s\th:m:s\n{wall}\t0:00:{int(wall):02d}\n")
    rates = estimate_budget.measured_rates(str(runs))
    assert rates == pytest.approx({"eos": 500.0, "helfand": 250.0, "leidenfrost_sweep": 125.0})
    assert estimate_budget.measured_startup(str(runs)) == pytest.approx(6.0)  # median of 7, 6, 5


def test_run_cost_page_lists_every_rule_with_its_engine_rate_and_the_paper_estimate_page_its_command(tmp_path):
    import estimate_budget
    import run_cost
    results = tmp_path / "results"
    (results / "runs" / "eos").mkdir(parents=True)
    _fake_eos_run(results / "runs" / "eos" / "a.nc", 0.8, 1)
    with netCDF4.Dataset(results / "runs" / "eos" / "a.nc", "a") as nc:
        nc.cpu_seconds, nc.collisions = 4.0, 2.0e6
    for rule, stem, wall in (("run_eos", "a", 9.0), ("plot_fig1", "fig1", 2.0)):
        (results / "benchmarks" / rule).mkdir(parents=True)
        (results / "benchmarks" / rule / f"{stem}.tsv").write_text(f"s\th:m:s\n{wall}\t0:00:{int(wall):02d}\n")
    run_cost.main([str(results), "--out", str(results / "report" / "run_cost.md")])
    rows = [line.split("|")[1:-1] for line in (results / "report" / "run_cost.md").read_text().splitlines()
            if line.startswith("| ")]
    assert [r[0].strip() for r in rows] == ["rule", "run_eos", "plot_fig1", "all"]
    assert [c.strip() for c in rows[1]] == ["run_eos", "1", "9", "4", "2e+06", "0.500"]
    assert [c.strip() for c in rows[3][:4]] == ["all", "2", "11", "4"]
    with pytest.raises(SystemExit, match="no benchmark files"):
        run_cost.main([str(tmp_path / "empty"), "--out", str(tmp_path / "x.md")])
    page = tmp_path / "estimate.md"
    estimate_budget.main(["config/paper.yaml", "--out", str(page)])
    text = page.read_text()
    assert "    python scripts/estimate_budget.py config/paper.yaml\n" in text and "total MD CPU" in text


# ---------------------------------------------------------------- collection
def _fake_eos_run(path, nu, seed):
    ds = xr.Dataset()
    for name, val in (("pressure", 50.0), ("temperature", 1.0), ("nu_bulk", nu + 0.001), ("Z", 40.0)):
        ds[name] = ((), val, {"units": "1", "long_name": name})
        ds[name + "_err"] = ((), 0.01 * val, {"units": "1", "long_name": name + " error"})
    ds.attrs.update(scene="eos", seed=seed, N=100, nu=nu, r=1.0, g=0.0, Lx=10.0, Ly=10.0, tc=0.0,
                    collisions=1000, collisions_measured=800, events=1200, cpu_seconds=2.0, wall_seconds=2.1,
                    t_equilibration=1.0, t_measurement=4.0, parameters=json.dumps({"nu": nu}))
    ds.to_netcdf(path)


def test_collect_runs_builds_dataset_with_coordinates(tmp_path):
    paths = []
    for nu, seed in ((0.8, 1), (0.85, 1), (0.85, 2)):
        p = tmp_path / f"eos_{nu}_{seed}.nc"
        _fake_eos_run(p, nu, seed)
        paths.append(str(p))
    ds = collect.collect_runs(paths, "eos")
    assert ds.sizes["run"] == 3
    assert list(ds["seed"].values) == [1, 1, 2]
    np.testing.assert_allclose(ds["nu"].values, [0.8, 0.85, 0.85])
    assert ds["Z_err"].attrs["units"] == "1"
    assert ds["cpu_seconds_measured"].values[0] == pytest.approx(1.6)
    with pytest.raises(ValueError, match="expected 'cooling'"):
        collect.collect_runs(paths, "cooling")


def test_cluster_summary_of_a_top_hat_cluster():
    from granular.cluster import cluster_summary

    y = np.linspace(0.0, 1.0, 1001)
    nu = np.where((y > 0.5) & (y < 0.8), 0.9, 0.05)
    T = np.where(nu > 0.5, 1e-3, 1.0)
    s = cluster_summary(y, nu, T)
    assert s["nu_max"] == 0.9 and 0.5 < s["y_max"] < 0.8
    assert s["y_top"] == pytest.approx(0.8, abs=2e-3) and s["y_bottom"] == pytest.approx(0.5, abs=2e-3)
    assert s["T_at_max"] == 1e-3 and s["T_min"] == 1e-3
    s = cluster_summary(y, np.where(y > 0.5, 0.9, 0.05), T)  # touching the lid: no top
    assert np.isnan(s["y_top"])


def test_six_fold_fraction_of_a_perfect_and_a_holey_crystal():
    from granular.analysis.validation import six_fold_fraction
    from granular.engine.initial import triangular

    lat = triangular(800, 0.89, walls_along="y")
    x, y = lat.positions[:, 0], lat.positions[:, 1]
    inner = (y.min() + 2, y.max() - 2)
    assert six_fold_fraction(x, y, lat.Lx, *inner) == 1.0
    keep = np.random.default_rng(1).random(len(x)) > 0.05  # 5% vacancies: ~6 x 5% lose a neighbour
    f = six_fold_fraction(x[keep], y[keep], lat.Lx, *inner)
    assert 0.6 < f < 0.8


def test_local_kappa_profile_of_an_exact_linear_profile():
    import xarray as xr

    from granular import closures
    from granular.analysis.validation import local_kappa_profile

    H, nu = 60.0, 0.85
    y = np.arange(0.5, H, 1.0)
    kappa = float(closures.kappa(nu))
    q = 2.0
    t15 = 6.0 - 1.5 * q / kappa * y  # r = 1: no bulk loss, flux uniform
    ds = xr.Dataset({"T15": ("y", t15), "T15_err": ("y", np.full_like(y, 1e-3)), "n": ("y", np.full_like(y, 1.0)),
                     "n_smooth": ("y", np.full_like(y, 4 * nu / np.pi)), "nu_bulk": ((), nu),
                     "heat_flux_bottom": ((), q), "heat_flux_top": ((), -q)}, coords={"y": y})
    ds.attrs.update(Ly=H, r=1.0, nu=nu, N=100, seed=1)
    prof = local_kappa_profile(ds, width=0.15, points=7, skip=2.0)
    np.testing.assert_allclose(prof["kappa_over_eq5"], 1.0, rtol=1e-9)
    assert len(prof) == 7 and prof["y_over_H"].is_monotonic_increasing


def test_sweep_point_of_a_cluster_at_the_lid_has_its_top_at_one():
    """MD and hydrodynamics share one convention: a dense phase touching the lid has y_top = 1 (H)."""
    import xarray as xr
    from granular.analysis.leidenfrost_sweep import md_point

    H, nb = 100.0, 4
    y = np.linspace(0.5, 99.5, 100)
    nu = np.where(y > 50.0, 0.85, 0.05)
    T = np.where(nu > 0.5, 1e-3, 1.0)
    ds = xr.Dataset({"y": ("y", y), "nu_profile": ("y", nu), "T": ("y", T),
                     "n_block": (("block", "y"), np.tile(nu * 4 / np.pi, (nb, 1))),
                     "T_block": (("block", "y"), np.tile(T, (nb, 1))),
                     "T_b": 1.0, "T_b_err": 0.01, "R": 100.0, "F": 0.15, "F_err": 0.002, "f": 0.433},
                    attrs=dict(Ly=H, N=800, seed=1, T_wall=1.5, collisions=1e6, cpu_seconds=1.0))
    p = md_point(ds)
    assert p["y_top"] == 1.0 and p["y_top_err"] == 0.0
    assert p["nu_max"] == pytest.approx(0.85)
