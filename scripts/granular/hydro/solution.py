"""The result of a solve: profiles at the nodes, diagnostics, evaluation at any height, comparison."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .kernels import IY
from .mesh import hermite
from .verify import derived_profiles


@dataclass
class LeidenfrostSolution:
    """A static Leidenfrost profile and its diagnostics (dimensionless units of Eq. 8).

    Units: y in H; n in n_c = 4 nu_c/(pi d^2); T in T_b; P in n_c T_b; the upward heat
    flux q = -kappa(nu) T^1/2 dT/dy in T_b^1.5 m^-1/2 / (d H) (physical flux
    = q T_b^1.5 / (d H) for m = 1).  Profiles are given at the collocation nodes (wall to
    lid, non-uniform, refined at the layers); :meth:`at` evaluates them at any heights.
    ``gap`` = nu_c - nu carries the relative precision that ``nu`` cannot near close
    packing; ``log_P``/``log_P_lid`` stay finite when P underflows in the near vacuum.

    Diagnostics: ``converged`` (all checks passed) and ``message``; ``residual`` (largest
    relative collocation residual); ``verification`` (see :func:`verify_solution`);
    ``mesh_size``; ``error_estimate`` (max of the components in ``error_components``:
    differences to the solve on the mesh with every interval halved, in ln T, y and n
    at equal computational coordinate and relative in the wall heat flux -- about the
    error of the unrefined solution; the returned, refined one is more accurate);
    ``run_time`` (s, wall clock); ``nu_max`` and ``y_nu_max``; ``y_cluster_top`` (the
    height above the density maximum where nu first falls below nu_max / 2, 1 if it never
    does); ``P_lid``/``log_P_lid``; ``continuation`` (steps, failures, Newton iterations,
    folds: values of R where the solution branch turns); ``warnings``.
    """
    R: float
    F: float
    f: float
    converged: bool
    message: str
    y: np.ndarray = None
    n: np.ndarray = None
    nu: np.ndarray = None
    gap: np.ndarray = None
    T: np.ndarray = None
    log_T: np.ndarray = None
    P: np.ndarray = None
    log_P: np.ndarray = None
    q: np.ndarray = None
    mu: np.ndarray = None
    heat_flux_wall: float = math.nan
    P_wall: float = math.nan
    P_lid: float = math.nan
    log_P_lid: float = math.nan
    nu_max: float = math.nan
    gap_min: float = math.nan
    y_nu_max: float = math.nan
    y_cluster_top: float = math.nan
    T_min: float = math.nan
    residual: float = math.nan
    verification: dict = field(default_factory=dict)
    mesh_size: int = 0
    error_estimate: float = math.nan
    error_components: dict = field(default_factory=dict)
    run_time: float = math.nan
    tol: float = math.nan
    continuation: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    _state: tuple = field(default=None, repr=False)

    def at(self, y):
        """Profiles (dict of arrays: y, n, nu, gap, T, log_T, P, log_P, q) at heights y in [0, 1]."""
        if self._state is None:
            raise RuntimeError("no profile: the solve did not converge")
        prob, x, Z, p = self._state
        yq = np.clip(np.asarray(y, dtype=float), 0.0, 1.0)
        fZ = prob.rhs(Z, p)
        ynodes = Z[IY]
        i = np.clip(np.searchsorted(ynodes, yq, side="right") - 1, 0, x.size - 2)
        lo, hi = x[i].copy(), x[i + 1].copy()
        for _ in range(60):                                # bisection on the monotone y(s)
            mid = 0.5 * (lo + hi)
            ym, _ = hermite(x, Z[IY:IY + 1], fZ[IY:IY + 1], mid)
            left = ym[0] < yq
            lo = np.where(left, mid, lo)
            hi = np.where(left, hi, mid)
        Zq, _ = hermite(x, Z, fZ, 0.5 * (lo + hi))
        d = derived_profiles(Zq)
        return dict(y=yq, n=d["n"], nu=d["nu"], gap=d["gap"], T=d["T"], log_T=d["theta"],
                    P=d["P"], log_P=d["log_P"], q=d["q"])

    def raise_if_failed(self):
        """Raise LeidenfrostConvergenceError unless the solve converged."""
        if not self.converged:
            raise LeidenfrostConvergenceError(self.message, self)
        return self


class LeidenfrostConvergenceError(RuntimeError):
    """No verified static solution was found; ``.solution`` holds the diagnostics."""

    def __init__(self, message, solution):
        super().__init__(message)
        self.solution = solution


def profile_difference(sol, ref):
    """Error of solution ``sol`` against a (more accurate) reference ``ref``, at equal height.

    Evaluated at the reference's nodes (dense at the layers): ``log_T`` = max |ln T - ln T_ref|
    (relative temperature error), ``n_L1`` = integral |n - n_ref| dy / f (a shift of the
    cluster's sharp top by dy costs about dy n_jump / f here, where a max-norm would be
    O(1)), ``n_max`` = max |n - n_ref|, ``heat_flux_wall`` (relative), ``log_P_lid``
    (relative), ``y_cluster_top`` (absolute), and ``error`` = max(log_T, n_L1,
    heat_flux_wall), the number used in the error-against-time study.
    """
    pr = sol.at(ref.y)
    dT = np.abs(pr["log_T"] - ref.log_T)
    dn = np.abs(pr["n"] - ref.n)
    n_L1 = float(np.sum(0.5 * (dn[1:] + dn[:-1]) * np.diff(ref.y))) / ref.f
    out = dict(log_T=float(np.max(dT)), n_L1=n_L1, n_max=float(np.max(dn)),
               heat_flux_wall=abs(sol.heat_flux_wall - ref.heat_flux_wall) / abs(ref.heat_flux_wall)
               if ref.heat_flux_wall else abs(sol.heat_flux_wall),
               log_P_lid=abs(sol.log_P_lid - ref.log_P_lid) / max(1.0, abs(ref.log_P_lid)),
               y_cluster_top=abs(sol.y_cluster_top - ref.y_cluster_top))
    out["error"] = max(out["log_T"], out["n_L1"], out["heat_flux_wall"])
    return out
