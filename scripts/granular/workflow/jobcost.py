"""What each job of a finished workflow run cost: Snakemake's benchmark files beside the run files.

A results folder holds ``benchmarks/<rule>/<name>.tsv`` (the job's wall time, column ``s``) and,
for an MD job of rule ``run_<kind>``, the run file ``runs/<kind>/<name>.nc`` whose attributes give
the engine's own CPU time and collisions. Used by scripts/estimate_budget.py (the start-up per MD
job), scripts/run_cost.py (the workflow's results/report/run_cost.md) and benchmarks/workflow_cost.py
(the per-rule table).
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


def rule_costs(results):
    """DataFrame indexed by rule, most expensive first: jobs, wall_s (summed job wall time), engine_cpu_s,
    collisions, rate (collisions per engine CPU second; NaN for rules without collisions). Raises
    FileNotFoundError when ``results`` holds no benchmark files."""
    jobs = job_costs(results)
    if not len(jobs):
        raise FileNotFoundError(f"no benchmark files under {results}/benchmarks")
    df = jobs.groupby("rule").agg(jobs=("wall_s", "size"), wall_s=("wall_s", "sum"),
                                  engine_cpu_s=("engine_cpu_s", "sum"), collisions=("collisions", "sum"))
    # NaN for rules without MD runs and for Monte Carlo runs (lifts, not collisions)
    df["rate"] = (df["collisions"] / df["engine_cpu_s"].where(df["engine_cpu_s"] > 0)).where(df["collisions"] > 0)
    return df.sort_values("wall_s", ascending=False)


def rule_costs_markdown(df):
    """The per-rule table of ``rule_costs`` as markdown lines, with a total row."""
    total = df.sum(numeric_only=True)
    lines = ["| rule | jobs | job wall s | engine CPU s | collisions | M coll / engine CPU-s |",
             "|---|---|---|---|---|---|"]
    for rule, r in df.iterrows():
        rate = "" if pd.isna(r["rate"]) else f"{r['rate'] / 1e6:.3f}"
        coll = f"{r['collisions']:.3g}" if r["collisions"] else ""
        cpu = f"{r['engine_cpu_s']:.0f}" if r["engine_cpu_s"] else ""
        lines.append(f"| {rule} | {int(r['jobs'])} | {r['wall_s']:.0f} | {cpu} | {coll} | {rate} |")
    lines.append(f"| all | {int(total['jobs'])} | {total['wall_s']:.0f} | {total['engine_cpu_s']:.0f} | "
                 f"{total['collisions']:.3g} | |")
    return lines
