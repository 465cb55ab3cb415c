"""Leidenfrost states along a sweep of F at fixed (R, f) (the gravity sweep: F = m g H / T_b)
or of R at fixed (F, f): MD runs against hydrodynamic solutions.

Compared along the sweep: the cluster's top (height above the density peak where nu falls to
half the peak), the peak area fraction, the temperature at the peak (in T_b), and, from MD
only, the temperature jump at the thermal wall, 1 - T_b / T_wall (the hydrodynamics takes
T_b as its boundary value). MD errors are block errors of each quantity evaluated on the
run's per-block profiles.

Two thresholds of the hydrodynamic solution, found by bisection on the swept parameter
between grid points where their indicator changes sign:

* levitation (the cluster forms): the lid empties, nu(lid) = nu_max / 2. On one side the
  dense phase rests against the lid; on the other it floats, with a near vacuum above.
* inversion (the cluster vanishes): the density gradient at the wall changes sign,
  dnu/dy(0) = 0. Beyond it the density falls from the wall upward, as in a barometric
  profile, and there is no dense phase above a gas.

A threshold outside the searched range is reported as NaN with the range.
"""
from __future__ import annotations

import math

import numpy as np

from ..closures import NU_C
from ..cluster import cluster_summary, top_or_lid
from .oscillation import run_oscillation

#: compared quantities: (name, long name, units)
QUANTITIES = (("y_top", "height of the cluster's top (half the peak area fraction)", "H"),
              ("nu_max", "peak area fraction", "1"),
              ("T_at_max", "temperature at the density peak", "T_b"),
              ("T_jump", "temperature jump at the thermal wall, 1 - T_b / T_wall", "1"))


def md_point(ds):
    """R, F, f of a sweep run, the compared quantities with block errors, and the centre of mass's
    oscillation (f0_H = f0 sqrt(H/g), Q, with the segment jackknife's errors; dict)."""
    H = float(ds.attrs["Ly"])
    Tb = float(ds["T_b"])
    y = ds["y"].values / H
    whole = cluster_summary(y, ds["nu_profile"].values, ds["T"].values / Tb)
    out = {"R": float(ds["R"]), "F": float(ds["F"]), "F_err": float(ds["F_err"]), "f": float(ds["f"]),
           "R_err": 0.0, "N": int(ds.attrs["N"]), "seed": int(ds.attrs["seed"]),
           "T_wall": float(ds.attrs["T_wall"]), "collisions": float(ds.attrs["collisions"]),
           "cpu_seconds": float(ds.attrs["cpu_seconds"])}
    per = []
    if "n_block" in ds:
        nu_b = ds["n_block"].values * np.pi / 4
        T_b = ds["T_block"].values / Tb
        per = [cluster_summary(y, nu_b[i], T_b[i]) for i in range(nu_b.shape[0])]
    for q in ("y_top", "nu_max", "T_at_max"):
        out[q] = top_or_lid(whole[q]) if q == "y_top" else whole[q]
        vals = np.array([top_or_lid(p[q]) if q == "y_top" else p[q] for p in per], float)
        vals = vals[np.isfinite(vals)]
        out[q + "_err"] = float(vals.std(ddof=1) / math.sqrt(vals.size)) if vals.size >= 2 else math.nan
    Tw = float(ds.attrs["T_wall"])
    out["T_jump"] = 1.0 - Tb / Tw
    out["T_jump_err"] = float(ds["T_b_err"]) / Tw
    out.update(run_oscillation(ds))
    return out


def _lid_and_wall(sol):
    """Indicators of a converged solution: ln(nu_lid / (nu_max/2)) and dchi/dy at the wall (chi = logit nu)."""
    from .. import hydro as lh

    prob, x, Z, p = sol._state
    chi_lid = float(Z[lh.ICHI][-1])
    ln_nu_lid = math.log(NU_C) - float(np.logaddexp(0.0, -chi_lid))
    lev = ln_nu_lid - math.log(0.5 * sol.nu_max)
    dchi = prob.derived(Z[:, :1], p)[4]
    return lev, float(dchi[0])


