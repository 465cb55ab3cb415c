"""The linear theory's centre-of-mass mode (granular.hydro.modes) against the MD cluster's oscillation:
the paper's cases and a Leidenfrost sweep over F (docs/leidenfrost.md, "The oscillation against the
linear theory").

MD: f0 sqrt(H/g) and Q of each run's centre-of-mass spectrum with the segment jackknife's errors
(``oscillation.run_oscillation``). Theory: the centre-of-mass mode of the static solution at the
run's measured (R, F, f) in its box height H with T_b fixed at the wall (``theory_*``), and with the
run's temperature jump at the wall responding to the heat flux (``theory_jump_*``: Delta T_b =
-alpha Delta q(0), alpha = (T_wall / T_b - 1) / q(0) from the run's T_wall and T_b and the solution's
flux); per case also with each viscosity scaled by ``VISCOSITY_FACTOR`` and by its inverse (the
static state does not depend on them).
"""
from __future__ import annotations

import functools
import math

import numpy as np

from ..leidenfrost_parameters import box_height
from .oscillation import SEGMENTS, run_oscillation

#: theory points along a sweep (``leidenfrost.modes.points``)
CURVE_POINTS = 16
#: factor by which each viscosity is scaled up and down for the sensitivity (``leidenfrost.modes.viscosity_factor``)
VISCOSITY_FACTOR = 2.0


@functools.lru_cache(maxsize=64)
def _static_solution(R, F, f, tol):
    """The static state at (R, F, f), solved once: the viscosities and the wall jump change only the
    dynamics, so a case's variants and a sweep's two theories share it."""
    from .. import hydro as lh

    return lh.solve_leidenfrost(R, F, f, tol=tol, estimate_error=False)


def theory_point(R, F, f, H, tol=1e-6, wall_ratio=None, **scales):
    """The centre-of-mass mode at (R, F, f) in a box of height H (d), closures scaled by ``scales``;
    with ``wall_ratio`` = T_wall / T_b of a run, the wall's temperature jump follows the heat flux
    (``wall_jump`` = (wall_ratio - 1) / q(0), reported as ``alpha``).

    Returns dict(converged, message, f0_H, Q, re, im (the eigenvalue in sqrt(T_b)/H), com
    (|centre-of-mass share|), gain (the resonance's height over the quasi-static response), stable
    (Re lambda < 0)); a static solve or a mode search that fails gives converged False, NaNs and
    the reason.
    """
    from .. import hydro as lh

    out = dict(R=R, F=F, f=f, H=H, converged=False, message="", f0_H=math.nan, Q=math.nan, re=math.nan,
               im=math.nan, com=math.nan, gain=math.nan, stable=False, alpha=0.0)
    try:
        sol = _static_solution(float(R), float(F), float(f), float(tol))
        if wall_ratio is not None:
            out["alpha"] = max(float(wall_ratio) - 1.0, 0.0) / sol.heat_flux_wall
        m, resp = lh.solution_com_mode(sol, H, wall_jump=out["alpha"], **scales)
    except (RuntimeError, ValueError, FloatingPointError) as exc:
        out["message"] = f"{type(exc).__name__}: {exc}"
        return out
    lam = m.eigenvalue
    out.update(converged=True, message="converged", f0_H=m.f0_H, Q=m.Q, re=lam.real, im=lam.imag, com=abs(m.com),
               gain=resp["gain"], stable=bool(lam.real < 0))
    return out


def _ratio(a, ea, b):
    """a / b and its error (b exact)."""
    return a / b, ea / abs(b)


def md_and_theory(ds, viscosity_factor=VISCOSITY_FACTOR, n_segments=SEGMENTS, sensitivity=True):
    """One run: its MD oscillation and the theory at its measured (R, F, f) and height (dict).

    ``sensitivity``: also the theory with the shear (eta) and bulk (mu) viscosity each scaled by
    ``viscosity_factor`` and its inverse: the relative changes ``df0_<variant>``, ``dQ_<variant>``.
    """
    from ..hydro import params_from_md_run

    p = params_from_md_run(ds)
    H = float(ds.attrs["Ly"])
    row = {"N": int(ds.attrs["N"]), "seed": int(ds.attrs["seed"]), "R": p["R"], "F": p["F"], "f": p["f"], "H": H,
           "F_err": float(ds["F_err"]) if "F_err" in ds else math.nan, "T_wall": float(ds.attrs["T_wall"]),
           "collisions": float(ds.attrs["collisions"]), "cpu_seconds": float(ds.attrs["cpu_seconds"])}
    md = run_oscillation(ds, n_segments)
    row.update({f"md_{k}": v for k, v in md.items()})
    th = theory_point(p["R"], p["F"], p["f"], H)
    row.update({f"theory_{k}": th[k] for k in ("f0_H", "Q", "re", "im", "com", "gain", "stable", "converged",
                                               "message")})
    jump = theory_point(p["R"], p["F"], p["f"], H, wall_ratio=row["T_wall"] / p["T_b"])
    row.update({f"theory_jump_{k}": jump[k] for k in ("f0_H", "Q", "re", "im", "stable", "alpha")})
    for q in ("f0_H", "Q"):
        r, er = _ratio(md[q], md[q + "_err"], th[q])
        row[f"{q}_ratio"], row[f"{q}_ratio_err"] = r, er
        row[f"{q}_pull"] = (md[q] - th[q]) / md[q + "_err"] if md[q + "_err"] > 0 else math.nan
    if sensitivity:
        k = float(viscosity_factor)
        for name, scale in (("eta", "eta_scale"), ("mu", "mu_scale")):
            for label, s in ((f"{name}_x{k:g}", k), (f"{name}_over{k:g}", 1.0 / k)):
                v = theory_point(p["R"], p["F"], p["f"], H, **{scale: s})
                row[f"df0_{label}"] = v["f0_H"] / th["f0_H"] - 1.0
                row[f"dQ_{label}"] = v["Q"] / th["Q"] - 1.0
    return row


