"""Standard error against CPU time, from the estimators that fill the tables.

For every run of a scene's representative point, each headline quantity
(``estimators.measures.HEADLINE``) is estimated on growing prefixes of the measurement
stored in the run file, with the run's own blocks and the run's own estimator, so the curve
ends at the error the run reports. Several runs of the point (independent seeds) give the
true error at each length, the scatter of their prefix values, to check the curve along its
length (``replica_points``). ``cost_laws`` fits err = A t^-alpha to each quantity's curves
and gives the CPU time a target precision costs.
"""
from __future__ import annotations

import math

import numpy as np

from ..estimators import measures, precision
from ..estimators import helfand as helfand_est
from ..estimators.blocks import split_blocks
from ..estimators.replicas import chi2_ratio_interval, scatter_summary
from .runio import measurement_cpu_seconds

#: relative precision targets every table row is priced at (the config adds each scene's own)
STANDARD_TARGETS = (1e-2, 1e-3)


def _blocks_of(ds):
    return int(ds.attrs.get("blocks", 20))


def prefix_estimator(scene, ds):
    """(n_total, estimate): ``estimate(k)`` returns {quantity: (value, standard error)} from the
    first k units of the run's measurement (samples; sub-blocks for a Leidenfrost run; blocks
    for event-chain Monte Carlo), with the run's own number of blocks and estimator."""
    B = _blocks_of(ds)
    a = ds.attrs
    if scene == "eos":
        if str(a.get("boundary", "walls")) != "periodic" and "virial_xx" not in ds:
            raise ValueError("error against run time: the eos curves need a periodic run (the virial)")
        t, wxx, wyy = ds["time"].values, ds["virial_xx"].values, ds["virial_yy"].values
        T = ds["temperature_series"].values if "temperature_series" in ds else np.full(len(t), float(ds["temperature"]))
        N, area = float(a["N"]), float(a["Lx"]) * float(a["Ly"])

        def est(k):
            r = measures.eos_virial(t, wxx, wyy, T, N, area, split_blocks(k, B))
            return {"Z": (r["Z"], r["Z_err"])}
        return len(t) - 1, est
    if scene == "cooling":
        t, T, D = ds["time"].values, ds["temperature"].values, ds["dissipated_energy"].values
        n, r_ = float(a["N"]) / (float(a["Lx"]) * float(a["Ly"])), float(a["r"])

        def est(k):
            r = measures.haff_cooling(t, T, D, n, r_, split_blocks(k, B))
            return {q: (r[q], r[f"{q}_err"]) for q in ("I_haff", "t0", "I_direct")}
        return len(t) - 1, est
    if scene == "conduction":
        if "sample_count" not in ds:
            raise ValueError("error against run time: this conduction run has no per-sample profile sums (rerun it)")
        sums = {f: ds[f"sample_{f}"].values for f in ("count", "sum_vx", "sum_vy", "sum_v2")}
        t, eb, et = ds["time"].values, ds["energy_bottom"].values, ds["energy_top"].values
        y, edges = ds["y"].values, ds["y_edges"].values
        H, L = float(a["Ly"]), float(a["Lx"])
        bin_area = (edges[1] - edges[0]) * L
        nu_bulk, r_ = float(ds["nu_bulk"]), float(a["r"])
        window, skip = float(a["fit_window"]), float(a["fit_skip"])

        def est(k):
            r = measures.conduction_kappa(y, sums, t, eb, et, split_blocks(k, B), H, L, bin_area, r_, nu_bulk, window, skip)
            return {q: (r[q], r[f"{q}_err"]) for q in ("kappa", "kappa_bottom", "kappa_top")}
        return len(t) - 1, est
    if scene == "helfand":
        kin, col = ds["helfand_kinetic"].values, ds["helfand_collisional"].values
        t = ds["time"].values
        dt = float(t[1] - t[0])
        area, T = float(a["Lx"]) * float(a["Ly"]), float(ds["temperature"])
        t_coll = float(ds["t_collision"])
        lag_min, lag_max = float(a["lag_min_collisions"]), float(a["lag_max_collisions"])

        def est(k):
            r = helfand_est.analyse(kin[:k + 1], col[:k + 1], dt, area, T, t_coll, lag_min, lag_max, blocks=B)
            return {"kappa": (r["kappa_total"], r["kappa_total_err"])}
        return len(t) - 1, est
    if scene == "leidenfrost":
        if "sub_block_count" not in ds:
            raise ValueError("error against run time: this Leidenfrost run has no sub-block profile sums (rerun it)")
        sums = {f: ds[f"sub_block_{f}"].values for f in ("count", "sum_vx", "sum_vy", "sum_v2")}
        samples = ds["sub_block_samples"].values
        edges, L, g = ds["y_edges"].values, float(a["Lx"]), float(a["g"])
        com = ds["com_height"].values
        n_sub = len(samples)

        def est(k):
            groups = split_blocks(k, min(B, k))
            s_edges = np.concatenate([[0], np.cumsum(samples[:k])]).astype(int)
            com_blocks = [(s_edges[i], s_edges[j]) for i, j in groups]
            r = measures.leidenfrost_state({f: v[:k] for f, v in sums.items()}, samples[:k], groups, edges, L, g,
                                           com, com_blocks)
            return {q: (r[q], r[f"{q}_err"]) for q in ("T_b", "F", "com_mean", "nu_peak", "y_top")}
        return n_sub, est
    if scene == "ecmc":
        z = ds["Z_block"].values

        def est(k):
            if k < 2:
                raise ValueError("two blocks at least")
            return {"Z": (float(z[:k].mean()), float(z[:k].std(ddof=1) / math.sqrt(k)))}
        return len(z), est
    raise ValueError(f"no error-against-run-time estimator for scene {scene!r}")


