"""The ODE system in the computational coordinate s and its Hermite-Simpson residuals (numba kernels).

Unknowns Z = (y, theta = ln T, chi = logit(nu / nu_c), G = -d ln T/dy, mu) at each point, parameters
(S, p0).  With ' = d/dy and the closure state of chi (``closures.state_scalar``)::

    y' = 1,  theta' = -G,  chi' = (G - F/(T Z))/zeta_chi,  mu' = n,
    G' = 1.5 G^2 - R I/kappa - G (ln kappa)_chi chi',

each times dy/ds = S / w with the coordinate weight
w = ALPHA + BETA sqrt(zeta'^2 + 1)/sqrt(zeta^2 + ZETA_C^2) + GAMMA (sqrt(m'^2 + 1) - 1).
Jacobian columns in theta, chi and G are forward differences with step sqrt(eps) (1 + |z|)
(relative error O(sqrt(eps)), which slows Newton slightly but does not move its solution);
df/dS = f/S and the zero columns (y, mu, p0) are exact.  exp(-theta - ln Z) is clipped at
exp(EXP_MAX) so that an iterate with T Z below ~1e-304 gives a large finite residual rather
than inf (the final verification rejects such a solution).
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..closures import state_scalar

# coordinate weights of w = ds/dy * S (above): 1 everywhere, the zeta and m terms at unit weight
ALPHA, BETA, GAMMA, ZETA_C = 1.0, 1.0, 1.0, 1.0
NVAR, NPAR = 5, 2
IY, ITH, ICHI, IG, IMU = range(NVAR)
EXP_MAX = 700.0


@nb.njit(cache=True, inline="always")
def rhs_from_state(st, th, G, S, R, F):
    """dZ/ds at one point given the closure state tuple of its chi (see state_scalar)."""
    x, log_Z, zeta, dzeta, IoK, dlk, dm = st[2], st[3], st[4], st[5], st[6], st[7], st[11]
    e = -th - log_Z
    if e > EXP_MAX:
        e = EXP_MAX
    a = F * math.exp(e)                          # dt/dy = F / (T Z), t = ln(P0/P)
    dze = G - a                                  # d zeta / dy
    dchi = dze / dzeta
    dmy = dm * dchi
    w = (ALPHA + BETA * math.sqrt(dze * dze + 1.0) / math.sqrt(zeta * zeta + ZETA_C * ZETA_C)
         + GAMMA * (math.sqrt(dmy * dmy + 1.0) - 1.0))
    SJ = S / w                                   # dy/ds
    return (SJ, -SJ * G, SJ * dchi, SJ * (1.5 * G * G - R * IoK - G * dlk * dchi), SJ * x)


@nb.njit(cache=True)
def rhs_kernel(Z, S, R, F):
    """dZ/ds (5 x m) at every column of Z (5 x m) for parameters S, R, F (exact up to rounding)."""
    m = Z.shape[1]
    out = np.empty((5, m))
    for i in range(m):
        st = state_scalar(Z[2, i])
        r = rhs_from_state(st, Z[1, i], Z[3, i], S, R, F)
        for k in range(5):
            out[k, i] = r[k]
    return out


@nb.njit(cache=True)
def rhs_jac_kernel(Z, S, R, F):
    """Right-hand side and its Jacobians: A = df/dZ (m x 5 x 5), B = df/dp (m x 5 x 2).

    The system is autonomous in y and mu (zero columns) and does not contain p0
    (zero column); df/dS = f/S exactly; theta, chi and G columns by forward differences
    with step sqrt(eps) (1 + |z|), the closure state being re-evaluated only for chi.
    """
    m = Z.shape[1]
    f = np.empty((5, m))
    A = np.zeros((m, 5, 5))
    B = np.zeros((m, 5, 2))
    eps = 1.4901161193847656e-08
    for i in range(m):
        th, chi, G = Z[1, i], Z[2, i], Z[3, i]
        st = state_scalar(chi)
        r0 = rhs_from_state(st, th, G, S, R, F)
        for k in range(5):
            f[k, i] = r0[k]
            B[i, k, 0] = r0[k] / S
        h = eps * (1.0 + abs(th))
        r = rhs_from_state(st, th + h, G, S, R, F)
        for k in range(5):
            A[i, k, 1] = (r[k] - r0[k]) / h
        h = eps * (1.0 + abs(chi))
        r = rhs_from_state(state_scalar(chi + h), th, G, S, R, F)
        for k in range(5):
            A[i, k, 2] = (r[k] - r0[k]) / h
        h = eps * (1.0 + abs(G))
        r = rhs_from_state(st, th, G + h, S, R, F)
        for k in range(5):
            A[i, k, 3] = (r[k] - r0[k]) / h
    return f, A, B


@nb.njit(cache=True)
def point_and_jacobian(th, chi, G, S, R, F, jac, f, A):
    """f = dZ/ds at one point and, if jac, the theta/chi/G columns of df/dZ (forward differences)."""
    st = state_scalar(chi)
    r0 = rhs_from_state(st, th, G, S, R, F)
    for k in range(5):
        f[k] = r0[k]
    if jac:
        eps = 1.4901161193847656e-08
        h = eps * (1.0 + abs(th))
        r = rhs_from_state(st, th + h, G, S, R, F)
        for k in range(5):
            A[k, 1] = (r[k] - r0[k]) / h
        h = eps * (1.0 + abs(chi))
        r = rhs_from_state(state_scalar(chi + h), th, G, S, R, F)
        for k in range(5):
            A[k, 2] = (r[k] - r0[k]) / h
        h = eps * (1.0 + abs(G))
        r = rhs_from_state(st, th, G + h, S, R, F)
        for k in range(5):
            A[k, 3] = (r[k] - r0[k]) / h


@nb.njit(cache=True)
def colloc_kernel(x, Z, S, R, F, jac):
    """Hermite-Simpson residuals r (N x 5) and, if jac, the blocks d r_i/d Z_i, d r_i/d Z_{i+1}
    (N x 5 x 5) and d r_i/d (S, p0) (N x 5 x 2) -- one pass over nodes and midpoints."""
    N = x.size - 1
    fZ = np.empty((5, N + 1))
    A = np.zeros((N + 1, 5, 5))
    for i in range(N + 1):
        point_and_jacobian(Z[1, i], Z[2, i], Z[3, i], S, R, F, jac, fZ[:, i], A[i])
    r = np.empty((N, 5))
    dZi = np.zeros((N, 5, 5))
    dZi1 = np.zeros((N, 5, 5))
    dP = np.zeros((N, 5, 2))
    zm = np.empty(5)
    fm = np.empty(5)
    Am = np.zeros((5, 5))
    for i in range(N):
        h = x[i + 1] - x[i]
        for k in range(5):
            zm[k] = 0.5 * (Z[k, i] + Z[k, i + 1]) - 0.125 * h * (fZ[k, i + 1] - fZ[k, i])
        point_and_jacobian(zm[1], zm[2], zm[3], S, R, F, jac, fm, Am)
        for k in range(5):
            r[i, k] = Z[k, i + 1] - Z[k, i] - h / 6.0 * (fZ[k, i] + fZ[k, i + 1] + 4.0 * fm[k])
        if jac:
            for a in range(5):
                for b in range(5):
                    s1 = 0.0
                    s2 = 0.0
                    for c in range(5):
                        dcb = 0.5 if c == b else 0.0
                        s1 += Am[a, c] * (dcb + 0.125 * h * A[i, c, b])
                        s2 += Am[a, c] * (dcb - 0.125 * h * A[i + 1, c, b])
                    dab = 1.0 if a == b else 0.0
                    dZi[i, a, b] = -dab - h / 6.0 * (A[i, a, b] + 4.0 * s1)
                    dZi1[i, a, b] = dab - h / 6.0 * (A[i + 1, a, b] + 4.0 * s2)
                # df/dS = f/S exactly (S multiplies the whole right-hand side)
                s3 = 0.0
                for c in range(5):
                    s3 += Am[a, c] * (fZ[c, i + 1] - fZ[c, i]) / S
                dP[i, a, 0] = -h / 6.0 * ((fZ[a, i] + fZ[a, i + 1]) / S
                                          + 4.0 * (fm[a] / S - 0.125 * h * s3))
    return r, dZi, dZi1, dP
