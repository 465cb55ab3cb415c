"""How long the eos runs in the melting region need to equilibrate: two starts, running Z and psi6.

For each (nu, start, seed) the eos scene's own initial state (``--start triangular`` or
``square``) is advanced in chunks of ``--chunk`` collisions per particle; after each chunk the
script records the chunk's virial Z = 1 + dW / (2 N T dt) and the global bond order |psi_6|.
From the chunk series, Z after discarding the first ``d`` collisions per particle (its error from
the chunk means' scatter, chunks being longer than the virial's correlation time in a fluid and
checked against replicas) is printed for a few d, so one can read off the equilibration that makes
the two starts agree. Writes every series to ``--out`` (JSON).

    PYTHONPATH=scripts nice -n 19 python studies/melting_equilibration.py \\
        --nu 0.70 0.71 0.72 --start triangular square --seeds 1 --collisions 30000 --out melt.json
"""
import argparse
import json
import sys
import time

import numpy as np

from granular import closures
from granular.scenes import make_scene
from granular.scenes.eos import bond_order
from granular.estimators.blocks import rate_error


def run_one(nu, start, seed, N, collisions, chunk):
    scene = make_scene("eos", nu=nu, N=N, start=start, seed=seed)
    system = scene.build()
    n = system.N
    cpu0 = time.process_time()
    c0 = system.pair_collisions
    rows = []
    w_prev = sum(system.virial())
    t_prev = system.time
    for k in range(int(round(collisions / chunk))):
        system.advance_collisions(int(chunk * n))
        w = sum(system.virial())
        t = system.time
        T = system.temperature()
        z = 1.0 + 0.5 * (w - w_prev) / (t - t_prev) / (n * T)
        rows.append(((system.pair_collisions - c0) / n, t, z, bond_order(system.x, system.y, scene.Lx, scene.Ly)))
        w_prev, t_prev = w, t
    cpu = time.process_time() - cpu0
    cpp, t, z, psi6 = (np.array(c) for c in zip(*rows))
    return dict(nu=nu, start=start, seed=seed, N=n, Lx=scene.Lx, Ly=scene.Ly, chunk=chunk, cpu_seconds=cpu,
                collisions=int(system.pair_collisions - c0), cpp=cpp.tolist(), time=t.tolist(), Z=z.tolist(),
                psi6=psi6.tolist())


def z_after(run, discard):
    """Z (time-weighted mean of the chunks after ``discard`` collisions per particle) and its error
    from the scatter of 10 equal groups of those chunks."""
    cpp, t, z = (np.asarray(run[k]) for k in ("cpp", "time", "Z"))
    dt = np.diff(np.r_[0.0, t])
    keep = cpp > discard + 1e-9
    zk, dtk = z[keep], dt[keep]
    groups = np.array_split(np.arange(len(zk)), min(10, len(zk)))
    gm = np.array([np.average(zk[g], weights=dtk[g]) for g in groups])
    return float(np.average(zk, weights=dtk)), float(gm.std(ddof=1) / np.sqrt(len(gm)))


def z_rate_error(run, discard):
    """The eos scene's error estimator (``stats.rate_error``: the virial's increment variance against the
    lag) on the chunks after ``discard``; the cumulative virial is rebuilt from the chunk Z (T = T0 = 1
    exactly in an elastic periodic box with zero total momentum)."""
    cpp, t, z = (np.asarray(run[k]) for k in ("cpp", "time", "Z"))
    dt = np.diff(np.r_[0.0, t])
    keep = cpp > discard + 1e-9
    w = np.r_[0.0, np.cumsum(2 * run["N"] * (z[keep] - 1.0) * dt[keep])]
    tt = np.r_[0.0, np.cumsum(dt[keep])]
    return rate_error(tt, w)[0] / (2 * run["N"])


def report(runs, discard):
    """One line per run after discarding ``discard`` collisions per particle, then per (nu, start) the
    replicas' mean and scatter against the claimed errors."""
    print(f"discard {discard:g} collisions per particle")
    print("nu, start, seed, Z, err(groups), err(rate_error), psi6 (mean over kept), Z_Engel, dev, CPU s")
    by = {}
    for r in runs:
        z, e = z_after(r, discard)
        e2 = z_rate_error(r, discard)
        keep = np.asarray(r["cpp"]) > discard + 1e-9
        psi = float(np.mean(np.asarray(r["psi6"])[keep]))
        ze = float(closures.Z_engel(r["nu"]))
        print(f"{r['nu']:.3f} {r['start']:10s} {r['seed']} {z:.4f} {e:.4f} {e2:.4f} {psi:.2f} {ze:.4f} "
              f"{z / ze - 1:+.2%} {r['cpu_seconds']:.0f}")
        by.setdefault((r["nu"], r["start"]), []).append((z, e, e2))
        by.setdefault((r["nu"], "both"), []).append((z, e, e2))
    for (nu, start), v in sorted(by.items()):
        if len(v) < 2:
            continue
        z, e, e2 = (np.array(c) for c in zip(*v))
        sd = z.std(ddof=1)
        print(f"{nu:.3f} {start:10s} n={len(z)} mean {z.mean():.4f} +- {sd / np.sqrt(len(z)):.4f}  scatter {sd:.4f}  "
              f"scatter/err(groups) {sd / e.mean():.2f}  scatter/err(rate_error) {sd / e2.mean():.2f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nu", type=float, nargs="+", default=[0.70, 0.71, 0.72])
    ap.add_argument("--start", nargs="+", default=["triangular", "square"])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1])
    ap.add_argument("--N", type=int, default=2000)
    ap.add_argument("--collisions", type=float, default=30000.0, help="collisions per particle per run")
    ap.add_argument("--chunk", type=float, default=250.0, help="collisions per particle per recorded chunk")
    ap.add_argument("--out", help="JSON file of the runs' series")
    ap.add_argument("--report", nargs="+", help="JSON files of earlier runs: print their table instead of running")
    ap.add_argument("--discard", type=float, nargs="+", default=[2000.0], help="with --report: equilibration(s) to discard")
    a = ap.parse_args(argv)
    if a.report:
        runs = [r for f in a.report for r in json.load(open(f))]
        for d in a.discard:
            report(runs, d)
        return 0
    if not a.out:
        ap.error("--out is required (or --report)")
    runs = []
    for nu in a.nu:
        for seed in a.seeds:
            for start in a.start:
                r = run_one(nu, start, seed, a.N, a.collisions, a.chunk)
                runs.append(r)
                cuts = [d for d in (0, 1000, 2000, 5000, 10000, 20000) if d < a.collisions - 10 * a.chunk]
                zs = "  ".join(f"d={d}: {z:.3f}+-{e:.3f}" for d, (z, e) in ((d, z_after(r, d)) for d in cuts))
                print(f"nu={nu} start={start} seed={seed} cpu={r['cpu_seconds']:.0f}s psi6_end={r['psi6'][-1]:.2f}  {zs}",
                      flush=True)
                with open(a.out, "w") as f:
                    json.dump(runs, f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
