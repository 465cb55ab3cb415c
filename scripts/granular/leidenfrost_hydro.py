"""Static granular hydrodynamics of the granular Leidenfrost state (paper Eqs. 7-8, SPEC.md).

Dimensionless problem (y in units of H, T of T_b, n of n_c, P of n_c T_b)::

    dP/dy = -F n,    d/dy( kappa(nu) T^1/2 dT/dy ) = R I(nu) T^3/2,
    P = n T Z(nu),   nu = NU_C n,   I(nu) = (32/pi^1.5) nu^2 g_l(nu),
    T(0) = 1,  heat flux zero at the lid y = 1,  integral_0^1 n dy = f.

Formulation (why the naive solve in y fails and what is solved instead)
---------------------------------------------------------------------
For the paper's cases T falls by five orders of magnitude, the cluster comes
within ~1e-4..1e-3 of close packing and above it lies an isothermal atmosphere
with scale height T/F ~ 1e-5, so the lid pressure is ~exp(-10^4) of F f: it is
not representable, nor is the mass above the cluster (the mass coordinate
mu in [0, f] hits the same wall: the vacuum is a sliver of width exp(-10^4)
at mu = f).  The solver therefore works with logarithms throughout:

* unknowns as functions of a computational coordinate s in [0, 1]:
  ``y`` (height), ``theta = ln T``, ``chi = ln(nu/(nu_c - nu))`` (the logit of
  the area fraction: full relative precision for nu -> 0 *and* for the gap
  nu_c - nu -> 0), ``G = -d ln T/dy`` (the log-temperature gradient; the heat
  flux is q = kappa T^1.5 G) and the mass coordinate ``mu``; two unknown
  parameters ``S`` (length of the coordinate) and ``p0 = ln P(0)``.
* ``t = ln(P(0)/P) = p0 - theta - zeta(chi)`` is the log-pressure drop; in the
  vacuum it grows linearly in y with slope F/T ~ 1e5 and reaches ~1e4 at the lid:
  ln P_lid = p0 - t(1) is reported, P_lid itself may underflow to 0.
* the coordinate is ds/dy = S^-1 [alpha + beta (dt/dy) / (t_c + t)]: it is the
  height where the pressure changes slowly (hot gas, cluster) and the logarithm of
  the log-pressure drop across the cluster's top and the vacuum, so that neither the
  thin top of the cluster (width ~ T/F in y) nor the vacuum (10^4 in t) is squeezed.
* equations (' = d/dy, then times dy/ds = S / [alpha + beta t'/(t_c + t)]):
  y' = 1,  theta' = -G,  t' = F/(T Z),  chi' = (G - t')/zeta_chi,
  G' = 1.5 G^2 - R I/kappa - G (ln kappa)_chi chi',  mu' = n.
  The G equation is the Riccati form of the heat equation (q = kappa T^1.5 G):
  integrated from the lid down it is stable, and it keeps every unknown O(1..sqrt R).
* boundary conditions: y(0) = 0, theta(0) = 0, t(0) = 0, mu(0) = 0; y(1) = 1,
  G(1) = 0 (no flux through the lid), mu(1) = f (mass).

Numerical method: 4th-order Lobatto IIIA (Hermite-Simpson) collocation, damped
Newton with Deuflhard's natural monotonicity test, residual-based mesh
equidistribution; continuation in R from the exact isothermal (R = 0) profile.
Every returned solution is verified on the original equations in integrated form
(hydrostatics, global and local heat balance, mass, boundary conditions) and its
error is estimated from a solve on the mesh with every interval halved.
"""
from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field, asdict

import numpy as np
import scipy.sparse as sp
from scipy.optimize import brentq
from scipy.sparse.linalg import splu

from .closures import NU_C, N_C, logit_from_zeta, state_from_logit

__all__ = [
    "LeidenfrostSolution", "LeidenfrostError", "validate_parameters", "isothermal_profile",
    "collocation_residual", "newton_collocation", "estimate_mesh_error", "adapt_mesh",
    "solve_on_mesh", "continuation_in_R", "verify_solution", "solve_leidenfrost",
    "params_from_md_run", "solve_md_run", "solution_to_dataset",
]

