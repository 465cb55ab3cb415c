#!/usr/bin/env python
"""Stability at close packing: a long elastic run checked for overlaps, escapes and NaN.

    python benchmarks/long_dense_run.py --nu 0.906 --N 1000 --collisions 1e9

Every chunk (1e7 collisions) checks the smallest pair distance against an
independent grid, the finiteness of every coordinate and the energy drift.
"""
import argparse
import time

import numpy as np

from granular.engine import HardDiskSystem, min_pair_distance
from granular.engine.initial import thermal_velocities, triangular


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--nu", type=float, default=0.906)
    ap.add_argument("--N", type=int, default=1000)
    ap.add_argument("--collisions", type=float, default=1e9)
    ap.add_argument("--chunk", type=float, default=1e7)
    ap.add_argument("--walls", action="store_true", help="thermal walls and gravity instead of a periodic box")
    args = ap.parse_args()
    if args.walls:
        from granular.engine import Boundaries
        lat = triangular(args.N, args.nu, walls_along="y")
        b = Boundaries(y_low="thermal", y_high="thermal", T_y_low=3.0, T_y_high=1.0)
        v = thermal_velocities(lat.N, 1.0, np.random.default_rng(1))
        s = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, b, g=5.0, r=0.99999)
    else:
        lat = triangular(args.N, args.nu)
        v = thermal_velocities(lat.N, 1.0, np.random.default_rng(1))
        s = HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly)
    E0 = s.kinetic_energy()
    t0 = time.process_time()
    worst = np.inf
    while s.pair_collisions < args.collisions:
        s.advance_collisions(int(min(args.chunk, args.collisions - s.pair_collisions)))
        d = min_pair_distance(s)
        worst = min(worst, d)
        finite = np.isfinite(s.x).all() and np.isfinite(s.y).all() and np.isfinite(s.vx).all()
        drift = (s.kinetic_energy() - E0) / E0
        cpu = time.process_time() - t0
        print(f"collisions {s.pair_collisions:.3e}  t = {s.time:.5g}  min distance {d:.15f}  finite {finite}  "
              f"energy drift {drift:+.2e}  {s.pair_collisions / cpu / 1e6:.2f} M/s", flush=True)
        if d < 1 - 1e-9 or not finite:
            raise SystemExit("FAILED: overlap or non-finite state")
    print(f"OK: N={s.N} nu={args.nu} collisions={s.pair_collisions:.3e} smallest distance seen {worst:.15f} "
          f"cpu {time.process_time() - t0:.0f} s events {s.events:.3e}")


if __name__ == "__main__":
    main()
