"""Closures of the paper (Eqs. 1, 2, 4, 5, A1-A3): limits, divergences, inversion, kernel."""
import math

import numpy as np
import pytest

from granular import closures as C

NU_C = math.pi / (2.0 * math.sqrt(3.0))
SQ38 = math.sqrt(3.0 / 8.0)


def test_close_packing_constant():
    assert C.NU_C == pytest.approx(0.9068996821171089, rel=1e-15)
    assert C.NU_C == pytest.approx(NU_C, rel=1e-15)


# ---------------------------------------------------------------- dilute limits
def test_dilute_pressure_is_ideal_gas_plus_second_virial():
    nu = np.array([1e-9, 1e-7])
    # Z = 1 + 2 nu g(0) + O(nu^2), g(0) = 1: the 2D hard-disk second virial coefficient
    assert np.allclose((C.Z(nu) - 1.0) / (2.0 * nu), 1.0, rtol=1e-6)
    assert C.pressure(1e-9, 2.0) == pytest.approx(4e-9 / math.pi * 2.0, rel=1e-8)


def test_dilute_heat_loss_and_conductivity():
    nu = 1e-8
    assert C.heat_loss_rescaled(nu) / nu**2 == pytest.approx(32.0 / math.pi**1.5, rel=1e-7)
    # the standard dilute conductivity kappa = 2 T^1/2 / (sqrt(pi) d), also at nu = 0 exactly
    for k in (C.kappa_enskog, C.kappa):
        assert k(0.0) == pytest.approx(2.0 / math.sqrt(math.pi), rel=1e-14)
        assert k(nu) == pytest.approx(2.0 / math.sqrt(math.pi), rel=1e-6)


def test_gzb_constants_from_the_dilute_limits():
    nu = 1e-8
    assert C.Z_gzb(nu) == pytest.approx(1.0, abs=1e-7)
    # A1-A2 with c_I from the demanded dilute limit reproduce Eq. (4) there
    assert C.heat_loss_gzb_rescaled(nu) / C.heat_loss_rescaled(nu) == pytest.approx(1.0, rel=1e-7)
    for alpha in (C.ALPHA_GZB, C.ALPHA_GZB_LATER):
        assert C.kappa_gzb(0.0, alpha) == pytest.approx(2.0 / math.sqrt(math.pi), rel=1e-14)
        assert C.kappa_gzb(nu, alpha) == pytest.approx(2.0 / math.sqrt(math.pi), rel=1e-6)
        # the printed c_kappa = sqrt(32/pi)/alpha^2 is the one the limit demands
        assert C.c_kappa_gzb(alpha) == pytest.approx(math.sqrt(32.0 / math.pi) / alpha**2, rel=1e-15)


def test_printed_c_I_violates_the_limit_it_is_derived_from():
    """The Appendix's c_I = (pi/8)^1/2 does not give the dilute Eq. (4); sqrt(pi/2) does."""
    assert C.C_I_GZB_PRINTED == pytest.approx(math.sqrt(math.pi / 8.0), rel=1e-15)
    assert C.C_I_GZB == pytest.approx(2.0 * C.C_I_GZB_PRINTED, rel=1e-15)
    nu = 1e-8
    n = 4.0 * nu / math.pi
    L = C.mean_free_path_gzb(nu)
    eq4 = 8.0 * n * nu / math.sqrt(math.pi)              # Eq. (4) over (1-r) T^1.5 at g_l = 1
    assert C.C_I_GZB * n / L / eq4 == pytest.approx(1.0, rel=1e-7)
    assert C.C_I_GZB_PRINTED * n / L / eq4 == pytest.approx(0.5, rel=1e-7)
    # and with the derived constant GZB is "off approximately by a factor of 2" at high density
    d = 1e-6
    ratio = C.heat_loss_gzb_rescaled(NU_C - d) / C.heat_loss_rescaled(NU_C - d)
    assert ratio == pytest.approx(NU_C * SQ38, rel=1e-4)
    assert 0.45 < ratio < 0.65


def test_mean_free_path_dilute():
    nu = 1e-8
    n = 4.0 * nu / math.pi
    assert C.mean_free_path_gzb(nu) * math.sqrt(8.0) * n == pytest.approx(1.0, rel=1e-7)