# coordinate weights: ds/dy ~ ALPHA + BETA t'/(T_C + t)
ALPHA, BETA, T_C, GAMMA = 1.0, 1.0, 1.0, 2.0
NVAR, NPAR = 5, 2
IY, ITH, ICHI, IG, IMU = range(NVAR)
_EXP_MAX = 700.0


class LeidenfrostError(ValueError):
    """Bad input to the Leidenfrost solver (names the parameter)."""


# ----------------------------------------------------------------------------------
# input
def validate_parameters(R, F, f):
    """Check (R, F, f) before any work; raise LeidenfrostError naming the parameter.

    R >= 0 and F >= 0 finite, 0 < f < 1 (f = mean nu / nu_c must stay below close packing).
    Returns the three values as floats.
    """
    out = []
    for name, v in (("R", R), ("F", F), ("f", f)):
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise LeidenfrostError(f"parameter {name} must be a real number; got {v!r}") from None
        if not math.isfinite(x):
            raise LeidenfrostError(f"parameter {name} must be finite; got {v!r}")
        out.append(x)
    R, F, f = out
    if R < 0:
        raise LeidenfrostError(f"parameter R = (1-r) H^2/d^2 must be >= 0; got {R!r}")
    if F < 0:
        raise LeidenfrostError(f"parameter F = m g H / T_b must be >= 0; got {F!r}")
    if not (0.0 < f < 1.0):
        raise LeidenfrostError(f"parameter f = mean(nu)/nu_c must satisfy 0 < f < 1; got {f!r}")
    return R, F, f


# ----------------------------------------------------------------------------------
# R = 0: isothermal hydrostatics
def isothermal_profile(F, f, n_points=400):
    """Exact R = 0 solution (T = 1): hydrostatic n(y) from dP/dy = -F n, P = n Z(nu).

    Pressure is the variable: on a grid uniform in ln P between P_lid and
    P_0 = P_lid + F f, nu follows from the inverted equation of state and the
    height from y = integral dmu / n with mu = (P_0 - P)/F (trapezoid rule on the
    ln P grid, refined until y is stable to 1e-9); P_lid is found by Brent's method
    on ln P_lid so that y(lid) = 1.  F = 0 gives the uniform state nu = f nu_c.

    Returns dict with y, chi, mu, P (arrays, wall to lid) and p0 = ln P_0.
    Accuracy ~1e-8 in y at n_points = 400 (the guess for the BVP; the R -> 0
    test uses an independent ODE integration).
    """
    F, f = float(F), float(f)
    if F == 0.0:
        chi0 = math.log(f / (1.0 - f))
        y = np.linspace(0.0, 1.0, n_points)
        s = state_from_logit(np.full(n_points, chi0))
        P = float(s.n_hat[0] * math.exp(s.log_Z[0]))
        return dict(y=y, chi=np.full(n_points, chi0), mu=f * y, P=np.full(n_points, P),
                    p0=math.log(P))
    u = np.linspace(0.0, 1.0, n_points)

    def profile(lp_lid):
        p_lid = math.exp(lp_lid)
        P0 = p_lid + F * f
        lam = math.log(P0 / p_lid)
        psi = math.log(P0) - u * lam
        chi = logit_from_zeta(psi)
        n = state_from_logit(chi).n_hat
        mu = -np.expm1(psi - math.log(P0)) * P0 / F            # (P0 - P)/F, no cancellation
        dmu = np.diff(mu)
        y = np.concatenate([[0.0], np.cumsum(0.5 * (1.0 / n[1:] + 1.0 / n[:-1]) * dmu)])
        return y, chi, mu, np.exp(psi), math.log(P0)

    lo, hi = -80.0, 30.0
    lp = brentq(lambda a: profile(a)[0][-1] - 1.0, lo, hi, xtol=1e-13, rtol=1e-13)
    y, chi, mu, P, p0 = profile(lp)
    return dict(y=y / y[-1], chi=chi, mu=mu, P=P, p0=p0)


