#!/usr/bin/env python
"""Two engine checkouts in one process, timed chunk by chunk in turn (periodic elastic disks).

    python studies/engine_ab.py BEFORE/scripts AFTER/scripts --N 1.6e5 --nu 0.80 [--rounds 8]
           [--chunk 2] [--equilibrate 30] [--seed 1] [--pairs K]

Each checkout's ``granular`` package is copied under a private name (so both can be imported at
once), both build the same lattice start with the same velocities, run ``--equilibrate``
collisions per particle, then alternate timed chunks of ``--chunk`` collisions per particle (the
order flips every round). Both systems see the same machine load at nearly the same moment, so
the ratio survives a shared, noisy machine far better than rates from separate processes; the
absolute rates do not. Prints one JSON line: both rates (median chunk, M collisions per
CPU-second) and the ratio AFTER/BEFORE (median, min and max over the rounds).

One process is not enough: the same engine against itself gave 0.88 and 0.91 in two processes
(N = 10^4, quiet machine). Each process carries an offset of its own, of up to ~10 % (where the
compiled code and the arrays happen to land), larger than many changes. ``--pairs K`` therefore
runs 2K fresh processes, K with BEFORE built first and K with AFTER built first, and prints each
one's AFTER/BEFORE ratio and their median; read a change from that median and the spread.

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
    ap.add_argument("--pairs", type=int, default=0,
                    help="run K fresh processes in each construction order and print the median ratio")
    a = ap.parse_args(argv)
    if a.rounds < 1 or a.chunk <= 0 or a.equilibrate < 0 or a.pairs < 0:
        ap.error("--rounds >= 1, --chunk > 0, --equilibrate >= 0 and --pairs >= 0 are needed")
    if a.pairs:
        return run_pairs(a)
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


def run_pairs(a):
    """2K fresh processes alternating which checkout is built first; the median AFTER/BEFORE."""
    import subprocess

    common = ["--N", str(a.N), "--nu", str(a.nu), "--rounds", str(a.rounds), "--chunk", str(a.chunk),
              "--equilibrate", str(a.equilibrate), "--seed", str(a.seed)]
    ratios = []
    for k in range(a.pairs):
        for first, second, flip in ((a.before, a.after, False), (a.after, a.before, True)):
            out = subprocess.run([sys.executable, os.path.abspath(__file__), first, second] + common,
                                 check=True, capture_output=True, text=True).stdout
            d = json.loads(out.strip().splitlines()[-1])
            ratio = 1.0 / d["ratio_median"] if flip else d["ratio_median"]
            rates = (d["rate_after"], d["rate_before"]) if flip else (d["rate_before"], d["rate_after"])
            ratios.append(ratio)
            print(f"process {len(ratios)} ({'AFTER' if flip else 'BEFORE'} built first): AFTER/BEFORE {ratio:.3f} "
                  f"(BEFORE {rates[0]:.3f}, AFTER {rates[1]:.3f} M/s; load {d['load']:.2f})", flush=True)
    r = np.array(ratios)
    print(json.dumps(dict(N=int(a.N), nu=a.nu, processes=len(r), ratio_median=float(np.median(r)),
                          ratio_min=float(r.min()), ratio_max=float(r.max()))))


if __name__ == "__main__":
    main()