# ---------------------------------------------------------------- dense limits and divergences
@pytest.mark.parametrize("gap", [1e-5, 1e-7])
def test_dense_limits(gap):
    nu = NU_C - gap
    g = NU_C - nu                                          # the representable gap
    n = 4.0 * nu / math.pi
    # Luding's dense pressure P = n T 2 nu_c / (nu_c - nu)
    assert C.pressure(nu, 1.0) * g / (n * 2.0 * NU_C) == pytest.approx(1.0, rel=3 * gap)
    assert C.Z(nu) * g == pytest.approx(2.0 * NU_C, rel=3 * gap)
    assert C.heat_loss_rescaled(nu) * g == pytest.approx(32.0 / math.pi**1.5 * NU_C**2, rel=3 * gap)
    assert C.kappa(nu) * g == pytest.approx(4.5 * NU_C**2, rel=3 * gap)
    assert C.kappa_dense(nu) * g == pytest.approx(4.5 * NU_C**2, rel=3 * gap)
    assert C.Z_gzb(nu) * g == pytest.approx(2.0 * NU_C, rel=3 * gap)
    assert C.heat_loss_gzb_rescaled(nu) * g == pytest.approx(32.0 / math.pi**1.5 * NU_C**3 * SQ38,
                                                             rel=3 * gap)
    c_k = math.sqrt(32.0 / math.pi) / 1.15**2
    assert C.kappa_gzb(nu, 1.15) * g == pytest.approx(c_k * math.sqrt(8.0) * (4 * NU_C / math.pi)**2
                                                      * SQ38 * NU_C, rel=1e-4)


@pytest.mark.parametrize("func", [lambda nu: C.pressure(nu, 1.0), C.heat_loss_rescaled, C.kappa,
                                  C.Z_gzb, C.heat_loss_gzb_rescaled, lambda nu: C.kappa_gzb(nu, 0.6),
                                  C.Z_alder_hoover_young])
def test_divergence_exponent_is_minus_one(func):
    gaps = np.array([1e-8, 1e-7, 1e-6])
    vals = func(NU_C - gaps)
    slopes = np.diff(np.log(vals)) / np.diff(np.log(gaps))
    assert np.allclose(slopes, -1.0, atol=1e-5)


def test_eos_agrees_with_alder_hoover_young_on_the_solid_branch():
    """Independent hard-disk data (AHY 1968 fit) vs Eqs. 1-2: same divergence, within 1%."""
    nu = np.linspace(0.75, 0.905, 50)
    assert np.all(np.abs(C.Z(nu) / C.Z_alder_hoover_young(nu) - 1.0) < 0.01)
    # leading orders: Z - Z_AHY -> 2 - 1.90 = 0.1 at close packing (at a gap where the
    # logistic tail 1 - m(nu_c) = 8e-9 of the switch, times 2 nu_c / gap, is still negligible)
    assert C.Z(NU_C - 1e-4) - C.Z_alder_hoover_young(NU_C - 1e-4) == pytest.approx(0.1, abs=2e-3)


def test_liu_solid_branch_meets_ahy_at_high_density_and_engel_near_melting():
    """Two independent solid-branch fits agree where both rest on data (nu >= 0.78), share the
    free-volume limit Z a -> 2, and Liu's refit meets Engel et al.'s large-N pressure at the
    hexatic-solid boundary (0.72) where AHY's 1968 fit is 3% low."""
    nu = np.linspace(0.78, 0.905, 40)
    assert np.all(np.abs(C.Z_liu_solid(nu) / C.Z_alder_hoover_young(nu) - 1.0) < 1e-3)
    gap = NU_C / (NU_C - 1e-6) - 1.0
    assert C.Z_liu_solid(NU_C - 1e-6) * gap == pytest.approx(2.0, rel=1e-5)
    assert C.Z_liu_solid(0.72) / C.Z_engel(0.72) - 1.0 == pytest.approx(0.0, abs=0.005)
    assert C.Z_alder_hoover_young(0.72) / C.Z_engel(0.72) - 1.0 < -0.02


def test_gzb_conductivity_off_by_the_factors_the_paper_quotes():
    d = 1e-6
    nu = NU_C - d
    r115 = C.kappa_gzb(nu, 1.15) / C.kappa(nu)
    r06 = C.kappa_gzb(nu, 0.6) / C.kappa(nu)
    assert 1.2 < r115 < 1.5          # "off by 25%" (at the measured densities)
    assert 4.0 < r06 < 6.0           # "off by a factor of 5 at high densities"


