"""Standard error against CPU time for each scene's representative point, from the tables' own estimators.

    python scripts/error_vs_time.py --out results/error_vs_time/md.csv \
        --replicas-out results/error_vs_time/replicas.csv --laws-out results/error_vs_time/laws.csv \
        --eos R1.nc [R2.nc ...] --cooling ... --conduction ... --helfand ... --leidenfrost ... --ecmc ... \
        [--fractions 0.05 0.1 ... 1] [--target eos=1e-4 ...]

For each run: every headline quantity of its scene estimated on growing prefixes of the
measurement stored in the run file, with the run's own blocks and estimator
(granular.analysis.error_time), so each curve ends at the run's own error; CPU time =
prefix fraction x the measurement's CPU seconds. With several runs of a point
(independent seeds): the scatter of their prefix values at each length against the
claimed errors (``--replicas-out``), and per quantity the cost law err = A t^-alpha
fitted to every seed's curve with the CPU time to 1% and 0.1% and to the scene's own
precision target (``--laws-out``).
"""
import argparse
import os
import sys

import numpy as np
import pandas as pd

from granular.io import write_csv_atomic
from granular.workflow import entry

SCENES = ("eos", "cooling", "conduction", "helfand", "leidenfrost", "ecmc")


def parser():
    from granular.estimators.precision import PREFIX_FRACTIONS

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    for s in SCENES:
        p.add_argument(f"--{s}", nargs="*", default=[], help=f"{s} runs of one point (independent seeds)")
    p.add_argument("--fractions", type=float, nargs="+", default=list(PREFIX_FRACTIONS))
    p.add_argument("--target", nargs="*", default=[], metavar="SCENE=REL_ERR",
                   help="a scene's own precision target, priced in the laws table")
    p.add_argument("--out", required=True, help="CSV of the prefix curves")
    p.add_argument("--replicas-out", help="CSV of the replica checks along the curves")
    p.add_argument("--laws-out", help="CSV of the fitted cost laws and the CPU time per target")
    return p


def point_label(scene, ds):
    if scene == "leidenfrost":
        a = ds.attrs
        return f"R={float(ds['R']):.4g}, F={float(a.get('F_target', ds['F'])):.4g}, N={int(a['N'])}"
    return f"nu={float(ds.attrs['nu']):.4g}, N={int(ds.attrs['N'])}"


def targets_of(pairs):
    out = {}
    for item in pairs:
        scene, _, value = item.partition("=")
        if scene not in SCENES or not value:
            raise SystemExit(f"error_vs_time.py: error: --target {item!r}: expected SCENE=REL_ERR with SCENE one of {SCENES}")
        out[scene] = float(value)
    return out


def overhead_seconds(scene, ds):
    """CPU seconds a run spends before its measurement: the whole run's minus the measurement's."""
    from granular.analysis.error_time import measured_cpu_seconds

    return float(ds.attrs["cpu_seconds"]) - measured_cpu_seconds(scene, ds)


def open_any(path):
    import xarray as xr

    with xr.open_dataset(path) as ds:
        return ds.load()


def main(argv=None):
    args = parser().parse_args(argv)
    from granular.analysis import error_time

    targets = targets_of(args.target)
    rows, overhead = [], {}
    for scene in SCENES:
        runs = [(path, open_any(path)) for path in getattr(args, scene)]
        # the seeds share prefix lengths: fractions of the shortest run (runs stopped at a target differ)
        lengths = [error_time.prefix_estimator(scene, ds)[0] for _, ds in runs]
        for (path, ds) in runs:
            rows += error_time.run_curves(scene, ds, args.fractions, point_label(scene, ds), path,
                                          n_ref=min(lengths))
            overhead.setdefault(scene, []).append(overhead_seconds(scene, ds))
    md = pd.DataFrame(rows)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)) or ".", exist_ok=True)
    write_csv_atomic(md, args.out)
    rep = error_time.replica_points(rows)
    if args.replicas_out:
        write_csv_atomic(rep, args.replicas_out)
    laws = error_time.cost_laws(rows, targets, {s: float(np.mean(v)) for s, v in overhead.items()})
    if args.laws_out:
        write_csv_atomic(laws, args.laws_out)
    for _, r in laws.iterrows():
        inside = rep[(rep["scene"] == r["scene"]) & (rep["quantity"] == r["quantity"])] if len(rep) else rep
        check = f"; replicas inside {int(inside['inside'].sum())}/{len(inside)}" if len(inside) else ""
        print(f"{r['scene']:11s} {r['quantity']:12s} rel. error {r['rel_err_run']:.3g} at {r['cpu_seconds_run']:.3g} CPU s, "
              f"alpha = {r.get('alpha', np.nan):.3f} +- {r.get('alpha_err', np.nan):.3f}, "
              f"1% at {r.get('cpu_to_1pct', np.nan):.3g} s, 0.1% at {r.get('cpu_to_0.1pct', np.nan):.3g} s{check}")


def from_snakemake(smk):
    argv = ["--out", smk.output.md, "--replicas-out", smk.output.replicas, "--laws-out", smk.output.laws,
            "--fractions", *smk.params.fractions,
            "--target", *[f"{k}={v}" for k, v in smk.params.targets.items()]]
    for s in SCENES:
        if hasattr(smk.input, s):
            vals = getattr(smk.input, s)
            vals = [vals] if isinstance(vals, str) else list(vals)
            if vals:
                argv += [f"--{s}", *vals]
    return argv


if __name__ == "__main__":
    sys.exit(entry.run(main, globals(), from_snakemake))
