"""Gather one scene's run files into a single xarray dataset.

Layout: dimension ``run`` (one entry per file) with coordinates ``nu`` (the
nominal mean area fraction), ``g``, ``seed`` (and ``case`` for the Leidenfrost
scene), every measured scalar ``Q`` with ``Q_err``, the run's bookkeeping
(collisions, CPU seconds, ...) as per-run variables, and profiles on
``(run, bin)`` with their bin centres ``y(run, bin)`` (runs may have different
heights or bin counts; shorter profiles are padded with NaN), per-block raw data on
``(run, block)`` and ``(run, block, bin)`` (padded likewise).

A point of a sweep is a (nu, g) pair; several seeds of one point are
replicas. Combining them is ``granular.analysis.combine``' job, so the
dataset keeps every run.
"""
from __future__ import annotations

import datetime as _dt
import os

import numpy as np
import xarray as xr

from ..io import write_netcdf_atomic

from . import runio

SCENES = ("eos", "cooling", "conduction", "leidenfrost", "helfand")

#: scalars each scene must provide (docs/run-outputs.md); checked at collection
REQUIRED = {
    "eos": ["pressure", "pressure_err", "temperature", "nu_bulk", "Z", "Z_err"],
    "cooling": ["t0", "t0_err", "T0", "I_haff", "I_haff_err", "I_direct", "I_direct_err"],
    "conduction": ["heat_flux_bottom", "heat_flux_top", "T15", "T15_err", "n", "T"],
    "leidenfrost": ["n", "T", "T_b", "T_b_err", "R", "F", "f"],
    "helfand": ["kappa", "kappa_err", "kappa_kinetic", "kappa_collisional", "kappa_cross", "temperature"],
}


