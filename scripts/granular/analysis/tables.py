"""Per-scene tables: each MD point's value, its standard error, the closure's
value, the relative deviation, collisions and CPU seconds.

One row per (run, quantity). Columns: scene, quantity, nu, g, seed, (case),
value, stderr, rel_err, closure, closure_name, rel_dev = (value - closure)/closure,
pull = (value - closure)/stderr, collisions, cpu_seconds, plus scene-specific
diagnostics (density contrast, wall spread, ...).
"""
from __future__ import annotations

import html
import os

import numpy as np
import pandas as pd


def _row(scene, quantity, d, value, stderr, closure, closure_name, **extra):
    value = float(value)
    stderr = float(stderr)
    closure = float(closure) if closure is not None else np.nan
    row = {"scene": scene, "quantity": quantity,
           "nu": float(d["nu"]), "g": float(d["g"]), "seed": int(d["seed"]),
           "value": value, "stderr": stderr,
           "rel_err": abs(stderr / value) if value else np.nan,
           "closure": closure, "closure_name": closure_name,
           "rel_dev": (value - closure) / closure if closure else np.nan,
           "pull": (value - closure) / stderr if stderr > 0 else np.nan,
           "collisions": float(d["collisions"]), "cpu_seconds": float(d["cpu_seconds"])}
    row.update(extra)
    return row


def _runs(ds):
    """Each run of a collected dataset (or of a wall-fit dataset) as (one-run view, its nominal nu)."""
    for i in range(ds.sizes["run"]):
        d = ds.isel(run=i)
        yield d, float(d["nu"])


def eos_table(ds, closures):
    """Z = P/(n T) at the run's area fraction (periodic: the box's; walls: measured in the bulk) against
    1 + 2 nu g_l (Eqs. 1-2), with the Alder-Hoover-Young solid-branch fit alongside."""
    rows = []
    for d, _ in _runs(ds):
        nu_b = float(d["nu_bulk"])
        rows.append(_row("eos", "Z", d, d["Z"], d["Z_err"], closures.Z(nu_b), "Eqs. 1-2: 1 + 2 nu g_l",
                         nu_bulk=nu_b, Z_gzb=float(closures.Z_gzb(nu_b)),
                         Z_ahy=float(closures.Z_alder_hoover_young(nu_b)),
                         pressure=float(d["pressure"]), pressure_err=float(d["pressure_err"]),
                         wall_asymmetry=_wall_asym(d)))
    return pd.DataFrame(rows)


def _wall_asym(d):
    if "pressure_left" in d and "pressure_right" in d:
        pl, pr = float(d["pressure_left"]), float(d["pressure_right"])
        return abs(pl - pr) / (0.5 * (pl + pr))
    return np.nan


def _per_run(ds, scene, quantities, closure, closure_name, extra):
    """One row per (run, quantity) of ``ds``: each quantity ``q`` with its error ``q_err`` against
    ``closure(nu)``; ``extra(d, nu)`` gives the run's diagnostics shared by its rows."""
    rows = []
    for d, nu in _runs(ds):
        cl = closure(nu)
        more = extra(d, nu)
        for q in quantities:
            rows.append(_row(scene, q, d, d[q], d[f"{q}_err"], cl, closure_name, **more))
    return pd.DataFrame(rows)


def cooling_table(ds, closures):
    """Rescaled heat loss from Haff's t0 and from the dissipated energy against (32/pi^1.5) nu^2 g_l."""
    return _per_run(ds, "cooling", ("I_haff", "I_direct"), closures.heat_loss_rescaled, "Eq. 4",
                    lambda d, nu: {"I_gzb": float(closures.heat_loss_gzb_rescaled(nu)),
                                   "t0": float(d["t0"]), "t0_err": float(d["t0_err"]),
                                   "density_fluctuation_max": float(d.get("density_fluctuation_max", np.nan))})


def conduction_table(walls, closures):
    """kappa at each wall and their mean against Eq. (5); ``walls`` from ``wallfit.kappa_wall_fits``."""
    return _per_run(walls, "conduction", ("kappa", "kappa_bottom", "kappa_top"), closures.kappa, "Eq. 5",
                    lambda d, nu: {"density_contrast": float(d.get("density_contrast", np.nan)),
                                   "kappa_spread": float(d["kappa_spread"]), "nu_bottom": float(d["nu_bottom"]),
                                   "nu_top": float(d["nu_top"]), "kappa_enskog": float(closures.kappa_enskog(nu)),
                                   "sign_ok": int(d["sign_ok"])})


