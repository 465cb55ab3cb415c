"""Standard error of each scene's measured quantity against CPU time.

    python scripts/error_vs_time.py --out results/error_vs_time/md.csv \
        --eos R1.nc [R2.nc ...] --cooling ... --conduction ... --leidenfrost ... [--blocks 10] [--fractions 0.1 0.2 ... 1]

For each run: the quantity and its block-average standard error on growing
prefixes of the measurement (granular.analysis.error_time); CPU time = prefix
fraction x the measurement's CPU seconds. With several runs of one point
(independent seeds), also the replicas' standard error of the mean at their
summed CPU time. Rows: scene, point, seed, method (blocks|replicas), quantity,
fraction, cpu_seconds, samples, value, stderr, rel_err, n_replicas.
"""
import argparse
import os

import numpy as np
import pandas as pd

from granular.analysis import entry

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
        finals = []
        for path in paths:
            ds = runio.open_run(path)
            qname, t, x, kind, scale = series(scene, ds)
            cpu = runio.measurement_cpu_seconds(ds)
            res = error_time.error_vs_length(t, x, cpu, kind, args.fractions, args.blocks, scale)
            if not res:
                print(f"{path}: {len(t)} samples are too few for {args.blocks} blocks; skipped")
                continue
            for r in res:
                rows.append({"scene": scene, "point": point_label(scene, ds), "seed": int(ds.attrs["seed"]),
                             "method": "blocks", "quantity": qname, "n_replicas": 1, "file": path, **r})
            finals.append((res[-1]["value"], cpu, res[-1]["fraction"]))
        if len(finals) >= 2:
            vals = np.array([f[0] for f in finals])
            cpu_total = float(sum(f[1] * f[2] for f in finals))
            mean = float(vals.mean())
            se = float(vals.std(ddof=1) / np.sqrt(len(vals)))
            rows.append({"scene": scene, "point": rows[-1]["point"], "seed": -1, "method": "replicas",
                         "quantity": rows[-1]["quantity"], "n_replicas": len(vals), "file": "",
                         "fraction": 1.0, "cpu_seconds": cpu_total, "samples": np.nan, "value": mean,
                         "stderr": se, "rel_err": abs(se / mean) if mean else np.nan})
    df = pd.DataFrame(rows)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)) or ".", exist_ok=True)
    df.to_csv(args.out + ".tmp", index=False, float_format="%.6g")
    os.replace(args.out + ".tmp", args.out)
    for (scene, method), grp in df.groupby(["scene", "method"], sort=False):
        slope = error_time.loglog_slope(grp["cpu_seconds"], grp["stderr"]) if method == "blocks" else np.nan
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
    entry.run(main, globals(), from_snakemake)
