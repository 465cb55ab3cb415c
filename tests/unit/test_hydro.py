"""The static Leidenfrost solver: paper cases, conservation, limits, refinement, failures.

Residual checks use the public closures (granular.closures), not the solver's kernel, and
plain trapezoid quadrature on the returned node profiles.
"""
import math
import os

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from granular import closures as C
from granular import hydro as L
from granular.hydro.collocation import collocation_residual_numpy

PAPER = {"fig5": (289.3066, 0.6793, 0.5543), "fig7": (360.0, 0.1414, 0.433)}


@pytest.fixture(scope="module", params=sorted(PAPER))
def paper(request):
    # solve time is a benchmark (scripts/solver_convergence.py), never a test: a shared
    # or slow machine would make a wall-clock bound fail by chance
    return L.solve_leidenfrost(*PAPER[request.param])


def _trapz(yv, x):
    return float(np.sum(0.5 * (yv[1:] + yv[:-1]) * np.diff(x)))


def _cumtrapz(yv, x):
    return np.concatenate([[0.0], np.cumsum(0.5 * (yv[1:] + yv[:-1]) * np.diff(x))])


def _cumsimpson(sol, values):
    """Cumulative integral over y (at the nodes) of values(profile) by Simpson's rule on
    every node interval, midpoints from sol.at (independent of the solver's coordinate)."""
    ym = 0.5 * (sol.y[1:] + sol.y[:-1])
    node = values(dict(y=sol.y, n=sol.n, nu=sol.nu, T=sol.T, q=sol.q))
    mid = values(sol.at(ym))
    return np.concatenate([[0.0], np.cumsum(np.diff(sol.y) / 6.0 * (node[:-1] + 4.0 * mid + node[1:]))])


# ---------------------------------------------------------------- the paper's cases
def test_paper_case_converges(paper):
    assert paper.converged, paper.message
    assert paper.residual <= 10 * paper.tol
    assert paper.error_estimate < 1e-5


def test_paper_case_is_the_stiff_levitating_cluster(paper):
    # T falls by about five orders of magnitude, the cluster nearly reaches close packing,
    # and a near vacuum separates its top from the lid
    assert 1e-7 < paper.T_min < 1e-4
    assert paper.gap_min < 5e-3
    assert paper.y_nu_max < paper.y_cluster_top < 1.0
    assert paper.log_P_lid < math.log(paper.F * paper.f) - 100.0
    top = paper.y > paper.y_cluster_top + 0.01
    assert np.all(paper.nu[top] < 1e-10)


def test_boundary_conditions(paper):
    assert paper.y[0] == 0.0 and paper.y[-1] == pytest.approx(1.0, abs=1e-14)
    assert paper.T[0] == pytest.approx(1.0, abs=1e-14)
    assert abs(paper.q[-1]) < 1e-12 * paper.heat_flux_wall          # insulating lid
    assert np.all(np.diff(paper.y) > 0)


def test_mass_conservation(paper):
    assert _cumsimpson(paper, lambda d: d["n"])[-1] == pytest.approx(paper.f, rel=1e-8)
    assert _trapz(paper.n, paper.y) == pytest.approx(paper.f, rel=1e-4)   # 2nd order, coarse check
    assert paper.verification["mass"] < 1e-9


def test_residual_of_the_original_equations(paper):
    y, nu, T, P = paper.y, paper.nu, paper.T, paper.P
    # equation of state with the public closure, in units of n_c T_b
    assert np.allclose(P, nu / C.NU_C * T * C.Z(nu), rtol=1e-9)
    # hydrostatics dP/dy = -F n, integrated
    P_hyd = paper.P_wall - paper.F * _cumsimpson(paper, lambda d: d["n"])
    assert np.max(np.abs(P - P_hyd)) / paper.P_wall < 1e-8
    # heat equation, integrated from the insulating lid: q(y) = R int_y^1 I T^1.5
    mu_loss = _cumsimpson(paper, lambda d: paper.R * C.heat_loss_rescaled(d["nu"]) * d["T"] ** 1.5)
    assert np.max(np.abs(paper.q - (mu_loss[-1] - mu_loss))) / paper.heat_flux_wall < 1e-8
    # flux law q = -kappa T^1/2 dT/dy, integrated: ln T(y) = -int q / (kappa T^1.5) dy
    grad = _cumsimpson(paper, lambda d: d["q"] / (C.kappa(np.minimum(d["nu"], C.NU_C * (1 - 1e-15)))
                                                  * d["T"] ** 1.5))
    assert np.max(np.abs(np.log(T) + grad)) < 1e-7
    v = paper.verification
    assert max(v["hydrostatics"], v["heat"], v["mass"]) < 1e-8


