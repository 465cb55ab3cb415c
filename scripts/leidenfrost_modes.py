"""The levitating cluster's oscillation against the linear theory: the centre-of-mass mode of the static
hydrodynamics (granular.hydro.modes) at each case run's measured (R, F, f), with its sensitivity to the
viscosities, and along a Leidenfrost sweep over F (granular.analysis.leidenfrost_modes).

    python scripts/leidenfrost_modes.py --runs RUN5.nc RUN7.nc --cases fig5 fig7 \\
        --sweep results/sweeps/leidenfrost_F.nc --sweep-r 0.992 --csv modes.csv --html modes.html --out modes.nc

Under Snakemake ``script:``: input ``runs``, ``sweep`` (optional); output ``csv``, ``html``, ``dataset``;
params ``cases``, ``segments``, ``sweep_r``, ``points``, ``viscosity_factor``.
"""
import argparse
import sys

from granular.workflow import entry


def parser():
    from granular.analysis.leidenfrost_modes import CURVE_POINTS, VISCOSITY_FACTOR
    from granular.analysis.oscillation import SEGMENTS

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", nargs="+", required=True, help="the cases' Leidenfrost run files")
    p.add_argument("--cases", nargs="+", required=True, help="case label per run")
    p.add_argument("--sweep", help="a Leidenfrost sweep over F (scripts/leidenfrost_sweep.py)")
    p.add_argument("--sweep-r", dest="sweep_r", type=float, help="the sweep's restitution coefficient (its box height)")
    p.add_argument("--points", type=int, default=CURVE_POINTS, help="theory points along the sweep (>= 3)")
    p.add_argument("--viscosity-factor", dest="viscosity_factor", type=float, default=VISCOSITY_FACTOR,
                   help="each viscosity is scaled by this and its inverse (> 1)")
    p.add_argument("--segments", type=int, default=SEGMENTS, help="segments of the centre-of-mass series (>= 2)")
    p.add_argument("--csv", required=True)
    p.add_argument("--html", required=True)
    p.add_argument("--out", required=True, help="netCDF of the cases, the sweep's points and the theory curve")
    return p


def check(args):
    """Bad input, before any work (entry.BadInput naming the option)."""
    if len(args.cases) != len(args.runs):
        raise entry.BadInput(f"{len(args.cases)} --cases for {len(args.runs)} --runs")
    if args.points < 3:
        raise entry.BadInput(f"--points {args.points} must be >= 3")
    if not args.viscosity_factor > 1:
        raise entry.BadInput(f"--viscosity-factor {args.viscosity_factor} must be > 1")
    if args.segments < 2:
        raise entry.BadInput(f"--segments {args.segments} must be >= 2")
    if args.sweep and not (args.sweep_r is not None and 0 < args.sweep_r < 1):
        raise entry.BadInput(f"--sweep-r {args.sweep_r} must lie in (0, 1) with --sweep")


def main(argv=None):
    args = parser().parse_args(argv)
    check(args)
    import json

    import pandas as pd

    from granular.analysis import leidenfrost_modes as lm, tables
    from granular.analysis.runio import open_run
    from granular.io import write_netcdf_atomic

    sweep = None
    if args.sweep:
        sweep = open_run(args.sweep)
        if sweep.attrs.get("sweep") != "F":
            raise entry.BadInput(f"--sweep {args.sweep}: not a Leidenfrost sweep over F")
        if "md_f0_H" not in sweep:  # collected before the sweep recorded the runs' oscillation
            raise entry.BadInput(f"--sweep {args.sweep}: the sweep has no f0 and Q of its runs (collected by an "
                                 "older version); remake it: snakemake --cores 2 --forcerun leidenfrost_sweep")
    runs = [open_run(p) for p in args.runs]
    rows = []
    for case, ds in zip(args.cases, runs):
        row = lm.md_and_theory(ds, args.viscosity_factor, args.segments)
        rows.append({"case": case, **row})
    prov = {"command": "python scripts/leidenfrost_modes.py " + " ".join(argv if argv is not None else sys.argv[1:]),
            "runs": json.dumps(list(args.runs))}
    out = lm.modes_dataset(rows, args.cases, sweep, args.sweep_r, args.points, prov)
    write_netcdf_atomic(out, args.out)
    df = pd.DataFrame(rows)
    extra = [c for c in df.columns if c.startswith(("df0_", "dQ_"))]
    df = df[[c for c in lm.TABLE_COLUMNS if c in df.columns] + extra + ["collisions", "cpu_seconds"]]
    tables.write_table(df, args.csv, args.html, "The cluster's oscillation against the linear theory",
                       note="f0_H = f0 sqrt(H/g); MD from the centre-of-mass spectrum (segment-jackknife errors), "
                            "theory: the centre-of-mass mode of the static solution at the run's (R, F, f) and H; "
                            "ratio = MD / theory; pull = (MD - theory) / MD error; theory_re, theory_im: the "
                            "eigenvalue in sqrt(T_b)/H; df0_*, dQ_*: relative change of the theory with that "
                            "viscosity scaled.")
    print(df.T.to_string(), file=sys.stderr)
    if sweep is not None:
        bad = int((out["curve_converged"].values == 0).sum())
        print(f"sweep: {out.sizes['run']} MD points, {out.sizes['grid']} theory points ({bad} failed)", file=sys.stderr)
    return 0


def from_snakemake(smk):
    p = smk.params
    argv = ["--runs", *smk.input.runs, "--cases", *p.cases, "--points", str(p.points),
            "--viscosity-factor", str(p.viscosity_factor), "--segments", str(p.segments),
            "--csv", smk.output.csv, "--html", smk.output.html, "--out", smk.output.dataset]
    sweep_in = list(getattr(smk.input, "sweep", []) or [])
    if sweep_in:
        argv += ["--sweep", sweep_in[0], "--sweep-r", str(p.sweep_r)]
    return argv


if __name__ == "__main__":
    code = entry.run(main, globals(), from_snakemake)
    if code:
        raise SystemExit(code)
