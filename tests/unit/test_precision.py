"""Precision as an input: errors on growing prefixes, the cost law, the target-error stopping rule,
and the stationarity tests that end a detected equilibration (granular.estimators.precision)."""
import numpy as np
import pytest

from granular.estimators import precision
from granular.estimators.blocks import block_mean, split_blocks


def ar1(n, phi, rng, drift=0.0):
    """An AR(1) series x_k = phi x_{k-1} + e_k (unit innovations), plus a linear drift over its length."""
    e = rng.normal(size=n)
    x = np.empty(n)
    x[0] = e[0] / np.sqrt(1 - phi ** 2)
    for k in range(1, n):
        x[k] = phi * x[k - 1] + e[k]
    return x + drift * np.linspace(0.0, 1.0, n)


def block_estimate(x, blocks=10):
    """The block-mean estimator of a mean: what a scene's block error does."""
    def est(k):
        vals = [x[a:b].mean() for a, b in split_blocks(k, blocks)]
        return block_mean(vals)
    return est


def test_prefix_errors_of_a_stationary_series_fall_as_t_to_the_minus_half():
    """Eight independent AR(1) series (correlation time ~10 samples, blocks of >= 500): the pooled
    fit of their prefix errors gives alpha within its error (and within 0.1) of 1/2."""
    rng = np.random.default_rng(11)
    fractions = (0.1, 0.15, 0.2, 0.3, 0.5, 0.7, 1.0)
    cost, err = [], []
    for _ in range(8):
        x = ar1(50_000, 0.9, rng) + 3.0
        rows = precision.error_curve(block_estimate(x), len(x), fractions, cost_total=100.0, min_samples=20)
        assert rows[-1]["samples"] == len(x) and rows[-1]["cpu_seconds"] == pytest.approx(100.0)
        cost += [r["cpu_seconds"] for r in rows]
        err += [r["stderr"] for r in rows]
    law = precision.cost_law(cost, err, blocks=10)
    assert abs(law["alpha"] - 0.5) <= max(2 * law["alpha_err"], 0.02) and abs(law["alpha"] - 0.5) < 0.1


def test_prefix_errors_of_a_random_walk_do_not_fall_as_t_to_the_minus_half():
    """The test above can fail: the block error of a random walk's mean does not fall with length."""
    rng = np.random.default_rng(12)
    cost, err = [], []
    for _ in range(8):
        x = np.cumsum(rng.normal(size=20_000))
        rows = precision.error_curve(block_estimate(x), len(x), (0.1, 0.2, 0.3, 0.5, 0.7, 1.0), 100.0, 20)
        cost += [r["cpu_seconds"] for r in rows]
        err += [r["stderr"] for r in rows]
    law = precision.cost_law(cost, err, blocks=10)
    assert law["alpha"] < 0.2


def test_cost_for_inverts_the_law_and_refuses_a_flat_one():
    law = dict(A=0.1, alpha=0.5, lnA_err=0.0, alpha_err=0.0, cov_lnA_alpha=0.0)
    t, t_err = precision.cost_for(1e-3, law)
    assert t == pytest.approx(1e4) and t_err == 0.0
    assert precision.length_for(1e-3, 1e-2, 100.0) == pytest.approx(1e4)
    with pytest.raises(precision.PrecisionError, match="does not fall"):
        precision.cost_for(1e-3, dict(law, alpha=0.0))
    with pytest.raises(precision.PrecisionError, match="positive"):
        precision.cost_for(0.0, law)
    # a law fitted to a short run's noise can fall almost not at all: its time overflows any float,
    # which is a refusal, not a crash (seen once in the SLURM test's tiny runs)
    with pytest.raises(precision.PrecisionError, match="too slowly"):
        precision.cost_for(1e-3, dict(law, alpha=1e-4))


def test_drift_test_rejects_a_drift_and_accepts_a_stationary_series():
    """Chunk means of an AR(1) series: accepted; the same with a drift of 3 chunk standard deviations
    over the series: rejected. Over 200 independent series the stationary one is rejected at about
    the 3-sigma rate (a t statistic with 18 degrees of freedom: ~1%)."""
    rng = np.random.default_rng(5)

    def chunks(drift):
        x = ar1(20 * 500, 0.9, rng, drift)
        return x.reshape(20, 500).mean(axis=1)

    sd = chunks(0.0).std(ddof=1)
    rejected = sum(not precision.drift_test(chunks(0.0))["stationary"] for _ in range(200))
    assert rejected <= 8
    detected = sum(not precision.drift_test(chunks(6 * sd))["stationary"] for _ in range(50))
    assert detected >= 45
    with pytest.raises(precision.PrecisionError, match="at least 4"):
        precision.drift_test([1.0, 2.0, 3.0])


def test_stationary_since_looks_at_the_last_half():
    """A relaxation that has ended: the first half decays, the second is flat; the rule passes once the
    last half is flat, and not while the decay is in it."""
    rng = np.random.default_rng(3)
    k = np.arange(40)
    series = 1.0 + 5.0 * np.exp(-k / 3.0) + 0.01 * rng.normal(size=40)
    ok_early, _ = precision.stationary_since(series[:10], min_chunks=4)
    ok_late, res = precision.stationary_since(series, min_chunks=4)
    assert not ok_early and ok_late and res["n"] == 20
    assert precision.stationary_since(series[:6], min_chunks=4) == (False, None)


