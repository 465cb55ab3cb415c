"""Error-bar machinery: the blocking analysis and the replica check (scatter against claimed errors)."""
import numpy as np
import pandas as pd
import pytest

from granular.analysis import validation as V
from granular.workflow import sweep
from granular.estimators.blocks import blocking_analysis, plateau_test


def test_blocking_of_white_noise_is_flat_and_right():
    x = np.random.default_rng(1).normal(size=4000)
    b = blocking_analysis(x)
    assert b["block_size"][0] == 1
    # every level estimates 1/sqrt(4000) within a few of its own uncertainties
    assert np.all(np.abs(b["err"] - 1 / np.sqrt(4000)) < 3.5 * b["err_err"])
    on, err = plateau_test(b, 10)
    assert on and err == pytest.approx(np.interp(10, b["block_size"], b["err"]))


def test_blocking_flags_blocks_shorter_than_the_correlation_time():
    # AR(1) with correlation time ~ 50 samples: blocks of 2 samples underestimate the error ~ 10x
    rng = np.random.default_rng(2)
    a, x = np.exp(-1 / 50), np.zeros(20000)
    for i in range(1, len(x)):
        x[i] = a * x[i - 1] + rng.normal()
    b = blocking_analysis(x)
    on, err = plateau_test(b, 2)
    assert not on
    true = np.sqrt((1 + a) / (1 - a) / (1 - a * a) / len(x))  # the AR(1) error of the mean
    assert 0.6 < err / true < 1.6
    assert err > 5 * np.interp(2, b["block_size"], b["err"])


def test_chi2_interval_of_the_ratio():
    lo, hi = V.chi2_ratio_interval(8)
    # chi2(7) quantiles from the tables: 1.6899 (2.5%) and 16.0128 (97.5%)
    assert lo == pytest.approx(np.sqrt(1.6899 / 7), abs=1e-4) and hi == pytest.approx(np.sqrt(16.0128 / 7), abs=1e-4)
    lo2, hi2 = V.chi2_ratio_interval(100)
    assert lo2 > lo and hi2 < hi  # more replicas, narrower


#: the band a replica ratio is held to (the validation report's thresholds are its own; any band does here)
BAND = dict(band=(0.7, 1.4), band_min_n=8)


def _replicas(n, true_err, claimed_err, seed=0):
    v = 10 + np.random.default_rng(seed).normal(scale=true_err, size=n)
    return pd.DataFrame({"seed": range(n), "Z": v, "Z_err": np.full(n, claimed_err),
                         "collisions": 1.0, "cpu_seconds": 1.0})


def test_replica_check_accepts_right_errors_and_rejects_inflated_ones():
    ok = V.replica_check("eos", _replicas(400, 0.01, 0.01), **BAND).iloc[0]
    assert ok["consistent"] and ok["met"] and ok["ratio"] == pytest.approx(1, abs=0.1)
    bad = V.replica_check("eos", _replicas(8, 0.01, 0.25), **BAND).iloc[0]  # claimed 25x too large
    assert not bad["consistent"] and not bad["met"] and bad["ratio"] < 0.2
    small = V.replica_check("eos", _replicas(8, 0.01, 0.0025), **BAND).iloc[0]  # claimed 4x too small
    assert not small["met"] and small["ratio"] > 2


def test_replica_runs_reuse_the_sweeps_seeds_and_extend_them():
    from granular.workflow import configs

    cfg = configs.load(sweep.__file__.replace("scripts/granular/workflow/sweep.py", "config/config.yaml"))
    cfg["validation"]["replicas"] = {"eos": {"point": "0.885", "n": 5}, "leidenfrost": {"case": "fig7", "n": 3}}
    runs = sweep.replica_runs(cfg, "eos")
    assert [p for p, *_ in runs] == [f"runs/eos/nu0.885_N{cfg['eos']['N']}_s{s}.nc" for s in range(1, 6)]
    assert len(set(p for p, *_ in sweep.replica_runs(cfg, "leidenfrost"))) == 3
    assert sweep.replica_runs(cfg, "cooling") == []
    # sweep runs at the point are replicas too: the validation target adds only the missing seeds
    sweep_paths = set(sweep.run_paths(cfg, "eos", nu="0.885"))
    assert sweep_paths <= {p for p, *_ in runs}


