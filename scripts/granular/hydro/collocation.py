"""Hermite-Simpson collocation equations and their damped Newton solve on a fixed mesh.

The unknowns are packed node by node, (Z_0, ..., Z_N, S, p0); the residual vector holds 5
collocation equations per interval, then the 7 boundary conditions.  Newton works on
:class:`.banded.BandSystem`; in pseudo-arclength mode ln R is an extra unknown and one
arclength equation is appended (the bordered system).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .banded import BandSystem
from .kernels import NVAR, colloc_kernel
from .problem import Problem


def pack(Z, p):
    """The unknowns as one vector, node by node: (Z_0, ..., Z_N, S, p0)."""
    return np.concatenate([Z.T.ravel(), p])


def unpack(v, N):
    """Inverse of :func:`pack` for a mesh of N intervals: (Z (5 x N+1), p) as copies."""
    Z = v[:NVAR * (N + 1)].reshape(N + 1, NVAR).T.copy()
    return Z, v[NVAR * (N + 1):].copy()


def collocation_residual(prob, x, Z, p, with_jacobian=False):
    """Hermite-Simpson (Lobatto IIIA, order 4) residuals, boundary residuals (and Jacobian).

    r_i = Z_{i+1} - Z_i - h_i/6 (f_i + 4 f_{i+1/2} + f_{i+1}),
    Z_{i+1/2} = (Z_i + Z_{i+1})/2 - h_i/8 (f_{i+1} - f_i).  Returns the stacked vector
    (5 per interval, then the 7 boundary conditions) and, if asked, the Jacobian as
    blocks (d r_i/d Z_i, d r_i/d Z_{i+1}, d r_i/d p, boundary blocks) for
    :class:`BandSystem`.

    No tolerance of its own: the residual is exact up to rounding, the Jacobian blocks carry
    the O(sqrt(eps)) error of the kernels' forward differences.  Non-finite values (an iterate
    outside the closures' range) are returned as they are; the Newton solver rejects them.
    """
    r, dZi, dZi1, dP = colloc_kernel(np.ascontiguousarray(x, dtype=float), np.ascontiguousarray(Z),
                                     float(p[0]), prob.R, prob.F, bool(with_jacobian))
    res = np.concatenate([r.ravel(), prob.bc(Z[:, 0], Z[:, -1], p)])
    if not with_jacobian:
        return res
    return res, (dZi, dZi1, dP) + prob.bc_jac(Z[:, 0], Z[:, -1], p)


def collocation_residual_numpy(prob, x, Z, p):
    """Reference implementation of :func:`collocation_residual` with numpy block algebra
    (used by the tests to check the fused numba kernel)."""
    h = np.diff(x)
    fZ, A, B = prob.rhs_jac(Z, p)
    Zm = 0.5 * (Z[:, 1:] + Z[:, :-1]) - 0.125 * h * (fZ[:, 1:] - fZ[:, :-1])
    fm, Am, Bm = prob.rhs_jac(Zm, p)
    r = Z[:, 1:] - Z[:, :-1] - h / 6.0 * (fZ[:, :-1] + fZ[:, 1:] + 4.0 * fm)
    res = np.concatenate([r.T.ravel(), prob.bc(Z[:, 0], Z[:, -1], p)])
    I = np.eye(NVAR)
    hh = h[:, None, None]
    Ai, Ai1 = A[:-1], A[1:]
    dZi = -I - hh / 6.0 * (Ai + 4.0 * Am @ (0.5 * I + hh / 8.0 * Ai))
    dZi1 = I - hh / 6.0 * (Ai1 + 4.0 * Am @ (0.5 * I - hh / 8.0 * Ai1))
    dP = -hh / 6.0 * (B[:-1] + B[1:] + 4.0 * (Bm - hh / 8.0 * Am @ (B[1:] - B[:-1])))
    return res, (dZi, dZi1, dP) + prob.bc_jac(Z[:, 0], Z[:, -1], p)


def lnR_derivative(prob, x, Z, p, res0):
    """d(residual)/d(ln R) by a forward difference (R enters only the heat-loss term).

    ``res0`` is the residual at ``prob.R``.  Step 1e-7 in ln R: relative error ~1e-7 (truncation)
    plus ~1e-9 (rounding), ample for a Newton border and a tangent.  Zero at R = 0 (ln R is
    not defined there and the residual does not depend on R).
    """
    if prob.R == 0.0:
        return np.zeros_like(res0)
    eps = 1e-7
    pr = Problem(prob.R * math.exp(eps), prob.F, prob.f)
    return (collocation_residual(pr, x, Z, p) - res0) / eps


class TimeLimitReached(Exception):
    """The solve's deadline passed (``time.perf_counter()`` beyond it): raised from inside Newton, so
    that no single long step of the continuation or the final solve overruns the time limit."""


def check_deadline(deadline):
    """Raise TimeLimitReached once ``time.perf_counter()`` passes ``deadline`` (None: no limit)."""
    if deadline is not None and time.perf_counter() > deadline:
        raise TimeLimitReached


@dataclass
class NewtonInfo:
    """Outcome of :func:`newton_collocation`: converged, iterations used, reason, last step's scaled norm."""

    converged: bool
    iterations: int
    message: str
    step_norm: float


def scaled_norm(d, v):
    """max_j |d_j| / (1 + |v_j|): a step's size relative to the unknowns (absolute where |v| < 1)."""
    return float(np.max(np.abs(d) / (1.0 + np.abs(v))))


