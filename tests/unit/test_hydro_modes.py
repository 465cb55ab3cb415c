"""Linear modes of the static Leidenfrost state (granular.hydro.modes): the acoustic modes of a uniform
gas against the exact dispersion relation and its first-order damping, mesh convergence, the whole
spectrum on a coarse grid, and the least-damped mode against an independent time integration of the
nonlinear equations."""
import math

import numpy as np
import pytest
import scipy.linalg as sl
import scipy.sparse as sp
from scipy.integrate import solve_ivp
from scipy.optimize import least_squares
from scipy.sparse.linalg import spsolve

from granular import closures as C
from granular.hydro import solve_leidenfrost
from granular.hydro.background import background_from_solution, uniform_background
from granular.hydro.modes import ModeOperator, centre_of_mass_mode, epsilon, modes_near


# ------------------------------------------------------------------ a uniform gas between two walls
def uniform_gas(nu, eps):
    """The uniform elastic gas at T = 1 in the modes' units (n in n_c, P in n_c T_b)."""
    n = nu / C.NU_C
    Z = float(C.Z(nu))
    c2 = float(C.sound_speed(nu)) ** 2
    return dict(n=n, P=n * Z, Pn=c2 - Z * Z, kappa=float(C.kappa(nu)),
                ell=float(C.shear_viscosity(nu) + C.bulk_viscosity(nu)), eps=eps, c=math.sqrt(c2))


def dispersion_determinant(lam, g, jump=0.0):
    """det of the boundary conditions (v = 0 at y = 0, 1; dT = 0 at 0, or dT(0) = jump kappa dT'(0), the
    jump -jump dq(0) with dq = -kappa dT'; dT' = 0 at 1) on the exact solutions exp(+-i k y) of
    n lam v = -dP' + eps ell v'', lam dn = -n v', n lam dT = eps kappa dT'' - P v'."""
    n, P, Pn, ka, ell, eps = (g[k] for k in ("n", "P", "Pn", "kappa", "ell", "eps"))
    al = Pn * n / lam + eps * ell
    qa, qb, qc = al * eps * ka, n * lam * (al + eps * ka) + P * P, (n * lam) ** 2
    disc = np.sqrt(qb * qb - 4 * qa * qc + 0j)
    s = np.array([(-qb + disc) / (2 * qa), (-qb - disc) / (2 * qa)])      # the two k^2
    k = np.sqrt(s + 0j)
    k = np.where(k.imag < 0, -k, k)                                      # bounded exponentials
    E = np.exp(1j * k)
    D = n * lam + eps * ka * s
    M = np.array([[1, 1, E[0], E[1]], [E[0], E[1], 1, 1],
                  [(-1j * k[0] - jump * ka * s[0]) / D[0], (-1j * k[1] - jump * ka * s[1]) / D[1],
                   (1j * k[0] - jump * ka * s[0]) * E[0] / D[0], (1j * k[1] - jump * ka * s[1]) * E[1] / D[1]],
                  [s[0] * E[0] / D[0], s[1] * E[1] / D[1], s[0] / D[0], s[1] / D[1]]])
    return np.linalg.det(M)


def exact_mode(g, j, jump=0.0, steps=8):
    """The j-th acoustic eigenvalue by the secant method on the determinant, from its first-order value
    (with a jump: followed from 0 to ``jump`` in ``steps``)."""
    lam = first_order_mode(g, j)[0]
    for a in ([0.0] if jump == 0 else np.linspace(0.0, jump, steps + 1)):
        l1, l0 = lam, lam * (1 + 1e-4)
        f0, f1 = dispersion_determinant(l0, g, a), dispersion_determinant(l1, g, a)
        for _ in range(100):
            l0, f0, l1 = l1, f1, l1 - f1 * (l1 - l0) / (f1 - f0)
            f1 = dispersion_determinant(l1, g, a)
            if abs(l1 - l0) < 1e-12 * abs(l1):
                break
        else:
            raise RuntimeError("secant did not converge")
        lam = l1
    return lam