def hydro_point(R, F, f, tol=1e-6):
    """The compared quantities and the two threshold indicators of the solution at (R, F, f).

    A solve that fails (or raises) gives converged = False and NaNs.
    """
    from .. import hydro as lh

    out = {"R": R, "F": F, "f": f, "converged": False, "message": ""}
    try:
        sol = lh.solve_leidenfrost(R, F, f, tol=tol, estimate_error=False, raise_on_failure=False)
    except (RuntimeError, ValueError, FloatingPointError) as exc:  # e.g. no isothermal start at large F
        out["message"] = f"{type(exc).__name__}: {exc}"
        sol = None
    if sol is None or not sol.converged:
        if sol is not None:
            out["message"] = sol.message
        out.update({q: math.nan for q, _, _ in QUANTITIES}, levitation=math.nan, inversion=math.nan)
        return out
    s = cluster_summary(sol.y, sol.nu, sol.T)
    lev, inv = _lid_and_wall(sol)
    out.update(converged=True, message="converged", y_top=top_or_lid(s["y_top"]),
               nu_max=s["nu_max"], T_at_max=s["T_at_max"], T_jump=math.nan, levitation=lev, inversion=inv,
               y_nu_max=sol.y_nu_max)
    return out


def _solve_at(param, value, fixed):
    kw = dict(fixed)
    kw[param] = value
    return hydro_point(kw["R"], kw["F"], kw["f"])


def threshold(param, fixed, grid, values, key, rtol=5e-3, extend=(10.0, 100.0)):
    """The value of ``param`` where indicator ``key`` changes sign, by bisection in ln(param)
    between the first pair of neighbouring grid points where it does (NaN if none). The bracket
    returned is the final one: wider than ``rtol`` when solves near the threshold failed.

    Without a sign change on the grid, the search goes on at the grid's ends divided and
    multiplied by the factors ``extend`` (a threshold just outside the sweep is still found).
    Returns (value, (lo, hi) bracket or None, evaluations)."""
    grid = list(grid)
    values = list(values)
    x, bracket, n = _bisect_first_change(param, fixed, grid, values, key, rtol)
    if bracket is not None or not extend:
        return x, bracket, n
    lo_ext = [grid[0] / e for e in sorted(extend, reverse=True)]
    hi_ext = [grid[-1] * e for e in sorted(extend)]
    ext = [_solve_at(param, v, fixed) for v in lo_ext + hi_ext]
    x, bracket, m = _bisect_first_change(param, fixed, lo_ext + grid + hi_ext, ext[:len(lo_ext)] + values
                                         + ext[len(lo_ext):], key, rtol)
    return x, bracket, n + len(ext) + m


def _bisect_first_change(param, fixed, grid, values, key, rtol):
    ind = np.array([v.get(key, math.nan) for v in values], float)
    ok = np.isfinite(ind)
    idx = np.nonzero(ok)[0]
    for a, b in zip(idx[:-1], idx[1:]):
        if np.sign(ind[a]) == np.sign(ind[b]):
            continue
        lo, hi, s_lo = math.log(grid[a]), math.log(grid[b]), np.sign(ind[a])
        n = 0
        while hi - lo > rtol:
            # a solve can fail next to the threshold (the continuation in R does not always pass
            # the lid's emptying): try points off the middle before giving up on narrowing
            for frac in (0.5, 0.3, 0.7):
                mid = lo + frac * (hi - lo)
                v = _solve_at(param, math.exp(mid), fixed).get(key, math.nan)
                n += 1
                if np.isfinite(v):
                    break
            if not np.isfinite(v):
                break  # the bracket so far is the answer's uncertainty
            if np.sign(v) == s_lo:
                lo = mid
            else:
                hi = mid
        return math.exp(0.5 * (lo + hi)), (math.exp(lo), math.exp(hi)), n
    return math.nan, None, 0


def hydro_grid(param, fixed, lo, hi, points):
    """Solutions on a grid of ``points`` values of ``param`` log-spaced over [lo, hi]."""
    grid = np.geomspace(lo, hi, int(points))
    return grid, [_solve_at(param, float(x), fixed) for x in grid]