# ----------------------------------------------------------------------------------
# the ODE system in the computational coordinate
class _Problem:
    """Right-hand side, boundary conditions and their Jacobians for given (R, F, f)."""

    def __init__(self, R, F, f):
        self.R, self.F, self.f = float(R), float(F), float(f)

    def derived(self, Z, p):
        th, chi, G = Z[ITH], Z[ICHI], Z[IG]
        s = state_from_logit(chi)
        t = p[1] - th - s.zeta
        a = self.F * np.exp(np.minimum(-th - s.log_Z, _EXP_MAX))       # dt/dy = F / (T Z)
        dchi = (G - a) / s.dzeta
        dm = s.dm * dchi
        w = (ALPHA + BETA * a / (T_C + np.maximum(t, -0.5 * T_C))       # ds/dy up to S
             + GAMMA * (np.sqrt(dm * dm + 1.0) - 1.0))
        return s, t, a, w, dchi

    def rhs(self, Z, p):
        s, t, a, w, dchi = self.derived(Z, p)
        G = Z[IG]
        dG = 1.5 * G * G - self.R * s.I_over_kappa - G * s.dlog_kappa * dchi
        SJ = p[0] / w
        out = np.empty_like(Z)
        out[IY] = SJ
        out[ITH] = -SJ * G
        out[ICHI] = SJ * dchi
        out[IG] = SJ * dG
        out[IMU] = SJ * s.n_hat
        return out

    def rhs_jac(self, Z, p, f0=None):
        """Forward-difference Jacobians df/dZ (5x5 per point) and df/dp (5x2 per point)."""
        if f0 is None:
            f0 = self.rhs(Z, p)
        m = Z.shape[1]
        A = np.empty((m, NVAR, NVAR))
        B = np.empty((m, NVAR, NPAR))
        eps = math.sqrt(np.finfo(float).eps)
        for j in range(NVAR):
            h = eps * (1.0 + np.abs(Z[j]))
            Zp = Z.copy()
            Zp[j] += h
            A[:, :, j] = ((self.rhs(Zp, p) - f0) / h).T
        for k in range(NPAR):
            h = eps * (1.0 + abs(p[k]))
            pp = p.copy()
            pp[k] += h
            B[:, :, k] = ((self.rhs(Z, pp) - f0) / h).T
        return A, B

    def bc(self, za, zb, p):
        s0 = state_from_logit(za[ICHI:ICHI + 1])
        return np.array([za[IY], za[ITH], s0.zeta[0] - p[1] - za[ITH], za[IMU],
                         zb[IY] - 1.0, zb[IG], zb[IMU] - self.f])

    def bc_jac(self, za, zb, p):
        Ja = np.zeros((7, NVAR))
        Jb = np.zeros((7, NVAR))
        Jp = np.zeros((7, NPAR))
        s0 = state_from_logit(za[ICHI:ICHI + 1])
        Ja[0, IY] = 1.0
        Ja[1, ITH] = 1.0
        Ja[2, ICHI] = s0.dzeta[0]
        Ja[2, ITH] = -1.0
        Jp[2, 1] = -1.0
        Ja[3, IMU] = 1.0
        Jb[4, IY] = 1.0
        Jb[5, IG] = 1.0
        Jb[6, IMU] = 1.0
        return Ja, Jb, Jp


# ----------------------------------------------------------------------------------
# collocation
def _midpoints(prob, x, Z, p, fZ):
    h = np.diff(x)
    Zm = 0.5 * (Z[:, 1:] + Z[:, :-1]) - 0.125 * h * (fZ[:, 1:] - fZ[:, :-1])
    return h, Zm, prob.rhs(Zm, p)


