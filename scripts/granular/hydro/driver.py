"""The driver: continuation to R, the final adaptive solve, the error estimate and the verification."""
from __future__ import annotations

import math
import time
from dataclasses import asdict

import numpy as np

from ..cluster import half_maximum_heights, top_or_lid
from .collocation import TimeLimitReached, newton_collocation
from .continuation import continuation_in_R
from .kernels import EXP_MAX
from .mesh import halve_intervals, interpolate, solve_on_mesh
from .problem import LeidenfrostError, Problem, validate_parameters
from .solution import LeidenfrostConvergenceError, LeidenfrostSolution
from .verify import compare_in_s, derived_profiles, lobatto_sample, verify_solution


# acceptance threshold of the verification (relative): min(1e-3, max(100 tol, 1e-8)); on
# the 240-case grid at tol 1e-6 converged solutions give <= 2.5e-10, i.e. 4e5 times less,
# while a wrong profile misses mass or energy balance at the percent level
_VERIFY_FACTOR = 1e2


def _continuation_tolerances(ctol):
    """The continuation tolerances to try in turn: ``ctol``, then 10 times and 100 times coarser,
    up to 1e-2 (coarser meshes no longer resolve the cluster's edges)."""
    out = [ctol]
    for factor in (10.0, 100.0):
        if ctol * factor <= 1e-2:
            out.append(ctol * factor)
    return out


def solve_leidenfrost(R, F, f, *, tol=1e-6, continuation_tol=1e-4, n_max=20000,
                      estimate_error=True, time_limit=300.0, clock_start=None, raise_on_failure=True):
    """Solve the static granular Leidenfrost equations (paper Eq. 8) for (R, F, f).

    Method (see the module docstring): pseudo-arclength continuation in ln R from the
    exact isothermal profile (:func:`continuation_in_R` at the mesh tolerance
    ``continuation_tol``, independent of ``tol``: coarser continuation meshes make the
    Newton corrections less reliable),
    then an adaptive collocation solve at R to the relative residual ``tol``
    (:func:`solve_on_mesh`), then a Newton solve on the mesh with every interval halved
    (its difference to the first gives ``error_estimate``; the refined solution is the
    one returned) and :func:`verify_solution` on the original equations.

    Tolerances: ``tol`` bounds the rms relative residual of the collocation interpolant
    in every mesh interval (scipy solve_bvp's measure); the solution error it implies is
    reported, not assumed (``error_estimate``; see docs/hydrodynamics.md for measured
    error against run time).

    Failure modes -- all reported in ``converged``/``message``, never as a silent profile:
    bad input (LeidenfrostError naming the parameter, raised before any work); the
    continuation stalls at ``continuation_tol`` and at 10 and 100 times it (up to 1e-2; step
    below minimum, e.g. at a fold it cannot pass); the whole solve exceeds ``time_limit``
    seconds of wall-clock time (one clock for every phase, checked before each Newton
    iteration, so it stops within about one iteration of the limit; the clock starts at the
    call, or at ``clock_start``, a ``time.perf_counter()`` value: a command's own start); the mesh would need more than ``n_max`` intervals; Newton fails on
    the refined mesh; the verification residuals exceed min(1e-3, max(100 tol, 1e-8)); the
    temperature leaves the double-precision range (T below ~1e-300).
    With ``raise_on_failure`` (default) a failure raises LeidenfrostConvergenceError
    carrying the diagnostics; otherwise the returned object has converged=False.
    Solutions that converge but are physically doubtful (gap to close packing below
    1e-12; a folded branch, i.e. several steady states) carry ``warnings``.
    """
    R, F, f = validate_parameters(R, F, f)
    t0 = time.perf_counter()
    tol = float(tol)
    if not (0.0 < tol < 1.0):
        raise LeidenfrostError(f"tol must satisfy 0 < tol < 1; got {tol!r}")
    ctol = float(continuation_tol)

    def fail(msg, cont=None):
        # the unconverged result with its diagnostics, raised or returned as asked
        sol = LeidenfrostSolution(R=R, F=F, f=f, converged=False, message=msg, tol=tol,
                                  run_time=time.perf_counter() - t0,
                                  continuation={} if cont is None else asdict(cont))
        if raise_on_failure:
            raise LeidenfrostConvergenceError(msg, sol)
        return sol

    # The continuation's mesh tolerance changes the path it takes, not the answer (the final
    # solve at tol decides that). Where the path stalls at one tolerance (measured: (R, F, f) =
    # (100, 0.238-0.240, 0.433), next to the levitation threshold, stalls at 1e-4 and passes at
    # 1e-3), a coarser one is tried before giving up.
    # One clock for the whole solve: every attempt, the final solve and the refined one share the
    # deadline, and Newton checks it before each iteration (TimeLimitReached), so no phase can
    # overrun it by more than one Newton iteration or one tangent.
    deadline = None if time_limit is None else (t0 if clock_start is None else clock_start) + float(time_limit)
    phase = "the continuation in R"
    cinfo = None
    try:
        for attempt_tol in _continuation_tolerances(ctol):
            left = None if deadline is None else deadline - time.perf_counter()
            if left is not None and left <= 0:
                raise TimeLimitReached
            x, Z, p, cinfo = continuation_in_R(R, F, f, tol=attempt_tol, n_max=n_max, time_limit=left)
            if cinfo.message.startswith("time limit"):  # its own check between steps (R_reached records where)
                raise TimeLimitReached
            if cinfo.converged:
                break
        cinfo.seconds = time.perf_counter() - t0
        if not cinfo.converged:
            return fail("continuation failed: " + cinfo.message, cinfo)
        phase = f"the final solve at tol {tol:g}"
        prob = Problem(R, F, f)
        x, Z, p, prob, _, info = solve_on_mesh(prob, x, Z, p, tol, n_max=n_max, coarsen=True, deadline=deadline)
        if not info.converged:
            return fail(f"final solve at tol {tol:g} failed: " + info.message, cinfo)
        err_comp = {}
        if estimate_error:
            phase = "the solve on the refined mesh (error estimate)"
            out = _refined_solve(prob, x, Z, p, tol, deadline)
            if out is None:
                return fail("solve on the refined mesh (error estimate) failed", cinfo)
            err_comp = compare_in_s((prob, x, Z, p), out)
            prob, x, Z, p = out
    except TimeLimitReached:
        if cinfo is not None:
            cinfo.seconds = time.perf_counter() - t0
        return fail(f"time limit of {float(time_limit):g} s reached in {phase}", cinfo)
    return _finish(prob, x, Z, p, tol, t0, asdict(cinfo), err_comp, raise_on_failure)


