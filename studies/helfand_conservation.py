"""Conservation and overlap check of the helfand scene's system: energy, momentum, smallest pair distance.

Builds the scene's state (strain-free lattice filling the periodic box, thermal velocities with
zero total momentum, elastic disks, moments on) and advances it, printing at every snapshot the
relative energy change, the total momentum, the smallest centre distance over all pairs (a fresh
cell grid, independent of the engine's neighbour lists) and the Helfand moment. The same script runs
with any engine version that has this API (point PYTHONPATH at that version's scripts/):

    PYTHONPATH=$PWD/scripts nice -n 19 python studies/helfand_conservation.py --N 4000 --nu 0.80 \
        --collisions 2000 --snapshots 10

Exits with status 1 if the energy drifts by more than 1e-9 relative, |P| exceeds 1e-9 N or two
disks overlap by more than 1e-9 d at any snapshot.
"""
import argparse
import time

import numpy as np

from granular.engine import Boundaries, HardDiskSystem, min_pair_distance
from granular.engine.initial import thermal_velocities, triangular


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=4000)
    ap.add_argument("--nu", type=float, default=0.80)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--collisions", type=float, default=2000.0, help="collisions per particle in all")
    ap.add_argument("--snapshots", type=int, default=10)
    args = ap.parse_args(argv)
    if args.snapshots < 1 or args.collisions <= 0:
        raise SystemExit("--snapshots and --collisions must be positive")
    lat = triangular(args.N, args.nu)
    v = thermal_velocities(lat.N, 1.0, np.random.default_rng(args.seed))
    s = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, Boundaries(), r=1.0, seed=args.seed, moments=True)
    E0 = s.kinetic_energy()
    per = int(args.collisions * s.N / args.snapshots)
    print(f"N = {s.N}, nu = {args.nu}, box {s.Lx:.4f} x {s.Ly:.4f}, {args.snapshots} snapshots every "
          f"{per / s.N:g} collisions per particle")
    print("collisions/N   time        dE/E0        |P|          min distance - 1   G_x          G_y")
    worst = dict(dE=0.0, P=0.0, overlap=0.0)
    t0 = time.process_time()
    for _ in range(args.snapshots):
        s.advance_collisions(per)
        dE = s.kinetic_energy() / E0 - 1.0
        P = float(np.hypot(s.vx.sum(), s.vy.sum()))
        dmin = min_pair_distance(s)
        gx, gy = s.helfand_moment()
        worst["dE"] = max(worst["dE"], abs(dE))
        worst["P"] = max(worst["P"], P)
        worst["overlap"] = max(worst["overlap"], 1.0 - dmin)
        print(f"{s.pair_collisions / s.N:12.1f} {s.time:10.3f} {dE:+.3e} {P:.3e} {dmin - 1:+.3e} "
              f"{gx:+.5e} {gy:+.5e}")
    cpu = time.process_time() - t0
    print(f"largest |dE/E0| {worst['dE']:.2e}, |P| {worst['P']:.2e}, overlap {worst['overlap']:.2e}; "
          f"{s.pair_collisions:.3g} collisions, {cpu:.1f} CPU s")
    ok = worst["dE"] < 1e-9 and worst["P"] < 1e-9 * s.N and worst["overlap"] < 1e-9
    raise SystemExit(0 if ok else 1)


if __name__ == "__main__":
    main()
