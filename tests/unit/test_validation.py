"""Unit tests of the validation report's checks (granular.analysis.validation) on synthetic runs
whose answer is known: the references, the deviations and pulls, the finite-size and restitution
ratios, the dense-coefficient fit and the replica check's band."""
import numpy as np
import pandas as pd
import pytest
import xarray as xr

from granular import closures
from granular.analysis import validation as V


def _run(attrs, **values):
    """A run file as the checks see it: scalar data variables and the run's attributes."""
    ds = xr.Dataset({k: ((), float(v)) for k, v in values.items()})
    ds.attrs.update({"collisions": 1e6, "cpu_seconds": 2.0, **attrs})
    return ds


def test_hard_disk_reference_is_ahy_in_the_solid_engel_in_coexistence_and_none_in_the_liquid():
    z, src = V.hard_disk_reference(0.85)
    assert z == pytest.approx(float(closures.Z_alder_hoover_young(0.85))) and "AHY" in src
    # Engel et al.'s tabulated pressure P d^2 / T (9.18415 at 0.710, 9.23083 at 0.720, interpolated
    # between their points): Z = P / (n T) with n = 4 nu / pi
    z, src = V.hard_disk_reference(0.71)
    assert z == pytest.approx(9.18415 * np.pi / (4 * 0.71), rel=1e-9) and "Engel" in src
    assert V.hard_disk_reference(0.72)[0] == pytest.approx(9.23083 * np.pi / (4 * 0.72), rel=1e-9)
    assert V.hard_disk_reference(0.717)[0] == pytest.approx((9.18327 + 9.19507) / 2 * np.pi / (4 * 0.717), rel=1e-9)
    # inside the coexistence interval the table is flat at the coexistence pressure
    assert abs(float(closures.P_engel(0.705)) / closures.ENGEL_COEXISTENCE_PRESSURE - 1) < 5e-4
    z, src = V.hard_disk_reference(0.60)
    assert np.isnan(z) and src == ""


def test_eos_check_deviation_and_pull_against_ahy():
    nu, dev, err = 0.85, 0.004, 0.01
    z_ahy = float(closures.Z_alder_hoover_young(nu))
    runs = [_run({"nu": nu, "N": 400, "seed": s, "boundary": "periodic"}, nu_bulk=nu, nu_bulk_err=0.0,
                 Z=z_ahy * (1 + dev), Z_err=err) for s in (2, 1)]
    table = V.eos_check(runs)
    assert list(table["seed"]) == [1, 2]  # sorted by (nu, N, seed)
    assert table["dev_ahy"].to_numpy() == pytest.approx(dev)
    assert table["pull_ahy"].to_numpy() == pytest.approx(z_ahy * dev / err)
    assert table["dev_ref"].to_numpy() == pytest.approx(dev)  # in the solid the reference is AHY
    assert table["Z_eq12"].to_numpy() == pytest.approx(float(closures.Z(nu)))


def test_eos_check_wall_pull_of_two_walls_that_differ_by_two_sigma():
    ds = _run({"nu": 0.80, "N": 400, "seed": 1, "boundary": "walls"}, nu_bulk=0.79, nu_bulk_err=0.001,
              Z=7.0, Z_err=0.02, pressure_left=10.0, pressure_left_err=0.03, pressure_right=9.9,
              pressure_right_err=0.04)
    row = V.eos_check([ds]).iloc[0]
    assert row["wall_pull"] == pytest.approx(0.1 / 0.05)  # hypot(0.03, 0.04) = 0.05
    assert row["wall_diff_rel"] == pytest.approx(0.1 / 9.95)


def _cooling_run(nu, N, r, fluct, scale=1.0):
    i4 = float(closures.heat_loss_rescaled(nu))
    ds = _run({"nu": nu, "N": N, "seed": 1, "r": r}, I_haff=i4 * scale, I_haff_err=0.01 * i4,
              I_direct=i4 * scale, I_direct_err=0.01 * i4)
    ds["density_fluctuation"] = ("sample", np.asarray(fluct, float))
    return ds


def test_cooling_check_against_eq4_and_an_equilibrium_run():
    run = _cooling_run(0.80, 200, 0.99999, [0.10, 0.30, 0.20], scale=1.02)
    equilibrium = _cooling_run(0.80, 200, 0.999999999, [0.10, 0.15, 0.12])
    row = V.cooling_check([run], [equilibrium]).iloc[0]
    assert row["dev_haff"] == pytest.approx(0.02)
    assert row["pull_haff"] == pytest.approx(0.02 / 0.01)
    assert row["haff_minus_direct_rel"] == pytest.approx(0.0, abs=1e-12)
    assert row["fluct_max_ratio"] == pytest.approx(0.30 / 0.15)
    # without an equilibrium run at the same (nu, N) there is no homogeneity ratio
    alone = V.cooling_check([run], [_cooling_run(0.80, 400, 0.999999999, [0.1])])
    assert "fluct_max_ratio" not in alone or np.isnan(alone["fluct_max_ratio"].iloc[0])