def _walk_plus_vibration(rng, n=200, T=100.0, D=0.5, A=30.0, omega=None):
    # a crystal vibrates in many modes: a frequency drawn per realization (the endpoint term averages to A^2)
    omega = rng.uniform(1.0, 3.0) if omega is None else omega
    t = np.linspace(0, T, n + 1)
    walk = np.concatenate(([0.0], np.cumsum(rng.normal(scale=np.sqrt(2 * D * T / n), size=n))))
    return t, 3.0 * t + walk + A * np.sin(omega * t + rng.uniform(0, 2 * np.pi))


def test_rate_error_separates_the_walk_from_a_bounded_vibration():
    from granular.estimators.blocks import rate_error, split_blocks

    rng = np.random.default_rng(7)
    T, D, A = 100.0, 0.5, 30.0
    rates, errs, block_errs = [], [], []
    for _ in range(300):
        t, c = _walk_plus_vibration(rng, T=T, D=D, A=A)
        rates.append((c[-1] - c[0]) / T)
        errs.append(rate_error(t, c)[0])
        blk = [(c[b] - c[a]) / (t[b] - t[a]) for a, b in split_blocks(len(t) - 1, 20)]
        block_errs.append(np.std(blk, ddof=1) / np.sqrt(20))
    true = np.std(rates, ddof=1)
    expected = np.sqrt(2 * D * T + A**2) / T
    assert true == pytest.approx(expected, rel=0.15)  # the model of the synthetic series
    assert np.mean(errs) == pytest.approx(true, rel=0.2)  # the estimator
    assert np.mean(block_errs) > 2.5 * true  # block means are anticorrelated: their error is far too large


def test_rate_error_of_a_pure_walk_is_the_block_error():
    from granular.estimators.blocks import rate_error

    rng = np.random.default_rng(8)
    errs, rates = [], []
    for _ in range(300):
        t, c = _walk_plus_vibration(rng, A=0.0)
        rates.append((c[-1] - c[0]) / t[-1])
        errs.append(rate_error(t, c)[0])
    assert np.mean(errs) == pytest.approx(np.std(rates, ddof=1), rel=0.2)


def test_rate_per_block_is_each_blocks_slope_per_unit():
    from granular.estimators.blocks import rate_per_block, split_blocks

    # a counter growing at 2 per unit time up to t = 2.5 and 7 per unit time after, sampled unevenly
    t = np.array([0.0, 1.0, 2.5, 5.0, 6.0, 9.0])
    c = np.where(t <= 2.5, 2.0 * t, 5.0 + 7.0 * (t - 2.5))
    blocks = split_blocks(len(t) - 1, 2)  # samples (0, 2] and (2, 5]: 5/2 rounds to even
    assert blocks == [(0, 2), (2, 5)]
    assert rate_per_block(t, c, blocks) == pytest.approx([2.0, 7.0], rel=1e-14)
    assert rate_per_block(t, c, blocks, per=4.0) == pytest.approx([0.5, 1.75], rel=1e-14)


