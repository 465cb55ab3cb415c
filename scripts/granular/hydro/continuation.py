"""Pseudo-arclength continuation in ln R from the exact isothermal (R = 0) profile.

Arclength rather than natural continuation is needed: for (F, f) = (0.1414, 0.433) the
branch is nearly vertical near R = 199, where the lid region empties and the density there
crosses the flat part of the equation of state.  One step of the loop in
:func:`continuation_in_R` is: predict along the unit tangent, correct (Newton in arclength
mode with re-meshing, :func:`_arc_step`), orient the new tangent along the secant
(:meth:`_Continuation.oriented_tangent`), record folds and adapt the step length; when a
step would pass the target, :meth:`_Continuation.land_on_target` finds the point at R.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .banded import BandSystem
from .collocation import arc_weight, collocation_residual, lnR_derivative, pack, unpack
from .isothermal import isothermal_profile
from .kernels import NPAR, NVAR
from .mesh import interp_linear, solve_on_mesh
from .problem import Problem

# below this |cos| between the new tangent and the secant of the step just taken the
# tangent's orientation is not trusted and the step is retried shorter
_COS_MIN = 0.05
# a fold is a reversal of ln R along the branch by more than this (sign flips of d lnR/ds on
# a nearly vertical stretch are noise, not folds)
_FOLD_MIN = 1e-4


def guess_from_isothermal(prob, n_points=400):
    """Mesh, unknowns and parameters of the exact R = 0 profile in the computational coordinate.

    The coordinate s is the normalised integral of the weight w(y) (trapezoid rule on the
    isothermal grid of ``n_points``); nodes closer than 1e-12 in s are dropped.  Inherits the
    failure modes of :func:`isothermal_profile` (RuntimeError if its lid height misses 1).
    Returns (x, Z, p).
    """
    iso = isothermal_profile(prob.F, prob.f, n_points)
    y, chi, mu, p0 = iso["y"], iso["chi"], iso["mu"], iso["p0"]
    Z = np.vstack([y, np.zeros_like(y), chi, np.zeros_like(y), mu])
    p = np.array([1.0, p0])
    _, _, _, w, _ = prob.derived(Z, p)
    sig = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(y))])
    p[0] = sig[-1]
    x = sig / sig[-1]
    keep = np.concatenate([[True], np.diff(x) > 1e-12])   # drop coincident nodes
    return x[keep], Z[:, keep], p


def tangent(prob, x, Z, p, tau_old):
    """Unit tangent (dv, d lnR) of the solution branch, oriented along tau_old.

    Solves [[J, dF/dlnR], [w tau_v_old, tau_l_old]] t = [0, 1]; with tau_old = (0, 1)
    this is the natural-parameter tangent dv/dlnR.  Normalised in the arclength norm
    (:func:`.collocation.arc_weight`).  Accuracy: that of the Jacobian (forward differences,
    relative O(sqrt(eps)); d/d lnR O(1e-7)), enough for a predictor.  Raises RuntimeError if
    the bordered matrix is singular (e.g. tau_old orthogonal to the branch).
    """
    res, blocks = collocation_residual(prob, x, Z, p, with_jacobian=True)
    dres = lnR_derivative(prob, x, Z, p, res)
    v = pack(Z, p)
    wgt = arc_weight(v)
    tv_old, tl_old = tau_old
    lu = BandSystem(x.size - 1, blocks, (wgt * tv_old, tl_old, dres))
    t = lu.solve(np.zeros_like(res), -1.0)
    tv, tl = t[:-1], t[-1]
    nrm = math.sqrt(float(np.dot(wgt * tv, tv)) + tl * tl)
    return tv / nrm, tl / nrm


@dataclass
class ContinuationInfo:
    """Outcome of :func:`continuation_in_R`: counts, the R reached, the folds passed, the time."""

    converged: bool
    message: str
    steps: int
    failed_steps: int
    newton_iterations: int
    R_reached: float
    folds: list = field(default_factory=list)
    seconds: float = math.nan


@dataclass
class _Continuation:
    """The fixed settings of one continuation to R and its running counts."""

    R: float
    F: float
    f: float
    tol: float
    n_max: int
    deadline: float = None
    newton: int = 0
    steps: int = 0
    failed: int = 0
    folds: list = field(default_factory=list)

    @property
    def lam_t(self):
        """ln R of the target."""
        return math.log(self.R)

    def info(self, converged, message, R_reached, *, failed_extra=0):
        """ContinuationInfo with the running counts (``failed_extra`` added to the failed steps)."""
        return ContinuationInfo(converged, message, self.steps, self.failed + failed_extra, self.newton,
                                R_reached, self.folds)

    def solve(self, R, x, Z, p, **kw):
        """:func:`solve_on_mesh` at R (natural mode unless ``arclength`` is given), counting Newton."""
        out = solve_on_mesh(Problem(R, self.F, self.f), x, Z, p, self.tol, n_max=self.n_max,
                            deadline=self.deadline, **kw)
        self.newton += out[-1].newton_iterations
        return out

    def arc_step(self, x, Z, p, lam, tau, ds):
        """Predictor along tau by ds from (Z, p, ln R = lam), corrected on the arclength hyperplane."""
        v = pack(Z, p)
        Zg, pg = unpack(v + ds * tau[0], x.size - 1)
        arc = (lam, v, tau[0], tau[1], ds, arc_weight(v))
        R_guess = math.exp(min(lam + ds * tau[1], 700.0))
        out = solve_on_mesh(Problem(R_guess, self.F, self.f), x, Zg, pg, self.tol, n_max=self.n_max,
                            arclength=arc, deadline=self.deadline)
        self.newton += out[-1].newton_iterations
        return out

    def secant(self, point, lo, l_lo, hi, l_hi, best, close, iters):
        """Illinois regula falsi on ln R(ds) - ln R_target along the arclength step from ``point``.

        ``point`` = (x, Z, p, lam, tau), the last accepted branch point; [lo, hi] brackets the
        step length whose ln R is the target (l_lo, l_hi: their ln R).  Stops when ``best``
        (x, Z, p, ln R) is within ``close`` of the target, after ``iters`` steps or when an
        arclength solve fails both at the secant and at the bisection point.
        Returns (lo, l_lo, hi, l_hi, best).
        """
        x, Z, p, lam, tau = point
        lam_t = self.lam_t
        f_lo, f_hi, side = l_lo - lam_t, l_hi - lam_t, 0
        for _ in range(iters):
            if abs(best[3] - lam_t) <= close:
                break
            dst = lo - f_lo * (hi - lo) / (f_hi - f_lo)
            for attempt in (dst, 0.5 * (lo + hi)):           # a failed solve: retry at the bisection point
                xt, Zt, pt, prt, _, it = self.arc_step(x, Z, p, lam, tau, attempt)
                self.steps += 1
                if it.converged:
                    break
            if not it.converged:
                break
            ft = math.log(prt.R) - lam_t
            if ft >= 0.0:
                hi, f_hi = attempt, ft
                if side == 1:
                    f_lo *= 0.5
                side = 1
            else:
                lo, f_lo = attempt, ft
                if side == -1:
                    f_hi *= 0.5
                side = -1
            if abs(ft) < abs(best[3] - lam_t):
                best = (xt, Zt, pt, ft + lam_t)
        return lo, f_lo + lam_t, hi, f_hi + lam_t, best

    def land_on_target(self, point, ds, landed):
        """The solution at R once the arclength step ``ds`` from ``point`` landed on or beyond it.

        Secant iteration in ds between the last point and the landed one (``landed`` = (x, Z, p,
        ln R)) until ln R is within 1e-3 of the target, then a natural solve at R; if that fails
        (a steep branch: ill-conditioned at fixed R), the secant goes on until ln R matches the
        target to 1e-11 and that arclength point is polished (or, should even that fail, taken:
        its R differs from the target by < 1e-11).  Returns (x, Z, p, ContinuationInfo); on
        failure the last branch point with converged=False.
        """
        x, Z, p, lam, _ = point
        lam_t = self.lam_t
        lo, l_lo, hi, l_hi = 0.0, lam, ds, landed[3]
        best = landed
        for close in (1e-3, 1e-11 * max(1.0, abs(lam_t))):
            lo, l_lo, hi, l_hi, best = self.secant(point, lo, l_lo, hi, l_hi, best, close, 30)
            xb, Zb, pb, lb = best
            xf, Zf, pf, _, _, info = self.solve(self.R, xb, Zb, pb)
            if info.converged:
                return xf, Zf, pf, self.info(True, "converged", self.R)
        if abs(lb - lam_t) <= 1e-11 * max(1.0, abs(lam_t)):
            return xb, Zb, pb, self.info(True, "converged (arclength point at R within "
                                         f"{abs(math.expm1(lb - lam_t)):.1e} relative)", self.R)
        return x, Z, p, self.info(False, "solve at the target R after continuation failed: " + info.message,
                                  math.exp(lam), failed_extra=1)


def oriented_tangent(point, new, tau):
    """Tangent at the new branch point ``new`` = (x, Z, p, prob), oriented along the secant.

    ``point`` = (x, Z, p, lam) is the previous point, ``tau`` its tangent (interpolated to the
    new mesh when the mesh changed).  Unlike the old tangent, the secant of the step just taken
    stays a reliable reference when the branch turns sharply (orienting along the old tangent
    makes the path double back there, seen as spurious folds).  Returns (tau_new, cos) with
    cos = |cos(tau_new, secant)| in the arclength norm, or (None, nan) if the tangent system is
    singular.
    """
    x, Z, p, lam = point
    xn, Zn, pn, prn = new
    tv, tl = tau
    remeshed = xn.size != x.size or np.any(xn != x)
    tau_old = (interp_linear(x, tv, xn), tl) if remeshed else tau
    try:
        tau_new = tangent(prn, xn, Zn, pn, tau_old)
    except RuntimeError:
        return None, math.nan
    v_prev = interp_linear(x, pack(Z, p), xn) if remeshed else pack(Z, p)
    w_new = arc_weight(pack(Zn, pn))
    sec_v, sec_l = pack(Zn, pn) - v_prev, math.log(prn.R) - lam
    along = float(np.dot(w_new * tau_new[0], sec_v) + tau_new[1] * sec_l)
    if along < 0.0:
        tau_new = (-tau_new[0], -tau_new[1])
    cos = abs(along) / max(math.sqrt(float(np.dot(w_new * sec_v, sec_v)) + sec_l ** 2), 1e-300)
    return tau_new, cos


def next_step_length(ds, newton_per_mesh):
    """Step-length control: x2 after corrections in <= 3 Newton iterations per mesh, x1.3 in
    <= 5, unchanged in <= 8, x0.7 beyond; at most 2 (in the arclength norm)."""
    ds *= 2.0 if newton_per_mesh <= 3 else (1.3 if newton_per_mesh <= 5 else (1.0 if newton_per_mesh <= 8 else 0.7))
    return min(ds, 2.0)


def _start_branch(run, R1, x, Z, p):
    """Natural solve at R1 from the R = 0 solution, R1 cut by 10 after each failure down to 1e-6.

    Returns (x, Z, p, prob, R1) or, on failure, the solve's message as a str.
    """
    while True:
        xs, Zs, ps, prob_s, _, info = run.solve(R1, x, Z, p)
        run.steps += 1
        if info.converged:
            return xs, Zs, ps, prob_s, R1
        run.failed += 1
        R1 *= 0.1
        if R1 < 1e-6:
            return info.message


def continuation_in_R(R, F, f, *, tol=1e-3, R_start=1.0, n_max=20000, max_steps=2000,
                      ds_min=1e-6, time_limit=None):
    """Pseudo-arclength continuation in ln R from the exact isothermal (R = 0) profile.

    Parameters
    ----------
    R, F, f : float
        Target parameters (checked by the caller, :func:`.driver.solve_leidenfrost`).
    tol : float
        Mesh tolerance of every solve along the branch (:func:`.mesh.solve_on_mesh`).
    R_start : float
        The branch is started at min(R, R_start) by Newton from the R = 0 profile.
    n_max, max_steps, ds_min, time_limit
        Limits: intervals of a mesh, steps, smallest step length, seconds.

    Each step predicts along the unit tangent (arclength norm: rms relative change of the
    unknowns plus the change of ln R), corrects with Newton in arclength mode (ln R free,
    bordered system) and re-meshes.  A turn of the branch (fold, several steady states) is
    detected as a reversal of ln R by more than 1e-4 along the path and recorded.  The step
    length follows :func:`next_step_length` and is cut by 0.35 after a failure.  The new
    tangent is oriented along the secant of the step just taken (:func:`oriented_tangent`);
    if it is nearly orthogonal to the secant (cos < 0.05) the step is retried shorter.  When a
    step would pass the target, the predictor is aimed at it and solved in natural mode at R;
    if that fails (steep branch), the arclength step is taken and refined by
    :meth:`_Continuation.land_on_target`.

    Returns
    -------
    (x, Z, p, ContinuationInfo)
        Fails (converged=False, with the reason) when the R = 0 start or the start of the
        branch near R = 0 fails, when ds < ds_min, after max_steps steps or after time_limit
        seconds; the last converged state is returned with R_reached (None, None, None when
        even the isothermal profile could not be built). A time limit that passes inside a
        Newton solve raises :class:`.collocation.TimeLimitReached` (the caller reports it).
    """
    t0 = time.perf_counter()
    deadline = None if time_limit is None else t0 + time_limit
    run = _Continuation(R, F, f, tol, n_max, deadline)
    prob = Problem(0.0, F, f)
    try:
        x, Z, p = guess_from_isothermal(prob)
    except (RuntimeError, ValueError, ArithmeticError) as exc:
        return None, None, None, ContinuationInfo(False, f"isothermal (R = 0) start: {type(exc).__name__}: {exc}",
                                                  0, 1, 0, 0.0)
    x, Z, p, prob, _, info = run.solve(0.0, x, Z, p)
    if not info.converged:
        return x, Z, p, ContinuationInfo(False, "isothermal (R = 0) start: " + info.message, 0, 1,
                                         run.newton, 0.0)
    if R == 0.0:
        return x, Z, p, ContinuationInfo(True, "converged", 0, 0, run.newton, 0.0)
    start = _start_branch(run, min(R, R_start), x, Z, p)
    if isinstance(start, str):
        return x, Z, p, run.info(False, "no solution near R = 0 could be continued: " + start, 0.0)
    x, Z, p, prob, R1 = start
    lam, lam_t = math.log(R1), run.lam_t
    if lam >= lam_t:
        return x, Z, p, run.info(True, "converged", R)
    tau = tangent(prob, x, Z, p, (np.zeros(NVAR * x.size + NPAR), 1.0))
    ds = min(0.5, lam_t - lam)
    direction, extremum = 1.0, lam
    last_failure = "none"
    tried_natural = False
    while run.steps < max_steps:
        if deadline is not None and time.perf_counter() > deadline:
            return x, Z, p, run.info(False, f"time limit of {time_limit:g} s reached at "
                                     f"R = {math.exp(lam):.6g}", math.exp(lam))
        run.steps += 1
        tv, tl = tau
        if tl > 0 and lam + ds * tl > lam_t:
            ds = (lam_t - lam) / tl                      # aim at the target ...
            if not tried_natural:                        # ... and first try to land on it directly
                tried_natural = True
                Zg, pg = unpack(pack(Z, p) + ds * tv, x.size - 1)
                xf, Zf, pf, _, _, info = run.solve(R, x, Zg, pg)
                if info.converged:
                    return xf, Zf, pf, run.info(True, "converged", R)
                run.failed += 1
                run.steps += 1
        xn, Zn, pn, prn, _, info = run.arc_step(x, Z, p, lam, tau, ds)
        if not info.converged:
            run.failed += 1
            last_failure = info.message
            ds *= 0.35
            if ds < ds_min:
                break
            continue
        ln = math.log(prn.R)
        if ln >= lam_t - 1e-12 * max(1.0, abs(lam_t)):  # landed on or beyond the target
            return run.land_on_target((x, Z, p, lam, tau), ds, (xn, Zn, pn, ln))
        tau_new, cos = oriented_tangent((x, Z, p, lam), (xn, Zn, pn, prn), tau)
        if tau_new is None or cos < _COS_MIN:
            # the new tangent is nearly orthogonal to the step just taken: its orientation
            # is not reliable (the path could double back), so retry with a shorter step
            run.failed += 1
            last_failure = "tangent nearly orthogonal to the step"
            ds *= 0.35
            if ds < ds_min:
                break
            continue
        x, Z, p, prob, lam = xn, Zn, pn, prn, ln
        tau = tau_new
        if direction * (lam - extremum) >= 0.0:
            extremum = lam
        elif abs(lam - extremum) > _FOLD_MIN:
            run.folds.append(math.exp(extremum))
            direction, extremum = -direction, lam
        ds = next_step_length(ds, info.newton_iterations / info.mesh_iterations)
    return x, Z, p, run.info(False, "continuation in R stalled (step below minimum or too many steps) at "
                             f"R = {math.exp(lam):.6g}; last failure: " + last_failure, math.exp(lam))
