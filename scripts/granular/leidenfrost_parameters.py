"""The dimensionless parameters of a Leidenfrost state, and the box that holds a case at any N.

In units d = m = 1, a state of the paper is fixed by three numbers and r:

- R = (1 - r) H^2, the heat lost in collisions over the height H (``heat_loss_parameter``);
- F = g H / T_b, gravity over the gas temperature T_b next to the thermal wall (``gravity_parameter``);
- f = nu_mean / nu_c, the filling (``filling``).

A case (R, f, r) fixes the height, H = sqrt(R / (1 - r)), and the mean area fraction; the width
L = N (pi/4) / (nu_mean H) then absorbs a smaller N (a narrower column), so (R, F, f) stay the
case's (``box_for_case``). The scene builds its box and reports its run's (R, F, f) with these
functions, and the hydrodynamic solver reads a run with them: one home for the formulas (numpy only).
"""
from __future__ import annotations

import numpy as np

from .closures import NU_C


def heat_loss_parameter(r, H):
    """R = (1 - r) H^2."""
    return (1.0 - r) * H * H


def gravity_parameter(g, H, T_b):
    """F = g H / T_b (m = 1)."""
    return g * H / T_b


def filling(nu_mean):
    """f = nu_mean / nu_c."""
    return nu_mean / NU_C


def hydro_parameters(H, r, g, T_b, nu_mean):
    """(R, F, f) of a run of height H, restitution r, gravity g, wall-side gas temperature T_b and
    mean area fraction nu_mean, as a dict."""
    return {"R": heat_loss_parameter(r, H), "F": gravity_parameter(g, H, T_b), "f": filling(nu_mean)}


def box_height(R, r):
    """H = sqrt(R / (1 - r)), the height at which restitution r gives the heat-loss parameter R."""
    return float(np.sqrt(R / (1.0 - r)))


def disks_for_box(f, H, L):
    """The number of disks that fill an H x L box to f: round(f nu_c H L / (pi/4))."""
    return int(round(f * NU_C * H * L / (np.pi / 4)))


def box_for_case(R, f, r, N):
    """Box of a Leidenfrost case keeping its R and f at any N: dict with H, L, nu = f nu_c and
    aspect = H / L. ValueError for r or f outside (0, 1)."""
    if not 0 < r < 1:
        raise ValueError(f"Leidenfrost restitution r must be in (0, 1), got {r}")
    if not 0 < f < 1:
        raise ValueError(f"Leidenfrost f = nu_mean/nu_c must be in (0, 1), got {f}")
    H = box_height(R, r)
    nu = f * NU_C
    L = N * np.pi / 4 / (nu * H)
    return {"H": H, "L": float(L), "nu": float(nu), "aspect": float(H / L)}
