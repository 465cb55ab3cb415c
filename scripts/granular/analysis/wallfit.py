"""The thermal-wall kappa estimator (``granular.estimators.wallfit.wall_kappa``) applied to run
files and collected conduction datasets."""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..closures import NU_C
from ..estimators.wallfit import FIT_SKIP, FIT_WINDOW, wall_kappa


def _value(d, name):
    """A run's ``name``: a variable or coordinate (collected dataset) or a global attribute (run file)."""
    if name in d.variables:
        return float(d[name].values)
    return float(d.attrs[name])


def wall_kappa_of_run(d, window=FIT_WINDOW, skip=FIT_SKIP, groups=None, weighted=True):
    """``wall_kappa`` of one run: a run file (dims ``y``, ``block``) or one row of a collected
    dataset (dims ``bin``, ``block``). Raises ValueError naming what is missing."""
    missing = [k for k in ("block_T15", "block_heat_flux_bottom", "block_heat_flux_top", "nu_bulk") if k not in d]
    if missing:
        raise ValueError(f"conduction run {d.attrs.get('source', '')!s}: no {', '.join(missing)} "
                         "(written by the conduction scene since kappa is estimated from blocks): rerun it")
    y = np.asarray(d["y"].values, float)
    ok = np.isfinite(y)
    prof_dim = d["y"].dims[-1]
    T = d["block_T15"].transpose("block", prof_dim).values[:, ok]
    return wall_kappa(y[ok], T, d["block_heat_flux_bottom"].values, d["block_heat_flux_top"].values,
                      _value(d, "Ly"), _value(d, "r"), float(d["nu_bulk"].values), window=window, skip=skip,
                      n=d["n"].values[ok] if "n" in d else None, groups=groups, weighted=weighted)


# units and long names of the wall-fit variables: a data table of the same shape as
# runio.RUN_ATTRS (name -> (units, long name)) for other quantities, not a copy of it
_UNITS = {
    "slope": ("T_ref^1.5 / d", "slope of T^1.5 in the fit window"),
    "intercept": ("T_ref^1.5", "intercept of the T^1.5 fit line at y = 0"),
    "nbins": ("1", "bins in the fit window"),
    "y0": ("d", "lower end of the fit window (bin centres)"),
    "y1": ("d", "upper end of the fit window (bin centres)"),
    "y_centre": ("d", "centre of the fit window (mean bin centre), where the flux is taken"),
    "kappa": ("1", "rescaled thermal conductivity kappa(nu) = kappa d / T^1/2"),
    "kappa_asymmetry": ("1", "kappa_top / kappa_bottom"),
    "kappa_spread": ("1", "|kappa_bottom - kappa_top| / kappa"),
    "nu": ("1", "area fraction in the fit window"),
    "flux": ("m / tau^3", "heat flux given to the gas by the wall, per unit wall length (signed)"),
    "flux_centre": ("m / tau^3", "upward heat flux at the fit window's centre (wall's flux carried through the bulk loss)"),
    "flux_correction": ("1", "flux at the window centre / |flux at the wall| - 1"),
    "energy_balance": ("1", "(|q_bottom| - |q_top|) / bulk loss of Eq. 4 (1 if the energy balance closes)"),
    "bulk_loss": ("m / tau^3", "collisional loss between the walls per unit length, (1 - r) I(nu) int T^1.5 dy"),
    "n_blocks": ("1", "blocks of the run"),
    "jackknife_groups": ("1", "groups of blocks of the jackknife"),
    "sign_ok": ("1", "1 if both fluxes run down the fitted gradients"),
}


def kappa_wall_fits(ds, window=FIT_WINDOW, skip=FIT_SKIP):
    """``wall_kappa`` for every run of a collected conduction dataset (``collect.collect_runs``).

    Returns a dataset on ``run`` (same coords as ``ds``) with, per wall (``bottom``, ``top``):
    slope and intercept of T^1.5(y), window ends and centre, area fraction in the window, the
    wall's flux and the flux at the window centre, ``kappa_<wall>``; ``kappa`` (mean of the
    walls), ``kappa_asymmetry`` (top / bottom), ``kappa_spread``, ``energy_balance``,
    ``sign_ok``; jackknife errors as ``_err``.
    """
    rows = [wall_kappa_of_run(ds.isel(run=i), window=window, skip=skip) for i in range(ds.sizes["run"])]
    out = xr.Dataset(coords={k: ds.coords[k] for k in ds.coords if ds.coords[k].dims == ("run",)})
    for key in rows[0]:
        vals = np.array([r[key] for r in rows])
        base = key.replace("_err", "")
        stem = base.rsplit("_", 1)[0] if base.endswith(("_bottom", "_top")) else base
        units, long_name = _UNITS.get(stem, ("1", key.replace("_", " ")))
        if key.endswith("_err"):
            long_name = "jackknife standard error of " + long_name
        if base.endswith(("_bottom", "_top")):
            long_name += f" ({base.rsplit('_', 1)[1]} wall)"
        if key == "sign_ok":
            vals = vals.astype("i1")
        out[key] = ("run", vals, {"units": units, "long_name": long_name})
    for name in ("density_contrast", "cpu_seconds", "collisions", "Ly", "T_jump_bottom", "T_jump_top"):
        if name in ds:
            out[name] = ds[name].copy()
    out["nu_c_minus_nu"] = ("run", NU_C - ds["nu"].values, {"units": "1", "long_name": "nu_c - nu"})
    out.attrs.update({"title": "kappa at each thermal wall (granular.estimators.wallfit.wall_kappa)",
                      "fit_window_fraction_of_height": float(window), "fit_skip_diameters": float(skip),
                      "formula": "kappa = q(y_c) / ((2/3) |d T^1.5/dy|) at each wall; q(y_c) the wall's flux "
                                 "carried to the fit window's centre through the bulk loss (1 - r) I(nu) T^1.5",
                      "errors": "delete-one jackknife over the run's blocks"})
    return out
