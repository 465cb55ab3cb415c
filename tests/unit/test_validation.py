"""Unit tests of the validation report's checks (granular.analysis.validation) and of the numbers and
verdicts its sections quote (granular.analysis.validation_summary), on synthetic runs and tables whose
answer is known: the references, the deviations and pulls, the finite-size and restitution ratios,
the dense-coefficient fit, the replica check's band and each section's statistics."""
import numpy as np
import pandas as pd
import pytest
import xarray as xr

from granular import closures
from granular.analysis import validation as V, validation_summary as S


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


# ---------------------------------------------------------------- the report's numbers (validation_summary)

def test_in_band_includes_the_edges_to_the_decimal_slack_and_can_open_the_upper_one():
    nu = pd.Series([0.6999999999999, 0.70, 0.72, 0.75, 0.7500000000001, 0.76])
    assert list(S.in_band(nu, (0.70, 0.75))) == [True, True, True, True, True, False]
    assert list(S.in_band(nu, (0.70, 0.75), upper_open=True)) == [True, True, True, False, False, False]


def _eos_rows():
    rows = [dict(nu=nu, N=400, dev_ahy=d, pull_ahy=p, dev_liu=l, dev_eq12=q, Z_blocking_plateau=b)
            for nu, d, p, l, q, b in ((0.70, 0.05, 9.0, 0.04, 0.01, 1), (0.75, 0.001, 0.5, 0.006, -0.02, 1),
                                      (0.80, -0.003, -0.8, -0.0025, 0.03, 0), (0.85, 0.0005, 2.0, 0.0004, 0.05, 1))]
    rows.append(dict(nu=0.85, N=100, dev_ahy=0.5, pull_ahy=50.0, dev_liu=0.5, dev_eq12=0.5, Z_blocking_plateau=-1))
    return _table(rows)


def test_eos_summary_counts_the_points_held_to_ahy_by_deviation_or_error_bar():
    s = S.eos_summary(_eos_rows(), 400, (0.75, 0.905), 0.002, (0.70, 0.75), 0.78)
    assert len(s["table"]) == 4  # the other N is not the sweep's
    # 0.75 within 0.2%, 0.80 by its pull (-0.8), 0.85 by its deviation: 3 of 3; 0.70 is below the band
    assert (s["within"], s["points"], s["met"]) == (3, 3, True)
    assert s["dev_ahy"] == (-0.003, 0.001) and s["pull_ahy"] == (-0.8, 2.0) and s["dev_eq12"] == (-0.02, 0.05)
    assert list(s["liu_apart"]["nu"]) == [0.75] and list(s["melting"]["nu"]) == [0.70]
    assert s["blocking"] == (3, 4)
    t = _eos_rows()
    t.loc[2, "pull_ahy"] = -1.5  # -0.3% and 1.5 sigma off: missed
    assert not S.eos_summary(t, 400, (0.75, 0.905), 0.002, (0.70, 0.75), 0.78)["met"]
    assert S.eos_summary(t.drop(columns="Z_blocking_plateau"), 400, (0.75, 0.905), 0.002, (0.70, 0.75), 0.78)["blocking"] is None


def test_largest_box_walls_and_ecmc_summaries():
    eos = _table([dict(nu=0.8, N=n, dev_ref=d, Z_err=0.01, Z_ref=5.0) for n, d in ((400, 0.01), (1600, 0.001))])
    big = S.largest_box(eos, 0.002)
    assert big["N"] == 1600 and big["met"] and big["rows"]["rel_err"].iloc[0] == pytest.approx(0.002)
    assert not S.largest_box(eos.assign(dev_ref=-0.003), 0.002)["met"]
    assert S.walls_summary(pd.DataFrame({"virial_wall_pull": [1.0, -2.9]}), 3)["met"]
    assert not S.walls_summary(pd.DataFrame({"virial_wall_pull": [1.0, -3.1]}), 3)["met"]
    t = pd.DataFrame({"nu": [0.7, 0.8, 0.9], "Z_md": [np.nan, 5.0, 9.0], "agree": [False, True, True],
                      "reference": ["", "AHY solid branch", np.nan]})
    s = S.ecmc_summary(t)
    assert list(s["both"]["nu"]) == [0.8, 0.9] and s["met"] and list(s["references"]["nu"]) == [0.8]
    assert S.ecmc_summary(t.assign(agree=[True, True, False]))["met"] is False
    assert S.ecmc_summary(t.drop(columns="Z_md"))["met"] is None


