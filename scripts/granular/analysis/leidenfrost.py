"""The parameters of a Leidenfrost case: (R, F, f) of a run and the box that keeps a case's
(R, f) at any N. The profile summaries compared with hydrodynamics live in granular.cluster.
"""
from __future__ import annotations

import numpy as np

from ..closures import NU_C


def hydro_parameters(H, r, g, T_b, nu_mean):
    """(R, F, f) of a run: R = (1 - r) H^2, F = g H / T_b, f = nu_mean / nu_c (d = m = 1)."""
    return {"R": (1.0 - r) * H**2, "F": g * H / T_b, "f": nu_mean / NU_C}


def box_for_case(R, f, r, N):
    """Box of a Leidenfrost case keeping the paper's R and f at any N.

    H follows from R = (1 - r) H^2 and the mean area fraction from f; the width
    L = N (pi/4) / (nu H) then absorbs a smaller N (a narrower column), so (R, F, f)
    stay the paper's. Returns dict with H, L, nu, aspect = H / L.
    """
    if not 0 < r < 1:
        raise ValueError(f"Leidenfrost restitution r must be in (0, 1), got {r}")
    if not 0 < f < 1:
        raise ValueError(f"Leidenfrost f = nu_mean/nu_c must be in (0, 1), got {f}")
    H = np.sqrt(R / (1.0 - r))
    nu = f * NU_C
    L = N * np.pi / 4.0 / (nu * H)
    return {"H": float(H), "L": float(L), "nu": float(nu), "aspect": float(H / L)}
