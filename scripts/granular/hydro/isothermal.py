"""The exact R = 0 (isothermal) profile: the start of the continuation in R."""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from ..closures import logit_from_zeta, state_from_logit


def isothermal_profile(F, f, n_points=400):
    """Exact R = 0 solution (T = 1): hydrostatic n(y) from dP/dy = -F n, P = n Z(nu).

    Pressure is the variable: on a grid uniform in ln P between P_lid and
    P_0 = P_lid + F f, nu follows from the inverted equation of state and the
    height from y = integral dmu / n = (1/F) integral Z d ln P with mu = (P_0 - P)/F
    (trapezoid rule on the ln P grid; a grid uniform in mass, integrating dmu / n, when
    ln(P_0/P_lid) < 1), and P_lid is found by Brent's method on ln P_lid so that
    y(lid) = 1, bracketed by n(lid) <= f <= n(0). Everything is computed in logarithms,
    so a strongly stratified column (F in the hundreds or thousands, P_lid below the
    double-precision range) has a profile too.
    F = 0 gives the uniform state nu = f nu_c.

    Returns dict with y, chi, mu, P (arrays, wall to lid) and p0 = ln P_0.  It is the
    starting guess of the BVP (trapezoid rule, accuracy ~1e-5 at n_points = 400); the
    R -> 0 test compares the BVP solution with an independent ODE integration.
    """
    F, f = float(F), float(f)
    if F == 0.0:
        chi0 = math.log(f / (1.0 - f))
        y = np.linspace(0.0, 1.0, n_points)
        s = state_from_logit(np.full(n_points, chi0))
        P = float(s.n_hat[0] * math.exp(s.log_Z[0]))
        return dict(y=y, chi=np.full(n_points, chi0), mu=f * y, P=np.full(n_points, P),
                    p0=math.log(P))
    u = np.linspace(0.0, 1.0, n_points)
    l_Ff = math.log(F * f)

    def profile(lp_lid):
        # the profile for a trial ln P_lid: (y, chi, mu, P, ln P_0); y(lid) = 1 picks P_lid. In logs
        # throughout: at large F, P_lid ~ exp(-F) underflows (F = 1000: exp(-600))
        lp0 = float(np.logaddexp(lp_lid, l_Ff))        # ln(P_lid + F f)
        lam = lp0 - lp_lid                               # ln(P_0 / P_lid)
        if lam > 1.0:              # strong stratification: a grid uniform in ln P
            psi = lp0 - u * lam
            mu = -np.expm1(psi - lp0) * math.exp(lp0) / F          # (P0 - P)/F, no cancellation
            s = state_from_logit(logit_from_zeta(psi))
            # height y = int dmu / n = (1/F) int Z d ln P (dmu = -dP / F, P = n Z at T = 1): Z is smooth
            # on the ln P grid where 1/n grows exponentially, so the trapezoid rule stays accurate
            Zc = np.exp(s.log_Z)
            y = np.concatenate([[0.0], np.cumsum(0.5 * (Zc[1:] + Zc[:-1]) * (psi[:-1] - psi[1:]))]) / F
        else:                      # weak: a grid uniform in mass (ln P would lose digits)
            mu = f * u
            psi = np.log(math.exp(lp_lid) + F * (f - mu))
            n = state_from_logit(logit_from_zeta(psi)).n_hat
            y = np.concatenate([[0.0], np.cumsum(0.5 * (1.0 / n[1:] + 1.0 / n[:-1]) * np.diff(mu))])
        return y, logit_from_zeta(psi), mu, np.exp(psi), lp0

    # n decreases with height and averages f, so n(lid) <= f <= n(0): P_lid lies below
    # P(n = f) (where y(lid) <= 1) and above P(n = f) - F f (where y(lid) >= 1); where that is
    # not positive, at ln(F f) - F - 1, where ln(P_0/P_lid) > F + 1 and Z >= 1 give y(lid) > 1
    chi_f = math.log(f / (1.0 - f))
    s_f = state_from_logit(np.array([chi_f]))
    P_f = float(s_f.n_hat[0] * math.exp(s_f.log_Z[0]))
    hi = math.log(P_f)
    lo = math.log(P_f - F * f) if P_f > 2.0 * F * f else l_Ff - F - 1.0
    lp = brentq(lambda a: profile(a)[0][-1] - 1.0, lo, hi, xtol=1e-15, rtol=1e-15)
    y, chi, mu, P, p0 = profile(lp)
    if not abs(y[-1] - 1.0) < 1e-6:
        raise RuntimeError(f"isothermal profile: lid height {y[-1]!r} instead of 1")
    return dict(y=y / y[-1], chi=chi, mu=mu, P=P, p0=p0)
