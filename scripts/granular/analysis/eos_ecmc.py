"""The EDMD equation of state against event-chain Monte Carlo in the same box, and both against the
published hard-disk references (one table, used by Fig. 1 and the validation report).

Two algorithms that share nothing but the model (``granular.ecmc`` has no velocities, no event
calendar and no virial) measure Z at the same N in the same periodic box. Where they agree, a
deviation of both from a reference belongs to the reference (or to N, which a bigger box tests),
not to the engine. MD's Z is first referred to the canonical ensemble
(``ecmc.canonical_from_md``: its fixed total momentum makes its collisional part N/(N-1) times larger).
"""
from __future__ import annotations

import numpy as np
import pandas as pd
import xarray as xr

from .. import closures
from ..ecmc import canonical_from_md
from ..estimators.replicas import combine, scatter_summary

#: agreement the comparison asks of the two algorithms (and of either with a reference): 0.2% of Z,
#: the issue's target for the hard-disk references, or 3 combined standard errors where those are larger
TOLERANCE = 0.002


def read_runs(paths):
    """One row per ECMC file: nu (requested, as the sweep names it), N, Lx, seed, Z, Z_err, lifts, cpu_seconds."""
    rows = []
    for p in paths:
        with xr.open_dataset(p) as ds:
            a = ds.attrs
            rows.append(dict(nu=round(float(a["nu_requested"]), 6), N=int(a["N"]), Lx=float(a["Lx"]), seed=int(a["seed"]),
                             Z=float(ds["Z"]), Z_err=float(ds["Z_err"]), lifts=float(a["lifts"]),
                             cpu_seconds=float(a["cpu_seconds"]), sweeps=float(a["sweeps"]), file=str(p)))
    return pd.DataFrame(rows)


def _reference(nu):
    """(name, Z) of the published hard-disk reference at nu: Engel et al. in the melting region,
    Alder-Hoover-Young on the solid branch, none in the fluid."""
    ze = float(closures.Z_engel(nu))
    if np.isfinite(ze):
        return "Engel et al. 2013", ze
    if nu >= closures.ENGEL_HEXATIC_SOLID:
        return "Alder-Hoover-Young", float(closures.Z_alder_hoover_young(nu))
    return "", np.nan


def compare(ecmc_runs, eos_ds=None):
    """Per (nu, N): ECMC's Z (seeds combined by ``replicas.combine``; their scatter against the claimed
    block errors), the EDMD Z in the same box (same nu, N and Lx: the periodic eos runs) from the eos
    dataset, referred to the canonical ensemble, their difference, and ECMC against AHY, Liu's refit
    and Engel et al. Points without an EDMD run in the same box have no MD columns."""
    md = None
    if eos_ds is not None:
        md = pd.DataFrame({"nu": np.round(eos_ds["nu"].values, 6), "N": eos_ds["N"].values.astype(int),
                           "Lx": eos_ds["Lx"].values, "Z": eos_ds["Z"].values, "Z_err": eos_ds["Z_err"].values})
    rows = []
    for (nu, N), grp in ecmc_runs.groupby(["nu", "N"], sort=True):
        z, err, n = combine(grp["Z"], grp["Z_err"])
        sc = scatter_summary(grp["Z"], grp["Z_err"])
        name, zref = _reference(nu)
        row = dict(nu=nu, N=int(N), n_seeds=n, Z_ecmc=z, Z_ecmc_err=err, replica_ratio=sc["ratio"],
                   lifts=float(grp["lifts"].sum()), cpu_seconds=float(grp["cpu_seconds"].sum()),
                   phase=closures.hard_disk_phase(nu), reference=name, Z_reference=zref,
                   dev_reference=z / zref - 1.0 if np.isfinite(zref) else np.nan,
                   Z_ahy=float(closures.Z_alder_hoover_young(nu)) if nu >= closures.ENGEL_HEXATIC_SOLID else np.nan,
                   Z_liu=float(closures.Z_liu_solid(nu)) if nu >= closures.ENGEL_HEXATIC_SOLID else np.nan)
        row["dev_ahy"] = z / row["Z_ahy"] - 1.0
        row["dev_liu"] = z / row["Z_liu"] - 1.0
        if md is not None:
            m = md[(md["nu"] == nu) & (md["N"] == N) & np.isclose(md["Lx"], grp["Lx"].iloc[0], rtol=1e-9)]
            if len(m):
                zm, em, nm = combine(m["Z"], m["Z_err"])
                zc = float(canonical_from_md(zm, N))
                dz = zc - z
                e = float(np.hypot(err, em * (N - 1) / N))
                row.update(Z_md=zm, Z_md_err=em, n_md=nm, Z_md_canonical=zc, md_minus_ecmc=dz / z, pull=dz / e,
                           agree=bool(abs(dz) <= max(TOLERANCE * z, 3 * e)))
        rows.append(row)
    return pd.DataFrame(rows)
