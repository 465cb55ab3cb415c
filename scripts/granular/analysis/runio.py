"""Read one MD run file (docs/run-outputs.md) into plain Python/numpy pieces.

The run file is the contract between the engine and the analysis: global
attributes describe the run, 0-d variables are measured scalars (each ``Q``
with a companion ``Q_err``), variables on dim ``y`` are profiles, on dim
``time`` time series.
"""
from __future__ import annotations

import json
import os

#: attributes copied into datasets as per-run variables (name -> units, long name)
RUN_ATTRS = {
    "N": ("1", "number of disks"),
    "r": ("1", "restitution coefficient"),
    "Lx": ("d", "box width"),
    "Ly": ("d", "box height"),
    "tc": ("d sqrt(m/T_ref)", "TC-model time"),
    "collisions": ("1", "collisions in the run, including equilibration"),
    "collisions_measured": ("1", "collisions in the measurement"),
    "events": ("1", "events processed"),
    "cpu_seconds": ("s", "CPU time of the run"),
    "wall_seconds": ("s", "wall-clock time of the run"),
    "t_equilibration": ("d sqrt(m/T_ref)", "equilibration time"),
    "t_measurement": ("d sqrt(m/T_ref)", "measurement time"),
}


class RunFileError(ValueError):
    """A run file misses something the contract promises."""


class DamagedRunFile(RunFileError):
    """A workflow file that cannot be read (empty, truncated, not netCDF): the message names it and
    the command that remakes it."""


def remake_command(path):
    """The command that remakes one file of the workflow (the rule that made it, alone)."""
    return f"snakemake --cores 1 --force {path}"


def open_run(path):
    """Open a run netCDF fully loaded (the file is closed on return). FileNotFoundError for a missing
    file; DamagedRunFile (one line: the file, what is wrong, the command that remakes it) for one that
    cannot be read."""
    from ..io import InputFileError, open_netcdf

    if not os.path.exists(path):
        raise FileNotFoundError(f"run file {path!r} does not exist")
    try:
        return open_netcdf(path, "file", "expected a netCDF file of the workflow")
    except InputFileError as e:
        raise DamagedRunFile(f"{e}: remake it with `{remake_command(path)}`, or delete it and rerun "
                             "the workflow") from None


def scalars(ds):
    """Measured 0-d variables of a run as {name: float}."""
    return {k: float(v.values) for k, v in ds.data_vars.items() if v.ndim == 0}


def profile_names(ds):
    """Names of the variables on the profile dim ``y`` (excluding the coordinate)."""
    return [k for k, v in ds.data_vars.items() if v.dims == ("y",)]


def measurement_cpu_seconds(ds):
    """CPU seconds spent on the measured part, assuming a uniform collision rate.

    The engine reports CPU time for the whole run; equilibration is not part of
    the measurement, so scale by collisions_measured / collisions.
    """
    cpu = float(ds.attrs["cpu_seconds"])
    total = float(ds.attrs.get("collisions", 0) or 0)
    measured = float(ds.attrs.get("collisions_measured", total) or total)
    if total <= 0:
        return cpu
    return cpu * measured / total


def parameters(ds):
    """The run's input parameters (JSON attribute ``parameters``) as a dict."""
    raw = ds.attrs.get("parameters", "{}")
    try:
        return json.loads(raw)
    except (TypeError, ValueError):
        return {}


def require(ds, names, path="run"):
    """Raise RunFileError naming every missing variable of ``names``."""
    missing = [n for n in names if n not in ds.variables]
    if missing:
        raise RunFileError(f"{path}: missing variable(s) {missing} (scene {ds.attrs.get('scene')!r}); "
                           "see docs/run-outputs.md")