def collocation_residual(prob, x, Z, p):
    """Hermite-Simpson (Lobatto IIIA, order 4) residuals and boundary residuals.

    r_i = Z_{i+1} - Z_i - h_i/6 (f_i + 4 f_{i+1/2} + f_{i+1}),
    Z_{i+1/2} = (Z_i + Z_{i+1})/2 - h_i/8 (f_{i+1} - f_i).  Returns the stacked vector
    (5 per interval, then the 7 boundary conditions) and the pieces for the Jacobian.
    """
    fZ = prob.rhs(Z, p)
    h, Zm, fm = _midpoints(prob, x, Z, p, fZ)
    r = Z[:, 1:] - Z[:, :-1] - h / 6.0 * (fZ[:, :-1] + fZ[:, 1:] + 4.0 * fm)
    bc = prob.bc(Z[:, 0], Z[:, -1], p)
    return np.concatenate([r.T.ravel(), bc]), (fZ, h, Zm, fm)


def _jacobian(prob, x, Z, p, parts):
    fZ, h, Zm, fm = parts
    N = x.size - 1
    A, B = prob.rhs_jac(Z, p, fZ)
    Am, Bm = prob.rhs_jac(Zm, p, fm)
    I = np.eye(NVAR)
    hh = h[:, None, None]
    Ai, Ai1 = A[:-1], A[1:]
    Bi, Bi1 = B[:-1], B[1:]
    dZi = -I - hh / 6.0 * (Ai + 4.0 * Am @ (0.5 * I + hh / 8.0 * Ai))
    dZi1 = I - hh / 6.0 * (Ai1 + 4.0 * Am @ (0.5 * I - hh / 8.0 * Ai1))
    dP = -hh / 6.0 * (Bi + Bi1 + 4.0 * (Bm - hh / 8.0 * Am @ (Bi1 - Bi)))
    nz = NVAR * (N + 1)
    rows_blk = (NVAR * np.arange(N))[:, None, None] + np.arange(NVAR)[None, :, None]
    cols_i = (NVAR * np.arange(N))[:, None, None] + np.arange(NVAR)[None, None, :]
    rows = [np.broadcast_to(rows_blk, dZi.shape).ravel(), np.broadcast_to(rows_blk, dZi.shape).ravel(),
            np.broadcast_to(rows_blk, dP.shape).ravel()]
    cols = [np.broadcast_to(cols_i, dZi.shape).ravel(), np.broadcast_to(cols_i + NVAR, dZi.shape).ravel(),
            np.broadcast_to(nz + np.arange(NPAR)[None, None, :], dP.shape).ravel()]
    vals = [dZi.ravel(), dZi1.ravel(), dP.ravel()]
    Ja, Jb, Jp = prob.bc_jac(Z[:, 0], Z[:, -1], p)
    rb = NVAR * N + np.arange(7)
    for Jm, c0 in ((Ja, 0), (Jb, NVAR * N), (Jp, nz)):
        rr, cc = np.nonzero(Jm)
        rows.append(rb[rr])
        cols.append(c0 + cc)
        vals.append(Jm[rr, cc])
    n = nz + NPAR
    return sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(n, n))


def _pack(Z, p):
    return np.concatenate([Z.T.ravel(), p])


def _unpack(v, N):
    Z = v[:NVAR * (N + 1)].reshape(N + 1, NVAR).T.copy()
    return Z, v[NVAR * (N + 1):].copy()


@dataclass
class NewtonInfo:
    converged: bool
    iterations: int
    message: str
    step_norm: float