def test_eos_finite_size_keeps_the_area_fractions_run_at_other_sizes():
    eos = _table([dict(nu=nu, N=n, seed=1, Z=z, Z_err=0.01, dev_ref=0.0, dev_eq12=0.0)
                  for nu, n, z in ((0.8, 400, 5.0), (0.8, 1600, 5.1), (0.85, 400, 7.0))])
    fs = S.eos_finite_size(eos, 400)
    assert list(fs["nu"]) == [0.8, 0.8] and fs["ratio_to_N1600"].iloc[0] == pytest.approx(5.0 / 5.1)


def test_cooling_summary_holds_the_band_to_eq4_and_the_two_estimates_to_each_other():
    rows = [dict(nu=nu, r=0.99999, dev_haff=d, haff_minus_direct_rel=h, I_haff=10.0, I_haff_err=0.1,
                 fluct_max_ratio=f) for nu, d, h, f in ((0.70, 0.2, 0.5, 1.1), (0.75, -0.02, 0.002, 1.0),
                                                        (0.88, 0.01, -0.004, 1.2))]
    rows.append(dict(nu=0.75, r=0.9, dev_haff=0.5, haff_minus_direct_rel=0.5, I_haff=1.0, I_haff_err=0.1,
                     fluct_max_ratio=9.0))  # another r: not the sweep's
    s = S.cooling_summary(_table(rows), 0.99999, (0.72, 0.90), 0.03, 3, 1.25)
    assert s["haff_met"] and s["dev_haff"] == (-0.02, 0.01)
    assert s["agree_met"] and s["haff_minus_direct_max"] == pytest.approx(0.004) and s["haff_rel_err_median"] == 0.01
    assert s["fluct"] == {"met": True, "ratio": (1.0, 1.2)}
    s = S.cooling_summary(_table(rows), 0.99999, (0.72, 0.90), 0.015, 0.3, 1.15)
    assert not s["haff_met"] and not s["agree_met"] and not s["fluct"]["met"]
    assert S.cooling_summary(_table(rows).drop(columns="fluct_max_ratio"), 0.99999, (0.72, 0.90), 0.03, 3, 1.25)["fluct"] is None


def _conduction_rows(local=(1.02, 0.98, 1.01), pulls=(0.5, -0.5, 0.2)):
    rows = [dict(nu=0.70 + 0.05 * i, N=300, r=0.99999, seed=1, kappa_top=2.0 + 0.1 * i, kappa_bottom=2.0,
                 kappa_asymmetry_local=a, wall_pull_local=p, wall_pull=p - 1, density_contrast=0.005 * (i + 1),
                 nu_fit_bottom=0.71 + 0.05 * i, nu_fit_top=0.70 + 0.05 * i, energy_balance=1.0 + 0.01 * i,
                 dev_eq5=-0.1 * i, T_jump_bottom_rel=0.02, T_jump_top_rel=0.03, kappa=2.0, kappa_err=0.1,
                 kappa_eq5=float(closures.kappa(0.70 + 0.05 * i)))
            for i, (a, p) in enumerate(zip(local, pulls))]
    rows.append({**rows[0], "N": 600, "kappa_asymmetry_local": 5.0, "wall_pull_local": 40.0})  # another N
    return _table(rows)


def test_conduction_summary_tests_the_walls_against_each_other_by_their_mean_and_chi2():
    from scipy.stats import chi2

    s = S.conduction_summary(_conduction_rows(), 300, 0.99999, 3, 0.02, 2, 0.01)
    assert s["runs"] == 3 and s["points"] == 3 and s["points_met"] and s["nu"] == (0.70, pytest.approx(0.80))
    mean, err = s["asymmetry_local"]
    assert mean == pytest.approx(np.mean([1.02, 0.98, 1.01]))
    assert err == pytest.approx(np.std([1.02, 0.98, 1.01], ddof=1) / np.sqrt(3))
    assert s["pulls_chi2"] == pytest.approx(0.54) and s["pulls_p"] == pytest.approx(chi2.sf(0.54, 3))
    assert s["walls_met"] and s["contrast_met"] and s["contrast_max"] == pytest.approx(0.015)
    assert s["asymmetry"][0] == pytest.approx(np.mean([1.0, 1.05, 1.1]))
    assert s["hot_denser_by"] == (pytest.approx(0.01), pytest.approx(0.01)) and s["dev_eq5_mean"] == pytest.approx(-0.1)
    # walls apart by far more than their errors, or pulls too many for chi2: missed
    assert not S.conduction_summary(_conduction_rows(local=(1.2, 1.21, 1.19)), 300, 0.99999, 3, 0.02, 2, 0.01)["walls_met"]
    assert not S.conduction_summary(_conduction_rows(pulls=(4.0, -4.0, 3.0)), 300, 0.99999, 3, 0.02, 2, 0.01)["walls_met"]
    assert not S.conduction_summary(_conduction_rows(), 300, 0.99999, 10, 0.01, 2, 0.01)["points_met"]