# ---------------------------------------------------------------- the interpolation and the forms
def test_interpolation_switch():
    assert C.m_interp(0.70) == pytest.approx(0.5, rel=1e-15)
    assert C.m_interp(0.70 + 0.0111) == pytest.approx(1.0 / (1.0 + math.exp(-1.0)), rel=1e-14)
    nu = 0.3                              # m ~ 1e-16: g_l = g and kappa = kappa_E
    assert C.g_l(nu) == pytest.approx(C.g_equilibrium(nu), rel=1e-14)
    assert C.kappa(nu) == pytest.approx(C.kappa_enskog(nu), rel=1e-14)
    nu = 0.9                              # m ~ 1: g_l is the dense form
    assert C.g_l(nu) == pytest.approx((NU_C + nu) / (2 * nu * (NU_C - nu)), rel=1e-7)


def test_literal_formulas():
    nu, T, r = 0.55, 2.5, 0.98
    g = (1 - 7 * nu / 16) / (1 - nu) ** 2
    m = 1.0 / (1.0 + math.exp((0.70 - nu) / 0.0111))
    gl = g + m * ((NU_C + nu) / (2 * nu * (NU_C - nu)) - g)
    n = 4 * nu / math.pi
    assert C.g_equilibrium(nu) == pytest.approx(g, rel=1e-15)
    assert C.g_l(nu) == pytest.approx(gl, rel=1e-14)
    assert C.pressure(nu, T) == pytest.approx(n * T * (1 + 2 * nu * gl), rel=1e-14)
    assert C.heat_loss(nu, T, r) == pytest.approx(8 * (1 - r) * n * T**1.5 * nu * gl / math.sqrt(math.pi),
                                                  rel=1e-13)
    kE = 8 * nu**2 * g / math.pi**1.5 * (1 + 9 * math.pi / 16 * (1 + 2 / (3 * nu * g)) ** 2)
    assert C.kappa_enskog(nu) == pytest.approx(kE, rel=1e-14)
    assert C.kappa(nu) == pytest.approx(kE + m * (1.5 * NU_C * (NU_C + 2 * nu) / (NU_C - nu) - kE), rel=1e-14)
    L = (NU_C - nu) / (math.sqrt(8) * n * (NU_C - (1 - SQ38) * nu))
    c_k = math.sqrt(32 / math.pi) / 0.6**2
    assert C.kappa_gzb(nu, 0.6) == pytest.approx(c_k * n * (0.6 * L + 1) ** 2 / L, rel=1e-13)
    assert C.heat_loss_gzb_rescaled(nu) == pytest.approx(math.sqrt(math.pi / 2) * n / L, rel=1e-13)
    assert C.pressure_gzb(nu, T) == pytest.approx(n * T * (NU_C + nu) / (NU_C - nu), rel=1e-14)


def test_vectorised_and_scalar():
    nu = np.linspace(0.0, 0.9, 7)
    for f in (C.Z, C.kappa, C.heat_loss_rescaled, C.kappa_enskog, C.Z_gzb, C.heat_loss_gzb_rescaled):
        out = f(nu)
        assert out.shape == nu.shape
        assert np.all(np.isfinite(out))
        assert isinstance(f(0.5), float)
    assert C.pressure(np.array([[0.1, 0.2]]), np.array([[1.0], [2.0]])).shape == (2, 2)


@pytest.mark.parametrize("bad", [-0.1, NU_C, 0.95, float("nan")])
def test_bad_nu_is_named(bad):
    for f in (C.Z, C.kappa, C.heat_loss_rescaled, C.pressure, C.g_l, C.kappa_gzb):
        with pytest.raises(ValueError, match="nu"):
            f(np.array([0.3, bad]))


def test_heat_loss_needs_r():
    with pytest.raises(TypeError):
        C.heat_loss(0.3, 1.0)
    with pytest.raises(ValueError, match="r"):
        C.heat_loss(0.3, 1.0, 1.5)


# ---------------------------------------------------------------- inversion of the equation of state
def _inversion_grid():
    dilute = np.logspace(-8, np.log10(0.69), 400)
    flat = np.linspace(0.69, 0.72, 3001)                  # the nearly flat stretch of P(nu)
    dense = NU_C - np.logspace(-12, np.log10(NU_C - 0.72), 400)
    return np.concatenate([dilute, flat, dense])


def test_pressure_is_monotone_but_nearly_flat_at_070():
    nu = np.linspace(1e-6, NU_C - 1e-9, 200001)
    lp = np.log(C.pressure(nu, 1.0))
    slope = np.diff(lp) / np.diff(nu)
    assert np.all(slope > 0)
    k = np.argmin(slope)
    assert 0.70 < nu[k] < 0.71                            # the flat stretch is where docs/conventions.md says


