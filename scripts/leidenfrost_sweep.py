"""A Leidenfrost sweep: MD runs along F (fixed R, f) or R (fixed F, f) against hydrodynamic
solutions on a grid spanning the sweep, with the values where the cluster detaches from the lid
and where the density inversion vanishes (granular.analysis.leidenfrost_sweep).

    python scripts/leidenfrost_sweep.py --sweep F --R 100 --f 0.433 --values 0.15 0.25 0.4 \\
        --out results/sweeps/leidenfrost_F.nc results/runs/leidenfrost_sweep/F*.nc

Under Snakemake ``script:``: input ``runs``, output[0], params ``sweep``, ``fixed`` (dict),
``values``, ``hydro_points``.
"""
import argparse
import json
import sys

from granular.workflow import entry


def parser():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="*", help="the sweep's MD run files")
    p.add_argument("--sweep", required=True, choices=("F", "R"), help="the swept parameter")
    p.add_argument("--R", type=float, help="fixed R (sweep over F)")
    p.add_argument("--F", type=float, help="fixed F (sweep over R)")
    p.add_argument("--f", type=float, required=True, help="fixed filling f")
    p.add_argument("--values", nargs="+", required=True, help="the sweep's values (the grid spans them)")
    p.add_argument("--hydro-points", dest="hydro_points", type=int, default=24, help="hydrodynamic grid points")
    p.add_argument("--out", required=True, help="netCDF to write")
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    fixed_name = "R" if args.sweep == "F" else "F"
    fixed_value = getattr(args, fixed_name)
    if fixed_value is None or not fixed_value > 0:
        print(f"leidenfrost_sweep.py: error: --{fixed_name} (> 0) is needed for a sweep over {args.sweep}", file=sys.stderr)
        return entry.EXIT_BAD_INPUT
    if not 0 < args.f < 1:
        print(f"leidenfrost_sweep.py: error: --f {args.f} must lie in (0, 1)", file=sys.stderr)
        return entry.EXIT_BAD_INPUT
    if args.hydro_points < 3:
        print(f"leidenfrost_sweep.py: error: --hydro-points {args.hydro_points} must be >= 3", file=sys.stderr)
        return entry.EXIT_BAD_INPUT
    try:
        vals = [float(v) for v in args.values]
    except ValueError:
        print(f"leidenfrost_sweep.py: error: --values {args.values} must be numbers", file=sys.stderr)
        return entry.EXIT_BAD_INPUT
    if min(vals) <= 0:
        print(f"leidenfrost_sweep.py: error: --values {args.values} must be > 0", file=sys.stderr)
        return entry.EXIT_BAD_INPUT
    from granular.analysis import leidenfrost_sweep as ls
    from granular.analysis.runio import open_run
    from granular.io import write_netcdf_atomic

    runs = [open_run(path) for path in args.runs]
    fixed = {fixed_name: fixed_value, "f": args.f}
    prov = {"command": "python scripts/leidenfrost_sweep.py " + " ".join(argv if argv is not None else sys.argv[1:]),
            "runs": json.dumps(list(args.runs))}
    out = ls.sweep_dataset(args.sweep, fixed, runs, args.values, hydro_points=args.hydro_points, provenance=prov)
    write_netcdf_atomic(out, args.out)
    for key in ("levitation", "inversion"):
        x = out.attrs[f"{key}_{args.sweep}"]
        print(f"{key} threshold: {args.sweep} = {x:.5g}" if x == x else
              f"{key} threshold: none in {args.sweep} = {json.loads(out.attrs['span'])}", file=sys.stderr)
    print(f"sweep over {args.sweep}: {len(runs)} MD runs, {out.sizes['grid']} solutions -> {args.out}", file=sys.stderr)
    return 0


def from_snakemake(smk):
    fixed = smk.params.fixed
    argv = [*smk.input.runs, "--sweep", smk.params.sweep, "--f", str(fixed["f"]), "--out", smk.output[0],
            "--hydro-points", str(smk.params.hydro_points), "--values", *map(str, smk.params.values)]
    other = "R" if smk.params.sweep == "F" else "F"
    argv += [f"--{other}", str(fixed[other])]
    return argv


if __name__ == "__main__":
    code = entry.run(main, globals(), from_snakemake)
    if code:
        raise SystemExit(code)