def collect_runs(paths, scene, cases=None):
    """Return the dataset of ``paths`` (run files of ``scene``).

    Parameters
    ----------
    paths : sequence of str
        Run netCDF files.
    scene : str
        Expected scene; a file of another scene is an error (a miswired rule).
    cases : sequence of str, optional
        Case label per path (Leidenfrost: the config case, e.g. ``fig5``).

    Raises
    ------
    ValueError
        On an empty list; RunFileError (a ValueError) on a file of another scene, a file missing a
        contract variable, or one that cannot be read (``runio.DamagedRunFile``).
    """
    if scene not in SCENES:
        raise ValueError(f"scene must be one of {SCENES}, got {scene!r}")
    paths = list(paths)
    if not paths:
        raise ValueError(f"no run files given for scene {scene!r}")
    if cases is not None and len(cases) != len(paths):
        raise ValueError(f"{len(cases)} case labels for {len(paths)} run files")

    runs = []
    for p in paths:
        ds = runio.open_run(p)
        if ds.attrs.get("scene") != scene:
            raise runio.RunFileError(f"{p}: scene attribute {ds.attrs.get('scene')!r}, expected {scene!r} (a run file "
                                     "of another scene)")
        runio.require(ds, REQUIRED[scene], p)
        runs.append(ds)

    nrun = len(runs)
    out = xr.Dataset()
    coords = {
        "nu": ("run", [float(d.attrs["nu"]) for d in runs],
               {"units": "1", "long_name": "nominal mean area fraction"}),
        "g": ("run", [float(d.attrs.get("g", 0.0)) for d in runs],
              {"units": "d / t_ref^2", "long_name": "gravitational acceleration"}),
        "seed": ("run", [int(d.attrs["seed"]) for d in runs], {"long_name": "RNG seed"}),
        "file": ("run", [os.path.relpath(p) for p in paths], {"long_name": "run file"}),
    }
    if cases is not None:
        coords["case"] = ("run", list(cases), {"long_name": "Leidenfrost case"})
    out = out.assign_coords({k: (v[0], np.asarray(v[1]), v[2]) for k, v in coords.items()})

    # measured scalars: union over runs (a scalar missing in one run is NaN there)
    names = []
    for d in runs:
        names += [k for k in runio.scalars(d) if k not in names]
    for name in names:
        vals = np.array([float(d[name].values) if name in d else np.nan for d in runs])
        src = next(d[name] for d in runs if name in d)
        out[name] = ("run", vals, _var_attrs(src))

    for name, (units, long_name) in runio.RUN_ATTRS.items():
        vals = np.array([float(d.attrs.get(name, np.nan)) for d in runs])
        out[name] = ("run", vals, {"units": units, "long_name": long_name})
    out["cpu_seconds_measured"] = ("run", np.array([runio.measurement_cpu_seconds(d) for d in runs]),
                                   {"units": "s", "long_name": "CPU time of the measured part"})

    # profiles on (run, bin)
    pnames = []
    for d in runs:
        if "y" in d.dims:
            pnames += [k for k in runio.profile_names(d) if k not in pnames]
    if pnames:
        nbin = max(d.sizes.get("y", 0) for d in runs)
        y = np.full((nrun, nbin), np.nan)
        for i, d in enumerate(runs):
            if "y" in d.dims:
                y[i, : d.sizes["y"]] = d["y"].values
        yattrs = _var_attrs(next(d["y"] for d in runs if "y" in d.dims))
        out["y"] = (("run", "bin"), y, yattrs or {"units": "d", "long_name": "bin centre height"})
        for name in pnames:
            arr = np.full((nrun, nbin), np.nan)
            for i, d in enumerate(runs):
                if name in d:
                    arr[i, : d.sizes["y"]] = d[name].values
            src = next(d[name] for d in runs if name in d)
            out[name] = (("run", "bin"), arr, _var_attrs(src))

    # per-block raw data on (run, block) and (run, block, bin): estimators that take their errors from
    # the blocks (the conduction kappa) refit from these; runs with fewer blocks are padded with NaN
    bnames = []
    for d in runs:
        bnames += [k for k, v in d.data_vars.items() if v.dims in (("block",), ("block", "y")) and k not in bnames]
    if bnames:
        nblk = max(d.sizes.get("block", 0) for d in runs)
        nbin = max(d.sizes.get("y", 0) for d in runs)
        for name in bnames:
            src = next(d[name] for d in runs if name in d)
            shape = (nrun, nblk) if src.dims == ("block",) else (nrun, nblk, nbin)
            arr = np.full(shape, np.nan)
            for i, d in enumerate(runs):
                if name in d:
                    v = d[name].values
                    arr[(i, slice(0, v.shape[0])) + ((slice(0, v.shape[1]),) if v.ndim == 2 else ())] = v
            dims = ("run", "block") if src.dims == ("block",) else ("run", "block", "bin")
            out[name] = (dims, arr, _var_attrs(src))
    # curves against the lag (Helfand runs): (run, lag) and (run, lag_mid), padded with NaN
    for dim in ("lag", "lag_mid"):
        names = []
        for d in runs:
            names += [k for k, v in d.data_vars.items() if v.dims == (dim,) and k not in names]
        if not names:
            continue
        width = max(d.sizes.get(dim, 0) for d in runs)
        for name in [dim] + names:
            arr = np.full((nrun, width), np.nan)
            for i, d in enumerate(runs):
                if name in d.variables and dim in d.dims:
                    arr[i, : d.sizes[dim]] = d[name].values
            src = next(d[name] for d in runs if name in d.variables)
            out[f"{name}_tau" if name == dim else name] = (("run", f"{dim}_index"), arr, _var_attrs(src))

    out.attrs.update({
        "title": f"collected {scene} runs",
        "scene": scene,
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "source_files": "\n".join(os.path.relpath(p) for p in paths),
        "package_version": runs[0].attrs.get("package_version", "unknown"),
        "conventions": "dim run = one MD run; coords nu, g, seed identify the sweep point and replica; "
                       "Q_err = one-sigma standard error from the run's block averages",
    })
    return out


def _var_attrs(var):
    return {k: var.attrs[k] for k in ("units", "long_name") if k in var.attrs}


def write_atomic(ds, path):
    """Write a dataset to ``path`` through a temporary name (no half-written outputs)."""
    write_netcdf_atomic(ds, path)
