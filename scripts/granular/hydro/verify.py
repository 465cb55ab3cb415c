"""Physical profiles of a collocation solution and its check on the original equations.

Independent of the transformed unknowns: the mass, hydrostatics and heat balance are
integrated by 5-point Gauss-Lobatto quadrature on every mesh interval and compared with the
closures' equation of state and flux.
"""
from __future__ import annotations

import math

import numpy as np

from ..closures import state_from_logit
from .kernels import ICHI, IG, ITH, IY, IMU
from .mesh import estimate_mesh_error, hermite

_LOBATTO_S = np.array([0.0, 0.5 - 0.5 * math.sqrt(3.0 / 7.0), 0.5, 0.5 + 0.5 * math.sqrt(3.0 / 7.0), 1.0])
_LOBATTO_W = 0.5 * np.array([1.0 / 10.0, 49.0 / 90.0, 32.0 / 45.0, 49.0 / 90.0, 1.0 / 10.0])


def derived_profiles(Z):
    """Physical profiles from the unknowns (numpy, any set of points)."""
    s = state_from_logit(Z[ICHI])
    th = Z[ITH]
    log_P = th + s.zeta
    log_kT15 = np.log(s.kappa_delta) - s.log_delta + 1.5 * th       # ln(kappa T^1.5)
    log_IT15 = np.log(np.maximum(s.I_delta, 1e-300)) - s.log_delta + 1.5 * th
    with np.errstate(over="ignore", under="ignore"):
        return dict(y=Z[IY], mu=Z[IMU], theta=th, T=np.exp(th), nu=s.nu, gap=s.delta, n=s.n_hat,
                    log_P=log_P, P=np.exp(log_P), G=Z[IG], q=np.exp(log_kT15) * Z[IG],
                    IT15=np.where(s.I_delta > 0, np.exp(log_IT15), 0.0), exp_arg=-th - s.log_Z)


def lobatto_sample(prob, x, Z, p):
    """The solution at 5 Lobatto points of every interval (nodes shared), with dy/ds."""
    h = np.diff(x)
    xs = (x[:-1, None] + h[:, None] * _LOBATTO_S[None, :]).ravel()
    fZ = prob.rhs(Z, p)
    Zs, _ = hermite(x, Z, fZ, xs)
    fs = prob.rhs(Zs, p)
    w = (h[:, None] * _LOBATTO_W[None, :]).ravel()
    return xs, Zs, fs, w


def verify_solution(prob, x, Z, p):
    """Check a collocation solution against the original equations in integrated form.

    Independent of the transformed unknowns (quadrature with 5-point Gauss-Lobatto on
    every mesh interval, exact for degree 7):

    * ``mass``: |integral n dy - f| / f;
    * ``hydrostatics``: max over the nodes of |P_EOS - (P(0) - F integral_0^y n dy)| / P(0),
      P_EOS = n T Z(nu) from the unknowns (dP/dy = -F n integrated);
    * ``heat``: max over the nodes of |q(y) - R integral_y^1 I T^1.5 dy| / q(0), with
      q = kappa T^1.5 G the flux (the heat equation integrated from the insulating lid;
      at y = 0 this is the global energy balance);
    * ``bc``: largest violation of T(0) = 1, q(1) = 0, y(1) = 1;
    * ``collocation``: largest relative residual of the interpolant (as solve_bvp).
    Returns a dict of these numbers.
    """
    N = x.size - 1
    xs, Zs, fs, w = lobatto_sample(prob, x, Z, p)
    d = derived_profiles(Zs)
    dy = fs[IY] * w                                       # dy = (dy/ds) ds, per sample weight
    m = d["n"] * dy
    # cumulative integrals to the nodes: sum over complete intervals
    per_int = m.reshape(N, 5).sum(axis=1)
    mu_nodes = np.concatenate([[0.0], np.cumsum(per_int)])
    mass = float(mu_nodes[-1])
    dn = derived_profiles(Z)
    P0 = float(dn["P"][0])
    hyd = float(np.max(np.abs(dn["P"] - (P0 - prob.F * mu_nodes))) / P0)
    loss = (prob.R * d["IT15"] * dy).reshape(N, 5).sum(axis=1)
    from_top = np.concatenate([np.cumsum(loss[::-1])[::-1], [0.0]])
    q = dn["q"]
    q0 = float(q[0])
    if prob.R > 0.0 and q0 > 0.0:
        heat = float(np.max(np.abs(q - from_top)) / q0)
    else:
        heat = float(np.max(np.abs(q)))
    bc = float(max(abs(Z[ITH, 0]), abs(q[-1]) / max(q0, 1e-300) if q0 > 0 else abs(Z[IG, -1]),
                   abs(Z[IY, -1] - 1.0)))
    coll = float(np.max(estimate_mesh_error(prob, x, Z, p)))
    return dict(mass=abs(mass - prob.f) / prob.f, hydrostatics=hyd, heat=heat, bc=bc,
                collocation=coll, mass_integral=mass, heat_flux_wall=q0,
                heat_loss_integral=float(from_top[0]))


def compare_in_s(a, b):
    """Differences of solution a from solution b at b's nodes (same coordinate s)."""
    (pa, xa, Za, ppa), (pb, xb, Zb, ppb) = a, b
    fa = pa.rhs(Za, ppa)
    Zai, _ = hermite(xa, Za, fa, xb)
    na = state_from_logit(Zai[ICHI]).n_hat
    nb = state_from_logit(Zb[ICHI]).n_hat
    qa = derived_profiles(Za[:, :1])["q"][0]
    qb = derived_profiles(Zb[:, :1])["q"][0]
    lid_b = ppb[1] - log_pressure_drop(Zb, ppb)                  # ln P_lid of b
    comp = dict(theta=float(np.max(np.abs(Zai[ITH] - Zb[ITH]))),
                y=float(np.max(np.abs(Zai[IY] - Zb[IY]))),
                n=float(np.max(np.abs(na - nb))),
                heat_flux_wall=float(abs(qa - qb) / max(abs(qb), 1e-300)) if qb != 0 else float(abs(qa)),
                log_P_lid=float(abs((ppa[1] - log_pressure_drop(Za, ppa)) - lid_b) / max(1.0, abs(lid_b))))
    return comp


def log_pressure_drop(Z, p):
    """t(1) = ln(P(0) / P_lid) of a solution."""
    s = state_from_logit(Z[ICHI, -1:])
    return float(p[1] - Z[ITH, -1] - s.zeta[0])