def newton_collocation(prob, x, Z, p, *, xtol=1e-10, maxiter=40, lam_min=1e-6):
    """Damped Newton solve of the collocation equations on a fixed mesh.

    Affine-invariant damping (Deuflhard's natural monotonicity test): a step of
    length lam is accepted when the simplified correction J^-1 F(v + lam dv), computed
    with the same LU factors, is smaller in the scaled norm than (1 - lam/4) |dv|;
    otherwise lam is reduced (predicted from the contraction, at least halved).
    Scaled norm: max_j |dv_j| / (1 + |v_j|).  Converged when the full Newton step
    (lam = 1) has scaled norm <= xtol.  Fails (converged=False, with the reason) when
    lam < lam_min, after maxiter iterations, on a singular Jacobian, or when the
    residual becomes non-finite for every damping factor.
    """
    N = x.size - 1
    v = _pack(Z, p)
    lam = 1.0
    norm = np.inf
    for it in range(1, maxiter + 1):
        Zc, pc = _unpack(v, N)
        with np.errstate(all="ignore"):
            F0, parts = collocation_residual(prob, x, Zc, pc)
            if not np.all(np.isfinite(F0)):
                return Z, p, NewtonInfo(False, it, "non-finite residual", np.inf)
            J = _jacobian(prob, x, Zc, pc, parts)
        try:
            lu = splu(J)
        except RuntimeError:
            return Z, p, NewtonInfo(False, it, "singular Jacobian", np.inf)
        dv = -lu.solve(F0)
        if not np.all(np.isfinite(dv)):
            return Z, p, NewtonInfo(False, it, "singular Jacobian", np.inf)
        scale = 1.0 + np.abs(v)
        norm = float(np.max(np.abs(dv) / scale))
        if norm <= xtol:
            v = v + dv
            Zc, pc = _unpack(v, N)
            return Zc, pc, NewtonInfo(True, it, "converged", norm)
        lam = min(1.0, 2.0 * lam)
        while True:
            vt = v + lam * dv
            Zt, pt = _unpack(vt, N)
            with np.errstate(all="ignore"):
                Ft, _ = collocation_residual(prob, x, Zt, pt)
            ok = np.all(np.isfinite(Ft))
            if ok:
                dbar = -lu.solve(Ft)
                nbar = float(np.max(np.abs(dbar) / scale))
                ok = np.isfinite(nbar) and nbar <= (1.0 - 0.25 * lam) * norm
            if ok:
                v = vt
                if lam == 1.0 and nbar <= xtol:
                    v = vt + dbar
                    Zc, pc = _unpack(v, N)
                    return Zc, pc, NewtonInfo(True, it, "converged", nbar)
                break
            lam *= 0.5
            if lam < lam_min:
                Zc, pc = _unpack(v, N)
                return Zc, pc, NewtonInfo(False, it, "damping factor below minimum (no descent)", norm)
    Zc, pc = _unpack(v, N)
    return Zc, pc, NewtonInfo(False, maxiter, "maximum Newton iterations reached", norm)


def _hermite(x, Z, fZ, xq):
    """C1 cubic Hermite interpolant of the collocation solution and its derivative at xq."""
    i = np.clip(np.searchsorted(x, xq, side="right") - 1, 0, x.size - 2)
    h = x[i + 1] - x[i]
    s = (xq - x[i]) / h
    z0, z1, d0, d1 = Z[:, i], Z[:, i + 1], fZ[:, i] * h, fZ[:, i + 1] * h
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    val = h00 * z0 + h10 * d0 + h01 * z1 + h11 * d1
    der = ((6 * s**2 - 6 * s) * z0 + (3 * s**2 - 4 * s + 1) * d0 + (-6 * s**2 + 6 * s) * z1
           + (3 * s**2 - 2 * s) * d1) / h
    return val, der


def estimate_mesh_error(prob, x, Z, p):
    """Relative residual of the C1 cubic interpolant per interval (scipy's solve_bvp measure).

    The collocation conditions make the residual r = z' - f(z) vanish at the nodes and
    midpoints; it is sampled at the interior Lobatto points x_i + h/2 (1 +- sqrt(3/7)),
    divided by (1 + |f|) componentwise and combined into an rms over the interval and
    over components (5-point Lobatto quadrature).  It is O(h^3) in smooth regions.
    """
    with np.errstate(all="ignore"):
        fZ = prob.rhs(Z, p)
        h = np.diff(x)
        c = 0.5 * math.sqrt(3.0 / 7.0)
        out = []
        for off in (0.5 - c, 0.5 + c):
            xq = x[:-1] + off * h
            val, der = _hermite(x, Z, fZ, xq)
            fq = prob.rhs(val, p)
            out.append((der - fq) / (1.0 + np.abs(fq)))
        r2 = (49.0 / 90.0) * (out[0] ** 2 + out[1] ** 2) * 0.5
        rms = np.sqrt(np.sum(r2, axis=0) / (49.0 / 90.0))
    return np.where(np.isfinite(rms), rms, np.inf)