def _newton_system(prob, x, vv, lr, jac, arclength):
    """Residual, arclength residual g, Jacobian blocks, border and problem at packed unknowns vv.

    ``lr`` is ln R in arclength mode (None: R fixed at ``prob.R``); a ln R beyond +-700 gives
    infinite residuals (the caller damps the step).  Returns (res, g, blocks, arc, problem),
    blocks and arc None unless ``jac``.
    """
    N = x.size - 1
    if lr is not None and not (-700.0 < lr < 700.0):
        return np.full(vv.size, np.inf), np.inf, None, None, prob
    pr = prob if lr is None else Problem(math.exp(lr), prob.F, prob.f)
    Zc, pc = unpack(vv, N)
    with np.errstate(all="ignore"):
        out = collocation_residual(pr, x, Zc, pc, with_jacobian=jac)
        res, blocks = out if jac else (out, None)
        g = 0.0
        arc = None
        if lr is not None:
            lam_k, v_k, tau_v, tau_l, ds, wgt = arclength
            g = float(np.dot(wgt * tau_v, vv - v_k) + tau_l * (lr - lam_k) - ds)
            if jac:
                arc = (wgt * tau_v, tau_l, lnR_derivative(pr, x, Zc, pc, res))
    return res, g, blocks, arc, pr


def _with_lnR(vv, lr):
    """The Newton unknowns: packed vector, with ln R appended in arclength mode."""
    return vv if lr is None else np.concatenate([vv, [lr]])


def newton_collocation(prob, x, Z, p, *, xtol=1e-10, maxiter=30, lam_min=1e-5, arclength=None, deadline=None):
    """Damped Newton solve of the collocation equations on a fixed mesh.

    Affine-invariant damping (Deuflhard's natural monotonicity test): a step of
    length lam is accepted when the simplified correction J^-1 F(v + lam dv), computed
    with the same LU factors, is smaller in the scaled norm than (1 - lam/4) |dv|;
    otherwise lam is halved.  Scaled norm: max_j |dv_j| / (1 + |v_j|).  Converged when
    the Newton correction has scaled norm <= xtol.  Fails (converged=False, with the
    reason) when lam < lam_min, after maxiter iterations, on a singular Jacobian, or
    when the residual is not finite at the starting point.

    ``arclength=(lam_k, v_k, tau_v, tau_lam, ds, weight)`` turns on pseudo-arclength
    mode: ln R becomes an unknown (returned as ``prob.R``) and the equation
    <tau, (v - v_k, ln R - lam_k)>_w = ds is appended (bordered sparse system).
    ``deadline`` (a ``time.perf_counter()`` value): TimeLimitReached is raised before any
    iteration or damping step that starts after it.
    Returns (Z, p, prob, NewtonInfo).
    """
    N = x.size - 1
    v = pack(Z, p)
    lnR = math.log(prob.R) if arclength is not None else None

    lam = 1.0
    norm = np.inf
    for it in range(1, maxiter + 1):
        check_deadline(deadline)
        F0, g0, blocks, arc, pr = _newton_system(prob, x, v, lnR, True, arclength)
        if not (np.all(np.isfinite(F0)) and np.isfinite(g0)):
            return Z, p, prob, NewtonInfo(False, it, "non-finite residual", np.inf)
        try:
            lu = BandSystem(N, blocks, arc)
            dv = lu.solve(F0, g0)
        except (RuntimeError, ValueError):
            return Z, p, prob, NewtonInfo(False, it, "singular Jacobian", np.inf)
        if not np.all(np.isfinite(dv)):
            return Z, p, prob, NewtonInfo(False, it, "singular Jacobian", np.inf)
        u = _with_lnR(v, lnR)
        norm = scaled_norm(dv, u)
        if norm <= xtol:
            u = u + dv
            v, lnR = (u, None) if lnR is None else (u[:-1], u[-1])
            Zc, pc = unpack(v, N)
            pr = prob if lnR is None else Problem(math.exp(lnR), prob.F, prob.f)
            return Zc, pc, pr, NewtonInfo(True, it, "converged", norm)
        lam = min(1.0, 2.0 * lam)
        while True:
            check_deadline(deadline)
            ut = u + lam * dv
            vt, lt = (ut, None) if lnR is None else (ut[:-1], ut[-1])
            Ft, gt, _, _, _ = _newton_system(prob, x, vt, lt, False, arclength)
            ok = bool(np.all(np.isfinite(Ft)) and np.isfinite(gt))
            if ok:
                dbar = lu.solve(Ft, gt)
                nbar = scaled_norm(dbar, u)
                ok = np.isfinite(nbar) and nbar <= (1.0 - 0.25 * lam) * norm
            if ok:
                v, lnR = vt, lt
                break
            lam *= 0.5
            if lam < lam_min:
                Zc, pc = unpack(v, N)
                return Zc, pc, prob, NewtonInfo(False, it, "damping factor below minimum "
                                                "(no descent)", norm)
    Zc, pc = unpack(v, N)
    return Zc, pc, prob, NewtonInfo(False, maxiter, "maximum Newton iterations reached", norm)


def arc_weight(v):
    """Weights of the arclength inner product at packed unknowns v (same shape as v).

    Relative changes, averaged over the unknowns; beyond |v| = 100 (chi ~ -t in a deepening
    near vacuum, which can grow to 1e60 along a nearly vertical stretch of the branch) changes
    count as changes of ln|v|, so the steps are not limited to growing the vacuum by a fixed
    factor.
    """
    a = np.abs(v)
    damp = 1.0 + np.log(np.maximum(a, 100.0) / 100.0)
    return 1.0 / ((1.0 + a) ** 2 * damp ** 2 * v.size)