def first_order_mode(g, j):
    """Sound with its first-order damping: bulk (viscous and conductive, eps k^2/(2n) [ell + kappa
    (gamma-1)/gamma]) and the isothermal wall's thermal layer (gamma-1) sqrt(eps kappa w/(2 n gamma)),
    which also lowers the frequency by as much."""
    n, Pn, ka, ell, eps, c = (g[k] for k in ("n", "Pn", "kappa", "ell", "eps", "c"))
    w = c * j * math.pi
    gam = c * c / Pn
    bulk = eps * (j * math.pi) ** 2 / (2 * n) * (ell + ka * (gam - 1) / gam)
    wall = (gam - 1) * math.sqrt(eps * ka * w / (2 * n * gam))
    return 1j * w - bulk - (1 + 1j) * wall, bulk, wall


def stretched(N, a=3.0):
    """Nodes on [0, 1], finer at the thermal wall."""
    s = np.linspace(0.0, 1.0, N + 1)
    return (np.exp(a * s) - 1.0) / (math.exp(a) - 1.0)


def fd_mode(nu, eps, y, j, **scales):
    g = uniform_gas(nu, eps)
    op = ModeOperator(uniform_background(nu, y), eps, R=0.0, F=0.0, **scales)
    guess = 1j * g["c"] * j * math.pi
    return min(modes_near(op, [guess], k=2), key=lambda m: abs(m.eigenvalue - guess)).eigenvalue


def test_exact_dispersion_has_the_first_order_viscous_and_conductive_damping():
    """The reference itself: its damping tends to the classical first-order value as eps -> 0
    (the wall term ~ sqrt(eps), the bulk term ~ eps; what is left is O(eps) and small against the bulk)."""
    for nu in (0.3, 0.5):
        for eps in (1e-5, 1e-6):
            g = uniform_gas(nu, eps)
            lam = exact_mode(g, 1)
            fo, bulk, wall = first_order_mode(g, 1)
            assert abs(lam - fo) < 0.2 * bulk
            assert wall > 3 * bulk


@pytest.mark.parametrize("nu", [0.3, 0.6])
def test_acoustic_modes_of_a_uniform_gas(nu):
    """The first two modes between a thermal wall and an insulating lid: exact to 1e-4 on 400 stretched intervals."""
    eps = 1e-3
    g = uniform_gas(nu, eps)
    for j in (1, 2):
        exact = exact_mode(g, j)
        lam = fd_mode(nu, eps, stretched(400), j)
        assert abs(lam - exact) < 1e-4 * abs(exact)
        # the damping is resolved, not only the frequency
        assert abs(lam.real - exact.real) < 2e-3 * abs(exact.real)


def test_a_temperature_jump_at_the_wall_against_the_exact_modes():
    """dT_b = -alpha dq(0): exact to 1e-4 for jumps alpha kappa of 0.3-10 thermal layers; a large jump leaves
    the wall insulating, with the bulk damping alone and the undamped frequency c pi (the reference's limit)."""
    nu, eps = 0.3, 1e-3
    g = uniform_gas(nu, eps)
    y = stretched(400)
    for alpha in (0.003, 0.01, 0.1):
        exact = exact_mode(g, 1, jump=alpha, steps=12)
        op = ModeOperator(uniform_background(nu, y), eps, R=0.0, F=0.0, wall_jump=alpha)
        lam = min(modes_near(op, [exact.imag * 1j], k=2), key=lambda m: abs(m.eigenvalue - exact)).eigenvalue
        assert abs(lam - exact) < 1e-4 * abs(exact)
    insulated = exact_mode(g, 1, jump=10.0, steps=20)
    _, bulk, _ = first_order_mode(g, 1)
    assert -insulated.real == pytest.approx(bulk, rel=0.02)
    assert insulated.imag == pytest.approx(g["c"] * math.pi, rel=1e-4)


