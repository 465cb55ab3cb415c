"""Does stopping a run at a target error bias the result, and do its error bars still hold?

At one point per scene that can stop on its headline (eos Z, cooling I, conduction kappa, Helfand
kappa), run R independent seeds measured to a target error and R seeds of a fixed length, and
compare: the stopped mean against the fixed mean (the difference in units of its error), and each
set's scatter against its mean claimed error (the ratio's chi-squared 95% interval for R seeds).

    PYTHONPATH=$PWD/scripts python studies/target_error_bias.py [--replicas 8] [--scenes eos cooling ...] \
        [--out studies/target_error_bias.csv]

The points and lengths are the default config's (config/config.yaml), so the check is of the
workflow's own runs. Record: studies/target_error_bias.md.
"""
import argparse
import os
import sys
import time

import numpy as np
import pandas as pd

from granular.estimators.measures import HEADLINE
from granular.estimators.replicas import chi2_ratio_interval, scatter_summary
from granular.scenes import make_scene
from granular.scenes.runner import run_scene

#: scene -> (parameters common to both sets, the target set's, the fixed set's)
POINTS = {
    "eos": (dict(nu=0.885, N=2000, equilibrate=100), dict(target_error=1e-4, min_collisions=200, max_collisions=8000),
            dict(collisions=1000)),
    "cooling": (dict(nu=0.875, N=2000, equilibrate=100, r=0.99999),
                dict(target_error=5e-4, min_collisions=400, max_collisions=8000), dict(collisions=2000)),
    "conduction": (dict(nu=0.870, N=4000, equilibrate=2000, r=0.99999, bin_width=1.0),
                   dict(target_error=0.04, min_collisions=2000, max_collisions=16000), dict(collisions=8000)),
    "helfand": (dict(nu=0.850, N=1000, equilibrate=100, blocks=4, samples=1250, lag_min=10, lag_max=50),
                dict(target_error=0.1, min_collisions=2500, max_collisions=20000), dict(collisions=5000)),
}


def one(scene, params, seed):
    t0 = time.process_time()
    ds = run_scene(make_scene(scene, seed=seed, **params), progress=False)
    q = HEADLINE[scene][0]
    return dict(value=float(ds[q]), err=float(ds[f"{q}_err"]), collisions=float(ds.attrs["collisions"]),
                cpu=time.process_time() - t0, stop=str(ds.attrs.get("stop_reason", "")))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--replicas", type=int, default=8)
    ap.add_argument("--scenes", nargs="+", default=list(POINTS))
    ap.add_argument("--out", default="studies/target_error_bias.csv")
    args = ap.parse_args(argv)
    rows = []
    for scene in args.scenes:
        common, target, fixed = POINTS[scene]
        for kind, extra in (("target", target), ("fixed", fixed)):
            for seed in range(101, 101 + args.replicas):
                r = one(scene, {**common, **extra}, seed)
                rows.append(dict(scene=scene, kind=kind, seed=seed, **r))
                print(f"{scene:10s} {kind:6s} seed {seed}: {r['value']:.6g} +- {r['err']:.2g} "
                      f"({r['collisions']:.3g} collisions, {r['cpu']:.1f} CPU s, {r['stop']})", flush=True)
    df = pd.DataFrame(rows)
    df.to_csv(args.out, index=False)
    lo, hi = chi2_ratio_interval(args.replicas)
    print(f"\nscatter / claimed: 95% interval for {args.replicas} replicas {lo:.2f}-{hi:.2f}")
    for scene, grp in df.groupby("scene", sort=False):
        s = {k: scatter_summary(g["value"], g["err"]) for k, g in grp.groupby("kind")}
        diff = s["target"]["mean"] - s["fixed"]["mean"]
        err = np.hypot(s["target"]["err"], s["fixed"]["err"])
        cpu = {k: g["cpu"].sum() for k, g in grp.groupby("kind")}
        print(f"{scene:10s} stopped - fixed = {diff:+.3g} +- {err:.2g} ({diff / err:+.2f} sigma); "
              f"ratio stopped {s['target']['ratio']:.2f}, fixed {s['fixed']['ratio']:.2f}; "
              f"CPU stopped {cpu['target']:.0f} s, fixed {cpu['fixed']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
    sys.exit(main())