def _refined_solve(prob, x, Z, p, tol, deadline=None):
    """Newton solve on the mesh with every interval halved, from the interpolated solution."""
    xr = halve_intervals(x)
    Zr = interpolate(prob, x, Z, p, xr)
    Zr, pr, prob, ninfo = newton_collocation(prob, xr, Zr, p.copy(), xtol=max(1e-6 * tol, 1e-13),
                                             deadline=deadline)
    return (prob, xr, Zr, pr) if ninfo.converged else None


def _finish(prob, x, Z, p, tol, t0, cont, err_comp, raise_on_failure):
    """Verify a collocation solution and build its LeidenfrostSolution (or fail loudly)."""
    R, F, f = prob.R, prob.F, prob.f
    ver = verify_solution(prob, x, Z, p)
    d = derived_profiles(Z)
    warn = []
    problems = []
    limit = min(1e-3, max(_VERIFY_FACTOR * tol, 1e-8))
    for key in ("mass", "hydrostatics", "heat", "bc"):
        if not (ver[key] <= limit):
            problems.append(f"{key} residual {ver[key]:.3g} > {limit:.3g}")
    if not (ver["collocation"] <= 10.0 * tol):
        problems.append(f"collocation residual {ver['collocation']:.3g} > 10 tol")
    if np.any(d["exp_arg"] >= EXP_MAX) or np.any(~np.isfinite(Z)):
        problems.append("temperature outside the double-precision range (T Z below 1e-304)")
    if problems:
        msg = "verification failed: " + "; ".join(problems)
        sol = LeidenfrostSolution(R=R, F=F, f=f, converged=False, message=msg, tol=tol,
                                  run_time=time.perf_counter() - t0, continuation=cont,
                                  verification=ver)
        if raise_on_failure:
            raise LeidenfrostConvergenceError(msg, sol)
        return sol

    xs, Zs, fs, _ = lobatto_sample(prob, x, Z, p)
    ds_ = derived_profiles(Zs)
    k = int(np.argmin(ds_["gap"]))             # the gap keeps its precision where nu rounds to nu_c
    nu_max = float(ds_["nu"][k])
    gap_min = float(ds_["gap"][k])
    y_top = top_or_lid(half_maximum_heights(ds_["y"], ds_["nu"], k)[1])
    log_P_lid = float(d["log_P"][-1])
    if gap_min < 1e-12:
        warn.append(f"the cluster comes within {gap_min:.3g} of close packing (< 1e-12): a "
                    "mathematical solution of the model, physically meaningless there")
    folds = cont.get("folds") or []
    if folds:
        warn.append("the solution branch folds at R = " + ", ".join(f"{r:.6g}" for r in folds)
                    + ": several steady states exist; this is the one continued from R = 0")
    err = max(err_comp.values()) if err_comp else math.nan
    return LeidenfrostSolution(
        R=R, F=F, f=f, converged=True, message="converged", y=d["y"], n=d["n"], nu=d["nu"],
        gap=d["gap"], T=d["T"], log_T=d["theta"], P=d["P"], log_P=d["log_P"], q=d["q"],
        mu=d["mu"], heat_flux_wall=float(d["q"][0]), P_wall=float(d["P"][0]),
        P_lid=float(math.exp(log_P_lid)) if log_P_lid > -745 else 0.0, log_P_lid=log_P_lid,
        nu_max=nu_max, gap_min=gap_min, y_nu_max=float(ds_["y"][k]), y_cluster_top=y_top,
        T_min=float(np.min(d["T"])), residual=ver["collocation"], verification=ver,
        mesh_size=int(x.size), error_estimate=err, error_components=err_comp,
        run_time=time.perf_counter() - t0, tol=tol, continuation=cont, warnings=warn,
        _state=(prob, x, Z, p))


def refine_solution(sol, times=1):
    """A solution re-solved on its mesh with every interval halved ``times`` times (Newton).

    For reference solutions: each halving reduces the discretisation error ~16x; the
    error components report the change made by the last halving.  Raises
    LeidenfrostConvergenceError if a Newton solve fails.
    """
    sol.raise_if_failed()
    t0 = time.perf_counter()
    prob, x, Z, p = sol._state
    err = {}
    for _ in range(int(times)):
        out = _refined_solve(prob, x, Z, p, sol.tol)
        if out is None:
            raise LeidenfrostConvergenceError("refined solve failed", sol)
        err = compare_in_s((prob, x, Z, p), out)
        prob, x, Z, p = out
    new = _finish(prob, x, Z, p, sol.tol, t0, sol.continuation, err, True)
    new.run_time += sol.run_time
    return new