def test_inversion_accuracy_from_dilute_to_close_packing():
    nu = _inversion_grid()
    p = C.pressure(nu, 1.0)
    back = C.nu_from_pressure(p)
    assert np.max(np.abs(back / nu - 1.0)) < 1e-10
    # and the gap itself to 1e-10 relative, down to nu_c - 1e-12
    gap = NU_C - nu
    gap_back = C.gap_from_pressure(p)
    assert np.max(np.abs(gap_back / gap - 1.0)) < 1e-10
    # with the temperature: P/T is what is inverted
    assert C.nu_from_pressure(C.pressure(0.705, 3.0) / 3.0) == pytest.approx(0.705, rel=1e-13)


def test_inversion_limits_and_errors():
    assert C.nu_from_pressure(0.0) == 0.0
    assert C.nu_from_pressure(np.inf) == pytest.approx(NU_C, rel=1e-15)
    with pytest.raises(ValueError, match="p_over_T"):
        C.nu_from_pressure(-1.0)
    with pytest.raises(ValueError, match="p_over_T"):
        C.nu_from_pressure(float("nan"))


# ---------------------------------------------------------------- the solver's kernel
def test_logit_kernel_agrees_with_the_literal_closures():
    nu = np.concatenate([np.logspace(-8, -1, 20), np.linspace(0.1, 0.9, 81), NU_C - np.logspace(-9, -3, 10)])
    chi = np.log(nu / (NU_C - nu))
    s = C.state_from_logit(chi)
    gap = NU_C - nu
    assert np.allclose(s.nu, nu, rtol=1e-13, atol=0)
    assert np.allclose(s.delta, gap, rtol=1e-6)           # gap of the float nu: rounding of nu
    assert np.allclose(np.exp(s.log_Z), C.Z(nu), rtol=1e-9)
    assert np.allclose(s.kappa_delta / s.delta, C.kappa(nu), rtol=1e-9)
    assert np.allclose(s.I_delta / s.delta, C.heat_loss_rescaled(nu), rtol=1e-9)
    assert np.allclose(s.I_over_kappa, C.heat_loss_rescaled(nu) / C.kappa(nu), rtol=1e-9)
    assert np.allclose(s.m, C.m_interp(nu), rtol=1e-12)
    assert np.allclose(np.exp(s.zeta), nu / NU_C * C.Z(nu), rtol=1e-9)


def test_logit_kernel_derivatives():
    chi = np.linspace(-12.0, 14.0, 2001)
    h = 1e-6
    s, sp, sm = C.state_from_logit(chi), C.state_from_logit(chi + h), C.state_from_logit(chi - h)
    dzeta = (sp.zeta - sm.zeta) / (2 * h)
    assert np.allclose(s.dzeta, dzeta, rtol=1e-6, atol=1e-9)
    dlk = (np.log(sp.kappa_delta / sp.delta) - np.log(sm.kappa_delta / sm.delta)) / (2 * h)
    assert np.allclose(s.dlog_kappa, dlk, rtol=1e-5, atol=1e-8)
    dm = (sp.m - sm.m) / (2 * h)
    assert np.allclose(s.dm, dm, rtol=1e-5, atol=1e-9)
    assert s.dzeta.min() > 0.08                             # P monotone: the inversion is well posed


def test_logit_kernel_extreme_arguments():
    s = C.state_from_logit(np.array([-1e60, 800.0]))
    assert s.nu[0] == 0.0 and s.n_hat[0] == 0.0 and s.zeta[0] == pytest.approx(-1e60)
    assert s.log_delta[1] == pytest.approx(math.log(NU_C) - 800.0, rel=1e-12)   # delta underflows, ln does not
    m_c = 1.0 / (1.0 + math.exp((0.70 - NU_C) / 0.0111))
    assert s.zeta[1] == pytest.approx(800.0 + math.log(2.0 * m_c), rel=1e-14)
    assert np.all(np.isfinite(s.I_over_kappa)) and np.all(np.isfinite(s.dlog_kappa))


# ---------------------------------------------------------------- sound speed
@pytest.mark.parametrize("nu", [0.3, 0.8, 0.89])
def test_sound_speed_is_dP_drho_along_an_adiabat(nu):
    """Independent route: hard disks' entropy per particle is ln(T/n) - f_ex(nu) with
    f_ex' = (Z - 1) / nu, so an adiabat is T(nu) = T0 (nu/nu0) exp(int_nu0^nu (Z - 1)/x dx);
    c^2 = dP/dn along it (m = 1), P = n T Z, n = 4 nu / pi."""
    from scipy.integrate import quad

    T0 = 2.0

    def P_adiabat(x):
        lnT = math.log(T0 * x / nu) + quad(lambda y: (float(C.Z(y)) - 1.0) / y, nu, x, epsabs=0, epsrel=1e-13)[0]
        return 4.0 * x / math.pi * math.exp(lnT) * float(C.Z(x))

    h = 1e-4 * (NU_C - nu)
    c2 = (P_adiabat(nu + h) - P_adiabat(nu - h)) / (2 * h) * math.pi / 4.0
    assert float(C.sound_speed(nu, T0)) == pytest.approx(math.sqrt(c2), rel=1e-6)


