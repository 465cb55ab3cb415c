"""Static granular hydrodynamics of the granular Leidenfrost state (paper Eqs. 7-8; docs/hydrodynamics.md).

Dimensionless problem (y in units of H, T of T_b, n of n_c, P of n_c T_b)::

    dP/dy = -F n,    d/dy( kappa(nu) T^1/2 dT/dy ) = R I(nu) T^3/2,
    P = n T Z(nu),   nu = NU_C n,   I(nu) = (32/pi^1.5) nu^2 g_l(nu),
    T(0) = 1,  heat flux zero at the lid y = 1,  integral_0^1 n dy = f.

Formulation (why the naive solve in y fails and what is solved instead)
---------------------------------------------------------------------
For the paper's cases T falls by five orders of magnitude, the cluster comes
within ~1e-4..1e-3 of close packing and above it lies an isothermal atmosphere
with scale height T/F ~ 1e-5, so the lid pressure is ~exp(-7e4) of F f: it is
not representable, nor is the mass above the cluster (the mass coordinate
mu in [0, f] hits the same wall: the vacuum is a sliver of width exp(-7e4)
at mu = f), and in y the top of the cluster is a layer of width ~1e-4 that moves
with every iterate.  The solver therefore works with logarithms throughout:

* unknowns as functions of a computational coordinate s in [0, 1]:
  ``y`` (height), ``theta = ln T``, ``chi = ln(nu/(nu_c - nu))`` (the logit of
  the area fraction: full relative precision for nu -> 0 *and* for the gap
  nu_c - nu -> 0), ``G = -d ln T/dy`` (the log-temperature gradient; the heat
  flux is q = kappa T^1.5 G) and the mass coordinate ``mu``; two unknown
  constants ``S`` (length of the coordinate) and ``p0 = ln P(0)``.
* ln P = theta + zeta(chi), zeta = ln(n Z) (closures.state_scalar); ln P_lid is
  reported, P_lid itself may underflow to 0.
* the coordinate: ds/dy = S^-1 w, w = 1 + sqrt(zeta'^2 + 1)/sqrt(zeta^2 + 1)
  + (sqrt(m'^2 + 1) - 1) (' = d/dy): the height where nothing is fast, zeta = ln(P/T)
  on a log scale where |zeta| is large (the near vacuum, zeta ~ -ln(P0/P) up to
  -1e60), linearly across the top of the cluster, and the switch m(nu) of the
  closures at nu = 0.70 (the flat stretch of P(nu), where nu jumps).
* equations (then times dy/ds = S / w):
  y' = 1,  theta' = -G,  chi' = (G - F/(T Z))/zeta_chi,  mu' = n,
  G' = 1.5 G^2 - R I/kappa - G (ln kappa)_chi chi'.
  The G equation is the Riccati form of the heat equation (q = kappa T^1.5 G):
  integrated from the lid down it is stable, and it keeps every unknown O(1..sqrt R).
* boundary conditions: y(0) = 0, theta(0) = 0, zeta(chi(0)) + theta(0) = p0,
  mu(0) = 0; y(1) = 1, G(1) = 0 (no flux through the lid), mu(1) = f (mass).

Numerical method, one module each (as scipy's ``solve_bvp`` separates collocation,
Jacobian and driver):

* :mod:`.kernels` -- the right-hand side, its Jacobian and the 4th-order Lobatto IIIA
  (Hermite-Simpson) collocation residuals (numba);
* :mod:`.problem` -- input checks, ``Problem`` (right-hand side and boundary conditions for
  given (R, F, f));
* :mod:`.isothermal` -- the exact R = 0 profile, the start of the continuation;
* :mod:`.banded` -- the banded (LAPACK dgbtrf) LU of the Newton matrix, optionally bordered;
* :mod:`.collocation` -- the collocation equations and damped Newton with Deuflhard's
  natural monotonicity test;
* :mod:`.mesh` -- residual-based mesh error estimate and equidistribution, the
  Newton-plus-re-meshing loop;
* :mod:`.continuation` -- pseudo-arclength continuation in ln R;
* :mod:`.verify` -- physical profiles and the check on the original equations in integrated
  form (hydrostatics, heat balance, mass, boundary conditions);
* :mod:`.solution`, :mod:`.driver` -- the result object and ``solve_leidenfrost`` (error
  estimated from a solve on the mesh with every interval halved);
* :mod:`.mdrun`, :mod:`.output` -- (R, F, f) of an MD run, and the netCDF dataset of a solution;
* :mod:`.background`, :mod:`.modes` -- the linear modes of a static solution (the linearised
  time-dependent equations, shift-invert on their sparse operator, the centre-of-mass mode).

docs/hydrodynamics.md has the details and the measured error against run time.
"""
from .background import Background, background_from_solution, uniform_background
from .collocation import collocation_residual, newton_collocation
from .continuation import ContinuationInfo, continuation_in_R
from .driver import refine_solution, solve_leidenfrost
from .isothermal import isothermal_profile
from .kernels import ICHI, IG, IMU, ITH, IY, NPAR, NVAR
from .mdrun import open_md_run, params_from_md_run, solve_md_run
from .modes import Mode, ModeOperator, centre_of_mass_mode, com_response, epsilon, modes_near, shift_invert, \
    solution_com_mode
from .mesh import adapt_mesh, estimate_mesh_error, solve_on_mesh
from .output import solution_to_dataset
from .problem import LeidenfrostError, Problem, validate_parameters
from .solution import LeidenfrostConvergenceError, LeidenfrostSolution, profile_difference
from .verify import verify_solution

__all__ = [
    "LeidenfrostSolution", "LeidenfrostError", "LeidenfrostConvergenceError", "validate_parameters",
    "isothermal_profile", "Problem", "collocation_residual", "newton_collocation", "estimate_mesh_error",
    "adapt_mesh", "solve_on_mesh", "continuation_in_R", "ContinuationInfo", "verify_solution",
    "solve_leidenfrost", "refine_solution", "params_from_md_run", "open_md_run", "solve_md_run",
    "solution_to_dataset", "profile_difference", "NVAR", "NPAR", "IY", "ITH", "ICHI", "IG", "IMU",
    "Background", "background_from_solution", "uniform_background", "Mode", "ModeOperator", "epsilon",
    "shift_invert", "modes_near", "com_response", "centre_of_mass_mode", "solution_com_mode",
]
