"""A solution as an xarray Dataset with units and provenance (the netCDF written by solve_leidenfrost.py)."""
from __future__ import annotations

import time

import numpy as np


def solution_to_dataset(sol, n_uniform=1001, provenance=None):
    """xarray Dataset of a solution: node profiles (dim ``node``), a uniform-y resampling
    (dim ``y_uniform``), scalars and diagnostics as attributes, units on every variable."""
    import json

    import xarray as xr

    from .. import __version__

    units = dict(y="H", n="n_c = 4 nu_c/(pi d^2)", nu="1", gap="1", T="T_b", log_T="1",
                 P="n_c T_b", log_P="1", q="T_b^1.5 m^-0.5 d^-1 H^-1")
    names = dict(y="height", n="number density", nu="area fraction", gap="nu_c - nu",
                 T="granular temperature", log_T="ln T", P="pressure", log_P="ln P",
                 q="upward heat flux -kappa T^1/2 dT/dy")
    data = {}
    attrs = dict(R=sol.R, F=sol.F, f=sol.f, converged=int(sol.converged), message=sol.message,
                 package_version=__version__, solver="granular.hydro.solve_leidenfrost",
                 tol=sol.tol, run_time_seconds=sol.run_time,
                 created=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()))
    if sol.converged:
        for k in units:
            data[k] = xr.Variable(("node",), np.asarray(getattr(sol, k)),
                                  attrs=dict(units=units[k], long_name=names[k]))
        yu = np.linspace(0.0, 1.0, int(n_uniform))
        prof = sol.at(yu)
        for k in units:
            data[k + "_uniform"] = xr.Variable(("y_uniform",), prof[k],
                                               attrs=dict(units=units[k], long_name=names[k] +
                                                          " on a uniform grid in y"))
        for k in ("heat_flux_wall", "P_wall", "P_lid", "log_P_lid", "nu_max", "gap_min", "y_nu_max",
                  "y_cluster_top", "T_min", "residual", "error_estimate", "mesh_size"):
            attrs[k] = getattr(sol, k)
        attrs["verification"] = json.dumps(sol.verification)
        attrs["error_components"] = json.dumps(sol.error_components)
        attrs["warnings"] = json.dumps(sol.warnings)
    attrs["continuation"] = json.dumps(sol.continuation)
    if provenance:
        attrs.update({k: (json.dumps(v) if isinstance(v, (dict, list)) else v)
                      for k, v in provenance.items()})
    ds = xr.Dataset(data, attrs=attrs)
    if "y" in ds:
        ds = ds.assign_coords(node=("node", np.arange(ds.sizes["node"]),
                                    dict(units="1", long_name="index of the solver's mesh node, bottom to top")))
    return ds
