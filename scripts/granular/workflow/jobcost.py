"""What each job of a finished workflow run cost: Snakemake's benchmark files beside the run files.

A results folder holds ``benchmarks/<rule>/<name>.tsv`` (the job's wall time, column ``s``) and,
for an MD job of rule ``run_<kind>``, the run file ``runs/<kind>/<name>.nc`` whose attributes give
the engine's own CPU time and collisions. Used by scripts/estimate_budget.py (the start-up per MD
job) and benchmarks/workflow_cost.py (the per-rule table).
"""
from __future__ import annotations

import glob
import os

import pandas as pd
import xarray as xr


def job_costs(results):
    """DataFrame, one row per benchmarked job: rule, name, wall_s, and for MD (and Monte Carlo) jobs
    whose run file exists engine_cpu_s and collisions (0 otherwise, and for Monte Carlo runs)."""
    rows = []
    for tsv in glob.glob(os.path.join(results, "benchmarks", "*", "*.tsv")):
        rule, name = os.path.basename(os.path.dirname(tsv)), os.path.basename(tsv)[:-4]
        row = {"rule": rule, "name": name, "wall_s": float(pd.read_csv(tsv, sep="\t")["s"].iloc[0]),
               "engine_cpu_s": 0.0, "collisions": 0.0}
        run = os.path.join(results, "runs", rule[len("run_"):], name + ".nc") if rule.startswith("run_") else ""
        if run and os.path.exists(run):
            with xr.open_dataset(run) as ds:
                row["engine_cpu_s"] = float(ds.attrs["cpu_seconds"])
                # a Monte Carlo run (run_ecmc) has lifts, not collisions
                row["collisions"] = float(ds.attrs.get("collisions", 0.0))
        rows.append(row)
    return pd.DataFrame(rows, columns=["rule", "name", "wall_s", "engine_cpu_s", "collisions"])
