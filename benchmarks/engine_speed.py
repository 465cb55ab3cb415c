#!/usr/bin/env python
"""Engine speed: collisions per CPU-second, memory per particle, start-up time.

    python benchmarks/engine_speed.py [--quick] [--repeats 3] [--out results/benchmarks/engine_speed.md]

Elastic periodic disks at nu in {0.70, 0.80, 0.90} and N in {1e3, 1e4, 4e4, 1.6e5};
each scene at a paper-like size; the peak resident memory of the largest system;
the time a second process needs to start simulating (numba cache warm).
CPU time (process_time) of the event loop alone, best and median of --repeats
runs (the machine is shared: the best run is the least disturbed one).
"""
import argparse
import os
import resource
import subprocess
import sys
import time

import numpy as np

from granular.engine import HardDiskSystem, min_pair_distance
from granular.engine.initial import thermal_velocities, triangular

TARGETS = {(10000, 0.80): 1.5e6, (40000, 0.80): 1.0e6}


def periodic(N, nu, seed=1):
    lat = triangular(N, nu)
    v = thermal_velocities(lat.N, 1.0, np.random.default_rng(seed))
    return HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, seed=seed)


def rate_of(system, n_coll, repeats):
    rates = []
    for _ in range(repeats):
        c0 = system.pair_collisions
        t0 = time.process_time()
        system.advance_collisions(n_coll)
        dt = time.process_time() - t0
        rates.append((system.pair_collisions - c0) / dt)
    return max(rates), float(np.median(rates))


def bench_periodic(Ns, nus, repeats, total):
    rows = []
    for nu in nus:
        for N in Ns:
            s = periodic(N, nu)
            s.advance_collisions(5 * s.N)  # melt the lattice / settle the event calendar
            best, med = rate_of(s, max(int(total), 2 * s.N), repeats)
            assert min_pair_distance(s) > 1 - 1e-9
            rows.append(dict(what=f"periodic elastic nu={nu:.2f}", N=s.N, best=best, median=med,
                             bytes_per_particle=s.nbytes() / s.N, stale=s.counters()["stale_events"] / s.pair_collisions,
                             rebuilds=s.counters()["list_rebuilds"] / s.pair_collisions))
            print(_fmt(rows[-1]), flush=True)
    return rows


def bench_scenes(repeats, total, quick):
    from granular.scenes import make_scene
    N = 4000 if quick else 40000
    cases = [
        ("eos nu=0.85", dict(name="eos", nu=0.85, N=N)),
        ("cooling nu=0.85", dict(name="cooling", nu=0.85, N=N)),
        ("conduction nu=0.87", dict(name="conduction", nu=0.87, N=N)),
        ("leidenfrost Fig. 5 (N=10000, r=0.98815, g=1)",
         dict(name="leidenfrost", N=10000, nu=0.5543 * 0.9068996821171089, r=0.98815, g=1.0, T_wall=230.0,
              aspect=1.5625, tc=1e-5)),
    ]
    rows = []
    for label, kw in cases:
        name = kw.pop("name")
        scene = make_scene(name, **kw)
        s = scene.build()
        s.advance_collisions(10 * s.N)
        best, med = rate_of(s, max(int(total), 2 * s.N), repeats)
        rows.append(dict(what=label, N=s.N, best=best, median=med, bytes_per_particle=s.nbytes() / s.N,
                         stale=s.counters()["stale_events"] / s.pair_collisions,
                         rebuilds=s.counters()["list_rebuilds"] / s.pair_collisions))
        print(_fmt(rows[-1]), flush=True)
    return rows


def startup_seconds():
    """Wall time for a fresh process to import, build a 1000-disk system and run its first collisions."""
    code = ("import time; t=time.time(); import numpy as np; from granular.engine import HardDiskSystem;"
            "from granular.engine.initial import triangular, thermal_velocities;"
            "lat=triangular(1000,0.8); v=thermal_velocities(lat.N,1.0,np.random.default_rng(1));"
            "s=HardDiskSystem(lat.positions,v,lat.Lx,lat.Ly); s.advance_collisions(1000); print(time.time()-t)")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)  # fill the cache
    times = []
    for _ in range(3):
        t0 = time.time()
        subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
        times.append(time.time() - t0)
    return float(np.median(times))


def _fmt(r):
    return (f"{r['what']:<46s} N={r['N']:>7d}  best {r['best'] / 1e6:6.3f} M/s  median {r['median'] / 1e6:6.3f} M/s  "
            f"{r['bytes_per_particle']:6.1f} B/particle  stale/coll {r['stale']:.2f}  rebuild/coll {r['rebuilds']:.3f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="small sizes only (a smoke run)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--collisions", type=float, default=2e6, help="collisions per timed repeat")
    ap.add_argument("--out", default="results/benchmarks/engine_speed.md")
    args = ap.parse_args()
    Ns = [1000, 10000] if args.quick else [1000, 10000, 40000, 160000]
    rows = bench_periodic(Ns, [0.70, 0.80, 0.90], args.repeats, args.collisions)
    rows += bench_scenes(args.repeats, args.collisions, args.quick)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    start = startup_seconds()
    lines = ["| system | N | best M coll/CPU-s | median | bytes/particle | stale events/collision | list rebuilds/collision |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['what']} | {r['N']} | {r['best'] / 1e6:.3f} | {r['median'] / 1e6:.3f} | "
                     f"{r['bytes_per_particle']:.0f} | {r['stale']:.2f} | {r['rebuilds']:.3f} |")
    lines.append("")
    lines.append(f"Peak resident memory of the benchmark process: {peak_mb:.0f} MB. "
                 f"Start-up of a second process to its first collisions (warm numba cache): {start:.2f} s.")
    for (N, nu), target in TARGETS.items():
        got = [r["best"] for r in rows if r["what"] == f"periodic elastic nu={nu:.2f}" and abs(r["N"] - N) < 0.05 * N]
        if got:
            lines.append(f"Target at N={N}, nu={nu}: {target / 1e6:.1f} M/s; measured best {got[0] / 1e6:.2f} M/s "
                         f"({'met' if got[0] >= target else 'missed'}).")
    small = [r["best"] for r in rows if r["what"] == "periodic elastic nu=0.80"]
    if len(small) > 1:
        lines.append(f"Loss from the smallest to the largest N at nu=0.80: {small[0] / small[-1]:.2f}x (target < 2x).")
    text = "\n".join(lines)
    print(text)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as fh:
        fh.write(text + "\n")


if __name__ == "__main__":
    main()
