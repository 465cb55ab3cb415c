"""Estimate the MD cost of a workflow configuration (collisions and CPU time per scene).

    python scripts/estimate_budget.py config/config.yaml [--rate 6e5] [--cores 2]
    python scripts/estimate_budget.py config/config.yaml --from-runs results/runs
    python scripts/estimate_budget.py config/paper.yaml --from-benchmark results/benchmarks/engine_speed.json [MORE.json]
    python scripts/estimate_budget.py config/paper.yaml --out results/report/paper_estimate.md

The rate (collisions per CPU second) of each scene is the config's
``budget.scene_collisions_per_cpu_second`` (measured by benchmarks/engine_speed.py or by a
finished run) where given, else ``budget.collisions_per_cpu_second``; ``--from-runs`` measures it
instead from finished run files (their collisions and cpu_seconds attributes), per
run kind, so the sizes can be recalibrated after a first run; ``--from-benchmark`` takes
the per-scene rates of one or more engine_speed.py runs (``--size``: their default or paper sizes; a
later file's rate of a kind replaces an earlier one's). Each row says where its rate came from.
The workflow's own cost comes on top: ``budget.job_startup_seconds`` per MD job (interpreter,
imports, numba cache, writing) and ``budget.postprocessing_cpu_seconds`` for the collect, fit,
table and plot jobs (both measured from a default run's benchmark files; ``--from-runs`` measures
the start-up too when the results folder holds the jobs' benchmarks/). Wall time assumes the jobs
spread evenly over ``--cores`` (no run is split, so one long run can set it instead). ``--out``
writes the same as a markdown page (the workflow's results/report/paper_estimate.md).
"""
import argparse
import glob
import os
import sys


from granular.workflow import entry


def parser():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("config")
    p.add_argument("--rate", type=float, help="collisions per CPU second (overrides the config)")
    p.add_argument("--from-runs", help="measure the rate per scene from run files under this folder")
    p.add_argument("--from-benchmark", nargs="+", default=[],
                   help="per-scene rates from benchmarks/engine_speed.py's JSON output (one or more files)")
    p.add_argument("--size", choices=("default", "paper"), default="paper",
                   help="which of the benchmark's sizes to take (with --from-benchmark)")
    p.add_argument("--cores", type=int, default=2)
    p.add_argument("--out", help="write a markdown page with the command and its output instead of printing")
    return p


def measured_rates(folder):
    """Per run kind: collisions per CPU second of the finished runs under ``folder`` (results/runs)."""
    import xarray as xr
    from granular.workflow import sweep

    rates = {}
    for kind in sweep.SWEEP_SCENES:
        coll = cpu = 0.0
        for path in glob.glob(os.path.join(folder, kind, "**", "*.nc"), recursive=True):
            with xr.open_dataset(path) as ds:
                coll += float(ds.attrs["collisions"])
                cpu += float(ds.attrs["cpu_seconds"])
        if cpu > 0:
            rates[kind] = coll / cpu
    return rates


def measured_startup(folder):
    """Median (job wall time - engine CPU time) over the MD jobs whose Snakemake benchmark file
    (``<results>/benchmarks/run_<kind>/<run>.tsv``) sits beside the run file; None if there are none."""
    from granular.workflow.jobcost import job_costs

    jobs = job_costs(os.path.dirname(os.path.abspath(folder)))
    md = jobs[jobs["engine_cpu_s"] > 0]
    return float((md["wall_s"] - md["engine_cpu_s"]).median()) if len(md) else None


def benchmark_rates(path, size):
    """Per-scene collisions per CPU second from benchmarks/engine_speed.py's JSON file."""
    import json

    with open(path) as fh:
        data = json.load(fh)
    got = data.get("scene_rates", {}).get(size)
    if not got:
        raise entry.BadInput(f"--from-benchmark {path} has no scene rates for --size {size}")
    return {k: float(v) for k, v in got.items()}