def test_sound_speed_limits():
    # dilute: c^2 = gamma T with gamma = 2 (2D monatomic); dense: Z -> 2 nu_c / gap, so
    # d(nu Z)/d nu -> 2 nu_c^2 / gap^2 = Z^2 / 2 and c -> sqrt(3/2) Z sqrt(T)
    assert C.sound_speed(0.0, 3.0) == pytest.approx(math.sqrt(6.0), rel=1e-14)
    assert C.sound_speed(1e-8, 3.0) == pytest.approx(math.sqrt(6.0), rel=1e-6)
    nu = NU_C - 1e-6
    assert C.sound_speed(nu) / C.Z(nu) == pytest.approx(math.sqrt(1.5), rel=1e-5)
    with pytest.raises(ValueError, match="T"):
        C.sound_speed(0.5, 0.0)


# ---------------------------------------------------------------- viscosities
def test_dilute_shear_viscosity_is_chapman_enskog_for_hard_disks():
    """eta0 = (1/(2 d)) sqrt(m T / pi): the first Chapman-Enskog approximation for hard disks."""
    eta0 = 0.5 * math.sqrt(1.0 / math.pi)
    for f in (C.shear_viscosity, C.shear_viscosity_enskog):
        assert f(0.0) == pytest.approx(eta0, rel=1e-15)
        # first density correction of Enskog with Henderson's g: 1/g + 2 nu -> 1 + (7/16) nu
        nu = 1e-5
        assert (f(nu) / eta0 - 1.0) / nu == pytest.approx(7.0 / 16.0, rel=1e-3)


def test_bulk_viscosity_vanishes_in_the_dilute_limit():
    for f in (C.bulk_viscosity, C.bulk_viscosity_enskog):
        assert f(0.0) == 0.0
        for nu in (1e-8, 1e-6):
            assert f(nu) / nu**2 == pytest.approx(8.0 / math.pi**1.5, rel=1e-5)


@pytest.mark.parametrize("gap", [1e-4, 1e-7, 1e-10])
def test_viscosities_diverge_like_the_conductivity(gap):
    """(nu_c - nu) times each viscosity tends to the Enskog collisional term with Luding's contact value
    (times m(nu_c) = 1 - 8e-9: the dilute branch's weight never vanishes exactly)."""
    chi = math.log((NU_C - gap) / gap)
    eta, mu = C.viscosities_from_logit(chi)
    m_c = 1.0 / (1.0 + math.exp((0.70 - NU_C) / 0.0111))
    eta_lim = (1.0 + 8.0 / math.pi) / (2.0 * math.sqrt(math.pi)) * NU_C**2 * m_c
    mu_lim = 8.0 / math.pi**1.5 * NU_C**2 * m_c
    assert eta * gap == pytest.approx(eta_lim, rel=3 * gap + 1e-12)
    assert mu * gap == pytest.approx(mu_lim, rel=3 * gap + 1e-12)


def test_viscosities_switch_with_m():
    """Below the switch they are Enskog's with Henderson's g; the logit form agrees with the literal one."""
    nu = np.array([0.2, 0.5, 0.6])
    assert np.allclose(C.shear_viscosity(nu), C.shear_viscosity_enskog(nu), rtol=1e-4)
    assert np.allclose(C.bulk_viscosity(nu), C.bulk_viscosity_enskog(nu), rtol=1e-4)
    nu = np.array([0.1, 0.69, 0.7, 0.71, 0.85, 0.9])
    eta, mu = C.viscosities_from_logit(np.log(nu / (NU_C - nu)))
    assert np.allclose(eta, C.shear_viscosity(nu), rtol=1e-12)
    assert np.allclose(mu, C.bulk_viscosity(nu), rtol=1e-12)


@pytest.mark.parametrize("bad", [-0.1, NU_C, float("nan")])
def test_viscosities_name_bad_nu(bad):
    for f in (C.shear_viscosity, C.bulk_viscosity):
        with pytest.raises(ValueError, match="nu"):
            f(np.array([0.3, bad]))
