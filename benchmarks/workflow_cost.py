"""Where a finished workflow run spent its time: one row per rule, from Snakemake's benchmark files.

    python benchmarks/workflow_cost.py results [--markdown]

For each rule: jobs, summed job wall time (s), and for the MD rules the engine's own CPU time
(the run files' ``cpu_seconds``), their collisions and rate; the rest of an MD job's wall time
is its start-up and output (interpreter, imports, numba cache, netCDF). The summed job wall time
over the cores used is what the workflow's wall time can be at best; compare it with the
measured wall time to see the idle cores at the end (one long job running alone).
"""
import argparse

import pandas as pd

from granular.workflow.jobcost import job_costs


def rule_costs(results):
    """DataFrame indexed by rule: jobs, wall_s, engine_cpu_s, collisions, rate (collisions per engine CPU s)."""
    jobs = job_costs(results)
    if not len(jobs):
        raise SystemExit(f"workflow_cost.py: error: no benchmark files under {results}/benchmarks")
    df = jobs.groupby("rule").agg(jobs=("wall_s", "size"), wall_s=("wall_s", "sum"),
                                  engine_cpu_s=("engine_cpu_s", "sum"), collisions=("collisions", "sum"))
    df["rate"] = df["collisions"] / df["engine_cpu_s"].where(df["engine_cpu_s"] > 0)
    return df.sort_values("wall_s", ascending=False)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("results", help="the workflow's results folder (holds benchmarks/ and runs/)")
    p.add_argument("--markdown", action="store_true", help="print a markdown table")
    args = p.parse_args(argv)
    df = rule_costs(args.results)
    total = df.sum(numeric_only=True)
    if args.markdown:
        print("| rule | jobs | job wall s | engine CPU s | collisions | M coll / engine CPU-s |")
        print("|---|---|---|---|---|---|")
        for rule, r in df.iterrows():
            rate = "" if pd.isna(r["rate"]) else f"{r['rate'] / 1e6:.3f}"
            coll = f"{r['collisions']:.3g}" if r["collisions"] else ""
            cpu = f"{r['engine_cpu_s']:.0f}" if r["engine_cpu_s"] else ""
            print(f"| {rule} | {int(r['jobs'])} | {r['wall_s']:.0f} | {cpu} | {coll} | {rate} |")
        print(f"| all | {int(total['jobs'])} | {total['wall_s']:.0f} | {total['engine_cpu_s']:.0f} | "
              f"{total['collisions']:.3g} | |")
    else:
        print(df.to_string(float_format=lambda v: f"{v:.4g}"))
        print(f"total: {int(total['jobs'])} jobs, {total['wall_s']:.0f} job-seconds "
              f"({total['wall_s'] / 2 / 60:.1f} min on 2 cores at best), engine {total['engine_cpu_s']:.0f} CPU s")


if __name__ == "__main__":
    main()