def sweep_curve(R, f, r, F_values, wall_ratios=None):
    """The theory along F at fixed (R, f) in the box of the sweep's restitution r: a list of theory_point
    dicts; ``wall_ratios`` (T_wall / T_b per value): with the runs' temperature jumps."""
    H = box_height(R, r)
    ratios = [None] * len(F_values) if wall_ratios is None else list(wall_ratios)
    return [theory_point(R, float(F), f, H, wall_ratio=w) for F, w in zip(F_values, ratios)]


def curve_grid(F_md, points=CURVE_POINTS, span=1.25):
    """F values for the theory curve: log-spaced over the MD points' range widened by ``span`` each way."""
    F_md = np.asarray(F_md, float)
    F_md = F_md[np.isfinite(F_md) & (F_md > 0)]
    if F_md.size == 0:
        raise ValueError("no finite positive F among the sweep's MD points")
    return np.geomspace(F_md.min() / span, F_md.max() * span, int(points))


def modes_dataset(case_rows, cases, sweep=None, r_sweep=None, points=CURVE_POINTS, provenance=None):
    """The netCDF content: the cases (dim ``case``), the sweep's MD points with the theory at their F
    (dim ``run``) and the theory curve (dim ``grid``); ``sweep`` is a Leidenfrost sweep dataset over F
    (``leidenfrost_sweep.sweep_dataset``, with its md_f0_H and md_Q), ``r_sweep`` its restitution."""
    import json

    import xarray as xr

    from .. import __version__

    data, coords = {}, {"case": list(cases)}
    for key in sorted({k for row in case_rows for k in row}):
        vals = [row.get(key, math.nan) for row in case_rows]
        if all(isinstance(v, str) for v in vals):
            data[f"case_{key}"] = (("case",), np.array(vals, dtype=object))
        else:
            data[f"case_{key}"] = (("case",), np.array(vals, dtype=float))
    attrs = dict(package_version=__version__, cases=json.dumps(list(cases)))
    if sweep is not None:
        fixed = json.loads(sweep.attrs["fixed"])
        R, f = float(fixed["R"]), float(fixed["f"])
        F_md = sweep["md_F"].values
        at_md = sweep_curve(R, f, r_sweep, F_md)
        at_md_jump = sweep_curve(R, f, r_sweep, F_md, 1.0 / (1.0 - sweep["md_T_jump"].values))
        grid = curve_grid(F_md, points)
        curve = sweep_curve(R, f, r_sweep, grid)
        for q in ("F", "F_err", "f0_H", "f0_H_err", "Q", "Q_err", "resonance", "N", "seed"):
            data[f"md_{q}"] = (("run",), sweep[f"md_{q}"].values.astype(float))
        for q in ("f0_H", "Q", "re", "im", "com", "gain"):
            data[f"theory_md_{q}"] = (("run",), np.array([p[q] for p in at_md], float))
            data[f"curve_{q}"] = (("grid",), np.array([p[q] for p in curve], float))
        for q in ("f0_H", "Q", "re", "im", "alpha"):
            data[f"theory_jump_md_{q}"] = (("run",), np.array([p[q] for p in at_md_jump], float))
        data["curve_F"] = (("grid",), grid)
        data["curve_converged"] = (("grid",), np.array([int(p["converged"]) for p in curve], np.int8))
        coords.update(run=np.arange(F_md.size), grid=np.arange(grid.size))
        attrs.update(sweep_R=R, sweep_f=f, sweep_r=float(r_sweep), sweep_H=box_height(R, r_sweep),
                     levitation_F=float(sweep.attrs.get("levitation_F", math.nan)),
                     curve_messages=json.dumps([p["message"] for p in curve]))
    if provenance:
        attrs.update(provenance)
    return xr.Dataset(data, coords=coords, attrs=attrs)


#: the table's columns (``case_rows`` keys) in order
TABLE_COLUMNS = ["case", "N", "seed", "R", "F", "f", "H", "md_f0_H", "md_f0_H_err", "theory_f0_H", "f0_H_ratio",
                 "f0_H_ratio_err", "f0_H_pull", "md_Q", "md_Q_err", "theory_Q", "Q_ratio", "Q_ratio_err", "Q_pull",
                 "theory_re", "theory_im", "theory_com", "theory_gain", "theory_stable", "T_wall",
                 "theory_jump_alpha", "theory_jump_f0_H", "theory_jump_Q", "theory_jump_stable"]