def test_mesh_convergence_is_second_order():
    nu, eps = 0.3, 1e-3
    exact = exact_mode(uniform_gas(nu, eps), 1)
    err = [abs(fd_mode(nu, eps, stretched(N), 1) - exact) for N in (50, 100, 200)]
    for a, b in zip(err[:-1], err[1:]):
        assert 3.3 < a / b < 4.8


def test_each_closure_enters_with_its_first_order_weight():
    """Doubling the viscosity adds its bulk damping eps k^2 ell/(2 n); doubling kappa adds its bulk term and
    sqrt(2) - 1 of the wall term (the first-order formula, component by component)."""
    nu, eps = 0.3, 1e-4
    g = uniform_gas(nu, eps)
    y = stretched(800, a=5.0)
    base = fd_mode(nu, eps, y, 1)
    visc = eps * math.pi ** 2 / (2 * g["n"]) * g["ell"]
    d_eta_mu = fd_mode(nu, eps, y, 1, eta_scale=2.0, mu_scale=2.0) - base
    assert d_eta_mu.real == pytest.approx(-visc, rel=0.05)
    _, bulk, wall = first_order_mode(g, 1)
    d_kappa = fd_mode(nu, eps, y, 1, kappa_scale=2.0) - base
    assert d_kappa.real == pytest.approx(-((bulk - visc) + (math.sqrt(2) - 1) * wall), rel=0.1)


# ------------------------------------------------------------------ a Leidenfrost state
def test_whole_spectrum_of_a_coarse_levitating_state_is_stable_and_its_com_mode_is_found():
    """Dense eigenvalues of a coarse grid (the check, not the method): none grows, and the centre-of-mass
    mode that the response scan and shift-invert find is the least-damped oscillation among them."""
    R, F, f, H = 100.0, 1.0, 0.3, 50.0
    sol = solve_leidenfrost(R, F, f, tol=1e-2, estimate_error=False)
    bg = background_from_solution(sol)
    assert bg.top == "free"
    op = ModeOperator(bg, epsilon(H), R, F)
    w = sl.eigvals(op.A.toarray(), op.B.toarray())
    w = w[np.isfinite(w)]
    assert w.real.max() < 0
    m, resp = centre_of_mass_mode(op)
    osc = w[w.imag > 1e-6 * np.abs(w)]
    least = osc[np.argmax(osc.real)]
    assert abs(m.eigenvalue - least) < 1e-8 * abs(least)
    assert abs(m.com) > 0.5 and m.Q > 1
    assert resp["gain"] > 1                    # a resonance above the quasi-static response


def test_near_vacuum_cut_and_refinement_leave_the_mode_unchanged():
    R, F, f, H = 60.0, 2.0, 0.3, 50.0
    sol = solve_leidenfrost(R, F, f)
    lam = {}
    for refine, p_cut in ((1, 1e-4), (2, 1e-4), (1, 1e-6)):
        op = ModeOperator(background_from_solution(sol, refine, p_cut), epsilon(H), R, F)
        lam[refine, p_cut] = centre_of_mass_mode(op)[0].eigenvalue
    ref = lam[1, 1e-4]
    assert abs(lam[2, 1e-4] - ref) < 5e-5 * abs(ref)      # second order: the error of the solver mesh ~1.6e-5
    assert abs(lam[1, 1e-6] - ref) < 1e-3 * abs(ref)


