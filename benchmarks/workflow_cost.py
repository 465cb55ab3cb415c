"""Where a finished workflow run spent its time: one row per rule, from Snakemake's benchmark files.

    python benchmarks/workflow_cost.py results [--markdown]

For each rule: jobs, summed job wall time (s), and for the MD rules the engine's own CPU time
(the run files' ``cpu_seconds``), their collisions and rate; the rest of an MD job's wall time
is its start-up and output (interpreter, imports, numba cache, netCDF). The summed job wall time
over the cores used is what the workflow's wall time can be at best; compare it with the
measured wall time to see the idle cores at the end (one long job running alone).
"""
import argparse

from granular.workflow.jobcost import rule_costs, rule_costs_markdown


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("results", help="the workflow's results folder (holds benchmarks/ and runs/)")
    p.add_argument("--markdown", action="store_true", help="print a markdown table")
    args = p.parse_args(argv)
    try:
        df = rule_costs(args.results)
    except FileNotFoundError as exc:
        raise SystemExit(f"workflow_cost.py: error: {exc}") from None
    if args.markdown:
        print("\n".join(rule_costs_markdown(df)))
    else:
        total = df.sum(numeric_only=True)
        print(df.to_string(float_format=lambda v: f"{v:.4g}"))
        print(f"total: {int(total['jobs'])} jobs, {total['wall_s']:.0f} job-seconds "
              f"({total['wall_s'] / 2 / 60:.1f} min on 2 cores at best), engine {total['engine_cpu_s']:.0f} CPU s")


if __name__ == "__main__":
    main()