def test_profiles_between_nodes(paper):
    yq = np.linspace(0.0, 1.0, 501)
    pr = paper.at(yq)
    assert np.allclose(np.interp(yq, paper.y, paper.log_T), pr["log_T"], atol=1e-3)
    assert _trapz(pr["n"], yq) == pytest.approx(paper.f, rel=2e-2)    # coarse grid over the sharp top


# ---------------------------------------------------------------- limits and refinement
def _hydrostatic_reference(F, f):
    """Independent R = 0 profile: dP/dy = -F n(P) at T = 1 by ODE integration, P(1) by Brent."""
    def n_of_P(P):
        return C.nu_from_pressure(np.asarray(P) * C.N_C) / C.NU_C

    def shoot(lp_lid):
        sol = solve_ivp(lambda y, u: [-F * n_of_P(u[0]), -n_of_P(u[0])], (1.0, 0.0), [math.exp(lp_lid), 0.0],
                        rtol=1e-12, atol=1e-14, dense_output=True, method="DOP853")
        return sol

    lp = brentq(lambda a: shoot(a).y[1, -1] - f, -20.0, 5.0, xtol=1e-14)
    return shoot(lp)


@pytest.mark.parametrize("R", [0.0, 1e-7])
def test_isothermal_limit(R):
    F, f = 0.8, 0.4
    sol = L.solve_leidenfrost(R, F, f)
    ref = _hydrostatic_reference(F, f)
    P_ref = ref.sol(sol.y)[0]
    n_ref = C.nu_from_pressure(P_ref * C.N_C) / C.NU_C
    assert np.max(np.abs(sol.n - n_ref)) < 1e-7 + 10 * R
    assert np.max(np.abs(sol.T - 1.0)) < 1e-12 + 10 * R
    if R > 0:
        assert 0 < np.max(1.0 - sol.T) < 10 * R                      # first order in R


def test_isothermal_limit_of_a_strongly_stratified_column():
    """F = 100: the lid pressure is exp(-52) of the wall's and the isothermal start is built in
    logarithms; the solution against an ODE integration of ln P from the lid down (RK, adaptive)."""
    F, f = 100.0, 0.4
    sol = L.solve_leidenfrost(0.0, F, f)

    def n_of_P(P):
        return C.nu_from_pressure(np.asarray(P) * C.N_C) / C.NU_C

    def shoot(lp_lid):  # (ln P, mass above) from the lid down: d ln P/dy = -F n / P
        return solve_ivp(lambda y, u: [-F * n_of_P(math.exp(u[0])) / math.exp(u[0]), -n_of_P(math.exp(u[0]))],
                         (1.0, 0.0), [lp_lid, 0.0], rtol=1e-10, atol=1e-12, dense_output=True, method="DOP853")

    lp = brentq(lambda a: shoot(a).y[1, -1] - f, sol.log_P_lid - 1.0, sol.log_P_lid + 1.0, xtol=1e-11)
    log_P_ref = shoot(lp).sol(sol.y)[0]
    n_ref = n_of_P(np.exp(log_P_ref))
    assert sol.log_P_lid < -50 and abs(lp - sol.log_P_lid) < 1e-8
    assert np.max(np.abs(sol.n - n_ref)) < 1e-8 and np.max(np.abs(sol.log_P - log_P_ref)) < 1e-8


