"""Constitutive relations of dense inelastic hard disks (paper Eqs. 1, 2, 4, 5 and A1-A3).

Units: disk diameter d = 1, mass m = 1, k_B = 1, two dimensions.  ``nu`` is the
area fraction, ``n = 4 nu / pi`` the number density, ``T`` the granular
temperature (kinetic energy per particle in the rest frame).

Public functions of ``nu`` are written literally from the paper and are
vectorised (numpy broadcasting; a scalar in gives a scalar out).  They accept
``0 <= nu < NU_C`` and raise ``ValueError`` naming ``nu`` otherwise (NaN too).

Dimensionless form used by the Leidenfrost solver (paper Eq. 8; docs/conventions.md)
-----------------------------------------------------------------------
With y in units of H, T in units of T_b, density in units of
``n_c = 4 NU_C / pi`` and pressure in units of ``n_c T_b``:

* the scaled density is ``n_hat = n / n_c = nu / NU_C`` and the scaled pressure
  ``P_hat = n_hat T_hat Z(nu)``: the compressibility factor ``Z = P/(nT)`` is
  dimensionless, so only the prefactor changes (``P = (4 NU_C/pi) P_hat``);
* the heat losses ``I = (1-r) T^1.5 * (32/pi^1.5) nu^2 g_l`` and the flux
  ``kappa(nu) T^0.5 dT/dy`` are per d^3 and per d resp.; dividing the heat
  equation by ``T_b^1.5 / (d H^2)`` leaves ``R = (1-r) H^2/d^2`` times
  ``heat_loss_rescaled(nu) T_hat^1.5`` and ``kappa(nu)`` unchanged.
  So the solver uses ``kappa(nu)`` and ``heat_loss_rescaled(nu)`` as they are
  and ``Z(nu)`` with ``n_hat = nu / NU_C``.

For the solver, :func:`state_from_logit` evaluates every closure (and the
derivatives it needs) from the logit ``chi = ln(nu / (NU_C - nu))`` with all
quantities that diverge at close packing carried multiplied by the gap
``delta = NU_C - nu``; this keeps full relative precision for gaps far below
what ``NU_C - nu`` can resolve in double precision, and also for ``nu -> 0``.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np
from scipy.special import expit

#: area fraction of crystalline close packing of disks, pi / (2 sqrt 3)
NU_C = np.pi / (2.0 * np.sqrt(3.0))
#: centre and width of Luding's interpolation m(nu) (paper, after Eq. 2)
NU_BAR = 0.70
M0 = 0.0111
#: number density at close packing, d = 1
N_C = 4.0 * NU_C / np.pi

_C_I = 32.0 / np.pi**1.5          # prefactor of the rescaled heat loss (Eq. 4)
_SQRT38 = np.sqrt(3.0 / 8.0)      # appears in the GZB mean free path (A2)

# --- Grossman-Zhou-Ben-Naim constants, derived from the dilute limits -------------
# A1 with A2: I -> c_I (1-r) n T^1.5 sqrt(8) n as n -> 0; the text demands the dilute
# Eq. (4), 8 (1-r) n T^1.5 nu / sqrt(pi) = 2 sqrt(pi) (1-r) n^2 T^1.5.  Hence
# c_I = 2 sqrt(pi) / sqrt(8) = sqrt(pi/2).  The Appendix prints c_I = (pi/8)^(1/2),
# which is half of that and does NOT satisfy the limit it is derived from (docs/conventions.md:
# the demand wins).  With sqrt(pi/2) the GZB loss is 0.55 of Eq. (4) at close
# packing, i.e. "off approximately by a factor of 2", as the paper says of Fig. 2.
C_I_GZB = np.sqrt(np.pi / 2.0)
C_I_GZB_PRINTED = np.sqrt(np.pi / 8.0)   # the Appendix's printed value, kept for the record
#: GZB fitting parameters for the conductivity (A3): Ref. [7] and Refs. [5, 8]
ALPHA_GZB = 1.15
ALPHA_GZB_LATER = 0.6


def c_kappa_gzb(alpha):
    """c_kappa of Eq. (A3) from the dilute limit kappa -> 2 T^1/2 / sqrt(pi).

    As n -> 0, L -> 1/(sqrt(8) n), so c_kappa n (alpha L)^2 / L -> c_kappa alpha^2 / sqrt(8);
    equating with 2/sqrt(pi) gives c_kappa = sqrt(32/pi) / alpha^2, the value the
    Appendix prints (this one is consistent).
    """
    return np.sqrt(32.0 / np.pi) / np.asarray(alpha, dtype=float) ** 2


# ----------------------------------------------------------------------------------
# input checks
def _as_nu(nu, upper=NU_C, name="nu"):
    a = np.asarray(nu, dtype=float)
    bad = ~((a >= 0.0) & (a < upper))          # also catches NaN
    if np.any(bad):
        first = a[bad].ravel()[0] if a.ndim else float(a)
        raise ValueError(f"{name} must satisfy 0 <= {name} < {upper:.12g}; got {first!r}")
    return a


def _as_positive(x, name):
    a = np.asarray(x, dtype=float)
    if np.any(~(a > 0.0)) or np.any(~np.isfinite(a)):
        raise ValueError(f"{name} must be positive and finite; got {x!r}")
    return a


def _out(a):
    return a[()] if isinstance(a, np.ndarray) and a.ndim == 0 else a


# ----------------------------------------------------------------------------------
# paper Eqs. (1), (2), (4), (5): functions of nu
def g_equilibrium(nu):
    """Henderson's pair correlation at contact, g = (1 - 7 nu/16) / (1 - nu)^2 (0 <= nu < 1)."""
    nu = _as_nu(nu, upper=1.0)
    return _out((1.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 2)


def m_interp(nu):
    """Luding's switch m = 1 / (1 + exp((0.70 - nu) / 0.0111)) between dilute and dense forms."""
    nu = _as_nu(nu)
    return _out(expit((nu - NU_BAR) / M0))


def _nu_g_l(nu):
    # nu * g_l, finite at nu = 0 (the dense form (nu_c+nu)/(2 nu (nu_c-nu)) times nu)
    g = (1.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 2
    m = expit((nu - NU_BAR) / M0)
    return (1.0 - m) * nu * g + m * (NU_C + nu) / (2.0 * (NU_C - nu))


def g_l(nu):
    """Interpolated contact value, Eq. (2): g_l = g + m [(nu_c+nu)/(2 nu (nu_c-nu)) - g].

    Written as in the paper.  Because m(0) = 3.6e-28 > 0, the dense term makes
    g_l ~ m(0) nu_c / (2 nu) for nu < 1e-16 (and inf at nu = 0); every physical
    quantity uses nu * g_l, which is finite, so this tail never matters.
    """
    nu = _as_nu(nu)
    with np.errstate(divide="ignore"):
        return _out(_nu_g_l(nu) / nu)


def Z(nu):
    """Compressibility factor P / (n T) = 1 + 2 nu g_l (Eq. 1); -> 1 + 2 nu dilute, 2 nu_c/(nu_c-nu) dense."""
    nu = _as_nu(nu)
    return _out(1.0 + 2.0 * _nu_g_l(nu))


def pressure(nu, T=1.0):
    """Pressure P = n T (1 + 2 nu g_l), n = 4 nu / pi (Eqs. 1-2), units m = d = 1."""
    nu = _as_nu(nu)
    T = np.asarray(T, dtype=float)
    return _out(4.0 * nu / np.pi * T * (1.0 + 2.0 * _nu_g_l(nu)))


def sound_speed(nu, T=1.0):
    """Adiabatic sound speed of elastic hard disks with the equation of state of Eqs. 1-2.

    c^2 = (dP/drho)_s = T [d(nu Z)/d nu + Z^2] (m = 1, 2D, c_v = 1 per particle: the first
    term is (dP/dn)_T / T, the second T (dP/dT)_n^2 / (n^2 c_v) / T); dilute c^2 -> 2 T
    (gamma = 2); dense, Z -> 2 nu_c / (nu_c - nu) makes d(nu Z)/d nu -> Z^2 / 2, so
    c -> sqrt(3/2) Z sqrt(T). d(nu Z)/d nu by a central difference with a step
    1e-5 of the distance to 0 or nu_c (relative error ~1e-10). It is the fluid's sound speed:
    in the crystal the longitudinal phonons also feel the shear modulus, which this omits.
    """
    nu = np.asarray(_as_nu(nu), dtype=float)
    T = np.asarray(_as_positive(T, "T"), dtype=float)
    h = 1e-5 * np.minimum(nu, NU_C - nu)
    safe = np.where(h > 0, h, 1e-300)  # nu = 0: a step inside [0, nu_c) that the limit below overrides
    up, dn = nu + safe, np.maximum(nu - safe, 0.0)
    d_nuZ = np.where(h > 0, (up * Z(up) - dn * Z(dn)) / (up - dn), 1.0)  # nu = 0: d(nu Z)/d nu = 1
    return _out(np.sqrt(T * (d_nuZ + Z(nu) ** 2)))


def heat_loss_rescaled(nu):
    """I / ((1 - r) T^1.5) = (32 / pi^1.5) nu^2 g_l (Eq. 4 with n = 4 nu/pi); diverges as (nu_c-nu)^-1."""
    nu = _as_nu(nu)
    return _out(_C_I * nu * _nu_g_l(nu))


def heat_loss(nu, T=1.0, r=None):
    """Energy loss rate per unit area, Eq. (4): I = 8 (1-r) n T^1.5 nu g_l / sqrt(pi).

    ``r`` (restitution, 0 < r <= 1) is required; 1 - r^2 ~ 2 (1 - r) is assumed (1 - r << 1).
    """
    if r is None:
        raise TypeError("heat_loss() needs the restitution coefficient r")
    r = np.asarray(r, dtype=float)
    if np.any(~((r > 0.0) & (r <= 1.0))):
        raise ValueError(f"r must satisfy 0 < r <= 1; got {r!r}")
    return _out((1.0 - r) * np.asarray(T, dtype=float) ** 1.5 * heat_loss_rescaled(nu))


def _kappa_enskog(nu, g):
    # 8 nu^2 g / pi^1.5 [1 + 9 pi/16 (1 + 2/(3 nu g))^2], rewritten without 1/nu
    return 8.0 / np.pi**1.5 * (nu * nu * g + 9.0 * np.pi / 16.0 * (nu * g + 2.0 / 3.0) ** 2 / g)


def kappa_enskog(nu):
    """Enskog conductivity coefficient kappa_E (kappa = kappa_E T^1/2 / d); -> 2/sqrt(pi) dilute."""
    nu = _as_nu(nu)
    return _out(_kappa_enskog(nu, (1.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 2))


def kappa_dense(nu):
    """Dense part of Eq. (5): (3 nu_c / 2) (nu_c + 2 nu) / (nu_c - nu)."""
    nu = _as_nu(nu)
    return _out(1.5 * NU_C * (NU_C + 2.0 * nu) / (NU_C - nu))


def kappa(nu):
    """Thermal conductivity coefficient of Eq. (5), the factor multiplying T^1/2 / d.

    kappa = kappa_E + m [(3 nu_c/2)(nu_c + 2 nu)/(nu_c - nu) - kappa_E]; diverges as
    4.5 nu_c^2 / (nu_c - nu) at close packing.
    """
    nu = _as_nu(nu)
    g = (1.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 2
    kE = _kappa_enskog(nu, g)
    m = expit((nu - NU_BAR) / M0)
    return _out(kE + m * (1.5 * NU_C * (NU_C + 2.0 * nu) / (NU_C - nu) - kE))


# ----------------------------------------------------------------------------------
# viscosities (not in the paper: needed by the time-dependent hydrodynamics, docs/hydrodynamics.md)
#: Chapman-Enskog dilute shear viscosity of hard disks over sqrt(m T) / d: eta0 = 1 / (2 sqrt(pi))
ETA0 = 0.5 / np.sqrt(np.pi)
_ETA_COLL = 1.0 + 8.0 / np.pi       # collisional shear term of Enskog for disks, in units of eta0
_MU_PRE = 8.0 / np.pi**1.5          # Enskog bulk viscosity of disks: mu = (8/pi^1.5) nu^2 g sqrt(T)


def _viscosities_enskog(nu, g, inv_g):
    # Enskog for elastic disks, first Sonine approximation (Gass 1971; the d = 2 case of the
    # d-dimensional Enskog results): eta/eta0 = 1/g + 2 nu + (1 + 8/pi) nu^2 g, mu = (8/pi^1.5) nu^2 g.
    # ``inv_g`` is 1/g passed separately so that g -> inf (close packing) stays exact.
    return ETA0 * (inv_g + 2.0 * nu + _ETA_COLL * nu * nu * g), _MU_PRE * nu * nu * g


def _viscosities(nu, delta):
    # (1 - m) Enskog(g) + m Enskog(g_dense): g_dense = (nu_c + nu)/(2 nu delta) is Luding's dense
    # contact value (Eq. 2), which makes both viscosities diverge as 1/delta like Eq. (5)
    g = (1.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 2
    m = expit((nu - NU_BAR) / M0)
    eta_d, mu_d = _viscosities_dense(nu, delta)
    eta_e, mu_e = _viscosities_enskog(nu, g, 1.0 / g)
    return eta_e + m * (eta_d - eta_e), mu_e + m * (mu_d - mu_e)


def _viscosities_dense(nu, delta):
    # Enskog with the dense contact value; nu^2 g_dense = nu (nu_c + nu) / (2 delta), 1/g_dense = 2 nu delta/(nu_c + nu)
    nu2g = nu * (NU_C + nu) / (2.0 * delta)
    inv_g = 2.0 * nu * delta / (NU_C + nu)
    return ETA0 * (inv_g + 2.0 * nu + _ETA_COLL * nu2g), _MU_PRE * nu2g


def shear_viscosity_enskog(nu):
    """Enskog shear viscosity of elastic disks over sqrt(m T)/d with Henderson's g (0 <= nu < 1):
    eta0 [1/g + 2 nu + (1 + 8/pi) nu^2 g], eta0 = 1/(2 sqrt(pi)); -> eta0 dilute."""
    nu = _as_nu(nu, upper=1.0)
    g = (1.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 2
    return _out(_viscosities_enskog(nu, g, 1.0 / g)[0])


def bulk_viscosity_enskog(nu):
    """Enskog bulk viscosity of elastic disks over sqrt(m T)/d with Henderson's g: (8/pi^1.5) nu^2 g; -> 0 dilute."""
    nu = _as_nu(nu, upper=1.0)
    g = (1.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 2
    return _out(_viscosities_enskog(nu, g, 1.0 / g)[1])


def shear_viscosity(nu):
    """Shear viscosity eta over sqrt(m T)/d: Enskog with g, switched by m(nu) to Enskog with the dense
    contact value (nu_c + nu)/(2 nu (nu_c - nu)) of Eq. (2).

    eta = eta_E(g) + m [eta_E(g_dense) - eta_E(g)]; dilute eta0 = 1/(2 sqrt(pi)) (Chapman-Enskog for
    hard disks), dense (nu_c - nu) eta -> eta0 (1 + 8/pi) nu_c^2 = 0.822. Elastic disks: the
    inelastic corrections are O(1 - r) and left out, as in the paper's other closures.
    """
    nu = _as_nu(nu)
    return _out(_viscosities(nu, NU_C - nu)[0])


def bulk_viscosity(nu):
    """Bulk viscosity mu over sqrt(m T)/d, switched like :func:`shear_viscosity`.

    mu = mu_E(g) + m [mu_E(g_dense) - mu_E(g)], mu_E = (8/pi^1.5) nu^2 g; -> 0 as (8/pi^1.5) nu^2
    dilute; dense (nu_c - nu) mu -> (8/pi^1.5) nu_c^2 = 1.18.
    """
    nu = _as_nu(nu)
    return _out(_viscosities(nu, NU_C - nu)[1])


def viscosities_from_logit(chi):
    """(shear, bulk) viscosities at chi = ln(nu/(nu_c - nu)) (any real chi), with the gap taken from chi
    so that they keep full relative precision where nu_c - nu is below what nu can resolve."""
    chi = np.asarray(chi, dtype=float)
    nu, delta = NU_C * expit(chi), NU_C * expit(-chi)
    eta, mu = _viscosities(nu, delta)
    return _out(eta), _out(mu)


# ----------------------------------------------------------------------------------
# Grossman-Zhou-Ben-Naim forms (Appendix)
def Z_gzb(nu):
    """GZB compressibility factor, P = n T (n_c + n)/(n_c - n): Z = (nu_c + nu)/(nu_c - nu)."""
    nu = _as_nu(nu)
    return _out((NU_C + nu) / (NU_C - nu))


def pressure_gzb(nu, T=1.0):
    """GZB pressure P = n T (n_c + n) / (n_c - n), n = 4 nu / pi."""
    nu = _as_nu(nu)
    return _out(4.0 * nu / np.pi * np.asarray(T, dtype=float) * (NU_C + nu) / (NU_C - nu))


def mean_free_path_gzb(nu):
    """GZB mean free path, Eq. (A2): L = (n_c - n) / (sqrt(8) n (n_c - (1 - sqrt(3/8)) n)), d = 1."""
    nu = _as_nu(nu)
    n = 4.0 * nu / np.pi
    with np.errstate(divide="ignore"):
        return _out((NU_C - nu) / (np.sqrt(8.0) * n * (NU_C - (1.0 - _SQRT38) * nu)))


def heat_loss_gzb_rescaled(nu):
    """GZB heat loss (A1-A2) over (1 - r) T^1.5: c_I n / L with c_I = sqrt(pi/2) (dilute limit).

    Equals (32/pi^1.5) nu^2 (nu_c - (1 - sqrt(3/8)) nu) / (nu_c - nu); see C_I_GZB for why
    the Appendix's printed c_I = sqrt(pi/8) is not used.
    """
    nu = _as_nu(nu)
    n = 4.0 * nu / np.pi
    n_over_L = np.sqrt(8.0) * n * n * (NU_C - (1.0 - _SQRT38) * nu) / (NU_C - nu)
    return _out(C_I_GZB * n_over_L)


def kappa_gzb(nu, alpha=ALPHA_GZB):
    """GZB conductivity (A3) over T^1/2: c_kappa n (alpha L + d)^2 / L, c_kappa = sqrt(32/pi)/alpha^2.

    Evaluated as c_kappa (alpha^2 n L + 2 alpha n + n / L), finite at nu = 0 where it
    equals 2/sqrt(pi).  The paper uses alpha = 1.15 (Ref. 7) and 0.6 (Refs. 5, 8).
    """
    nu = _as_nu(nu)
    alpha = _as_positive(alpha, "alpha")
    n = 4.0 * nu / np.pi
    ratio = (NU_C - nu) / (NU_C - (1.0 - _SQRT38) * nu)       # (n_c - n)/(n_c - (1-s) n)
    nL = ratio / np.sqrt(8.0)
    n_over_L = np.sqrt(8.0) * n * n / ratio
    return _out(c_kappa_gzb(alpha) * (alpha**2 * nL + 2.0 * alpha * n + n_over_L))


# ----------------------------------------------------------------------------------
# independent hard-disk data
def Z_alder_hoover_young(nu):
    """Alder, Hoover and Young (1968) fit of the hard-disk solid branch: Z = 2/a + 1.90 + 0.67 a.

    a = nu_c / nu - 1.  Independent of the paper's fits; valid on the solid branch (nu >~ 0.72).
    """
    nu = _as_nu(nu)
    with np.errstate(divide="ignore"):
        a = NU_C / nu - 1.0
        return _out(2.0 / a + 1.90 + 0.67 * a)


def Z_liu_solid(nu):
    """H. Liu's (arXiv:2010.10624, 2020) refit of the hard-disk solid branch to modern simulation data:
    Z = 2/a + 1.9 + a - 5.2 a^2 + 114.48 a^4, a = nu_c / nu - 1 (nu > 0.72).

    A second, later reference beside Alder-Hoover-Young: the same free-volume limit 2/a + 1.9 as
    a -> 0 (equal to AHY within 0.07% for nu >= 0.78), but its a^2 and a^4 terms follow the pressures
    measured near melting; at nu = 0.75 it lies 0.52% above AHY, at 0.72 0.36% below Engel et al.'s
    N = 1024^2 pressure where AHY is 2.9% below. So near melting the two references differ by more than
    a 0.2% comparison can resolve (docs/validation.md). A fit, not data: its own error is not stated.
    """
    nu = _as_nu(nu)
    with np.errstate(divide="ignore"):
        a = NU_C / nu - 1.0
        return _out(2.0 / a + 1.9 + a - 5.2 * a**2 + 114.48 * a**4)


#: Bernard/Engel, Anderson, Glotzer, Isobe, Krauth, Phys. Rev. E 87, 042134 (2013): the liquid and the
#: hexatic coexist for 0.700 <= nu <= 0.716 at the pressure P d^2 / (k_B T) = 9.185 (d the diameter;
#: they write beta P (2 sigma)^2 with sigma the radius); the hexatic spans 0.716-0.720, the solid is above.
ENGEL_COEXISTENCE = (0.700, 0.716)
ENGEL_HEXATIC_SOLID = 0.720
ENGEL_COEXISTENCE_PRESSURE = 9.185


#: Engel et al. (2013), their equation of state at N = 1024^2 (massively parallel Monte Carlo, pressure
#: from the pair correlation at contact), beta P (2 sigma)^2 = P d^2 / (k_B T) at area fraction nu:
#: flat (the coexistence pressure) from 0.700 to 0.716, rising through the hexatic to the solid at 0.720.
#: Their errors are 1e-4 to 8e-4 in these units; N = 1024^2 is their finite-size limit (N = 256^2 and
#: 512^2 differ by < 0.07%), whereas at N ~ 1000-2000 the interface between the coexisting phases lowers
#: the pressure of a periodic box inside the coexistence interval by up to ~1% (docs/validation.md).
ENGEL_PRESSURE_TABLE = (
    (0.698, 0.700, 0.702, 0.704, 0.706, 0.708, 0.710, 0.712, 0.714, 0.716, 0.718, 0.720),
    (9.169342, 9.185405, 9.18818, 9.18674, 9.18587, 9.184959, 9.18415, 9.183379, 9.18195, 9.18327, 9.19507, 9.23083),
)


def P_engel(nu):
    """Engel et al.'s (2013) hard-disk pressure P d^2 / (k_B T) at area fraction nu, interpolated linearly in
    their table (``ENGEL_PRESSURE_TABLE``, 0.698 <= nu <= 0.720); NaN outside it."""
    nu = _as_nu(nu)
    x, y = ENGEL_PRESSURE_TABLE
    return _out(np.interp(nu, x, y, left=np.nan, right=np.nan))


def Z_engel(nu):
    """Z = P / (n T) = P_engel(nu) pi / (4 nu): Engel et al.'s hard-disk Z in the melting region (NaN outside
    0.698 <= nu <= 0.720)."""
    nu = _as_nu(nu)
    return _out(np.asarray(P_engel(nu)) * np.pi / (4.0 * nu))


def hard_disk_phase(nu):
    """The equilibrium phase of hard disks at area fraction nu (Engel et al. 2013): 'liquid',
    'liquid-hexatic coexistence', 'hexatic' or 'solid'."""
    nu = float(_as_nu(nu))
    lo, hi = ENGEL_COEXISTENCE
    if nu < lo:
        return "liquid"
    if nu <= hi:
        return "liquid-hexatic coexistence"
    if nu < ENGEL_HEXATIC_SOLID:
        return "hexatic"
    return "solid"


# ----------------------------------------------------------------------------------
# solver kernel: every closure from the logit chi = ln(nu / (nu_c - nu))
class ClosureState(NamedTuple):
    """Closures at logit chi, as needed by the hydrodynamic solver (all arrays).

    nu, delta   area fraction and gap nu_c - nu, each with full relative precision
    n_hat       nu / nu_c (density in units of n_c)
    log_Z       ln Z(nu)
    zeta        ln(n_hat Z) = ln(P_hat / T_hat), the scaled log pressure over temperature
    dzeta       d zeta / d chi  (> 0.086 everywhere: P is monotone)
    I_over_kappa            heat_loss_rescaled(nu) / kappa(nu)
    dlog_kappa  d ln kappa / d chi
    kappa_delta kappa(nu) * delta  (finite at close packing)
    I_delta     heat_loss_rescaled(nu) * delta
    m, dm       the switch m(nu) and d m / d chi
    log_delta   ln(delta)
    """
    nu: np.ndarray
    delta: np.ndarray
    n_hat: np.ndarray
    log_Z: np.ndarray
    zeta: np.ndarray
    dzeta: np.ndarray
    I_over_kappa: np.ndarray
    dlog_kappa: np.ndarray
    kappa_delta: np.ndarray
    I_delta: np.ndarray
    m: np.ndarray
    dm: np.ndarray
    log_delta: np.ndarray


_N_STATE = 13
_LOG_NU_C = float(np.log(NU_C))
_KE_PRE = 8.0 / np.pi**1.5
_KE_B = 9.0 * np.pi / 16.0


@nb.njit(cache=True, inline="always")
def _expit(x):
    if x >= 0.0:
        return 1.0 / (1.0 + math.exp(-x))
    e = math.exp(x)
    return e / (1.0 + e)


@nb.njit(cache=True, inline="always")
def _log_expit(x):
    if x >= 0.0:
        return -math.log1p(math.exp(-x))
    return x - math.log1p(math.exp(x))


@nb.njit(cache=True)
def state_scalar(chi):
    """All solver closures at one logit chi (numba); see :class:`ClosureState` for the fields.

    Returns the tuple (nu, delta, n_hat, log_Z, zeta, dzeta, I_over_kappa, dlog_kappa,
    kappa_delta, I_delta, m, dm, log_delta).
    """
    x = _expit(chi)                      # nu / nu_c
    nu = NU_C * x
    delta = NU_C * _expit(-chi)
    log_delta = _LOG_NU_C + _log_expit(-chi)
    dnu = nu * delta / NU_C              # d nu / d chi
    omn = 1.0 - nu
    g = (1.0 - 7.0 * nu / 16.0) / (omn * omn)
    gp = (25.0 - 7.0 * nu) / (16.0 * omn * omn * omn)
    m = _expit((nu - NU_BAR) / M0)
    mp = m * (1.0 - m) / M0
    d2 = delta * delta
    # pressure: delta Z and delta^2 dZ/dnu
    dZ = delta + 2.0 * (1.0 - m) * nu * g * delta + m * (NU_C + nu)
    d2Zp = 2.0 * ((1.0 - m) * (g + nu * gp) * d2 + m * NU_C
                  + mp * (0.5 * (NU_C + nu) * delta - nu * g * d2))
    log_Z = math.log(dZ) - log_delta
    zeta = _log_expit(chi) + log_Z
    dzeta = delta / NU_C + x * d2Zp / dZ
    # heat loss times delta: (32/pi^1.5) nu (nu g_l) delta
    I_delta = _C_I * nu * ((1.0 - m) * nu * g * delta + m * 0.5 * (NU_C + nu))
    # conductivity times delta and its chi-derivative times delta
    q = nu * g + 2.0 / 3.0
    kE = _KE_PRE * (nu * nu * g + _KE_B * q * q / g)
    kEp = _KE_PRE * (2.0 * nu * g + nu * nu * gp
                     + _KE_B * (2.0 * q * (g + nu * gp) * g - q * q * gp) / (g * g))
    kd_delta = 1.5 * NU_C * (NU_C + 2.0 * nu)
    kappa_delta = (1.0 - m) * kE * delta + m * kd_delta
    # delta d kappa/d chi = delta dnu [(1-m) kE' + m kd' + m' (kd - kE)], kd' = 4.5 nu_c^2/delta^2
    dkappa_delta = ((1.0 - m) * kEp * delta * dnu + m * 4.5 * NU_C * nu
                    + mp * dnu * (kd_delta - kE * delta))
    return (nu, delta, x, log_Z, zeta, dzeta, I_delta / kappa_delta, dkappa_delta / kappa_delta,
            kappa_delta, I_delta, m, mp * dnu, log_delta)


@nb.njit(cache=True)
def _state_array(chi):
    out = np.empty((_N_STATE, chi.size))
    for i in range(chi.size):
        r = state_scalar(chi[i])
        for k in range(_N_STATE):
            out[k, i] = r[k]
    return out


def state_from_logit(chi):
    """Evaluate the closures at chi = ln(nu/(nu_c - nu)), any real chi (vectorised).

    Quantities diverging as 1/delta are carried as (quantity * delta), their
    logarithms as ln(quantity * delta) - ln(delta) with ln(delta) computed from chi;
    so chi -> +inf (delta far below 1e-300) and chi -> -inf (nu -> 0) are exact limits,
    not overflows.  A numba kernel (:func:`state_scalar`) that the solver's right-hand
    side also calls; agreement with the literal nu-functions above is tested to 1e-12.
    """
    chi = np.asarray(chi, dtype=float)
    a = _state_array(np.ascontiguousarray(chi.ravel()))
    a = a.reshape((_N_STATE,) + chi.shape)
    return ClosureState(*(a[k] for k in range(_N_STATE)))


# ----------------------------------------------------------------------------------
# inversion of the equation of state
def _phi_bounds():
    # zeta(chi) - chi tends to 0 (chi -> -inf) and ln 2 (chi -> +inf); its range on the
    # real line, sampled finely, brackets every root: chi in [zeta - max, zeta - min].
    c = np.linspace(-40.0, 60.0, 200001)
    phi = state_from_logit(c).zeta - c
    return float(phi.min()) - 0.05, float(phi.max()) + 0.05


_PHI_MIN, _PHI_MAX = _phi_bounds()
INVERSION_RTOL = 1e-14


def logit_from_zeta(zeta, rtol=INVERSION_RTOL, maxiter=100):
    """Solve zeta(chi) = ln(n_hat Z(nu)) = zeta for the logit chi (vectorised).

    Safeguarded Newton on a bracket that provably contains the root (zeta - chi is
    bounded on the real line, see ``_phi_bounds``); Newton steps leaving the bracket are
    replaced by bisection.  Stops when |step| <= rtol (1 + |chi|).  zeta is monotone with
    d zeta/d chi >= 0.086 (minimum at nu = 0.7042), so the result is accurate to about
    1e-15 / 0.086 in chi, i.e. ~1e-14 relative in nu and in the gap nu_c - nu.
    Raises ``RuntimeError`` if any element fails to converge (not expected).
    """
    zeta = np.asarray(zeta, dtype=float)
    if np.any(np.isnan(zeta)):
        raise ValueError("zeta (log pressure over temperature) contains NaN")
    lo = zeta - _PHI_MAX
    hi = zeta - _PHI_MIN
    chi = zeta - 0.5 * (_PHI_MIN + _PHI_MAX)
    done = ~np.isfinite(zeta)
    chi = np.where(done, zeta, chi)
    for _ in range(maxiter):
        s = state_from_logit(chi)
        with np.errstate(invalid="ignore"):
            res = np.where(done, 0.0, s.zeta - zeta)
        lo = np.where(res < 0.0, chi, lo)
        hi = np.where(res > 0.0, chi, hi)
        new = chi - res / s.dzeta
        out = ~((new > lo) & (new < hi))
        new = np.where(out, 0.5 * (lo + hi), new)
        with np.errstate(invalid="ignore"):
            step = np.abs(new - chi)
        chi = np.where(done, chi, new)
        done = done | (step <= rtol * (1.0 + np.abs(chi))) | (res == 0.0)
        if np.all(done):
            return chi
    raise RuntimeError("logit_from_zeta: no convergence for "
                       f"{int(np.sum(~done))} of {done.size} values")


def _zeta_from_physical(p_over_T):
    p = np.asarray(p_over_T, dtype=float)
    if np.any(~(p >= 0.0)):
        raise ValueError(f"p_over_T must be >= 0 (and not NaN); got {p_over_T!r}")
    with np.errstate(divide="ignore"):
        return np.log(p) - np.log(N_C)        # P/T = n_c * n_hat Z


def nu_from_pressure(p_over_T):
    """Area fraction nu with pressure(nu, T) / T = p_over_T (inverse of Eqs. 1-2), vectorised.

    ``p_over_T = n Z(nu)`` in units d = 1 (n = 4 nu / pi); 0 gives 0 and +inf gives nu_c.
    Tolerance: relative error in nu below 1e-13 from the dilute limit (p -> 0) to
    close packing, including the nearly flat stretch nu = 0.70-0.71 (tested to 1e-10
    from nu = 1e-8 to nu_c - 1e-12).  Close to nu_c use :func:`gap_from_pressure`,
    since nu itself cannot represent a gap below ~1e-16.
    """
    chi = logit_from_zeta(_zeta_from_physical(p_over_T))
    return _out(NU_C * expit(chi))


def gap_from_pressure(p_over_T):
    """The gap nu_c - nu for pressure over temperature p_over_T, with full relative precision."""
    chi = logit_from_zeta(_zeta_from_physical(p_over_T))
    return _out(NU_C * expit(-chi))
