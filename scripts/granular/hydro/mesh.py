"""Mesh error estimate, residual-based re-meshing and the Newton-plus-re-meshing loop.

The error measure is scipy ``solve_bvp``'s: the relative residual of the C1 cubic Hermite
interpolant of the collocation solution, sampled inside each interval; new meshes equidistribute
the predicted step.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .collocation import arc_weight, newton_collocation, pack, unpack
from .kernels import NVAR


def hermite(x, Z, fZ, xq):
    """C1 cubic Hermite interpolant of the collocation solution and its derivative at xq.

    ``fZ`` = dZ/ds at the nodes. Points outside [x_0, x_N] are extrapolated from the end
    intervals. Interpolation error O(h^4) (value) and O(h^3) (derivative) for smooth solutions.
    """
    i = np.clip(np.searchsorted(x, xq, side="right") - 1, 0, x.size - 2)
    h = x[i + 1] - x[i]
    s = (xq - x[i]) / h
    z0, z1, d0, d1 = Z[:, i], Z[:, i + 1], fZ[:, i] * h, fZ[:, i + 1] * h
    s2, s3 = s * s, s * s * s
    val = (2 * s3 - 3 * s2 + 1) * z0 + (s3 - 2 * s2 + s) * d0 + (-2 * s3 + 3 * s2) * z1 + (s3 - s2) * d1
    der = ((6 * s2 - 6 * s) * z0 + (3 * s2 - 4 * s + 1) * d0 + (-6 * s2 + 6 * s) * z1
           + (3 * s2 - 2 * s) * d1) / h
    return val, der


def estimate_mesh_error(prob, x, Z, p):
    """Relative residual of the C1 cubic interpolant per interval (scipy's solve_bvp measure).

    The collocation conditions make the residual r = z' - f(z) vanish at the nodes and
    the midpoints; it is sampled at the interior Lobatto points x_i + h/2 (1 +- sqrt(3/7)),
    divided by (1 + |f|) componentwise and combined into an rms over the interval
    (Lobatto quadrature) and the components.  It is O(h^3) in smooth regions.  The part
    below the rounding error of the interpolant's derivative, 64 eps (|z|/h + |f|), is
    discarded, so that refinement cannot chase rounding noise.  Returns one value per
    interval; a non-finite residual (the interpolant leaving the closures' range) gives inf,
    which :func:`adapt_mesh` refines and :func:`solve_on_mesh` never accepts.
    """
    with np.errstate(all="ignore"):
        fZ = prob.rhs(Z, p)
        h = np.diff(x)
        c = 0.5 * math.sqrt(3.0 / 7.0)
        r2 = 0.0
        # rounding floor: the interpolant's derivative carries an error of ~eps |z| / h
        # (large where chi ~ -t is huge in the near vacuum); residuals below it are noise
        zmag = np.maximum(np.abs(Z[:, 1:]), np.abs(Z[:, :-1]))
        for off in (0.5 - c, 0.5 + c):
            val, der = hermite(x, Z, fZ, x[:-1] + off * h)
            fq = prob.rhs(val, p)
            noise = 64.0 * np.finfo(float).eps * (zmag / h + np.abs(fq))
            r = np.maximum(np.abs(der - fq) - noise, 0.0)
            r2 = r2 + (r / (1.0 + np.abs(fq))) ** 2
        rms = np.sqrt(np.sum(0.5 * r2, axis=0))
    return np.where(np.isfinite(rms), rms, np.inf)


def adapt_mesh(x, err, tol, *, order=3.0, n_min=40, n_max=20000, safety=0.5, coarsen=True):
    """New mesh equidistributing the predicted step h_new = h (safety tol / err)^(1/order).

    The node density 1/h_new (piecewise constant) is smoothed so that neighbouring
    intervals differ by at most a factor 2, and new nodes are placed at equal
    increments of its integral.  Without ``coarsen`` no interval grows.  The number of
    intervals is clipped to [n_min, n_max]; returns the new mesh (on [0, 1]).  Each interval
    shrinks by at most x20 and grows by at most x4 per call, so one call need not reach tol:
    :func:`solve_on_mesh` repeats it.  Errors of 0 or below 1e-300 count as 1e-300; an infinite
    error gives the largest refinement.
    """
    h = np.diff(x)
    e = np.maximum(err, 1e-300)
    fac = np.clip((safety * tol / e) ** (1.0 / order), 0.05, 4.0 if coarsen else 1.0)
    rho = 1.0 / (h * fac)
    for _ in range(3):                                   # limit density jumps to x2
        rho[1:] = np.maximum(rho[1:], 0.5 * rho[:-1])
        rho[:-1] = np.maximum(rho[:-1], 0.5 * rho[1:])
    cum = np.concatenate([[0.0], np.cumsum(rho * h)])
    n_int = int(np.clip(math.ceil(cum[-1]), n_min, n_max))
    xn = np.interp(np.linspace(0.0, cum[-1], n_int + 1), cum, x)
    xn[0], xn[-1] = 0.0, 1.0
    return xn


def interpolate(prob, x, Z, p, xn):
    """The collocation solution on a new mesh xn by its C1 cubic Hermite interpolant (end points kept exactly).

    Error O(h^4) of the old mesh where the solution is smooth: a starting guess for Newton, not a
    solution on xn.
    """
    with np.errstate(all="ignore"):
        fZ = prob.rhs(Z, p)
    val, _ = hermite(x, Z, fZ, xn)
    val[:, 0], val[:, -1] = Z[:, 0], Z[:, -1]
    return val


def interp_linear(x, v, xn):
    """Linear interpolation of a packed vector (tangent, previous point) to mesh xn."""
    N = x.size - 1
    Z, p = unpack(v, N)
    return pack(np.vstack([np.interp(xn, x, Z[j]) for j in range(NVAR)]), p)


@dataclass
class MeshSolveInfo:
    """Outcome of :func:`solve_on_mesh`: converged, reason, Newton iterations, rounds, largest mesh error."""

    converged: bool
    message: str
    newton_iterations: int
    mesh_iterations: int
    max_error: float


def solve_on_mesh(prob, x, Z, p, tol, *, n_max=20000, max_mesh_iter=10, coarsen=True, xtol=None,
                  arclength=None, deadline=None):
    """Newton on a mesh, then residual-based re-meshing, until the mesh error is below tol.

    Each round: :func:`newton_collocation`, :func:`estimate_mesh_error`; if the largest
    interval error exceeds tol, :func:`adapt_mesh` and interpolate (in arclength mode
    later solves keep R free on the hyperplane through the point found).  Fails when
    Newton fails, when the mesh would need more than n_max intervals, or after
    max_mesh_iter rounds.  ``deadline``: see :func:`newton_collocation` (TimeLimitReached).
    Returns (x, Z, p, prob, arclength, MeshSolveInfo).
    """
    its = 0
    emax = np.inf
    if xtol is None:
        xtol = max(1e-3 * tol, 1e-12)
    for k in range(1, max_mesh_iter + 1):
        Z, p, prob, info = newton_collocation(prob, x, Z, p, xtol=xtol, arclength=arclength, deadline=deadline)
        its += info.iterations
        if not info.converged:
            return x, Z, p, prob, arclength, MeshSolveInfo(False, "Newton: " + info.message, its, k,
                                                           np.inf)
        err = estimate_mesh_error(prob, x, Z, p)
        emax = float(np.max(err))
        if emax <= tol:
            return x, Z, p, prob, arclength, MeshSolveInfo(True, "converged", its, k, emax)
        if x.size - 1 >= n_max:
            break
        # coarsen only in the first round: afterwards refine only, so that the rounds
        # cannot oscillate between meshes
        xn = adapt_mesh(x, err, tol, n_max=n_max, coarsen=coarsen and k == 1)
        Zn = interpolate(prob, x, Z, p, xn)
        if arclength is not None:
            # re-solve on the new mesh on the hyperplane through the point just found
            # (ds = 0): keeping the old anchor would let the point slide along a steep
            # branch and the mesh chase it, and a natural solve at fixed R is
            # ill-conditioned where the branch is nearly vertical
            tau_v = interp_linear(x, arclength[2], xn)
            v_new = pack(Zn, p)
            arclength = (math.log(prob.R), v_new, tau_v, arclength[3], 0.0, arc_weight(v_new))
        Z = Zn
        x = xn
    return x, Z, p, prob, arclength, MeshSolveInfo(
        False, f"mesh error {emax:.2g} > tol after {k} rounds (at most {n_max} intervals)", its, k, emax)


def halve_intervals(x):
    """The mesh x with the midpoint of every interval added (the error estimate's refined mesh)."""
    return np.sort(np.concatenate([x, 0.5 * (x[1:] + x[:-1])]))

