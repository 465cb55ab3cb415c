"""The static state on the grid of the linear modes: the fields and closure derivatives the
linearised equations need, at the nodes and at the cell centres (docs/hydrodynamics.md, "Linear modes").

Everything is evaluated from the solver's unknowns (chi = logit of nu / nu_c, theta = ln T,
G = -d ln T/dy) with the closures' logit kernel, and products of a vanishing and a diverging
factor (the pressure times d ln P/d ln n in the near vacuum, for instance) are formed as
exponentials of sums of logarithms, so no intermediate overflows.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..closures import NU_C, state_from_logit, viscosities_from_logit
from .kernels import ICHI, IG, ITH, IY
from .mesh import hermite

#: step in chi of the central difference for d ln I / d chi (relative error ~1e-10)
_DCHI = 1e-5

#: the fields of :class:`Background` at each point, dimensionless as in Eq. 8 (n in n_c, T in T_b,
#: P in n_c T_b, q in T_b^1.5 / (d H)); closure coefficients are the factors of sqrt(T) / d
FIELDS = ("n", "T", "P", "PK", "q", "kappa", "lam_kappa", "S", "lam_I", "eta", "mu")


@dataclass
class Background:
    """Static fields at the nodes ``y`` (wall to lid) and the cell centres ``yc`` (one per interval).

    ``node`` and ``cell`` map each name of ``FIELDS`` to an array: n, T, P; PK = P d ln P/d ln n
    at fixed T; q = -kappa T^1/2 dT/dy (upward heat flux); kappa, eta, mu the conductivity and
    the shear and bulk viscosities over sqrt(T)/d; lam_kappa = d ln kappa/d ln n; S = I(nu)
    T^1.5 (the loss without its factor R); lam_I = d ln I/d ln n.

    ``top``: "lid" when the grid ends at the lid (y = 1, where the perturbations have v = 0), "free"
    when it ends at the height ``y[-1]`` < 1 where the static pressure has fallen below a fraction
    ``p_cut`` of the wall's (above it a near vacuum that transmits no stress: a free surface).
    """
    y: np.ndarray
    yc: np.ndarray
    node: dict
    cell: dict
    top: str = "lid"
    p_cut: float = 0.0

    @property
    def mass(self):
        """Integral of n dy by the trapezoidal rule on the nodes (= f up to the grid's error)."""
        n = self.node["n"]
        return float(np.sum(0.5 * (n[1:] + n[:-1]) * np.diff(self.y)))


def fields_from_unknowns(chi, theta, G):
    """The :data:`FIELDS` (dict of arrays) at points with logit chi, ln T theta and -d ln T/dy G."""
    chi, theta, G = (np.asarray(a, dtype=float) for a in (chi, theta, G))
    s = state_from_logit(chi)
    # d/d ln n = (nu_c / delta) d/d chi
    log_dlnn = np.log(NU_C) - s.log_delta
    log_P = theta + s.zeta
    with np.errstate(over="ignore", under="ignore", divide="ignore"):
        log_kappa = np.log(s.kappa_delta) - s.log_delta
        log_I = np.log(s.I_delta) - s.log_delta

        def lnI(c):
            st = state_from_logit(c)
            return np.log(st.I_delta) - st.log_delta
        dlnI = (lnI(chi + _DCHI) - lnI(chi - _DCHI)) / (2 * _DCHI)
        eta, mu = viscosities_from_logit(chi)
        out = dict(n=s.n_hat, T=np.exp(theta), P=np.exp(log_P),
                   PK=np.exp(log_P + np.log(s.dzeta) + log_dlnn),
                   q=np.exp(log_kappa + 1.5 * theta) * G, kappa=np.exp(log_kappa),
                   lam_kappa=s.dlog_kappa * np.exp(log_dlnn),
                   S=np.where(s.I_delta > 0, np.exp(log_I + 1.5 * theta), 0.0),
                   # where I underflows next to the point (the near vacuum), its dilute I ~ nu^2
                   lam_I=np.where(np.isfinite(dlnI), dlnI * np.exp(log_dlnn), 2.0),
                   eta=np.asarray(eta, float) * np.ones_like(chi), mu=np.asarray(mu, float) * np.ones_like(chi))
    return out


#: default fraction of the wall pressure below which the static state is a near vacuum
P_CUT = 1e-4


def background_from_solution(sol, refine=1, p_cut=P_CUT):
    """The :class:`Background` of a converged LeidenfrostSolution on its collocation mesh.

    ``refine`` (integer >= 1) splits every mesh interval into that many in the computational
    coordinate; the fields at the new nodes and at the cell centres (midpoints in the
    computational coordinate) come from the solution's C1 cubic interpolant (error O(h^4),
    below the modes' O(h^2)). Where the static pressure falls below ``p_cut`` times the wall's
    (the near vacuum above a levitating cluster: P_lid / P(0) = exp(-2808) in the Fig. 7 case),
    the grid ends at the first such node with a free surface (``top = "free"``): there the
    pressure, and with it every restoring force, is below any representable perturbation, while
    the hydrodynamics would leave the vacuum a density-independent dilute viscosity and
    conductivity (a continuum artefact where the mean free path exceeds the box) and a
    degenerate set of zero modes (the vacuum's displacements cost nothing). Otherwise the grid
    ends at the lid (``top = "lid"``). Raises RuntimeError if the solve did not converge.
    """
    sol.raise_if_failed()
    refine = int(refine)
    if refine < 1:
        raise ValueError(f"refine must be an integer >= 1; got {refine!r}")
    if not (0.0 < float(p_cut) < 1.0):
        raise ValueError(f"p_cut must satisfy 0 < p_cut < 1; got {p_cut!r}")
    prob, x, Z, p = sol._state
    fZ = prob.rhs(Z, p)
    if refine > 1:
        frac = np.arange(refine) / refine
        xs = np.concatenate([(x[:-1, None] + np.diff(x)[:, None] * frac[None, :]).ravel(), x[-1:]])
        Zs, _ = hermite(x, Z, fZ, xs)
        Zs[:, 0], Zs[:, -1] = Z[:, 0], Z[:, -1]
    else:
        xs, Zs = x, Z
    Zc, _ = hermite(x, Z, fZ, 0.5 * (xs[1:] + xs[:-1]))
    y = Zs[IY].copy()
    y[0], y[-1] = 0.0, 1.0
    log_P = Zs[ITH] + state_from_logit(Zs[ICHI]).zeta
    below = np.nonzero(log_P - log_P[0] < np.log(p_cut))[0]
    top = "lid"
    if below.size:
        k = max(int(below[0]), 2)
        Zs, Zc, y, top = Zs[:, :k + 1], Zc[:, :k], y[:k + 1], "free"
    node = fields_from_unknowns(Zs[ICHI], Zs[ITH], Zs[IG])
    cell = fields_from_unknowns(Zc[ICHI], Zc[ITH], Zc[IG])
    return Background(y=y, yc=Zc[IY].copy(), node=node, cell=cell, top=top, p_cut=float(p_cut))


def uniform_background(nu, y):
    """A uniform gas at area fraction ``nu`` and T = 1 on the nodes ``y`` (0 = y_0 < ... < y_N = 1),
    no gravity, no losses (the analytic test case of the modes); cell centres at the midpoints."""
    y = np.asarray(y, dtype=float)
    if y.ndim != 1 or y.size < 3 or y[0] != 0.0 or y[-1] != 1.0 or np.any(np.diff(y) <= 0):
        raise ValueError("y must increase strictly from 0 to 1 (at least 3 nodes)")
    if not 0.0 < float(nu) < NU_C:
        raise ValueError(f"nu must satisfy 0 < nu < {NU_C:.12g}; got {nu!r}")
    chi = np.log(nu / (NU_C - nu))
    yc = 0.5 * (y[1:] + y[:-1])
    node = fields_from_unknowns(np.full(y.size, chi), np.zeros(y.size), np.zeros(y.size))
    cell = fields_from_unknowns(np.full(yc.size, chi), np.zeros(yc.size), np.zeros(yc.size))
    return Background(y=y, yc=yc, node=node, cell=cell)
