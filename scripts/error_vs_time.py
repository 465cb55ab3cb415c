"""Standard error of each scene's measured quantity against CPU time.

    python scripts/error_vs_time.py --out results/error_vs_time/md.csv \
        --eos R1.nc [R2.nc ...] --cooling ... --conduction ... --leidenfrost ... [--blocks 10] [--fractions 0.1 0.2 ... 1]

For each run: the quantity and its block-average standard error on growing
prefixes of the measurement (granular.analysis.error_time); CPU time = prefix
fraction x the measurement's CPU seconds (method ``blocks``; the block
estimators need a time series, so conduction uses the bottom wall's heat flux
and Leidenfrost the centre-of-mass height). For the scene's headline quantity
(eos Z, cooling t0, conduction kappa, Leidenfrost mean c.o.m. height) also the
run's own standard error at its full CPU time (method ``run``) and, with several
runs of one point (independent seeds), the replicas' standard error of the mean
at their summed CPU time (method ``replicas``). Rows: scene, point, seed,
method, quantity, fraction, cpu_seconds, samples, value, stderr, rel_err, n_replicas.
"""
import argparse
import os
import sys

import numpy as np
import pandas as pd

from granular.workflow import entry
from granular.io import write_csv_atomic

SCENES = ("eos", "cooling", "conduction", "leidenfrost")


def parser():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    for s in SCENES:
        p.add_argument(f"--{s}", nargs="*", default=[], help=f"{s} runs of one point (first = main seed)")
    p.add_argument("--blocks", type=int, default=10)
    p.add_argument("--fractions", type=float, nargs="+", default=[0.1, 0.2, 0.3, 0.5, 0.7, 1.0])
    p.add_argument("--out", required=True)
    return p


def series(scene, ds):
    """(quantity name, t, x, block estimator kind, scale) of a run (docs/run-outputs.md)."""
    t = ds["time"].values
    if scene == "eos" and str(ds.attrs.get("boundary", "walls")) == "periodic":
        # Z = 1 + (dW/dt) / (2 N T): the block increment of the virial, T constant (elastic, periodic)
        NT = float(ds.attrs["N"]) * float(ds["temperature"])
        x = 0.5 * (ds["virial_xx"].values + ds["virial_yy"].values)
        return "Z", t, x, "increment", lambda s: 1.0 + s / NT
    if scene == "eos":
        x = 0.5 * (ds["impulse_left"].values + ds["impulse_right"].values)
        return "pressure", t, x, "increment", 1.0 / float(ds.attrs["Ly"])
    if scene == "cooling":
        T0 = float(ds["T0"]) if "T0" in ds else float(ds["temperature"].values[0])
        # T^-1/2 = T0^-1/2 (1 + t/t0): block slope s -> t0 = 1/(s sqrt(T0))
        return "t0", t, ds["temperature"].values ** -0.5, "slope", lambda s: 1.0 / (s * np.sqrt(T0))
    if scene == "conduction":
        return "heat_flux_bottom", t, ds["energy_bottom"].values, "increment", 1.0 / float(ds.attrs["Lx"])
    if scene == "leidenfrost":
        return "com_height", t, ds["com_height"].values, "mean", 1.0
    raise ValueError(scene)


#: the scene's headline quantity (a run scalar with _err): its own block error and the replicas' scatter
HEADLINE = {"eos": "Z", "cooling": "t0", "conduction": "kappa", "leidenfrost": "com_mean"}


def point_label(scene, ds):
    if scene == "leidenfrost":
        return f"N={int(ds.attrs['N'])}, tc={float(ds.attrs.get('tc', 0)):g}"
    return f"nu={float(ds.attrs['nu']):.4g}"


def main(argv=None):
    args = parser().parse_args(argv)
    from granular.analysis import error_time, runio

    rows = []
    for scene in SCENES:
        paths = getattr(args, scene)
        heads = []
        for path in paths:
            ds = runio.open_run(path)
            qname, t, x, kind, scale = series(scene, ds)
            cpu = runio.measurement_cpu_seconds(ds)
            label = point_label(scene, ds)
            res = error_time.error_vs_length(t, x, cpu, kind, args.fractions, args.blocks, scale)
            if not res:
                print(f"{path}: {len(t)} samples are too few for {args.blocks} blocks; skipped")
            for r in res:
                rows.append({"scene": scene, "point": label, "seed": int(ds.attrs["seed"]),
                             "method": "blocks", "quantity": qname, "n_replicas": 1, "file": path, **r})
            h = HEADLINE[scene]
            if h in ds:
                v, e = float(ds[h]), float(ds[f"{h}_err"]) if f"{h}_err" in ds else np.nan
                heads.append((v, cpu))
                rows.append({"scene": scene, "point": label, "seed": int(ds.attrs["seed"]), "method": "run",
                             "quantity": h, "n_replicas": 1, "file": path, "fraction": 1.0, "cpu_seconds": cpu,
                             "samples": len(t), "value": v, "stderr": e, "rel_err": abs(e / v) if v else np.nan})
        if len(heads) >= 2:
            vals = np.array([hv[0] for hv in heads])
            mean = float(vals.mean())
            se = float(vals.std(ddof=1) / np.sqrt(len(vals)))
            rows.append({"scene": scene, "point": label, "seed": -1, "method": "replicas",
                         "quantity": HEADLINE[scene], "n_replicas": len(vals), "file": "",
                         "fraction": 1.0, "cpu_seconds": float(sum(hv[1] for hv in heads)), "samples": np.nan,
                         "value": mean, "stderr": se, "rel_err": abs(se / mean) if mean else np.nan})
    df = pd.DataFrame(rows)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)) or ".", exist_ok=True)
    write_csv_atomic(df, args.out)
    for (scene, method), grp in df.groupby(["scene", "method"], sort=False):
        first = grp[grp["seed"] == grp["seed"].iloc[0]]
        slope = error_time.loglog_slope(first["cpu_seconds"], first["stderr"]) if method == "blocks" else np.nan
        last = grp.iloc[-1]
        print(f"{scene:12s} {method:8s} rel. error {last['rel_err']:.3g} at {last['cpu_seconds']:.3g} CPU s"
              + (f", log-log slope {slope:.2f} (expected -0.5)" if np.isfinite(slope) else ""))


def from_snakemake(smk):
    argv = ["--out", smk.output[0], "--blocks", smk.params.blocks, "--fractions", *smk.params.fractions]
    for s in SCENES:
        if hasattr(smk.input, s):
            vals = getattr(smk.input, s)
            argv += [f"--{s}", *([vals] if isinstance(vals, str) else vals)]
    return argv


if __name__ == "__main__":
    sys.exit(entry.run(main, globals(), from_snakemake))
