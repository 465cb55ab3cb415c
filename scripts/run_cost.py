"""What the workflow run that made a results folder cost, per rule: results/report/run_cost.md.

    python scripts/run_cost.py results --out results/report/run_cost.md

From Snakemake's benchmark files (``<results>/benchmarks/<rule>/*.tsv``, the latest job of every rule
that wrote into the folder) and the MD run files' collisions and CPU seconds
(``granular.workflow.jobcost``); the page names the machine and the commit it was measured on.
``python benchmarks/workflow_cost.py results --markdown`` prints the same table.

Under Snakemake ``script:``: params ``results``; output ``report``.
"""
import argparse
import os
import subprocess

from granular.workflow import entry


def machine():
    """The processor model and the number of cores of this machine ("unknown processor" off Linux)."""
    model = "unknown processor"
    try:
        with open("/proc/cpuinfo") as fh:
            model = next((line.split(":", 1)[1].strip() for line in fh if line.startswith("model name")), model)
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores"


def commit(folder):
    """The short commit of the checkout holding ``folder`` (with "+ changes" when its tree is dirty), or None."""
    try:
        head = subprocess.run(["git", "-C", folder, "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              timeout=10)
        dirty = subprocess.run(["git", "-C", folder, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    if head.returncode != 0:
        return None
    return head.stdout.strip() + (" + changes" if dirty.stdout.strip() else "")


def page(results, df, where, at):
    """The markdown page: what it is, the per-rule table, the summed job time."""
    from granular.workflow.jobcost import rule_costs_markdown

    total = df.sum(numeric_only=True)
    return "\n".join([
        "# What this run cost, per rule",
        "",
        f"Measured on {where}" + (f", at commit {at}" if at else "") + ". One row per rule: its jobs, their "
        "summed wall time (Snakemake's benchmark files under "
        f"`{results}/benchmarks/`, the latest job of each), and for the MD rules the engine's own CPU time and "
        "collisions (the run files' `cpu_seconds` and `collisions`; a job's wall time beyond them is its "
        "start-up and output). A rule rerun alone replaces only its own rows.",
        "",
        *rule_costs_markdown(df),
        "",
        f"Summed job wall time {total['wall_s']:.0f} s: at best {total['wall_s'] / 2 / 60:.1f} min on 2 cores "
        "(one long job running alone at the end makes the wall time longer). "
        f"`python scripts/estimate_budget.py CONFIG --from-runs {results}/runs` prices a config at the rates "
        "measured here.",
        "",
    ])


def parser():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("results", help="the workflow's results folder (holds benchmarks/ and runs/)")
    p.add_argument("--out", required=True, help="the markdown page to write")
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    from granular.workflow.jobcost import rule_costs
    from granular.io import write_text_atomic

    try:
        df = rule_costs(args.results)
    except FileNotFoundError as exc:
        raise SystemExit(f"run_cost.py: error: {exc}") from None
    here = os.path.dirname(os.path.abspath(__file__))
    write_text_atomic(args.out, page(args.results, df, machine(), commit(here)))
    print(f"run_cost: {len(df)} rules, {int(df['jobs'].sum())} jobs -> {args.out}")


if __name__ == "__main__":
    entry.run(main, globals(), lambda smk: [smk.params.results, "--out", smk.output.report])