def _leidenfrost_replicas(n, com_noise, seed=3, H=200.0, slope=-500.0):
    """Replicas whose feedback settled on different T_wall: T_b = 0.68 T_wall (+ 0.5% noise),
    F = g H / T_b, the true centre of mass c0 + slope F_true (+ com_noise), and a hydrodynamic
    solution at the measured F whose centre of mass has the same slope (a Gaussian cluster)."""
    import xarray as xr

    rng = np.random.default_rng(seed)
    g = 0.1414 * 0.68 * 1.47 / H
    runs, hydros = [], []
    for i in range(n):
        Tw = rng.uniform(1.44, 1.50)
        F_true = g * H / (0.68 * Tw)
        Tb = 0.68 * Tw * (1 + 0.005 * rng.normal())
        F = g * H / Tb
        com = 130.0 + slope * (F_true - 0.1414) + com_noise * rng.normal()
        runs.append(xr.Dataset({"F": F, "F_err": 0.005 * F, "T_b": Tb, "T_b_err": 0.005 * Tb,
                                "com_mean": com, "com_mean_err": com_noise},
                               attrs={"seed": i + 1, "T_wall": Tw, "Ly": H, "collisions": 1.0, "cpu_seconds": 1.0}))
        y = np.linspace(0, 1, 2001)
        yc = (125.0 + slope * (F - 0.1414)) / H
        hydros.append(xr.Dataset({"y": ("y", y), "nu": ("y", 0.8 * np.exp(-0.5 * ((y - yc) / 0.05) ** 2))}))
    return runs, hydros


def test_leidenfrost_replicas_at_different_wall_temperatures_are_compared_at_the_mean_one():
    runs, hydros = _leidenfrost_replicas(400, com_noise=0.5)
    v = V.replica_values("leidenfrost", runs, hydros=hydros)
    assert v["dcom_dF_hydro"].iloc[0] == pytest.approx(-500.0, rel=1e-3)  # the hydrodynamic slope
    chk = V.replica_check("leidenfrost", v, **BAND).set_index("quantity")
    # the raw centre of mass scatters with the wall temperature, far beyond its claimed error ...
    assert chk.loc["com_mean", "ratio"] > 1.5
    # ... referred to the mean wall temperature it scatters as claimed
    assert chk.loc["com_mean_at_mean_T_wall", "ratio"] == pytest.approx(1.0, abs=0.15)
    assert chk.loc["com_mean_at_mean_T_wall", "met"]
    assert chk.loc["T_b_over_T_wall", "ratio"] == pytest.approx(1.0, abs=0.15)


def test_leidenfrost_replicas_without_solutions_have_no_corrected_centre_of_mass():
    runs, _ = _leidenfrost_replicas(4, com_noise=0.5)
    v = V.replica_values("leidenfrost", runs)
    assert v["com_mean_at_mean_T_wall"].isna().all()
    for ds in runs:  # one wall temperature for all: nothing to correct
        ds.attrs["T_wall"] = 1.47
    v = V.replica_values("leidenfrost", runs)
    np.testing.assert_array_equal(v["com_mean_at_mean_T_wall"], v["com_mean"])


def _noise_driven_oscillator(rng, n, period, Q):
    """A sampled noise-driven damped oscillator (the AR(2) process with its poles exp(lambda dt), dt = 1)."""
    from scipy.signal import lfilter

    w0 = 2 * np.pi / period
    g = w0 / Q
    z = np.exp(-g / 2) * np.exp(1j * np.sqrt(w0 * w0 - g * g / 4))
    return lfilter([1.0], [1.0, -2 * z.real, abs(z) ** 2], rng.normal(size=n + 2000))[2000:]


def test_segment_jackknife_errors_of_f0_and_Q_match_the_scatter_of_replicas():
    """The oscillation's f0 and Q and their segment-jackknife errors on 24 independent series of a known
    oscillator (the MD runs' length: 10000 samples, 25 periods, Q = 3): the errors agree with the scatter
    within its chi-squared interval and the means with the truth."""
    from granular.analysis.oscillation import oscillation_summary
    from granular.estimators.replicas import chi2_ratio_interval, scatter_summary

    rng = np.random.default_rng(1)
    n, period, Q = 10000, 400.0, 3.0
    rows = [oscillation_summary(np.arange(n) * 1.0, _noise_driven_oscillator(rng, n, period, Q), 6) for _ in range(24)]
    lo, hi = chi2_ratio_interval(24)
    for q, truth in (("f0", 1 / period), ("Q", Q)):
        s = scatter_summary([r[q] for r in rows], [r[q + "_err"] for r in rows])
        assert lo < s["ratio"] < hi, (q, s)
        assert abs(s["mean"] - truth) < 3 * s["err"], (q, s)
