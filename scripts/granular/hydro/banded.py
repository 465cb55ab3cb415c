"""Banded LU factorisation of the (optionally arclength-bordered) collocation Jacobian.

The parameters (S, p0) -- and in arclength mode ln R and a running sum xi of the arclength
inner product -- are carried as extra unknowns at every node with continuity equations, so
that the Newton matrix is banded (almost block diagonal) and is factorised by LAPACK's banded
LU with partial pivoting (dgbtrf): stable for these boundary-value problems and O(N).
"""
from __future__ import annotations

import numpy as np
from scipy.linalg.lapack import dgbtrf, dgbtrs

from .kernels import ICHI, IG, IMU, ITH, IY, NPAR, NVAR

# band patterns by (N, arclength): the index arithmetic is done once per mesh size
_BAND_PATTERNS = {}


def band_pattern(N, arc):
    """Rows, columns and LAPACK band-storage positions of the Newton matrix's non-zeros on N intervals.

    ``arc``: with the arclength border (9 unknowns per node instead of 7). Returns a dict (rows,
    cols, flat positions, order n, sub/super-diagonals kl/ku, ldab, nloc, nL); cached for the 64
    most recent (N, arc). Exact index arithmetic: no tolerance, no failure mode.
    """
    key = (N, arc)
    if key in _BAND_PATTERNS:
        return _BAND_PATTERNS[key]
    nloc = 9 if arc else 7
    nL = 5 if arc else 4
    R_ = [np.array([0, 1, 2, 2, 2, 3]), ]                   # y0; theta0; (theta0, chi0, p0); mu0
    C_ = [np.array([IY, ITH, ITH, ICHI, 6, IMU])]
    if arc:                                                  # xi_0 - c_0 . dv_0 - c_S dS - c_p dp0
        R_.append(np.full(8, 4))
        C_.append(np.array([0, 1, 2, 3, 4, 5, 6, 8]))
    i = np.arange(N)
    r0 = nL + nloc * i
    c0 = nloc * i
    kk, jj = np.meshgrid(np.arange(NVAR), np.arange(NVAR), indexing="ij")
    R_.append((r0[:, None, None] + kk).ravel())              # d r/d Z_i
    C_.append((c0[:, None, None] + jj).ravel())
    R_.append((r0[:, None, None] + kk).ravel())              # d r/d Z_{i+1}
    C_.append((c0[:, None, None] + nloc + jj).ravel())
    kk2, jj2 = np.meshgrid(np.arange(NVAR), np.arange(NPAR), indexing="ij")
    R_.append((r0[:, None, None] + kk2).ravel())             # d r/d (S, p0) at node i
    C_.append((c0[:, None, None] + 5 + jj2).ravel())
    if arc:                                                  # d r/d lnR at node i
        R_.append((r0[:, None] + np.arange(NVAR)).ravel())
        C_.append(np.repeat(c0 + 7, NVAR))
    ncont = 3 if arc else 2                                  # S, p0 (, lnR) continuity
    for q in range(ncont):
        R_.append(np.repeat(r0 + 5 + q, 2))
        C_.append(np.stack([c0 + 5 + q, c0 + nloc + 5 + q], axis=1).ravel())
    if arc:                                                  # xi_{i+1} - xi_i - c_{i+1} . dZ_{i+1}
        R_.append(np.repeat(r0 + 8, 7))
        C_.append(np.concatenate([c0[:, None] + 8, c0[:, None] + nloc + 8,
                                  c0[:, None] + nloc + np.arange(NVAR)], axis=1).ravel())
    rR = nL + nloc * N
    R_.append(np.array([rR, rR + 1, rR + 2]))                # y(1); G(1); mu(1)
    C_.append(nloc * N + np.array([IY, IG, IMU]))
    if arc:                                                  # xi_N + tau_l dlnR = -g
        R_.append(np.array([rR + 3, rR + 3]))
        C_.append(np.array([nloc * N + 8, nloc * N + 7]))
    rows, cols = np.concatenate(R_), np.concatenate(C_)
    kl, ku = int(np.max(rows - cols)), int(np.max(cols - rows))
    ldab = 2 * kl + ku + 1
    # position of each entry in LAPACK band storage, column-major: ab[kl + ku + r - c, c]
    flat = cols * ldab + (kl + ku + rows - cols)
    pat = dict(rows=rows, cols=cols, flat=flat, n=nloc * (N + 1), kl=kl, ku=ku, ldab=ldab,
               nloc=nloc, nL=nL)
    _BAND_PATTERNS[key] = pat
    if len(_BAND_PATTERNS) > 64:
        _BAND_PATTERNS.pop(next(iter(_BAND_PATTERNS)))
    return pat


