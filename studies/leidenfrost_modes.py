"""The centre-of-mass mode of the paper's two Leidenfrost cases: its sensitivity to each closure of the
dynamics (shear and bulk viscosity, conductivity: factor 2 each way), to the mesh and the near-vacuum
cut, and the whole spectrum of a coarse grid (is any mode growing?).

The viscosities do not enter the static state, so scaling them changes the dynamics alone. The
conductivity does: kappa -> s kappa turns the static heat equation into the one of R / s, so the
consistent variant solves the static state at R / s and linearises with s kappa and the true R.

    PYTHONPATH=scripts python studies/leidenfrost_modes.py [--dense]

Record: studies/leidenfrost_modes.md.
"""
import argparse
import math
import time

import numpy as np

from granular.hydro import ModeOperator, background_from_solution, centre_of_mass_mode, epsilon, solve_leidenfrost

CASES = {"fig5": (289.3066, 0.6793, 0.5543, 0.98815), "fig7": (360.0, 0.1414, 0.433, 0.992)}
VARIANTS = [("base", {}), ("eta x 0.5", dict(eta_scale=0.5)), ("eta x 2", dict(eta_scale=2.0)),
            ("mu x 0.5", dict(mu_scale=0.5)), ("mu x 2", dict(mu_scale=2.0)),
            ("kappa x 0.5", dict(kappa_scale=0.5)), ("kappa x 2", dict(kappa_scale=2.0))]


def static_for(R, F, f, kw, cache):
    """The static solution of the scaled closures: kappa x s is the unscaled problem at R / s."""
    key = R / kw.get("kappa_scale", 1.0)
    if key not in cache:
        cache[key] = solve_leidenfrost(key, F, f)
    return cache[key]


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--dense", action="store_true", help="also the dense spectrum of a coarse grid (~1 min)")
    args = p.parse_args()
    for name, (R, F, f, r) in CASES.items():
        H = math.sqrt(R / (1 - r))
        cache = {}
        sol = static_for(R, F, f, {}, cache)
        print(f"\n{name}: R = {R}, F = {F}, f = {f}, H = {H:.2f}, eps = {epsilon(H):.4g}, mesh {sol.mesh_size}")
        base = None
        for label, kw in VARIANTS:
            t = time.perf_counter()
            op = ModeOperator(background_from_solution(static_for(R, F, f, kw, cache)), epsilon(H), R, F, **kw)
            m, _ = centre_of_mass_mode(op)
            dt = time.perf_counter() - t
            base = base or m
            print(f"  {label:12s} lambda = {m.eigenvalue.real:+.5f} {m.eigenvalue.imag:+.5f}i  f0 sqrt(H/g) = "
                  f"{m.f0_H:.4f} ({m.f0_H / base.f0_H - 1:+.2%})  Q = {m.Q:.3f} ({m.Q / base.Q - 1:+.2%})  "
                  f"|com| = {abs(m.com):.3f}  {op.size} unknowns, {dt:.1f} s")
        for label, kw in (("refine 2", dict(refine=2)), ("p_cut 1e-6", dict(p_cut=1e-6))):
            op = ModeOperator(background_from_solution(sol, **kw), epsilon(H), R, F)
            m, _ = centre_of_mass_mode(op)
            print(f"  {label:12s} f0 sqrt(H/g) = {m.f0_H:.6f} ({m.f0_H / base.f0_H - 1:+.1e})  "
                  f"Q = {m.Q:.5f} ({m.Q / base.Q - 1:+.1e})")
        if args.dense:
            import scipy.linalg as sl

            coarse = solve_leidenfrost(R, F, f, tol=1e-3, estimate_error=False)
            op = ModeOperator(background_from_solution(coarse), epsilon(H), R, F)
            t = time.perf_counter()
            w = sl.eigvals(op.A.toarray(), op.B.toarray())
            w = w[np.isfinite(w)]
            osc = w[w.imag > 1e-6 * np.abs(w)]
            least = osc[np.argmax(osc.real)]
            print(f"  dense, coarse grid ({op.size} unknowns, {time.perf_counter() - t:.0f} s): max Re lambda = "
                  f"{w.real.max():.4g}; least-damped oscillation {least:.5f} (f0 sqrt(H/g) "
                  f"{abs(least) / (2 * math.pi * math.sqrt(F)):.4f}, Q {abs(least) / (-2 * least.real):.3f})")


if __name__ == "__main__":
    main()