@pytest.mark.parametrize("F", [1000.0, 1e5])
def test_isothermal_start_far_beyond_levitation(F):
    """P_lid below the double-precision range (ln P_lid ~ -F): the start exists and the solve converges."""
    iso = L.isothermal_profile(F, 0.4)
    assert iso["y"][-1] == 1.0 and np.all(np.diff(iso["y"]) > 0) and iso["mu"][-1] == pytest.approx(0.4, rel=1e-12)
    if F == 1000.0:
        sol = L.solve_leidenfrost(20.0, F, 0.4)
        assert sol.converged and sol.log_P_lid < -700 and sol.verification["mass"] < 1e-8


def test_uniform_state_without_gravity_and_losses():
    sol = L.solve_leidenfrost(0.0, 0.0, 0.6)
    assert np.allclose(sol.nu, 0.6 * C.NU_C, rtol=1e-12)
    assert np.allclose(sol.T, 1.0, rtol=1e-12)


def test_convergence_under_refinement():
    R, F, f = PAPER["fig5"]
    ref = L.solve_leidenfrost(R, F, f, tol=1e-8)
    errs = [L.profile_difference(L.solve_leidenfrost(R, F, f, tol=t), ref)["error"] for t in (1e-4, 1e-6)]
    assert errs[1] < errs[0] / 20
    assert errs[1] < 1e-6


def test_error_estimate_bounds_the_error():
    R, F, f = PAPER["fig7"]
    ref = L.solve_leidenfrost(R, F, f, tol=1e-8)
    sol = L.solve_leidenfrost(R, F, f, tol=1e-5)
    err = L.profile_difference(sol, ref)
    assert err["log_T"] <= sol.error_components["theta"] * 1.5 + 1e-12


def test_extreme_corner_converges():
    sol = L.solve_leidenfrost(1e4, 1e-3, 0.01)
    assert sol.converged and sol.verification["mass"] < 1e-8


# ---------------------------------------------------------------- failures are loud
@pytest.mark.parametrize("R,F,f,name", [(1.0, 1.0, 0.0, "f"), (1.0, 1.0, -0.2, "f"), (1.0, 1.0, 1.0, "f"),
                                        (1.0, 1.0, 1.5, "f"), (-1.0, 1.0, 0.5, "R"), (1.0, -0.1, 0.5, "F"),
                                        (float("nan"), 1.0, 0.5, "R"), (1.0, float("nan"), 0.5, "F"),
                                        (1.0, 1.0, float("nan"), "f"), (float("inf"), 1.0, 0.5, "R"),
                                        ("x", 1.0, 0.5, "R")])
def test_bad_input_names_the_parameter(R, F, f, name, monkeypatch):
    def no_work(*args, **kwargs):
        raise AssertionError("the solver started working on bad input")

    monkeypatch.setattr(L, "continuation_in_R", no_work)               # before any work
    with pytest.raises(L.LeidenfrostError, match=rf"parameter {name}\b"):
        L.solve_leidenfrost(R, F, f)


def test_non_convergence_is_reported_not_hidden():
    R, F, f = PAPER["fig5"]
    with pytest.raises(L.LeidenfrostConvergenceError, match="time limit") as exc:
        L.solve_leidenfrost(R, F, f, time_limit=0.0)
    assert exc.value.solution.converged is False
    sol = L.solve_leidenfrost(R, F, f, n_max=50, raise_on_failure=False)
    assert not sol.converged and "mesh error" in sol.message
    assert sol.y is None
    with pytest.raises(RuntimeError):
        sol.at([0.5])
    with pytest.raises(L.LeidenfrostConvergenceError):
        sol.raise_if_failed()


# ---------------------------------------------------------------- MD comparison and the CLI
def _fake_md_run(path, with_params=True, **over):
    import xarray as xr
    H, r, g, T_b, nu = 156.25, 0.98815, 1.0, 230.0, 0.5543 * C.NU_C
    attrs = dict(scene="leidenfrost", r=r, g=g, Ly=H, Lx=100.0, nu=nu, N=10000, seed=1, tc=0.0)
    data = {"T_b": T_b, "T_b_err": 1.0}
    if with_params:
        data.update(R=(1 - r) * H**2, F=g * H / T_b, f=nu / C.NU_C)
    data.update(over)
    xr.Dataset({k: ((), v) for k, v in data.items()}, attrs=attrs).to_netcdf(path)
    return (1 - r) * H**2, g * H / T_b, nu / C.NU_C


