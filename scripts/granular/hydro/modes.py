"""Linear modes of the static Leidenfrost state (docs/hydrodynamics.md, "Linear modes").

The one-dimensional time-dependent hydrodynamics (paper Eq. 6 with the stress of its text) in
Lagrangian form about the static profile, dimensionless with y in H, T in T_b, n in n_c, P in
n_c T_b and time in H / sqrt(T_b) (velocity in sqrt(T_b))::

    n Dv/Dt = d sigma/dy - F n,        sigma = -P + eps (mu + eta) T^1/2 dv/dy,
    n DT/Dt = eps [ -dq/dy - R I(nu) T^1.5 ] + sigma dv/dy,     q = -kappa T^1/2 dT/dy,

with eps = 1 / (n_c H / d): the static state does not depend on eps, the dynamics does
(conduction and viscosity act on the time scale H^2 n / (kappa T^1/2 d) relative to the
acoustic H / sqrt(T_b)). Perturbing every mass element by a displacement xi(y), velocity
v = d xi/dt and Lagrangian temperature perturbation theta = Delta ln T, with a = Delta ln n =
-d xi/dy::

    d xi/dt = v
    n dv/dt = d/dy [ PK dxi/dy - P theta + eps (eta + mu) T^1/2 dv/dy ]
    n T dtheta/dt = -eps d(Delta q)/dy - eps R S [ (lam_I - 1) a + 1.5 theta ] - P dv/dy
    Delta q = q [ (lam_kappa + 1) a + theta / 2 ] - kappa T^1/2 d(T theta)/dy

(fields of :class:`granular.hydro.background.Background`; viscous heating is quadratic in v and
drops out, compression work -P dv/dy stays). Boundary conditions: xi = v = 0 at the wall and the
lid, Delta T = 0 at the thermal wall (T_b fixed; or a temperature jump, ``wall_jump``), Delta q = 0
at the lid; the total mass is fixed by the Lagrangian form itself. A mode xi ~ exp(lambda t): oscillation frequency Im lambda,
amplitude decay rate -Re lambda.

Discretisation: finite volumes on the background's nodes, second order: xi and v at the nodes,
theta, a and the stress at the cell centres, Delta q at the nodes. The generalised eigenproblem
A x = lambda B x (B diagonal, positive semi-definite: its zeros where n underflows in the near
vacuum are infinite eigenvalues) is solved by shift-invert: eigs on (A - sigma B)^-1 B with a
sparse complex LU of A - sigma B.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import LinearOperator, eigs, splu

from ..closures import N_C


def epsilon(H):
    """The dynamic parameter eps = 1 / (n_c H) of the equations above (H in d, > 0)."""
    H = float(H)
    if not (H > 0 and math.isfinite(H)):
        raise ValueError(f"H must be positive and finite; got {H!r}")
    return 1.0 / (N_C * H)


@dataclass
class Mode:
    """One eigenmode: ``eigenvalue`` lambda (time unit H / sqrt(T_b)), its undamped frequency
    ``omega0`` = |lambda| and ``gamma`` = -2 Re lambda (the damping of the oscillator
    x'' + gamma x' + omega0^2 x = 0 with that eigenvalue, as the MD spectrum is fitted), the quality
    factor ``Q`` = omega0 / gamma, ``f0_H`` = omega0 / (2 pi sqrt F) = f0 sqrt(H/g) (F > 0),
    ``com`` = the centre of mass's displacement (integral n xi dy / integral n dy, complex) per
    max |xi|, and the shape: ``xi``, ``v`` at the nodes ``y``, ``a`` = Delta ln n and ``theta`` =
    Delta ln T (Lagrangian) at the cell centres ``yc``; scaled so that com (or max |xi| when com
    vanishes) is 1."""
    eigenvalue: complex
    omega0: float
    gamma: float
    Q: float
    f0_H: float
    com: complex
    y: np.ndarray = field(repr=False)
    yc: np.ndarray = field(repr=False)
    xi: np.ndarray = field(repr=False)
    v: np.ndarray = field(repr=False)
    a: np.ndarray = field(repr=False)
    theta: np.ndarray = field(repr=False)


class ModeOperator:
    """The matrices A, B of the linearised equations on a :class:`Background`.

    ``eps`` (= :func:`epsilon` of H), ``R`` the loss parameter, ``F`` only for ``f0_H``;
    ``eta_scale``, ``mu_scale``, ``kappa_scale`` multiply the closures (sensitivity studies:
    the static profile is kept, so only the dynamics sees the change; the viscosities do not
    enter the static state, the conductivity does: a consistent kappa x s is the static state of
    R / s linearised with kappa_scale = s). ``wall_jump`` alpha >= 0: the gas temperature next to
    the thermal wall follows the heat flux, Delta T_b = -alpha Delta q(0) (a temperature jump
    proportional to the flux; 0, the default, holds T_b fixed; alpha = (T_wall / T_b - 1) / q(0)
    is the static jump of a run). Unknowns: xi and v at the nodes but the wall (and the lid, when
    the background ends there), theta at the cells.
    """

    def __init__(self, bg, eps, R, F, eta_scale=1.0, mu_scale=1.0, kappa_scale=1.0, wall_jump=0.0):
        for name, val in (("eps", eps), ("eta_scale", eta_scale), ("mu_scale", mu_scale),
                          ("kappa_scale", kappa_scale)):
            if not (float(val) > 0 and math.isfinite(float(val))):
                raise ValueError(f"{name} must be positive and finite; got {val!r}")
        if not (float(wall_jump) >= 0 and math.isfinite(float(wall_jump))):
            raise ValueError(f"wall_jump must be >= 0 and finite; got {wall_jump!r}")
        self.wall_jump = float(wall_jump)
        if not (float(R) >= 0 and math.isfinite(float(R))):
            raise ValueError(f"R must be >= 0 and finite; got {R!r}")
        if not (float(F) >= 0 and math.isfinite(float(F))):
            raise ValueError(f"F must be >= 0 and finite; got {F!r}")
        self.bg, self.eps, self.R, self.F = bg, float(eps), float(R), float(F)
        self.scales = dict(eta=float(eta_scale), mu=float(mu_scale), kappa=float(kappa_scale))
        self.A, self.B = self._assemble()

    @property
    def size(self):
        return self.A.shape[0]

    def _assemble(self):
        bg, eps, R = self.bg, self.eps, self.R
        nd, ce = bg.node, bg.cell
        y, yc = bg.y, bg.yc
        N = y.size - 1                          # cells
        h = np.diff(y)
        interior = np.arange(1, N)
        moving = self.moving                    # nodes with unknown xi, v
        nm = moving.size
        M = 2 * nm + N
        # maps from the unknowns to xi, v at all nodes (0 at the walls) and theta at the cells
        E_xi = sp.csr_matrix((np.ones(nm), (moving, np.arange(nm))), shape=(N + 1, M))
        E_v = sp.csr_matrix((np.ones(nm), (moving, nm + np.arange(nm))), shape=(N + 1, M))
        E_th = sp.csr_matrix((np.ones(N), (np.arange(N), 2 * nm + np.arange(N))), shape=(N, M))
        # node -> cell gradient
        j = np.arange(N)
        D_nc = sp.csr_matrix((np.concatenate([-1 / h, 1 / h]), (np.concatenate([j, j]), np.concatenate([j, j + 1]))),
                             shape=(N, N + 1))
        dxi_c = D_nc @ E_xi
        dv_c = D_nc @ E_v
        visc = self.scales["eta"] * ce["eta"] + self.scales["mu"] * ce["mu"]
        sigma = (sp.diags(ce["PK"]) @ dxi_c + sp.diags(eps * visc * np.sqrt(ce["T"])) @ dv_c
                 - sp.diags(ce["P"]) @ E_th)
        # momentum at the moving nodes: sigma_i - sigma_{i-1} (a free top node has no stress above it)
        above = moving < N
        r_ = np.arange(nm)
        D_cn = sp.csr_matrix((np.concatenate([np.ones(int(above.sum())), -np.ones(nm)]),
                              (np.concatenate([r_[above], r_]), np.concatenate([moving[above], moving - 1]))),
                             shape=(nm, N))
        mom = D_cn @ sigma
        # Delta q at the nodes 0..N-1 (the lid's is 0): a and theta interpolated, grad(T theta) between centres
        a_cell = -dxi_c
        rows, cols, vals = [0], [1], [-1.0 / h[0]]            # a at the wall: cell 0's value
        dy2 = y[2:] - y[:-2]
        rows += list(np.repeat(interior, 2))
        cols += list(np.stack([interior + 1, interior - 1], axis=1).ravel())
        vals += list(np.stack([-1 / dy2, 1 / dy2], axis=1).ravel())
        a_node = sp.csr_matrix((vals, (rows, cols)), shape=(N + 1, N + 1)) @ E_xi
        dc = yc[1:] - yc[:-1]
        wl = (yc[1:] - y[1:N]) / dc                          # weight of cell i-1 at node i
        th_node = sp.csr_matrix((np.concatenate([wl, 1 - wl]), (np.concatenate([interior, interior]),
                                                               np.concatenate([interior - 1, interior]))),
                                shape=(N + 1, N)) @ E_th
        Tc = ce["T"]
        g_rows = np.concatenate([[0], interior, interior])
        g_cols = np.concatenate([[0], interior, interior - 1])
        g_vals = np.concatenate([[Tc[0] / (yc[0] - y[0])], Tc[1:] / dc, -Tc[:-1] / dc])
        grad_Tth = sp.csr_matrix((g_vals, (g_rows, g_cols)), shape=(N + 1, N)) @ E_th
        ks = self.scales["kappa"]
        q = nd["q"] * ks
        live = np.ones(N + 1)
        live[N] = 0.0                                         # Delta q = 0 at the lid
        # with a jump, the wall's Delta T_b = -alpha Delta q(0) enters the wall's gradient and its theta: solved for Delta q(0)
        live[0] = 1.0 / (1.0 + self.wall_jump * (ks * nd["kappa"][0] * math.sqrt(nd["T"][0]) / (yc[0] - y[0])
                                                 + 0.5 * q[0]))
        dq = sp.diags(live) @ (sp.diags(q * (nd["lam_kappa"] + 1.0)) @ a_node + sp.diags(0.5 * q) @ th_node
                               - sp.diags(ks * nd["kappa"] * np.sqrt(nd["T"])) @ grad_Tth)
        energy = (-eps * (D_nc.multiply(h[:, None]).tocsr() @ dq)
                  - eps * R * (sp.diags(h * ce["S"] * (ce["lam_I"] - 1.0)) @ a_cell + sp.diags(1.5 * h * ce["S"]) @ E_th)
                  - sp.diags(ce["P"] * h) @ dv_c)
        A = sp.vstack([E_v[moving], mom, energy]).tocsc()
        w = 0.5 * (np.concatenate([h, [0.0]]) + np.concatenate([[0.0], h]))   # the nodes' share of the mesh
        B = sp.diags(np.concatenate([np.ones(nm), nd["n"][moving] * w[moving], ce["n"] * ce["T"] * h])).tocsc()
        if not (np.all(np.isfinite(A.data)) and np.all(np.isfinite(B.data))):
            raise ValueError("the linearised operator has non-finite entries: the background is outside "
                             "the closures' range")
        return A, B

    @property
    def moving(self):
        """The nodes whose displacement is unknown: all but the wall, and but the lid when the grid ends there."""
        N = self.bg.y.size - 1
        return np.arange(1, N + 1) if self.bg.top == "free" else np.arange(1, N)

    def shapes(self, x):
        """(xi, v, a, theta) of a vector of unknowns x: xi, v at all nodes, a, theta at the cells."""
        N = self.bg.y.size - 1
        nm = self.moving.size
        xi = np.zeros(N + 1, dtype=x.dtype)
        v = np.zeros(N + 1, dtype=x.dtype)
        xi[self.moving], v[self.moving] = x[:nm], x[nm:2 * nm]
        a = -np.diff(xi) / np.diff(self.bg.y)
        return xi, v, a, x[2 * nm:]

    def com_of(self, xi):
        """Centre-of-mass displacement of a displacement field xi at the nodes (trapezoidal rule)."""
        n, y = self.bg.node["n"], self.bg.y
        m = n * xi
        return complex(np.sum(0.5 * (m[1:] + m[:-1]) * np.diff(y)) / self.bg.mass)

    def mode(self, lam, x):
        """A :class:`Mode` from an eigenpair."""
        xi, v, a, th = self.shapes(x)
        scale = np.max(np.abs(xi)) or 1.0
        com = self.com_of(xi) / scale
        norm = com * scale if abs(com) > 1e-8 else scale
        lam = complex(lam)
        w0 = abs(lam)
        gamma = -2.0 * lam.real
        return Mode(eigenvalue=lam, omega0=w0, gamma=gamma, Q=w0 / gamma if gamma != 0 else math.inf,
                    f0_H=w0 / (2 * math.pi * math.sqrt(self.F)) if self.F > 0 else math.nan, com=com,
                    y=self.bg.y, yc=self.bg.yc, xi=xi / norm, v=v / norm, a=a / norm, theta=th / norm)


def shift_invert(A, B, sigma, k=3, tol=1e-8, maxiter=300):
    """Eigenpairs of A x = lambda B x near the complex shift ``sigma``: the up to k nearest that converge.

    Shift-invert: ARPACK (scipy's eigs) on the operator (A - sigma B)^-1 B, factorised once by a
    sparse complex LU (SuperLU); its eigenvalues nu give lambda = sigma + 1/nu. Works for a
    singular B (its null space maps to nu = 0, the infinite eigenvalues, never among the
    largest |nu|). ``tol``: ARPACK's relative accuracy of nu. The operator's own accuracy is
    limited by the condition number of A - sigma B (the stiff acoustic modes of the nearly
    incompressible cluster: ~1e9 in the paper's cases, so ~1e-7 relative), so tol much below
    1e-8 may not converge; clustered eigenvalues (the overdamped relaxation of a thin dilute
    layer) may converge slowly: the pairs converged within ``maxiter`` restarts are returned.
    Raises RuntimeError if A - sigma B is singular or none converged. Returns (lambdas,
    vectors) sorted by distance from sigma; the same, bit for bit, on every call (a fixed start
    vector).
    """
    from scipy.sparse.linalg import ArpackNoConvergence

    A = sp.csc_matrix(A, dtype=complex)
    B = sp.csc_matrix(B, dtype=complex)
    M = A.shape[0]
    try:
        lu = splu((A - sigma * B).tocsc())
    except RuntimeError as exc:
        raise RuntimeError(f"A - sigma B is singular at sigma = {sigma}: {exc}") from None
    op = LinearOperator((M, M), matvec=lambda v: lu.solve(B @ v), dtype=complex)
    k = int(min(k, M - 2))
    try:
        # a fixed start vector: ARPACK's own is random, and the modes would differ run to run in the last digits
        v0 = np.random.default_rng(0).standard_normal(M) + 0j
        nu, vec = eigs(op, k=k, which="LM", tol=tol, maxiter=maxiter, ncv=min(M, max(2 * k + 1, 20)), v0=v0)
    except ArpackNoConvergence as exc:
        nu, vec = exc.eigenvalues, exc.eigenvectors
    if len(nu) == 0:
        raise RuntimeError(f"shift-invert eigensolve at sigma = {sigma}: no eigenpair converged")
    lam = sigma + 1.0 / nu
    order = np.argsort(np.abs(lam - sigma))
    return lam[order], vec[:, order]


def polish(A, B, lam, tol=1e-10):
    """The eigenpair nearest an approximate eigenvalue ``lam``, by shift-invert at a shift 1e-6 |lam| off it
    (the nearest eigenvalue then dominates by a factor ~1e6 and converges in a few iterations)."""
    sigma = lam + 1e-6 * max(abs(lam), 1e-12) * (1 + 1j)
    out, vec = shift_invert(A, B, sigma, k=1, tol=tol)
    return out[0], vec[:, 0]


def modes_near(op, shifts, k=2, tol=1e-6, maxiter=50):
    """The distinct modes found by :func:`shift_invert` around each of ``shifts`` (complex; k each,
    to ``tol`` within ``maxiter`` restarts), each polished, as :class:`Mode` objects with Im lambda >= 0
    (the conjugates are implied), least damped first. Two eigenvalues closer than 1e-6 |lambda| are one."""
    found = []
    for s in shifts:
        lam, _ = shift_invert(op.A, op.B, complex(s), k=k, tol=tol, maxiter=maxiter)
        for l in lam:
            if not np.isfinite(l) or l.imag < -1e-9 * abs(l):
                continue
            if any(abs(l - m.eigenvalue) <= 1e-6 * max(abs(l), 1e-12) for m in found):
                continue
            lp, v = polish(op.A, op.B, l)
            if any(abs(lp - m.eigenvalue) <= 1e-6 * max(abs(lp), 1e-12) for m in found):
                continue
            found.append(op.mode(lp, v))
    return sorted(found, key=lambda m: -m.eigenvalue.real)


def com_response(op, omegas):
    """The centre of mass's response X(omega) to a uniform force per unit mass exp(i omega t) (complex array).

    One sparse LU solve of (i omega B - A) x = b per frequency, b the nodes' masses in the momentum
    rows: the linear theory's analogue of the MD's noise-driven centre-of-mass spectrum (|X|^2 for
    a white force). Frequencies in units of sqrt(T_b) / H, > 0.
    """
    omegas = np.asarray(omegas, dtype=float)
    if omegas.ndim != 1 or not np.all(omegas > 0):
        raise ValueError("omegas must be a 1-D array of positive frequencies")
    nm = op.moving.size
    b = np.zeros(op.size, dtype=complex)
    b[nm:2 * nm] = op.B.diagonal()[nm:2 * nm]
    A = sp.csc_matrix(op.A, dtype=complex)
    B = sp.csc_matrix(op.B, dtype=complex)
    out = np.empty(omegas.size, dtype=complex)
    for i, w in enumerate(omegas):
        x = splu((1j * w * B - A).tocsc()).solve(b)
        out[i] = op.com_of(op.shapes(x)[0])
    return out


#: the frequency window of the centre-of-mass response scan, in f0 sqrt(H/g)
SCAN_F0_H = (0.02, 5.0)


def centre_of_mass_mode(op, points=60, window=SCAN_F0_H):
    """The oscillatory mode that carries the centre of mass: the highest interior maximum of
    ``com_response`` over ``points`` log-spaced frequencies in ``window`` (in f0 sqrt(H/g); F > 0),
    polished by shift-invert at that frequency. Returns (Mode, dict(omega, response, gain)), gain =
    |X| at the peak over |X| at the window's lowest frequency (above 1: a resonance stands out of
    the quasi-static response; below 1: a weak one on the shoulder of an overdamped mode, as where
    the dense phase rests against the lid).

    The peak puts the shift closer to this mode than to any other (its distance is about its
    damping rate), so the polish converges to it. Raises RuntimeError when the response has no
    interior maximum (no resonance in the window), or when the mode found carries no centre of mass
    (|com| < 0.1) or does not oscillate. Failure modes: those of :func:`shift_invert`.
    """
    if not op.F > 0:
        raise ValueError("centre_of_mass_mode needs F > 0 (the frequency unit sqrt(g/H))")
    lo, hi = window
    w = 2 * np.pi * math.sqrt(op.F) * np.geomspace(lo, hi, int(points))
    X = com_response(op, w)
    a = np.abs(X)
    peaks = [i for i in range(1, a.size - 1) if a[i] > a[i - 1] and a[i] >= a[i + 1]]
    if not peaks:
        raise RuntimeError(f"the centre-of-mass response has no resonance for f0 sqrt(H/g) in {lo:g}-{hi:g}")
    k = max(peaks, key=lambda i: a[i])
    lam, vec = shift_invert(op.A, op.B, 1j * w[k], k=1, tol=1e-6, maxiter=100)
    lam, vec = polish(op.A, op.B, lam[0])
    m = op.mode(lam, vec)
    if abs(m.com) < 0.1 or not m.eigenvalue.imag > 0:
        raise RuntimeError(f"the mode nearest the centre-of-mass resonance (lambda = {m.eigenvalue:.4g}) "
                           f"is not an oscillation of the centre of mass (|com| = {abs(m.com):.3g})")
    return m, dict(omega=w, response=X, gain=float(a[k] / a[0]))


def solution_com_mode(sol, H, eta_scale=1.0, mu_scale=1.0, kappa_scale=1.0, wall_jump=0.0, refine=1):
    """The centre-of-mass mode of a converged LeidenfrostSolution in a box of height H (d): its
    (:class:`Mode`, response) from :func:`centre_of_mass_mode`, on the solution's mesh (``refine``: each interval split) with the near vacuum cut
    (``background_from_solution``), the closures scaled and the wall's jump as given (:class:`ModeOperator`)."""
    from .background import background_from_solution

    op = ModeOperator(background_from_solution(sol, refine), epsilon(H), sol.R, sol.F,
                      eta_scale=eta_scale, mu_scale=mu_scale, kappa_scale=kappa_scale, wall_jump=wall_jump)
    return centre_of_mass_mode(op)
