"""(R, F, f) of a Leidenfrost MD run, read from its netCDF file (docs/run-outputs.md)."""
from __future__ import annotations

import math

import numpy as np

from .. import leidenfrost_parameters
from .driver import solve_leidenfrost
from .problem import LeidenfrostError


def params_from_md_run(run):
    """(R, F, f) of a finished Leidenfrost MD run (path or xarray Dataset; docs/run-outputs.md).

    Uses the run's measured ``R``, ``F``, ``f`` (variables or attributes); where they are
    missing they are derived from the run itself: R = (1 - r) H^2, F = g H / T_b with T_b
    the measured gas temperature next to the wall (variable ``T_b``, not the wall
    setting), f = nu / nu_c, H = ``Ly`` (d = m = 1).  When both are present they must
    agree to 1e-6 relative, else ValueError.  Returns a dict with R, F, f and the MD
    provenance used (T_b, T_b_err, H, g, r, N, seed, tc where present).
    """
    import xarray as xr

    ds = run
    close = False
    if not isinstance(run, xr.Dataset):
        ds = open_md_run(run)
        close = True
    try:
        def get(name):
            # a 0-d variable or a global attribute of the run, None if neither
            if name in ds.variables:
                return float(np.asarray(ds[name].values).ravel()[0])
            if name in ds.attrs:
                return float(ds.attrs[name])
            return None

        where = f"MD run file {run!r}" if not isinstance(run, xr.Dataset) else "MD run"
        scene = ds.attrs.get("scene")
        if scene is None and "solver" in ds.attrs:
            src = ds.attrs.get("md_run")
            raise LeidenfrostError(f"{where} is a hydrodynamic solution written by solve_leidenfrost.py, not an MD "
                                   "run" + (f"; it was solved from {src}" if src else "")
                                   + "; expected a file written by simulate.py leidenfrost")
        if scene is None:
            raise LeidenfrostError(f"{where} has no 'scene' attribute: not an MD run written by simulate.py "
                                   "(expected a leidenfrost run, docs/run-outputs.md)")
        if str(scene) != "leidenfrost":
            raise LeidenfrostError(f"{where} is a {scene!r} run, not a leidenfrost run")
        info = {k: get(k) for k in ("T_b", "T_b_err", "g", "r", "N", "seed", "tc")}
        info["H"] = get("Ly")
        nu = get("nu")
        derived = {}
        if None not in (info["r"], info["H"]):
            derived["R"] = leidenfrost_parameters.heat_loss_parameter(info["r"], info["H"])
        if None not in (info["g"], info["H"], info["T_b"]) and info["T_b"] > 0:
            derived["F"] = leidenfrost_parameters.gravity_parameter(info["g"], info["H"], info["T_b"])
        if nu is not None:
            derived["f"] = leidenfrost_parameters.filling(nu)
        out = {}
        for k in ("R", "F", "f"):
            v = get(k)
            if v is None:
                if k not in derived:
                    raise LeidenfrostError(f"{where} has no {k!r} and it cannot be derived from its attributes "
                                           "(a leidenfrost run has R, F, f; docs/run-outputs.md)")
                v = derived[k]
            elif k in derived and not math.isclose(v, derived[k], rel_tol=1e-6, abs_tol=1e-12):
                raise LeidenfrostError(f"{where}: its {k} = {v!r} disagrees with the value {derived[k]!r} derived "
                                       "from its own attributes")
            if not math.isfinite(v):
                raise LeidenfrostError(f"{where}: its parameter {k} = {v!r} is not finite (T_b = {info['T_b']!r}, "
                                       f"g = {info['g']!r}, H = {info['H']!r}, r = {info['r']!r}): nothing to solve")
            out[k] = v
        out.update({k: v for k, v in info.items() if v is not None})
        return out
    finally:
        if close:
            ds.close()


def open_md_run(path):
    """Open an MD run netCDF fully loaded; LeidenfrostError naming the file and what was expected
    for a missing, empty, folder or unreadable (not netCDF, truncated) file."""
    from ..io import InputFileError, open_netcdf

    try:
        return open_netcdf(path, "MD run file", "expected a netCDF file written by simulate.py leidenfrost")
    except InputFileError as e:
        raise LeidenfrostError(str(e)) from None


def solve_md_run(run, **kwargs):
    """Solve the hydrodynamics with the (R, F, f) measured in an MD run: (solution, params)."""
    params = params_from_md_run(run)
    return solve_leidenfrost(params["R"], params["F"], params["f"], **kwargs), params
