"""Draw one figure of the paper (PNG and PDF).

    python scripts/plot_figure.py fig1 --dataset results/datasets/eos.nc [--ecmc results/tables/eos_ecmc.csv] --out fig1.png fig1.pdf
    python scripts/plot_figure.py fig2 --dataset results/datasets/cooling.nc --out ...
    python scripts/plot_figure.py fig3 --runs results/runs/conduction/nu0.870_grule_N4000_s1.nc --nu 0.870 --window 0.2 --skip 1 --out ...
    python scripts/plot_figure.py fig4 --walls results/fits/kappa_walls.nc --fit results/fits/kappa_fit.nc [--helfand results/datasets/helfand.nc] --out ...
    python scripts/plot_figure.py leidenfrost --runs RUN.nc [RUN2.nc ...] --hydro HYD.nc [HYD2.nc ...] --case CASE --targets '{"R": .., "F": .., "f": ..}' [--label "Fig. 5"] --out ...
    python scripts/plot_figure.py fig5 ...      (the same, labelled Fig. 5; fig7 likewise)
    python scripts/plot_figure.py fig6 --runs RUN.nc --out ...
    python scripts/plot_figure.py error_vs_time --md-csv results/error_vs_time/md.csv \
        --replicas-csv results/error_vs_time/replicas.csv --laws-csv results/error_vs_time/laws.csv \
        --solver-csv results/error_vs_time/solver.csv --out ...
    python scripts/plot_figure.py leidenfrost_sweep --dataset results/sweeps/leidenfrost_F.nc --out ...
    python scripts/plot_figure.py oscillation --runs RUN5.nc RUN7.nc --hydro HYD5.nc HYD7.nc --cases fig5 fig7 --out ...
    python scripts/plot_figure.py modes --dataset results/modes/leidenfrost_modes.nc --out ...

``--options`` is a JSON object of plot options (config ``plots.common`` merged with ``plots.<figure>``).
"""
import argparse
import json
import os
import sys

import pandas as pd
import xarray as xr

from granular.workflow import entry

FIGURES = ("fig1", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "leidenfrost", "error_vs_time", "leidenfrost_sweep",
           "oscillation", "modes")


def parser():
    from granular.analysis.oscillation import SEGMENTS
    from granular.estimators.wallfit import FIT_SKIP, FIT_WINDOW

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("figure", choices=FIGURES)
    p.add_argument("--out", nargs="+", required=True, help="output files (format from the extension)")
    p.add_argument("--options", default="{}", help="JSON plot options")
    p.add_argument("--dataset")
    p.add_argument("--walls")
    p.add_argument("--fit")
    p.add_argument("--ecmc", help="fig1: tables/eos_ecmc.csv, the same box by event-chain Monte Carlo, drawn beside MD")
    p.add_argument("--helfand", help="fig4: collected equilibrium (Einstein-Helfand) runs, drawn beside the walls' kappa")
    p.add_argument("--nu", help="fig3: area fraction of the run to draw")
    p.add_argument("--window", type=float, default=FIT_WINDOW, help="fig3: kappa fit window (fraction of H)")
    p.add_argument("--skip", type=float, default=FIT_SKIP, help="fig3: diameters next to each wall left out")
    p.add_argument("--runs", nargs="*", default=[])
    p.add_argument("--hydro", nargs="*", default=[])
    p.add_argument("--case", default="")
    p.add_argument("--label", help="leidenfrost: the paper's figure this case is, e.g. 'Fig. 5' (default: none; "
                                   "fig5, fig7: theirs)")
    p.add_argument("--cases", nargs="*", default=[], help="oscillation: case label per run")
    p.add_argument("--segments", type=int, default=SEGMENTS, help="oscillation: segments of the centre-of-mass series")
    p.add_argument("--targets", default="{}", help="leidenfrost: JSON of the case's requested R, F, f")
    p.add_argument("--md-csv", help="error_vs_time: the prefix curves of scripts/error_vs_time.py")
    p.add_argument("--replicas-csv", help="error_vs_time: the replica checks along the curves")
    p.add_argument("--laws-csv", help="error_vs_time: the fitted cost laws")
    p.add_argument("--solver-csv")
    return p


def _load(path, what):
    if not path:
        raise entry.BadInput(f"this figure needs --{what}")
    with xr.open_dataset(path) as ds:
        return ds.load()