def min_units(scene, ds):
    """The shortest prefix the curves use: enough samples for every block to hold two (eos: and the
    increment variance its lags); a Leidenfrost prefix's sub-blocks and an ECMC prefix's blocks."""
    if scene == "leidenfrost":
        return 10  # sub-blocks: two blocks of five
    if scene == "ecmc":
        return 5  # blocks: fewer leave the error itself uncertain by more than 35%
    return 2 * _blocks_of(ds) + (8 if scene == "eos" else 0)


def measured_cpu_seconds(scene, ds):
    """CPU seconds of the measurement alone (an ECMC run: its sweeps' share of the run)."""
    a = ds.attrs
    if scene == "ecmc":
        sweeps, eq = float(a["sweeps"]), float(a.get("equilibrate", 0.0))
        return float(a["cpu_seconds"]) * sweeps / (sweeps + eq)
    return measurement_cpu_seconds(ds)


def run_curves(scene, ds, fractions, point="", path="", n_ref=None):
    """Rows (one per quantity and prefix) of one run: scene, point, seed, quantity, headline (bool),
    fraction, samples, cpu_seconds (of the prefix's measurement), collisions, value, stderr, rel_err,
    file, and for T_b and F the feedback's relative error and the total standard error.

    The prefixes are ``fractions`` of ``n_ref`` samples (default: the run's own length), so that
    seeds of different lengths (runs stopped at a target error) share prefix lengths, plus the run's
    whole measurement, so that the curve ends at the run's own error."""
    n, est = prefix_estimator(scene, ds)
    cpu = measured_cpu_seconds(scene, ds)
    coll = float(ds.attrs.get("collisions_measured", np.nan))
    head = measures.HEADLINE.get(scene, ("Z", ()))[0]
    # a Leidenfrost run's T_b and F carry the wall feedback's error too, which the measurement's length
    # cannot reduce (the curves are the measurement's part; the floor is drawn beside them)
    floor = float(ds["feedback_relative_error"]) if "feedback_relative_error" in ds else np.nan
    rows = []
    sizes = precision.prefix_sizes(min(n, n_ref or n), fractions, min_units(scene, ds))
    for k in sorted(set(sizes) | {n}):
        try:
            vals = est(k)
        except ValueError:
            continue
        for q, (v, e) in vals.items():
            rows.append(dict(scene=scene, point=point, seed=int(ds.attrs.get("seed", -1)), quantity=q,
                             headline=q == head, fraction=k / n, samples=int(k), cpu_seconds=cpu * k / n,
                             collisions=coll * k / n,
                             value=float(v), stderr=float(e),
                             rel_err=abs(e / v) if v and np.isfinite(v) else np.nan, file=path,
                             feedback_rel_err=floor if q in ("T_b", "F") else np.nan,
                             stderr_total=float(np.hypot(e, abs(v) * floor)) if q in ("T_b", "F") and np.isfinite(floor)
                             else float(e)))
    return rows