# an independent scheme: the nonlinear Lagrangian equations by the method of lines on their own grid
def lagrangian_rhs(dm, eps, R, F, free, P_top):
    """d/dt of (node heights, node velocities, cell temperatures) for cells of masses dm (in n_c H),
    thermal wall at T = 1 below, a lid (v = 0) or a free top under the constant pressure P_top above."""
    M = dm.size
    nm = M if free else M - 1
    mnode = (0.5 * (np.concatenate([dm, [0.0]]) + np.concatenate([[0.0], dm])))[1:nm + 1]

    def rhs(t, u):
        y = np.concatenate([[0.0], u[:nm], [] if free else [1.0]])
        v = np.concatenate([[0.0], u[nm:2 * nm], [] if free else [0.0]])
        T = u[2 * nm:]
        h = np.diff(y)
        nu = C.NU_C * dm / h
        sig = -dm / h * T * C.Z(nu) + eps * (C.shear_viscosity(nu) + C.bulk_viscosity(nu)) * np.sqrt(T) * np.diff(v) / h
        yc = 0.5 * (y[1:] + y[:-1])
        kap = C.kappa(nu)
        q_in = -kap[0] * math.sqrt(0.5 * (T[0] + 1.0)) * (T[0] - 1.0) / yc[0]
        q = np.concatenate([[q_in], -0.5 * (kap[1:] + kap[:-1]) * np.sqrt(0.5 * (T[1:] + T[:-1])) * np.diff(T) / np.diff(yc),
                            [0.0]])
        above = np.concatenate([sig[1:], [-P_top]]) if free else sig[1:]
        dv = (above - sig[:nm]) / mnode - F
        dT = (-eps * np.diff(q) - eps * R * C.heat_loss_rescaled(nu) * T ** 1.5 * h + sig * np.diff(v)) / dm
        return np.concatenate([v[1:nm + 1], dv, dT])
    return rhs, nm


def fd_jacobian(fun, u, where, reach=3):
    """Forward-difference Jacobian of a function whose outputs depend on unknowns within ``reach`` grid
    positions (``where``: each unknown's position); unknowns 2 reach + 1 apart are perturbed together."""
    f0 = fun(u)
    rows, cols, vals = [], [], []
    for g in range(2 * reach + 1):
        for kind in np.unique(where[1]):
            cg = np.nonzero((where[1] == kind) & (where[0] % (2 * reach + 1) == g))[0]
            h = 1e-7 * (1.0 + np.abs(u[cg]))
            du = np.zeros(u.size)
            du[cg] = h
            df = fun(u + du) - f0
            for c, hc in zip(cg, h):
                r = np.nonzero(np.abs(where[0] - where[0][c]) <= reach)[0]
                rows.append(r), cols.append(np.full(r.size, c)), vals.append(df[r] / hc)
    return sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(u.size, u.size))


def integrate_kick(sol, H, M=100, p_cut=1e-4, t_end=10.0, amp=1e-4):
    """The centre of mass after a small velocity kick of the discrete equilibrium next to ``sol``."""
    R, F, f = sol.R, sol.F, sol.f
    lp = sol.log_P - math.log(sol.P_wall)
    free = bool(lp[-1] < math.log(p_cut))
    k = int(np.nonzero(lp < math.log(p_cut))[0][0]) if free else sol.y.size - 1
    y = np.linspace(0.0, float(sol.y[k]), M + 1)           # nodes uniform in height, masses from the profile
    dm = np.diff(np.interp(y, sol.y, sol.mu))
    T = np.exp(np.interp(0.5 * (y[1:] + y[:-1]), sol.y, sol.log_T))
    rhs, nm = lagrangian_rhs(dm, 1.0 / (C.N_C * H), R, F, free, float(sol.P[k]) if free else 0.0)
    u = np.concatenate([y[1:nm + 1], np.zeros(nm), T])
    where = (np.concatenate([np.arange(1, nm + 1), np.arange(1, nm + 1), np.arange(M)]),
             np.repeat([0, 1, 2], [nm, nm, M]))
    fun = lambda x: rhs(0.0, x)  # noqa: E731
    for _ in range(20):                                    # Newton to the scheme's own equilibrium
        r = fun(u)
        if np.max(np.abs(r)) < 1e-10:
            break
        u = u - spsolve(fd_jacobian(fun, u, where), r)
    assert np.max(np.abs(fun(u))) < 1e-10

    def com(x):
        yy = np.concatenate([[0.0], x[:nm], [] if free else [1.0]])
        return np.sum(0.5 * (yy[1:] + yy[:-1]) * dm) / np.sum(dm)
    c0 = com(u)
    u1 = u.copy()
    u1[nm:2 * nm] = amp * np.sin(0.5 * np.pi * np.cumsum(dm)[:nm] / np.sum(dm))
    S = (fd_jacobian(fun, u, where) != 0).astype(float)
    t = np.linspace(0.0, t_end, 400)
    out = solve_ivp(rhs, (0.0, t_end), u1, method="BDF", t_eval=t, jac_sparsity=S, rtol=1e-8, atol=1e-12)
    assert out.status == 0
    return t, np.array([com(x) for x in out.y.T]) - c0, free