def leidenfrost_table(ds, hydros, paper_targets):
    """Measured (R, F, f, T_b) against the paper's targets, and profile summaries against the hydro solution.

    ``hydros``: one dataset from scripts/solve_leidenfrost.py per run of ``ds`` (same order), or None;
    ``paper_targets``: {case: {"R": .., "F": .., "f": ..}}.
    Profile summaries: centre-of-mass height of nu(y), the peak area fraction and its height (y in H).
    """
    from ..cluster import profile_summary

    rows = []
    for i in range(ds.sizes["run"]):
        d = ds.isel(run=i)
        case = str(d["case"].values)
        tgt = paper_targets.get(case, {})
        common = {"case": case, "tc": float(d["tc"]) if "tc" in d else np.nan,
                  "hydro_converged": _converged(hydros[i])}
        for q in ("R", "F", "f"):
            err = float(d[f"{q}_err"]) if f"{q}_err" in d else np.nan
            rows.append(_row("leidenfrost", q, d, d[q], err, tgt.get(q), f"paper ({case})", **common))
        rows.append(_row("leidenfrost", "T_b", d, d["T_b"], d["T_b_err"], None, "", **common))
        ok = np.isfinite(d["y"].values)
        md = profile_summary(d["y"].values[ok] / float(d["Ly"]), d["n"].values[ok] * np.pi / 4.0,
                             d["n_err"].values[ok] * np.pi / 4.0 if "n_err" in d else None)
        if "com_mean" in d:  # the engine's time average of the centre of mass, block-average error
            H = float(d["Ly"])
            md["com"] = float(d["com_mean"]) / H
            md["com_err"] = float(d["com_mean_err"]) / H if "com_mean_err" in d else np.nan
        hs = profile_summary(hydros[i]["y"].values, hydros[i]["nu"].values) if hydros[i] is not None else {}
        for q in ("com", "nu_peak", "y_peak"):
            rows.append(_row("leidenfrost", q, d, md[q], md[f"{q}_err"], hs.get(q), "hydrodynamics", **common))
    return pd.DataFrame(rows)


def _converged(h):
    if h is None or "converged" not in h.attrs:
        return np.nan
    return int(bool(int(h.attrs["converged"])))


def error_vs_time_table(laws_csv, replicas_csv=None, solver_csv=None):
    """What precision costs: one row per (scene, quantity) at its representative point, with the run's
    relative error and measurement CPU seconds, the cost law err = A t^-alpha (alpha with its error),
    the measurement CPU seconds to reach 1%, 0.1% and the scene's own target (and with the run's
    equilibration and start-up added), and the replica check along the curve (prefix lengths whose
    scatter / claimed ratio lies in its chi-squared interval); then the solver's rows (level,
    tolerance, solve seconds, error against the finest level)."""
    laws = pd.read_csv(laws_csv).assign(kind="MD")
    if replicas_csv:
        rep = pd.read_csv(replicas_csv) if os.path.getsize(replicas_csv) > 1 else pd.DataFrame()
        if len(rep):
            summary = rep.groupby(["scene", "quantity"], sort=False).agg(
                replica_lengths=("inside", "size"), replica_inside=("inside", "sum"),
                replica_ratio_min=("ratio", "min"), replica_ratio_max=("ratio", "max"), replicas=("n", "max"))
            laws = laws.merge(summary.reset_index(), on=["scene", "quantity"], how="left")
    frames = [laws]
    if solver_csv:
        sv = pd.read_csv(solver_csv)
        frames.append(pd.DataFrame({"kind": "solver", "scene": "leidenfrost hydro", "point": sv["case"],
                                    "quantity": "max(|d ln T|, L1(dn)/f, d q_wall/q_wall) vs finest",
                                    "tol": sv["tol"], "nodes": sv["nodes"], "cpu_seconds_run": sv["solve_seconds"],
                                    "rel_err_run": sv["error"]}))
    return pd.concat(frames, ignore_index=True)


def to_html(df, title, floatfmt="{:.4g}", sections=(), note=""):
    """A self-contained HTML page with the table (for the Snakemake report).

    ``sections``: further (title, frame) pairs appended below the first table.
    """
    style = ("body{font-family:sans-serif;font-size:13px} table{border-collapse:collapse;margin-bottom:1em} "
             "td,th{padding:2px 8px;border-bottom:1px solid #ddd;text-align:right}")
    parts = []
    for t, frame in [(title, df), *sections]:
        body = frame.to_html(index=False, float_format=lambda v: floatfmt.format(v), na_rep="", border=0)
        parts.append(f"<h3>{html.escape(t)}</h3>{body}")
    if note:
        parts.append(f"<p>{html.escape(note)}</p>")
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
            f"<style>{style}</style></head><body>{''.join(parts)}</body></html>")


def write_table(df, csv_path, html_path, title, **kw):
    """Write ``df`` as CSV and as an HTML page, each atomically (granular.io)."""
    from ..io import write_csv_atomic, write_text_atomic

    write_csv_atomic(df, csv_path)
    write_text_atomic(html_path, to_html(df, title, **kw))