def main(argv=None):
    args = parser().parse_args(argv)
    opts = json.loads(args.options)
    from granular.plotting import style

    dpi = int(opts.get("dpi", style.DPI))
    fig = args.figure
    if fig == "fig1":
        from granular import closures
        from granular.plotting import eos
        ecmc = pd.read_csv(args.ecmc) if args.ecmc else None
        eos.plot_fig1(_load(args.dataset, "dataset"), closures, opts, args.out, dpi, ecmc=ecmc)
    elif fig == "fig2":
        from granular import closures
        from granular.plotting import cooling
        cooling.plot_fig2(_load(args.dataset, "dataset"), closures, opts, args.out, dpi)
    elif fig == "fig3":
        from granular.analysis import collect, wallfit  # kappa_wall_fits: collected datasets
        from granular.plotting import conduction
        if not args.nu or not args.runs:
            raise entry.BadInput("fig3 needs --runs and --nu")
        ds = collect.collect_runs(args.runs[:1], "conduction")
        walls = wallfit.kappa_wall_fits(ds, window=args.window, skip=args.skip)
        shown = conduction.plot_fig3(ds, walls, args.nu, opts, args.out, dpi)
        print("fig3: " + ", ".join(f"kappa_{w} = {k:.10g} +- {e:.3g}" for w, (k, e) in shown.items()))
    elif fig == "fig4":
        from granular import closures
        from granular.plotting import conduction
        helfand = _load(args.helfand, "helfand") if args.helfand else None
        pts = conduction.plot_fig4(_load(args.walls, "walls"), _load(args.fit, "fit"), closures, opts, args.out, dpi,
                                   helfand=helfand)
        for _, p in pts.iterrows():
            print(f"fig4: nu = {p['nu']:g}: " + ", ".join(f"{q} = {p[q]:.10g} +- {p[q + '_err']:.3g}"
                                                      for q in ("kappa_bottom", "kappa_top", "kappa")))
    elif fig in ("fig5", "fig7", "leidenfrost"):
        from granular.plotting import leidenfrost
        if not args.runs or len(args.runs) != len(args.hydro):
            raise entry.BadInput(f"{fig} needs --runs and one --hydro file per run")
        runs = [_load(p, "runs") for p in args.runs]
        hydros = [_load(p, "hydro") for p in args.hydro]
        label = args.label if args.label is not None else ("" if fig == "leidenfrost" else f"Fig. {fig[-1]}")
        leidenfrost.plot_profiles(runs, hydros, args.case, json.loads(args.targets), opts, args.out, dpi,
                                  fig_label=label)
    elif fig == "fig6":
        from granular.plotting import leidenfrost
        if not args.runs:
            raise entry.BadInput("fig6 needs --runs")
        leidenfrost.plot_snapshot(_load(args.runs[0], "runs"), opts, args.out, dpi)
    elif fig == "leidenfrost_sweep":
        from granular.plotting import leidenfrost_sweep
        leidenfrost_sweep.plot_sweep(_load(args.dataset, "dataset"), opts, args.out, dpi)
    elif fig == "modes":
        from granular.plotting import leidenfrost_modes
        leidenfrost_modes.plot_modes(_load(args.dataset, "dataset"), opts, args.out, dpi)
    elif fig == "oscillation":
        from granular.plotting import oscillation
        if not args.runs or len(args.runs) != len(args.hydro):
            raise entry.BadInput("oscillation needs --runs and one --hydro file per run")
        oscillation.plot_oscillation([_load(p, "runs") for p in args.runs], [_load(p, "hydro") for p in args.hydro],
                                     args.cases or args.runs, args.segments, opts, args.out, dpi)
    else:
        from granular.plotting import error_time
        frames = {k: pd.read_csv(v) if v and os.path.getsize(v) > 1 else pd.DataFrame()
                  for k, v in (("md", args.md_csv), ("replicas", args.replicas_csv), ("laws", args.laws_csv))}
        solver = pd.read_csv(args.solver_csv) if args.solver_csv else None
        error_time.plot_error_vs_time(frames["md"], frames["replicas"], frames["laws"], solver, opts, args.out, dpi)
    print(f"{fig} -> {', '.join(args.out)}")


def from_snakemake(smk):
    fig = smk.params.figure
    argv = [fig, "--options", json.dumps(smk.params.options), "--out", *smk.output]
    inp = smk.input
    for key, flag in (("dataset", "--dataset"), ("walls", "--walls"), ("fit", "--fit"), ("helfand", "--helfand"),
                      ("ecmc", "--ecmc"),
                      ("md_csv", "--md-csv"), ("replicas", "--replicas-csv"), ("laws", "--laws-csv"),
                      ("solver_csv", "--solver-csv")):
        val = getattr(inp, key, None) if hasattr(inp, key) else None
        if val is not None and not isinstance(val, str):  # an optional input given as a (possibly empty) list
            val = val[0] if len(val) else None
        if val:
            argv += [flag, val]
    for key in ("runs", "hydro"):
        if hasattr(inp, key):
            vals = getattr(inp, key)
            argv += [f"--{key}", *([vals] if isinstance(vals, str) else vals)]
    for key in ("nu", "case", "label", "window", "skip", "segments"):
        if hasattr(smk.params, key):
            argv += [f"--{key}", str(getattr(smk.params, key))]
    if hasattr(smk.params, "cases"):
        argv += ["--cases", *smk.params.cases]
    if hasattr(smk.params, "targets"):
        argv += ["--targets", json.dumps(smk.params.targets)]
    return argv


if __name__ == "__main__":
    sys.exit(entry.run(main, globals(), from_snakemake))
