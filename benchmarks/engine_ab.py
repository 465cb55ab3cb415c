#!/usr/bin/env python
"""Two engine checkouts in one process, timed chunk by chunk in turn (periodic elastic disks).

    python benchmarks/engine_ab.py BEFORE/scripts AFTER/scripts --N 1.6e5 --nu 0.80 [--rounds 8]
           [--chunk 2] [--equilibrate 30] [--seed 1]

Each checkout's ``granular`` package is copied under a private name (so both can be imported at
once), both build the same lattice start with the same velocities, run ``--equilibrate``
collisions per particle, then alternate timed chunks of ``--chunk`` collisions per particle (the
order flips every round). Both systems see the same machine load at nearly the same moment, so
the ratio survives a shared, noisy machine far better than rates from separate processes; the
absolute rates do not. Prints one JSON line: both rates (median chunk, M collisions per
CPU-second) and the ratio AFTER/BEFORE (median, min and max over the rounds).

Two large systems in one process share the cache, so at N where the working set outgrows it the
ratio is the one of two runs side by side, not of one run alone. Needs only the engine's public
interface (``HardDiskSystem``, ``initial.triangular``, ``initial.thermal_velocities``).
"""
import argparse
import importlib
import json
import os
import shutil
import sys
import tempfile
import time

import numpy as np


def load_engine(scripts, tag, workdir):
    """The ``granular`` package of a checkout's ``scripts`` folder, imported as ``tag``."""
    dst = os.path.join(workdir, tag)
    shutil.copytree(os.path.join(scripts, "granular"), os.path.join(dst, tag),
                    ignore=shutil.ignore_patterns("__pycache__"))
    sys.path.insert(0, dst)
    return importlib.import_module(f"{tag}.engine"), importlib.import_module(f"{tag}.engine.initial")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("before", help="the first checkout's scripts folder")
    ap.add_argument("after", help="the second checkout's scripts folder")
    ap.add_argument("--N", type=float, default=1e4)
    ap.add_argument("--nu", type=float, default=0.80)
    ap.add_argument("--rounds", type=int, default=8)
    ap.add_argument("--chunk", type=float, default=2.0, help="collisions per particle per timed chunk")
    ap.add_argument("--equilibrate", type=float, default=30.0, help="collisions per particle before timing")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args(argv)
    if a.rounds < 1 or a.chunk <= 0 or a.equilibrate < 0:
        ap.error("--rounds >= 1, --chunk > 0 and --equilibrate >= 0 are needed")
    with tempfile.TemporaryDirectory(prefix="engine_ab_") as work:
        systems = []
        for tag, scripts in (("engine_before", a.before), ("engine_after", a.after)):
            engine, initial = load_engine(scripts, tag, work)
            lat = initial.triangular(int(a.N), a.nu)
            v = initial.thermal_velocities(lat.N, 1.0, np.random.default_rng(a.seed))
            s = engine.HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, seed=a.seed)
            s.advance_collisions(int(a.equilibrate * s.N))  # also compiles (or loads) the kernels
            systems.append(s)
        chunk = int(a.chunk * systems[0].N)
        cpu = [[], []]
        for r in range(a.rounds):
            for k in ((0, 1) if r % 2 == 0 else (1, 0)):
                t0 = time.process_time()
                systems[k].advance_collisions(chunk)
                cpu[k].append(time.process_time() - t0)
    cpu = np.array(cpu)
    ratio = cpu[0] / cpu[1]
    print(json.dumps(dict(N=systems[0].N, nu=a.nu, rounds=a.rounds, chunk_collisions=chunk,
                          rate_before=chunk / np.median(cpu[0]) / 1e6, rate_after=chunk / np.median(cpu[1]) / 1e6,
                          ratio_median=float(np.median(ratio)), ratio_min=float(ratio.min()),
                          ratio_max=float(ratio.max()), load=os.getloadavg()[0])))


if __name__ == "__main__":
    main()