def sweep_dataset(param, fixed, runs, values, hydro_points=24, span=2.0, provenance=None):
    """The sweep's netCDF content: MD points (dim ``run``), hydrodynamic grid (dim ``grid``) and thresholds.

    ``param``: "F" or "R"; ``fixed``: {"R" or "F": value, "f": value}; ``runs``: the sweep's MD
    datasets; ``values``: the configured values (the grid spans their range widened by ``span``).
    """
    import json

    import xarray as xr

    from .. import __version__

    vals = [float(v) for v in values]
    lo, hi = min(vals) / span, max(vals) * span
    grid, hyd = hydro_grid(param, fixed, lo, hi, hydro_points)
    thr = {}
    for key in ("levitation", "inversion"):
        x, bracket, n = threshold(param, fixed, grid, hyd, key)
        thr[key] = (x, bracket, n)
    md = [md_point(ds) for ds in runs]
    data = {}
    units = {q: u for q, _, u in QUANTITIES}
    names = {q: n for q, n, _ in QUANTITIES}
    for q in ("R", "F", "f"):
        data[f"md_{q}"] = (("run",), [m[q] for m in md], dict(units="1", long_name=f"{q} measured in the run"))
    data["md_F_err"] = (("run",), [m["F_err"] for m in md], dict(units="1", long_name="standard error of md_F"))
    # the requested value: F is a target the feedback reaches within its error; R is exact
    data["md_value"] = (("run",), [float(ds.attrs["F_target"]) if param == "F" else float(ds["R"]) for ds in runs],
                        dict(units="1", long_name=f"requested {param}"))
    for q in units:
        data[f"md_{q}"] = (("run",), [m[q] for m in md], dict(units=units[q], long_name="MD: " + names[q]))
        data[f"md_{q}_err"] = (("run",), [m[q + "_err"] for m in md],
                               dict(units=units[q], long_name="block standard error of md_" + q))
    for q, name in (("f0_H", "f0 sqrt(H/g) of the centre of mass's oscillation"), ("Q", "its quality factor")):
        data[f"md_{q}"] = (("run",), [m[q] for m in md], dict(units="1", long_name="MD: " + name))
        data[f"md_{q}_err"] = (("run",), [m[q + "_err"] for m in md],
                               dict(units="1", long_name=f"segment-jackknife error of md_{q}"))
    data["md_resonance"] = (("run",), np.array([m["resonance"] for m in md], np.int8),
                            dict(units="1", long_name="1 if the spectrum has a resonance (Q > 1/2, inside the band)"))
    for q in ("N", "seed", "T_wall", "collisions", "cpu_seconds"):
        data[f"md_{q}"] = (("run",), [m[q] for m in md], dict(units="1" if q != "cpu_seconds" else "s",
                                                              long_name=f"run's {q}"))
    data["hydro_" + param] = (("grid",), grid, dict(units="1", long_name=f"{param} of the hydrodynamic solution"))
    for q in ("y_top", "nu_max", "T_at_max"):
        data[f"hydro_{q}"] = (("grid",), [h[q] for h in hyd], dict(units=units[q], long_name="hydrodynamics: " + names[q]))
    data["hydro_converged"] = (("grid",), np.array([int(h["converged"]) for h in hyd], np.int8),
                               dict(units="1", long_name="1 if the solve converged"))
    data["hydro_levitation_indicator"] = (("grid",), [h["levitation"] for h in hyd],
                                          dict(units="1", long_name="ln(nu_lid / (nu_max / 2)); < 0: the lid is empty"))
    data["hydro_inversion_indicator"] = (("grid",), [h["inversion"] for h in hyd],
                                         dict(units="1", long_name="d logit(nu)/dy at the wall; > 0: density inversion"))
    attrs = dict(sweep=param, fixed=json.dumps(fixed), values=json.dumps(values), span=json.dumps([lo, hi]),
                 package_version=__version__, hydro_messages=json.dumps([h["message"] for h in hyd]))
    for key, (x, bracket, n) in thr.items():
        attrs[f"{key}_{param}"] = x
        attrs[f"{key}_bracket"] = json.dumps(bracket)
        attrs[f"{key}_solves"] = n
    if provenance:
        attrs.update(provenance)
    return xr.Dataset(data, coords={"run": np.arange(len(md)), "grid": np.arange(len(grid))}, attrs=attrs)
