"""Per-scene table: each MD point's value, standard error, the closure's value, the
relative deviation, collisions and CPU seconds (CSV, and HTML for the report).

    python scripts/make_table.py --scene eos --dataset results/datasets/eos.nc \
        --csv results/tables/eos.csv --html results/tables/eos.html
    python scripts/make_table.py --scene eos_ecmc --dataset results/datasets/eos.nc \
        --runs results/runs/ecmc/*.nc --csv results/tables/eos_ecmc.csv --html results/tables/eos_ecmc.html
    python scripts/make_table.py --scene conduction --dataset results/fits/kappa_walls.nc ...
    python scripts/make_table.py --scene leidenfrost --dataset results/datasets/leidenfrost.nc \
        --hydro H1.nc H2.nc ... --targets '{"fig5": {"R": 289.3, "F": 0.679, "f": 0.554}}' ...

For conduction the dataset is the wall-fit file of scripts/fit_kappa.py; for
leidenfrost, ``--hydro`` lists one solver file per run, in the dataset's run order.
"""
import argparse
import json
import sys

import xarray as xr

from granular.workflow import entry

TITLES = {"eos": "Fig. 1 - equation of state: Z = P/(nT) against Eqs. (1)-(2)",
          "eos_ecmc": "Fig. 1 by a second algorithm - event-chain Monte Carlo in the eos box, against the EDMD "
                      "virial and the hard-disk references",
          "cooling": "Fig. 2 - rescaled heat loss I/((1-r)T^1.5) against Eq. (4)",
          "conduction": "Figs. 3-4 - kappa(nu) from both walls against Eq. (5)",
          "leidenfrost": "Figs. 5-7 - measured (R, F, f) against the paper, profiles against hydrodynamics",
          "error_vs_time": "What precision costs: the cost law of each headline quantity, the CPU time per target, "
                           "the replica checks; the solver error against solve time"}


def parser():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scene", required=True, choices=sorted(TITLES))
    p.add_argument("--dataset", help="collected dataset (wall fits for conduction)")
    p.add_argument("--laws-csv", help="error_vs_time: the cost laws of scripts/error_vs_time.py")
    p.add_argument("--replicas-csv", help="error_vs_time: the replica checks of scripts/error_vs_time.py")
    p.add_argument("--solver-csv", help="error_vs_time: output of scripts/solver_convergence.py")
    p.add_argument("--hydro", nargs="*", default=[], help="leidenfrost: solver file per run")
    p.add_argument("--runs", nargs="*", default=[], help="eos_ecmc: the event-chain Monte Carlo files")
    p.add_argument("--targets", default="{}", help="leidenfrost: JSON {case: {R, F, f}} of the paper")
    p.add_argument("--csv", required=True)
    p.add_argument("--html", required=True)
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    from granular import closures
    from granular.analysis import tables

    if args.scene == "error_vs_time":
        df = tables.error_vs_time_table(args.laws_csv, args.replicas_csv, args.solver_csv)
        tables.write_table(df, args.csv, args.html, TITLES[args.scene])
        print(df.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
        return
    if not args.dataset:
        raise entry.BadInput(f"--dataset is required for scene {args.scene}")
    with xr.open_dataset(args.dataset) as ds:
        ds = ds.load()
    if args.scene == "eos":
        df = tables.eos_table(ds, closures)
    elif args.scene == "eos_ecmc":
        from granular.analysis import eos_ecmc

        if not args.runs:
            raise entry.BadInput("--runs: scene eos_ecmc needs the ECMC files")
        df = eos_ecmc.compare(eos_ecmc.read_runs(args.runs), ds)
    elif args.scene == "cooling":
        df = tables.cooling_table(ds, closures)
    elif args.scene == "conduction":
        df = tables.conduction_table(ds, closures)
    else:
        if len(args.hydro) != ds.sizes["run"]:
            raise entry.BadInput(f"--hydro: {len(args.hydro)} solver files for {ds.sizes['run']} runs")
        hydros = []
        for path in args.hydro:
            with xr.open_dataset(path) as h:
                hydros.append(h.load())
        df = tables.leidenfrost_table(ds, hydros, json.loads(args.targets))
    tables.write_table(df, args.csv, args.html, TITLES[args.scene])
    print(f"{args.scene}: {len(df)} rows -> {args.csv}")
    cols = [c for c in ("quantity", "nu", "case", "value", "stderr", "rel_err", "closure", "rel_dev", "Z_ecmc",
                        "Z_ecmc_err", "Z_md_canonical", "md_minus_ecmc", "pull", "dev_reference") if c in df]
    print(df[cols].to_string(index=False, float_format=lambda v: f"{v:.4g}"))


def from_snakemake(smk):
    argv = ["--scene", smk.params.scene, "--csv", smk.output.csv, "--html", smk.output.html]
    if smk.params.scene == "error_vs_time":
        return argv + ["--laws-csv", smk.input.laws, "--replicas-csv", smk.input.replicas,
                       "--solver-csv", smk.input.solver_csv]
    argv += ["--dataset", smk.input.dataset]
    if smk.params.scene == "leidenfrost":
        argv += ["--targets", json.dumps(smk.params.targets), "--hydro", *smk.input.hydro]
    if smk.params.scene == "eos_ecmc":
        argv += ["--runs", *smk.input.runs]
    return argv


if __name__ == "__main__":
    sys.exit(entry.run(main, globals(), from_snakemake))