def test_balance_test():
    rng = np.random.default_rng(8)
    assert precision.balance_test(rng.normal(0.0, 1.0, 30))["balanced"]
    assert not precision.balance_test(rng.normal(2.0, 1.0, 30))["balanced"]


def _check_points(n_min, n_stop, blocks):
    """The sample counts at which the runner checks the error (runner.Plan.measurement_step)."""
    n, out = n_min, []
    while n <= n_stop:
        out.append(n)
        n = n + max(1, n // (2 * blocks))
    return out


def test_target_error_stops_within_one_block_of_the_target(tmp_path):
    """An eos run with a target: the file says why it stopped; its validated relative error is at most
    the target; every earlier check (recomputed from the file's own series with the same estimator)
    was above it, and the last one lay less than one block before the stop."""
    import xarray as xr

    from granular.estimators import measures
    from granular.scenes import make_scene
    from granular.scenes.runner import run_scene

    scene = make_scene("eos", nu=0.85, N=200, equilibrate=20, target_error=3e-4, min_collisions=40,
                       max_collisions=4000, blocks=10, samples=10, seed=4)
    ds = run_scene(scene, out=str(tmp_path / "z.nc"), progress=False)
    assert ds.attrs["stop_reason"] == "target error reached"
    rel = float(ds["Z_err"]) / float(ds["Z"])
    assert rel <= 3e-4 and rel == pytest.approx(float(ds.attrs["target_rel_err_at_stop"]))
    n_stop = int(ds.attrs["samples"])
    checks = _check_points(100, n_stop, 10)
    assert checks[-1] == n_stop and len(checks) == int(ds.attrs["target_checks"])
    t, wxx, wyy, T = (ds[k].values for k in ("time", "virial_xx", "virial_yy", "temperature_series"))
    area = float(ds.attrs["Lx"]) * float(ds.attrs["Ly"])
    for n in checks[:-1]:
        r = measures.eos_virial(t, wxx, wyy, T, int(ds.attrs["N"]), area, split_blocks(n, 10))
        assert r["Z_err"] / r["Z"] > 3e-4
    if len(checks) > 1:
        assert n_stop - checks[-2] <= n_stop / 10
    with xr.open_dataset(tmp_path / "z.nc") as f:
        assert f.attrs["stop_reason"] == "target error reached"


def test_target_error_stops_at_the_maximum_and_says_so(tmp_path):
    from granular.scenes import make_scene
    from granular.scenes.runner import run_scene

    scene = make_scene("cooling", nu=0.8, N=200, equilibrate=5, target_error=1e-6, min_collisions=10,
                       max_collisions=30, blocks=5, samples=4, seed=2)
    ds = run_scene(scene, progress=False)
    assert ds.attrs["stop_reason"] == "maximum length reached"
    assert int(ds.attrs["samples"]) == 5 * 4 * 3
    assert float(ds["I_haff_err"]) / float(ds["I_haff"]) > 1e-6


@pytest.mark.parametrize("params, message", [
    (dict(target_error=1e-3, collisions=100), "not both"),
    (dict(target_error=1e-3, min_collisions=500, max_collisions=100), "above max_collisions"),
    (dict(max_collisions=100), "for a run with a target"),
    (dict(target_error=2.0), "below 1"),
    (dict(equilibration="sometimes"), "equilibration"),
])
def test_a_fixed_length_and_a_target_together_are_refused(params, message):
    from granular.scenes import ParameterError, make_scene

    with pytest.raises(ParameterError, match=message):
        make_scene("eos", nu=0.8, N=200, **params)


def test_a_scene_without_a_headline_estimator_refuses_a_target():
    from granular.scenes import ParameterError, make_scene

    with pytest.raises(ParameterError, match="no headline"):
        make_scene("eos", nu=0.8, N=200, boundary="walls", target_error=1e-3)
    with pytest.raises(ParameterError, match="no headline"):
        make_scene("leidenfrost", R=100, F=0.4, f=0.43, r=0.99, N=300, target_error=1e-2)


def test_detected_equilibration_ends_when_stationary_and_records_it(tmp_path):
    """A conduction box started from its expected steady state: the fluxes settle and balance the loss,
    so detection ends the equilibration before its cap; the record says when and the test's numbers."""
    import json

    from granular.scenes import make_scene
    from granular.scenes.runner import DETECT_CHUNKS, DETECT_MIN_CHUNKS, run_scene

    scene = make_scene("conduction", nu=0.8, N=400, equilibrate=400, equilibration="detect", collisions=20,
                       blocks=4, samples=5, seed=1)
    ds = run_scene(scene, progress=False)
    a = ds.attrs
    assert a["equilibration"] == "detect"
    assert DETECT_MIN_CHUNKS <= int(a["equilibration_chunks"]) <= DETECT_CHUNKS
    assert int(a["equilibration_detected"]) == 1 and int(a["equilibration_chunks"]) < DETECT_CHUNKS
    assert set(json.loads(a["equilibration_test"])) == {"flux_bottom", "flux_top", "balance"}
    assert float(a["equilibration_collisions_per_particle"]) == pytest.approx(
        int(a["equilibration_chunks"]) * 400 / DETECT_CHUNKS, rel=0.01)