def _table(rows):
    base = {"collisions": 1e6, "cpu_seconds": 1.0}
    return pd.DataFrame([{**base, **r} for r in rows])


def test_finite_size_ratios_and_pulls_against_the_largest_box():
    t = _table([{"nu": 0.8, "N": n, "kappa": k, "kappa_err": e}
                for n, k, e in ((100, 9.0, 0.3), (400, 10.0, 0.4), (1600, 10.5, 0.4))])
    fs = V.finite_size(t, "kappa")
    assert list(fs["N"]) == [100, 400, 1600]
    assert fs["ratio_to_N1600"].to_numpy() == pytest.approx([9.0 / 10.5, 10.0 / 10.5, 1.0])
    assert fs["pull_vs_ref"].iloc[0] == pytest.approx((9.0 - 10.5) / 0.5)
    assert np.isnan(fs["pull_vs_ref"].iloc[2])
    assert V.finite_size(t, "kappa", reference_N=400)["ratio_to_N400"].iloc[1] == pytest.approx(1.0)


def test_restitution_ratio_to_the_most_elastic_run():
    t = _table([{"nu": 0.87, "N": 300, "r": r, "I_haff": v, "I_haff_err": 0.1}
                for r, v in ((0.99999, 5.0), (0.9999, 4.8), (0.999, 4.0))])
    rr = V.restitution(t, "I_haff")
    assert list(rr["r"]) == sorted(rr["r"])
    assert rr.set_index("r")["ratio_to_r_max"].to_dict() == pytest.approx({0.999: 0.8, 0.9999: 0.96, 0.99999: 1.0})
    assert rr.set_index("r")["pull_vs_r_max"][0.999] == pytest.approx(-1.0 / np.hypot(0.1, 0.1))


def test_dense_coefficient_fit_recovers_the_papers_coefficients_from_eq5_itself():
    nu = np.array([0.70, 0.74, 0.78, 0.82, 0.85, 0.87, 0.88, 0.89, 0.895, 0.90])
    k = closures.kappa(nu)
    t = _table([{"nu": n, "kappa": kk, "kappa_err": 1e-3 * kk} for n, kk in zip(nu, k)])
    fit = V.dense_coefficient_fit(t).set_index("paper")
    assert fit.loc[1.5, "value"].to_numpy() == pytest.approx(1.5, rel=1e-6)  # A, and the free c1
    assert fit.loc[3.0, "value"] == pytest.approx(3.0, rel=1e-5)
    assert fit.loc[4.5, "value"] == pytest.approx(4.5, rel=1e-5)
    assert np.abs(fit["pull_paper"]).max() < 1e-3


def _replicas(ratio, n, claimed=0.1):
    """n replicas whose sample standard deviation is exactly ``ratio`` times their claimed error."""
    z = np.linspace(-1.0, 1.0, n)
    z = (z - z.mean()) / z.std(ddof=1)
    return pd.DataFrame({"Z": 5.0 + ratio * claimed * z, "Z_err": np.full(n, claimed),
                         "collisions": 1.0, "cpu_seconds": 1.0})


@pytest.mark.parametrize("ratio, n, band_min_n, met", [
    (1.0, 8, 8, True),     # right errors
    (1.45, 8, 8, False),   # inside the chi2 interval of 8 replicas, outside the 0.7-1.4 band: missed
    (1.45, 8, 9, True),    # the same with too few replicas for the band: the chi2 interval alone
    (0.3, 8, 8, False),    # errors claimed three times too large: outside the chi2 interval
])
def test_replica_check_applies_the_band_only_from_enough_replicas(ratio, n, band_min_n, met):
    lo, hi = V.chi2_ratio_interval(n)
    row = V.replica_check("eos", _replicas(ratio, n), band=(0.7, 1.4), band_min_n=band_min_n).iloc[0]
    assert row["ratio"] == pytest.approx(ratio)
    assert row["consistent"] == (lo <= ratio <= hi)
    assert row["met"] == met
    assert (row["ratio_lo95"], row["ratio_hi95"]) == pytest.approx((lo, hi))


def test_replica_check_needs_two_finite_replicas():
    vals = _replicas(1.0, 3)
    vals.loc[1:, "Z"] = np.nan
    row = V.replica_check("eos", vals, band=(0.7, 1.4), band_min_n=2).iloc[0]
    assert row["n"] == 1 and not row["met"] and np.isnan(row["ratio"])