class BandSystem:
    """LU factors of the (optionally arclength-bordered) collocation Jacobian.

    ``arc = (c, tau_l, dres)``: c the weights of the arclength row on the packed
    unknowns (Z_0..Z_N, S, p0), tau_l its ln R coefficient, dres = d residual / d ln R.
    ``solve(res, g)`` returns d with J d = -res (and, in arclength mode,
    c.d_v + tau_l d_lnR = -g) as a packed vector (with d lnR appended in arclength mode).
    Raises RuntimeError if the matrix is singular.
    """

    def __init__(self, N, blocks, arc=None):
        dZi, dZi1, dP, Ja, Jb, Jp = blocks
        self.N, self.arc = N, arc is not None
        self.pat = pat = band_pattern(N, self.arc)
        data = [np.array([Ja[0, IY], Ja[1, ITH], Ja[2, ITH], Ja[2, ICHI], Jp[2, 1], Ja[3, IMU]])]
        if self.arc:
            c, tau_l, dres = arc
            cZ = c[:NVAR * (N + 1)].reshape(N + 1, NVAR)
            data.append(np.concatenate([-cZ[0], -c[NVAR * (N + 1):], [1.0]]))
        data += [dZi.ravel(), dZi1.ravel(), dP.ravel()]
        if self.arc:
            data.append(dres[:NVAR * N])
        pm = np.tile([-1.0, 1.0], N)
        data += [pm] * (3 if self.arc else 2)
        if self.arc:
            data.append(np.concatenate([-np.ones((N, 1)), np.ones((N, 1)), -cZ[1:]], axis=1).ravel())
        data.append(np.array([Jb[4, IY], Jb[5, IG], Jb[6, IMU]]))
        if self.arc:
            data.append(np.array([1.0, tau_l]))
        data = np.concatenate(data)
        kl, ku, n, ldab = pat["kl"], pat["ku"], pat["n"], pat["ldab"]
        ab = np.zeros(ldab * n)
        ab[pat["flat"]] = data
        lu, piv, info = dgbtrf(ab.reshape(n, ldab).T, kl, ku, overwrite_ab=1)
        if info != 0 or not np.all(np.isfinite(lu)):
            raise RuntimeError("singular Jacobian")
        self.lu, self.piv = lu, piv

    def solve(self, res, g=0.0):
        """Newton correction d with J d = -res (and c.d + tau_l d_lnR = -g in arclength mode), packed.

        Backward stable (LU with partial pivoting); no failure mode once factorised (a singular
        matrix was rejected in the constructor), but the result may be inaccurate if J is nearly
        singular -- the caller checks its finiteness and the Newton contraction.
        """
        N, pat = self.N, self.pat
        nloc, nL = pat["nloc"], pat["nL"]
        b = np.zeros(pat["n"])
        b[:4] = -res[NVAR * N:NVAR * N + 4]
        idx = nL + nloc * np.arange(N)
        b[idx[:, None] + np.arange(NVAR)] = -res[:NVAR * N].reshape(N, NVAR)
        rR = nL + nloc * N
        b[rR:rR + 3] = -res[NVAR * N + 4:NVAR * N + 7]
        if self.arc:
            b[rR + 3] = -g
        xs, info = dgbtrs(self.lu, pat["kl"], pat["ku"], b, self.piv)
        X = xs.reshape(N + 1, nloc)
        out = np.concatenate([X[:, :NVAR].ravel(), X[0, 5:7]])
        if self.arc:
            out = np.concatenate([out, [X[0, 7]]])
        return out