def main(argv=None):
    args = parser().parse_args(argv)
    if not args.out:
        return estimate(args)
    import contextlib
    import io
    import shlex
    import sys

    from granular.io import write_text_atomic

    text = io.StringIO()
    with contextlib.redirect_stdout(text):
        estimate(args)
    given = sys.argv[1:] if argv is None else list(argv)
    i = given.index("--out") if "--out" in given else None
    # the command that prints the same, run from the repository (the workflow passes absolute paths)
    shown = [_from_here(a) for a in (given[:i] + given[i + 2:] if i is not None else given)]
    command = " ".join(shlex.quote(a) for a in ["python", "scripts/estimate_budget.py", *shown])
    write_text_atomic(args.out, f"# Cost estimate of {_from_here(args.config)}\n\n    {command}\n\nEach row says where its rate "
                      "came from: the config's `budget` section, finished runs (`--from-runs`) or "
                      "`benchmarks/engine_speed.py` (`--from-benchmark`; the workflow's `engine_speed` target "
                      f"writes one).\n\n```\n{text.getvalue()}```\n")
    print(text.getvalue(), end="")


def _from_here(arg):
    """A path inside the working directory relative to it; anything else unchanged."""
    if not os.path.isabs(str(arg)):
        return arg
    rel = os.path.relpath(arg)
    return arg if rel.startswith("..") else rel


def estimate(args):
    """Print the estimate's table and totals for the parsed arguments."""
    from granular.workflow import sweep

    from granular.workflow import configs
    config = configs.load(args.config)  # with its extends: chain
    rate = args.rate or float(config["budget"]["collisions_per_cpu_second"])
    rates = measured_rates(args.from_runs) if args.from_runs else {}
    source = {k: "runs" for k in rates}
    for path in args.from_benchmark:
        got = benchmark_rates(path, args.size)
        rates.update(got)
        source.update({k: "benchmark" for k in got})
    startup = (measured_startup(args.from_runs) if args.from_runs else None) or sweep.job_startup_seconds(config)
    total = 0.0
    n_runs = 0
    print(f"{'scene':17s} {'runs':>5s} {'collisions':>12s} {'rate':>10s} {'CPU s':>9s}  rate from")
    for scene, b in sweep.budget(config).items():
        # --rate overrides everything; then measured rates; then the config's (per scene if given)
        r = args.rate or rates.get(scene, b["rate"])
        origin = "--rate" if args.rate else source.get(scene, "config")
        cpu = b["collisions"] / r
        total += cpu
        n_runs += b["runs"]
        print(f"{scene:17s} {b['runs']:5d} {b['collisions']:12.3e} {r:10.3g} {cpu:9.0f}  {origin}")
    ecmc = sweep.ecmc_cpu_seconds(config)
    if ecmc > 0:
        n_ecmc = len(sweep.ecmc_runs(config))
        print(f"{'ecmc (Fig. 1)':17s} {n_ecmc:5d} {'':>12s} {'':>10s} {ecmc:9.0f}   (event-chain Monte Carlo, "
              "from the lifts)")
        total += ecmc
        n_runs += n_ecmc
    overhead = sweep.overhead_cpu_seconds(config, n_runs, startup)
    print(f"total MD CPU {total:.0f} s = {total / 3600:.2f} h; with start-up ({startup:.1f} s per MD job) and "
          f"the collect/fit/table/plot jobs {total + overhead:.0f} s; on {args.cores} cores about "
          f"{(total + overhead) / args.cores / 60:.1f} min")
    extra = sweep.validation_collisions(config)
    if extra:
        cpu = extra / args.rate if args.rate else sweep.validation_cpu_seconds(config, rates)
        print(f"validation target (not in `all`): {extra:.3e} more collisions, about {cpu:.0f} CPU s "
              f"({cpu / 3600:.2f} h) at the same rates; the largest runs set its wall time")


if __name__ == "__main__":
    sys.exit(entry.run(main, globals(), lambda smk: []))