def replica_points(rows, level=0.95):
    """At each prefix length (in samples) reached by at least two seeds: the seeds' scatter against
    their mean claimed error (the total one where a run's error has a part the measurement cannot
    reduce: a Leidenfrost run's T_b and F carry the wall feedback's). Returns rows scene, point,
    quantity, samples, fraction, n, cpu_seconds (the seeds' mean), mean, scatter, claimed, ratio, lo,
    hi, inside (the ratio within its chi-squared interval), rel_err_replicas (scatter / |mean|, one
    run's true relative error) and rel_err_claimed."""
    import pandas as pd

    df = pd.DataFrame(rows)
    out = []
    if df.empty:
        return pd.DataFrame(out)
    claimed = df["stderr_total"] if "stderr_total" in df else df["stderr"]
    df = df.assign(claimed_err=claimed.fillna(df["stderr"]))
    for (scene, point, q, k), grp in df.groupby(["scene", "point", "quantity", "samples"], sort=True):
        if grp["seed"].nunique() < 2:
            continue
        s = scatter_summary(grp["value"].values, grp["claimed_err"].values)
        lo, hi = chi2_ratio_interval(s["n"], level)
        out.append(dict(scene=scene, point=point, quantity=q, samples=int(k), fraction=float(grp["fraction"].mean()), n=s["n"],
                        cpu_seconds=float(grp["cpu_seconds"].mean()), mean=s["mean"], scatter=s["scatter"],
                        claimed=s["claimed"], ratio=s["ratio"], lo=lo, hi=hi,
                        inside=bool(np.isfinite(s["ratio"]) and lo <= s["ratio"] <= hi),
                        rel_err_replicas=s["scatter"] / abs(s["mean"]) if s["mean"] else np.nan,
                        rel_err_claimed=s["claimed"] / abs(s["mean"]) if s["mean"] else np.nan))
    return pd.DataFrame(out)


def cost_laws(rows, targets=None, overhead=None):
    """err = A t^-alpha per (scene, point, quantity) from every seed's prefix curve, and the CPU time
    of the measurement that reaches each relative target (``STANDARD_TARGETS`` plus ``targets``:
    {scene: target}); ``overhead``: {scene: CPU seconds a run spends before it measures (equilibration,
    start-up)}, added in ``cpu_total_*``. Returns a frame, one row per quantity."""
    import pandas as pd

    df = pd.DataFrame(rows)
    out = []
    if df.empty:
        return pd.DataFrame(out)
    for (scene, point, q), grp in df.groupby(["scene", "point", "quantity"], sort=False):
        row = dict(scene=scene, point=point, quantity=q, headline=bool(grp["headline"].iloc[0]),
                   seeds=int(grp["seed"].nunique()), points=len(grp))
        last = grp[grp["fraction"] >= grp["fraction"].max() - 1e-9]
        row["rel_err_run"] = float(last["rel_err"].mean())
        row["cpu_seconds_run"] = float(last["cpu_seconds"].mean())
        try:
            law = precision.cost_law(grp["cpu_seconds"], grp["rel_err"])
        except precision.PrecisionError:
            law = None
        if law is not None:
            row.update(A=law["A"], alpha=law["alpha"], alpha_err=law["alpha_err"])
        # the same law in collisions (N x collisions per particle), which does not depend on the machine:
        # the workflow prices runs measured to a target with it (budget.precision_laws)
        try:
            by_coll = precision.cost_law(grp["collisions"], grp["rel_err"]) if "collisions" in grp else None
        except precision.PrecisionError:
            by_coll = None
        if by_coll is not None:
            row.update(A_collisions=by_coll["A"], alpha_collisions=by_coll["alpha"],
                       alpha_collisions_err=by_coll["alpha_err"])
        tgts = list(STANDARD_TARGETS)
        own = (targets or {}).get(scene)
        if own is not None and own not in tgts:
            tgts.append(float(own))
        row["target_own"] = float(own) if own is not None else np.nan
        for tgt in tgts:
            key = _target_key(tgt) if own is None or tgt != own else "own"
            try:
                t, t_err = precision.cost_for(tgt, law) if law is not None else (np.nan, np.nan)
            except precision.PrecisionError:
                t, t_err = np.nan, np.nan
            row[f"cpu_to_{key}"] = t
            row[f"cpu_to_{key}_err"] = t_err
            row[f"cpu_total_to_{key}"] = t + (overhead or {}).get(scene, 0.0) if np.isfinite(t) else np.nan
        out.append(row)
    return pd.DataFrame(out)


def _target_key(target):
    """1e-2 -> '1pct', 1e-3 -> '0.1pct'."""
    return f"{100 * target:g}pct"