def test_dense_coefficient_fits_at_the_sweeps_size_and_the_prefactor_at_bigger_ones():
    nu = np.array([0.70, 0.74, 0.78, 0.82, 0.85, 0.87, 0.88, 0.89, 0.895, 0.90])
    k = closures.kappa(nu)
    rows = [{"nu": n, "N": 300, "r": 0.99999, "kappa": kk, "kappa_err": 1e-3 * kk} for n, kk in zip(nu, k)]
    rows += [{"nu": n, "N": 1200, "r": 0.99999, "kappa": 1.1 * kk, "kappa_err": 1e-3 * kk} for n, kk in zip(nu[-2:], k[-2:])]
    rows += [{"nu": 0.9, "N": 4800, "r": 0.99999, "kappa": k[-1], "kappa_err": 1e-3}]  # one point: no fit
    fit = S.dense_coefficient_fits(_table(rows), 300, 0.99999)
    assert list(fit["N"]) == [300] * 4 + [1200]
    assert fit["value"].iloc[0] == pytest.approx(1.5, rel=1e-6) and fit["value"].iloc[4] > 1.5


def test_fit_window_summary_averages_each_variant_over_the_sweeps_runs():
    sens = pd.DataFrame({"nu": [0.8, 0.8, 0.85, 0.85, 0.9], "seed": [1, 1, 1, 1, 7], "window": [0.2, 0.3, 0.2, 0.3, 0.2],
                         "skip": 1.0, "ratio_bottom": [1.0, 1.1, 1.2, 1.3, 9.0], "ratio_top": [0.9, 1.0, 0.7, 1.0, 9.0]})
    rows, summ = S.fit_window_summary(sens, pd.DataFrame({"nu": [0.8, 0.85], "seed": [1, 1]}))
    assert len(rows) == 4  # the (0.9, seed 7) run is not the sweep's
    assert list(summ.columns) == ["window", "skip", "ratio_bottom_mean", "ratio_bottom_min", "ratio_bottom_max",
                                  "ratio_top_mean", "ratio_top_min", "ratio_top_max"]
    first = summ.iloc[0]
    assert (first["window"], first["ratio_bottom_mean"], first["ratio_top_min"]) == (0.2, pytest.approx(1.1), 0.7)


def _linear_conduction_run(r, slope=-0.08, q=0.5, H=40.0, nu_bulk=0.8):
    """An elastic-limit conduction run with a straight T^1.5 profile: kappa = q / ((2/3) |slope|) everywhere."""
    y = np.arange(0.5, H, 1.0)
    T15 = 5.0 + slope * y
    return xr.Dataset({"T15": ("y", T15), "T15_err": ("y", np.full_like(y, 0.01)), "n": ("y", np.full_like(y, 1.0)),
                       "nu_bulk": ((), nu_bulk), "heat_flux_bottom": ((), q), "heat_flux_top": ((), -q)},
                      coords={"y": y}, attrs={"nu": nu_bulk, "N": 300, "seed": 1, "Ly": H, "r": r})


def test_local_profiles_of_a_straight_profile_give_one_kappa_at_every_height():
    prof = S.local_profiles([_linear_conduction_run(1.0), _linear_conduction_run(0.9)], 1.0, 0.15, 7, 2.0)
    assert len(prof) == 7  # the run at another r is left out
    assert prof["kappa"].to_numpy() == pytest.approx(0.5 / (2 / 3 * 0.08), rel=1e-9)
    assert prof["y_over_H"].iloc[0] == pytest.approx((2.0 + 0.075 * 40) / 40)  # skip + half a window
    assert prof["kappa_over_eq5"].to_numpy() == pytest.approx(prof["kappa"] / float(closures.kappa(0.8)))


def test_local_profile_by_height_averages_each_window_over_the_runs():
    prof = pd.DataFrame({"nu": [0.8] * 4 + [0.85] * 2, "N": [300] * 6, "seed": [1, 1, 2, 2, 1, 1],
                         "y_over_H": [0.1, 0.9, 0.1, 0.9, 0.1, 0.9], "kappa_over_eq5": [1.0, 2.0, 1.2, 2.2, 1.4, 2.4]})
    pos = S.local_profile_by_height(prof)
    assert list(pos["position"]) == [0, 1] and list(pos["kappa_over_eq5_count"]) == [3, 3]
    assert pos["kappa_over_eq5_mean"].to_numpy() == pytest.approx([1.2, 2.2])
    assert pos["kappa_over_eq5_stderr"].iloc[0] == pytest.approx(0.2 / np.sqrt(3))