def test_params_from_md_run(tmp_path):
    p = tmp_path / "run.nc"
    R, F, f = _fake_md_run(p)
    got = L.params_from_md_run(str(p))
    assert got["R"] == pytest.approx(R) and got["F"] == pytest.approx(F) and got["f"] == pytest.approx(f)
    assert got["T_b"] == 230.0
    q = tmp_path / "run2.nc"
    _fake_md_run(q, with_params=False)                                # derived from the attributes
    assert L.params_from_md_run(str(q))["F"] == pytest.approx(F, rel=1e-12)
    w = tmp_path / "run3.nc"
    _fake_md_run(w, F=0.5)                                            # inconsistent with g H / T_b
    with pytest.raises(ValueError, match="F"):
        L.params_from_md_run(str(w))


def test_cli(tmp_path):
    import importlib.util
    import xarray as xr
    spec = importlib.util.spec_from_file_location(
        "solve_leidenfrost_cli", os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "solve_leidenfrost.py"))
    cli = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cli)
    out = tmp_path / "prof.nc"
    assert cli.main(["--R", "2.0", "--F", "0.5", "--f", "0.3", "--out", str(out)]) == 0
    with xr.open_dataset(out) as ds:
        assert ds.attrs["converged"] == 1 and ds.attrs["R"] == 2.0
        assert ds["T"].attrs["units"] == "T_b" and "package_version" in ds.attrs
        assert ds["n"].sizes["node"] == ds["y"].sizes["node"]
        assert float(ds["T"][0]) == pytest.approx(1.0)
    run = tmp_path / "run.nc"
    _fake_md_run(run)
    out2 = tmp_path / "hydro.nc"
    assert cli.main(["--from-run", str(run), "--R", "2.0", "--out", str(out2)]) == 0
    with xr.open_dataset(out2) as ds:
        assert ds.attrs["F"] == pytest.approx(156.25 / 230.0) and ds.attrs["R"] == 2.0
    out3 = tmp_path / "hydro100.nc"  # F far beyond levitation: a solution (the start used to divide by 0)
    assert cli.main(["--from-run", str(run), "--F", "100", "--out", str(out3)]) == 0
    assert cli.main(["--R", "1", "--F", "1", "--f", "1.2", "--out", str(tmp_path / "bad.nc")]) == 2
    assert not (tmp_path / "bad.nc").exists()
    assert not [p for p in os.listdir(tmp_path) if ".tmp" in p]


def test_fused_collocation_kernel_matches_numpy_reference():
    sol = L.solve_leidenfrost(*PAPER["fig7"], tol=1e-4, estimate_error=False)
    prob, x, Z, p = sol._state
    r1, b1 = L.collocation_residual(prob, x, Z, p, with_jacobian=True)
    r2, b2 = collocation_residual_numpy(prob, x, Z, p)
    assert np.allclose(r1, r2, rtol=0, atol=1e-14)
    for a, b in zip(b1, b2):
        assert np.allclose(a, b, rtol=1e-12, atol=1e-12 * np.max(np.abs(b)))


def test_md_run_with_nan_parameter_is_rejected(tmp_path):
    p = tmp_path / "run.nc"
    _fake_md_run(p, T_b=float("nan"), F=float("nan"))
    with pytest.raises(ValueError, match="parameter F"):
        L.params_from_md_run(str(p))


def test_point_next_to_the_levitation_threshold_converges():
    """(R, F, f) = (100, 0.24, 0.433) lies just below the levitation threshold (F = 0.255), where
    the continuation at its default mesh tolerance stalls: the driver retries coarser and the
    answer still satisfies the equations and conserves mass."""
    sol = L.solve_leidenfrost(100.0, 0.24, 0.433, tol=1e-6, estimate_error=False)
    assert sol.converged
    assert _trapz(sol.n, sol.y) == pytest.approx(0.433, rel=1e-4)
    assert sol.verification["mass"] < 1e-9
    assert 0.77 < sol.nu_max < 0.81   # between its neighbours' 0.784 (F = 0.23) and 0.769 (0.25)