def adapt_mesh(x, err, tol, *, order=3.0, n_min=60, n_max=20000, safety=0.5, coarsen=True):
    """New mesh equidistributing the predicted step h_new = h (safety tol / err)^(1/order).

    The node density 1/h_new (piecewise constant) is smoothed so that neighbouring
    intervals differ by at most a factor 2, and new nodes are placed at equal
    increments of its integral.  Without ``coarsen`` no interval grows.  The number of
    nodes is clipped to [n_min, n_max]; returns the new mesh (a 1-d array on [0, 1]).
    """
    h = np.diff(x)
    e = np.maximum(err, 1e-300)
    fac = (safety * tol / e) ** (1.0 / order)
    fac = np.clip(fac, 0.05, 4.0 if coarsen else 1.0)
    rho = 1.0 / (h * fac)
    for _ in range(3):                                   # limit density jumps to x2
        rho[1:] = np.maximum(rho[1:], 0.5 * rho[:-1])
        rho[:-1] = np.maximum(rho[:-1], 0.5 * rho[1:])
    cum = np.concatenate([[0.0], np.cumsum(rho * h)])
    n_int = int(np.clip(math.ceil(cum[-1]), n_min, n_max))
    targets = np.linspace(0.0, cum[-1], n_int + 1)
    xn = np.interp(targets, cum, x)
    xn[0], xn[-1] = 0.0, 1.0
    return xn


def _interpolate(prob, x, Z, p, xn):
    with np.errstate(all="ignore"):
        fZ = prob.rhs(Z, p)
    val, _ = _hermite(x, Z, fZ, xn)
    val[:, 0], val[:, -1] = Z[:, 0], Z[:, -1]
    return val


@dataclass
class MeshSolveInfo:
    converged: bool
    message: str
    newton_iterations: int
    mesh_iterations: int
    max_error: float


def solve_on_mesh(prob, x, Z, p, tol, *, n_max=20000, max_mesh_iter=12, coarsen=True):
    """Newton on a mesh, then residual-based re-meshing, until the mesh error is below tol.

    Each round: :func:`newton_collocation`, :func:`estimate_mesh_error`; if the largest
    interval error exceeds tol, :func:`adapt_mesh` and interpolate.  Fails when Newton
    fails, when the mesh would need more than n_max nodes, or after max_mesh_iter rounds.
    """
    its = 0
    for k in range(1, max_mesh_iter + 1):
        Z, p, info = newton_collocation(prob, x, Z, p)
        its += info.iterations
        if not info.converged:
            return x, Z, p, MeshSolveInfo(False, "Newton: " + info.message, its, k, np.inf)
        err = estimate_mesh_error(prob, x, Z, p)
        emax = float(np.max(err))
        if emax <= tol:
            return x, Z, p, MeshSolveInfo(True, "converged", its, k, emax)
        if x.size - 1 >= n_max:
            return x, Z, p, MeshSolveInfo(False, f"mesh would exceed {n_max} intervals", its, k, emax)
        xn = adapt_mesh(x, err, tol, n_max=n_max, coarsen=coarsen)
        Z = _interpolate(prob, x, Z, p, xn)
        x = xn
    return x, Z, p, MeshSolveInfo(False, f"mesh not adapted after {max_mesh_iter} rounds",
                                  its, max_mesh_iter, emax)


# ----------------------------------------------------------------------------------
# initial guess and continuation
def _guess_from_isothermal(prob, n_points=400):
    iso = isothermal_profile(prob.F, prob.f, n_points)
    y, chi, mu, p0 = iso["y"], iso["chi"], iso["mu"], iso["p0"]
    Z = np.vstack([y, np.zeros_like(y), chi, np.zeros_like(y), mu])
    p = np.array([1.0, p0])
    _, _, _, w, _ = prob.derived(Z, p)
    sig = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(y))])
    p[0] = sig[-1]
    x = sig / sig[-1]
    keep = np.concatenate([[True], np.diff(x) > 1e-12])   # drop coincident nodes
    return x[keep], Z[:, keep], p


