"""The boundary-value problem for given (R, F, f): input checks, right-hand side, boundary conditions.

``Problem`` wraps the numba kernels of :mod:`.kernels` (right-hand side and its Jacobian at
many points) and adds the seven boundary conditions and their Jacobian, and the derived
quantities used by the coordinate and the diagnostics (numpy).
"""
from __future__ import annotations

import math

import numpy as np

from ..closures import state_from_logit, state_scalar
from .kernels import (ALPHA, BETA, EXP_MAX, GAMMA, ICHI, IG, IMU, ITH, IY, NPAR, NVAR, ZETA_C,
                      rhs_jac_kernel, rhs_kernel)


class LeidenfrostError(ValueError):
    """Bad input to the Leidenfrost solver (names the parameter)."""

# The number parsing below has the shape of config_check's: deliberately separate, since each
# names the input in its caller's terms (a solver parameter here, a config key there) and the
# solver must not depend on the workflow's configuration code.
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


class Problem:
    """Right-hand side, boundary conditions and their Jacobians for given (R, F, f).

    ``rhs(Z, p)``/``rhs_jac(Z, p)``: dZ/ds (and df/dZ, df/dp) at every column of Z (5 x m),
    p = (S, p0).  No tolerance: forward-difference Jacobian columns carry an O(sqrt(eps))
    relative error (Newton converges regardless, only more slowly); non-finite values where
    T Z underflows are clipped at exp(EXP_MAX) (reported by the verification, not here).
    """

    def __init__(self, R, F, f):
        self.R, self.F, self.f = float(R), float(F), float(f)

    def rhs(self, Z, p):
        """dZ/ds at every column of Z."""
        return rhs_kernel(np.ascontiguousarray(Z), float(p[0]), self.R, self.F)

    def rhs_jac(self, Z, p):
        """(f, df/dZ, df/dp) at every column of Z."""
        return rhs_jac_kernel(np.ascontiguousarray(Z), float(p[0]), self.R, self.F)

    def derived(self, Z, p):
        """Closure state, t = ln(P0/P), dt/dy, ds/dy (up to S) and dchi/dy (numpy; diagnostics)."""
        th, chi, G = Z[ITH], Z[ICHI], Z[IG]
        s = state_from_logit(chi)
        t = p[1] - th - s.zeta
        a = self.F * np.exp(np.minimum(-th - s.log_Z, EXP_MAX))
        dzeta = G - a
        dchi = dzeta / s.dzeta
        dm = s.dm * dchi
        w = (ALPHA + BETA * np.sqrt(dzeta * dzeta + 1.0) / np.sqrt(s.zeta * s.zeta + ZETA_C**2)
             + GAMMA * (np.sqrt(dm * dm + 1.0) - 1.0))
        return s, t, a, w, dchi

    def bc(self, za, zb, p):
        """The 7 boundary residuals at the wall (za) and the lid (zb): y, theta, ln P(0) - p0, mu; y - 1, G, mu - f."""
        zeta0 = state_scalar(float(za[ICHI]))[4]
        return np.array([za[IY], za[ITH], zeta0 - p[1] - za[ITH], za[IMU],
                         zb[IY] - 1.0, zb[IG], zb[IMU] - self.f])

    def bc_jac(self, za, zb, p):
        """Jacobians of :meth:`bc` with respect to za, zb and p (exact)."""
        Ja = np.zeros((7, NVAR))
        Jb = np.zeros((7, NVAR))
        Jp = np.zeros((7, NPAR))
        Ja[0, IY] = 1.0
        Ja[1, ITH] = 1.0
        Ja[2, ICHI] = state_scalar(float(za[ICHI]))[5]
        Ja[2, ITH] = -1.0
        Jp[2, 1] = -1.0
        Ja[3, IMU] = 1.0
        Jb[4, IY] = 1.0
        Jb[5, IG] = 1.0
        Jb[6, IMU] = 1.0
        return Ja, Jb, Jp