def fit_damped_oscillation(t, x, t0):
    """lambda of a exp(Re lambda t) cos(Im lambda t + phi) + c exp(d t) fitted to x(t) for t >= t0 (the
    exponential: the overdamped modes the kick also excites); the frequency from the best of a grid of starts."""
    sel = t >= t0
    tt, xx = t[sel], x[sel]

    def res(p):
        return p[0] * np.exp(p[1] * tt) * np.cos(p[2] * tt + p[3]) + p[4] * np.exp(p[5] * tt) - xx
    best = min((least_squares(res, [np.max(np.abs(xx)), -0.4, w0, 0.0, 0.0, -0.5]) for w0 in np.linspace(1, 10, 19)),
               key=lambda r: r.cost)
    return complex(best.x[1], best.x[2]), math.sqrt(2 * best.cost / tt.size) / np.max(np.abs(xx))


@pytest.mark.parametrize("R,F,f,top", [(30.0, 1.0, 0.3, "lid"), (100.0, 1.0, 0.3, "free")])
def test_a_kicked_static_state_oscillates_and_decays_at_the_least_damped_eigenvalue(R, F, f, top):
    H = 50.0
    sol = solve_leidenfrost(R, F, f)
    t, X, free = integrate_kick(sol, H)
    assert free == (top == "free")
    lam_t, misfit = fit_damped_oscillation(t, X, t0=2.0)
    assert misfit < 2e-3
    bg = background_from_solution(sol)
    assert bg.top == top
    m, _ = centre_of_mass_mode(ModeOperator(bg, epsilon(H), R, F))
    assert lam_t.imag == pytest.approx(m.eigenvalue.imag, rel=2e-3)
    assert lam_t.real == pytest.approx(m.eigenvalue.real, rel=1e-2)


# ------------------------------------------------------------------ bad input
def test_bad_input_is_named():
    with pytest.raises(ValueError, match="H"):
        epsilon(0.0)
    bg = uniform_background(0.3, np.linspace(0, 1, 11))
    for kw, name in ((dict(eps=-1.0), "eps"), (dict(eta_scale=0.0), "eta_scale"), (dict(R=float("nan")), "R"),
                     (dict(wall_jump=-0.1), "wall_jump")):
        args = dict(eps=1e-3, R=0.0, F=0.0)
        args.update(kw)
        with pytest.raises(ValueError, match=name):
            ModeOperator(bg, **args)
    with pytest.raises(ValueError, match="y"):
        uniform_background(0.3, np.array([0.0, 0.6, 0.5, 1.0]))
    with pytest.raises(ValueError, match="nu"):
        uniform_background(0.95, np.linspace(0, 1, 11))
    sol = solve_leidenfrost(1.0, 0.5, 0.3, tol=1e-3, estimate_error=False)
    with pytest.raises(ValueError, match="refine"):
        background_from_solution(sol, refine=0)
    with pytest.raises(ValueError, match="p_cut"):
        background_from_solution(sol, p_cut=2.0)


def test_shift_invert_is_the_same_bit_for_bit_on_every_call():
    """ARPACK starts from a random vector unless given one: two calls must agree exactly (a local and a
    SLURM run of the workflow are compared number by number)."""
    from granular.hydro.modes import shift_invert

    rng = np.random.default_rng(3)
    n = 300
    A = sp.diags(rng.standard_normal(n) + 1j * rng.standard_normal(n)) + sp.random(n, n, density=0.01, random_state=1)
    first, second = shift_invert(A, sp.identity(n), 0.3 + 0.2j), shift_invert(A, sp.identity(n), 0.3 + 0.2j)
    assert np.array_equal(first[0], second[0]) and np.array_equal(first[1], second[1])