@dataclass
class ContinuationInfo:
    converged: bool
    message: str
    steps: int
    failed_steps: int
    R_reached: float
    newton_iterations: int


def continuation_in_R(R, F, f, *, tol=1e-3, R_start=1.0, n_max=20000, max_steps=400,
                      min_step=1e-3, time_limit=None):
    """Natural-parameter continuation in ln R from the exact isothermal profile (R = 0).

    The first target is min(R, R_start), solved from the R = 0 profile; then ln R is
    advanced with a step that doubles after easy solves (<= 6 Newton iterations) and
    is cut to 0.4x after a failed one, with a secant predictor from the last two
    solutions (falling back to the last solution when the secant guess fails).
    Each step is :func:`solve_on_mesh` at tolerance ``tol`` with coarsening allowed.
    Fails when the step falls below ``min_step`` (in ln R), after ``max_steps`` steps,
    or after ``time_limit`` seconds; the last converged state is returned with R_reached.
    Returns (x, Z, p, ContinuationInfo).
    """
    t_start = time.perf_counter()
    prob0 = _Problem(0.0, F, f)
    x, Z, p = _guess_from_isothermal(prob0)
    x, Z, p, info = solve_on_mesh(prob0, x, Z, p, tol, n_max=n_max)
    newton_total = info.newton_iterations
    if not info.converged:
        return x, Z, p, ContinuationInfo(False, "isothermal start: " + info.message, 0, 1, 0.0,
                                         newton_total)
    if R == 0.0:
        return x, Z, p, ContinuationInfo(True, "converged", 0, 0, 0.0, newton_total)
    lr_target = math.log(R)
    lr = None                     # ln R of the current solution (None: R = 0)
    prev = None                   # (lr, x, Z, p) of the solution before
    step = 1.0
    steps = failed = 0
    while steps < max_steps:
        if time_limit is not None and time.perf_counter() - t_start > time_limit:
            return x, Z, p, ContinuationInfo(False, f"time limit {time_limit:g} s reached", steps,
                                             failed, 0.0 if lr is None else math.exp(lr),
                                             newton_total)
        lr_new = min(math.log(min(R, R_start)) if lr is None else lr + step, lr_target)
        prob = _Problem(math.exp(lr_new), F, f)
        guesses = []
        if prev is not None:
            Zp = _interpolate(_Problem(math.exp(prev[0]), F, f), prev[1], prev[2], prev[3], x)
            c = (lr_new - lr) / (lr - prev[0])
            guesses.append((Z + c * (Z - Zp), p + c * (p - prev[3])))
        guesses.append((Z, p))
        ok = False
        for Zg, pg in guesses:
            steps += 1
            xn, Zn, pn, info = solve_on_mesh(prob, x, Zg, pg, tol, n_max=n_max)
            newton_total += info.newton_iterations
            if info.converged:
                ok = True
                break
            failed += 1
        if ok:
            prev = None if lr is None else (lr, x, Z, p)
            x, Z, p, lr = xn, Zn, pn, lr_new
            if lr >= lr_target:
                return x, Z, p, ContinuationInfo(True, "converged", steps, failed, R, newton_total)
            step *= 2.0 if info.newton_iterations <= 6 * info.mesh_iterations else 1.0
        else:
            if lr is None:
                R_start = math.exp(math.log(min(R, R_start)) - 2.0)
                if R_start < 1e-8:
                    break
                continue
            step *= 0.4
            if step < min_step:
                break
    return x, Z, p, ContinuationInfo(False, "continuation in R stalled (step below minimum or too "
                                     "many steps)", steps, failed, 0.0 if lr is None else math.exp(lr),
                                     newton_total)