def test_kappa_finite_size_and_its_summary():
    cond = _table([dict(nu=nu, N=n, r=0.99999, kappa=k, kappa_err=0.1, kappa_eq5=10.0, dev_eq5=k / 10 - 1,
                        density_contrast=0.01, H=h) for nu, n, k, h in ((0.87, 300, 9.0, 17), (0.87, 600, 9.5, 24),
                                                                       (0.80, 300, 5.0, 17))])
    fs = S.kappa_finite_size(cond, 300, 0.99999)
    assert list(fs["N"]) == [300, 600] and set(fs["nu"]) == {0.87}
    s = S.kappa_finite_size_summary(fs, 300)
    assert s["N_max"] == 600 and s["ratios"]["ratio"].iloc[0] == pytest.approx(9.0 / 9.5)
    assert s["largest"]["dev_eq5"].iloc[0] == pytest.approx(-0.05) and s["largest"]["rel_err"].iloc[0] == pytest.approx(0.01)


def test_restitution_checks_take_each_studys_point_from_its_runs():
    cond = _table([dict(nu=0.87, N=300, r=r, seed=s, kappa=k, kappa_err=0.1)
                   for r, s, k in ((0.99999, 1, 10.0), (0.9999, 1, 9.0), (0.99999, 2, 99.0))])
    at = lambda nu, seed, r: xr.Dataset(attrs={"nu": nu, "seed": seed, "r": r})  # noqa: E731
    sweep = [_cooling_run(0.88, 200, 0.99999, [0.1]), _cooling_run(0.75, 200, 0.99999, [0.1])]
    other_r = [_cooling_run(0.88, 200, 0.999, [0.1], scale=0.9)]
    rr, ir = S.restitution_checks(cond, 300, [at(0.87, 1, 0.9999)], sweep, other_r)
    assert list(rr["r"]) == [0.9999, 0.99999] and rr["ratio_to_r_max"].iloc[0] == pytest.approx(0.9)
    assert list(ir["nu"]) == [0.88, 0.88] and ir["ratio_to_r_max"].iloc[0] == pytest.approx(0.9)


def test_helfand_summary_and_the_walls_replicas():
    pts = pd.DataFrame({"dev_eq5": [-0.1, 0.05], "pull_eq5": [-2.0, 1.0]})
    s = S.helfand_summary(pts, {"points": 2, "ratio_rms": 1.3, "expected_spread": 0.2}, 3, 3)
    assert s["pull_met"] and s["spread_met"] and s["dev_eq5"] == (-0.1, 0.05)
    s = S.helfand_summary(pts.assign(pull_eq5=[-3.5, 1.0]), {"points": 2, "ratio_rms": 1.7, "expected_spread": 0.2}, 3, 3)
    assert not s["pull_met"] and not s["spread_met"]
    none = S.helfand_summary(pts.iloc[:0], {"points": 0, "ratio_rms": np.nan, "expected_spread": np.nan}, 3, 3)
    assert none == {"pull_met": False, "dev_eq5": None, "pull_eq5": None, "spread_met": False}
    walls = pd.DataFrame({"nu": [0.87, 0.87, 0.8], "N": [300, 300, 300], "kappa": [10.0, 10.4, 5.0],
                          "kappa_err": [0.2, 0.2, 0.1]})
    rows = S.wall_replicas(walls)
    assert len(rows) == 1 and (rows[0]["nu"], rows[0]["N"], rows[0]["n"]) == (0.87, 300, 2)
    assert rows[0]["ratio"] == pytest.approx(np.std([10.0, 10.4], ddof=1) / 0.2)


def test_leidenfrost_F_is_the_inverse_variance_mean_of_the_cases_runs():
    lt = pd.DataFrame({"case": ["fig7", "fig7", "fig7", "fig5"], "tc": [0.0, 0.0, 1e-3, 0.0], "N": [300, 300, 300, 300],
                       "F": [0.14, 0.15, 9.0, 0.7], "F_err": [0.01, 0.02, 0.01, 0.01]})
    F = S.leidenfrost_F(lt, "fig7", 300, 0.1414, 0.05)
    w = np.array([1 / 0.01 ** 2, 1 / 0.02 ** 2])
    assert F["runs"] == 2 and F["F"] == pytest.approx((w * [0.14, 0.15]).sum() / w.sum())
    assert F["F_err"] == pytest.approx(w.sum() ** -0.5) and F["met"] and F["dev"] == pytest.approx(F["F"] / 0.1414 - 1)
    assert not S.leidenfrost_F(lt, "fig7", 300, 0.1414, 0.001)["met"]
    assert S.leidenfrost_F(lt, "fig7", 600, 0.1414, 0.05) is None
