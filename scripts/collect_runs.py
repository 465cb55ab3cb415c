"""Collect one scene's MD run files into one xarray dataset (results/datasets/<scene>.nc).

    python scripts/collect_runs.py --scene eos --out results/datasets/eos.nc results/runs/eos/*.nc
    python scripts/collect_runs.py --scene leidenfrost --cases fig5 fig7 --out ... RUN5.nc RUN7.nc

Under Snakemake ``script:`` the inputs, ``output[0]``, ``params.scene`` and
``params.cases`` (optional) are used.
"""
import argparse
import sys

from granular.analysis import collect
from granular.workflow import entry


def parser():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", help="run netCDF files of one scene")
    p.add_argument("--scene", required=True, choices=collect.SCENES)
    p.add_argument("--cases", nargs="*", default=None, help="case label per run (leidenfrost)")
    p.add_argument("--out", required=True, help="dataset netCDF to write")
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    ds = collect.collect_runs(args.runs, args.scene, cases=args.cases or None)
    collect.write_atomic(ds, args.out)
    print(f"{args.scene}: {ds.sizes['run']} runs -> {args.out}")


def from_snakemake(smk):
    argv = list(smk.input) + ["--scene", smk.params.scene, "--out", smk.output[0]]
    cases = getattr(smk.params, "cases", None)
    if cases:
        argv += ["--cases", *cases]
    return argv


if __name__ == "__main__":
    sys.exit(entry.run(main, globals(), from_snakemake))
