#!/usr/bin/env python
"""An engine option that changes the event order, not the statistics: the check.

    python benchmarks/engine_option_statistics.py [--option sort_every] [--values 0,200]
                                                  [--seeds 1,2] [--N 2000] [--nu 0.80]
                                                  [--out results/benchmarks/engine_option_statistics.md]

``--option`` is a ``HardDiskSystem`` keyword that decides the order in which events are found
but not the dynamics: ``sort_every`` (a renumbering rebuilds every neighbour list and event
from scratch) or ``history_shell`` (values 0/1: shells widened by the rebuild history change
when lists are rebuilt) or ``round_shell`` (0/1: square or round shells in straight flight; the
gas column, under gravity, has square shells either way, so its runs must agree bit for bit) or
``exact_square_lists`` (0/1: square shells list the pairs within the circumscribed circle or
exactly those whose shells can meet; the same events, but a pair time computed anew at a
rebuild can differ in the last bit, so trajectories part by round-off: the gas column is the case
to look at, the periodic one has round shells and must agree bit for bit).
With another event order the trajectory leaves the one without it (round-off, then chaos), so
the check is statistical. Two cases, each with every value and
every seed (same seed: same start):

* periodic elastic disks at ``--nu`` (default 0.80): the virial compressibility factor
  Z = 1 + (W_xx + W_yy) / (2 N T t), the pair collision rate per particle and T;
* a gas column: thermal floor T_w = 1, elastic lid, gravity g = 0.05, mean area fraction 0.49
  (height twice the width; it starts packed at the floor, so it is equilibrated longer): the lid
  pressure (impulse per unit time and length), the collision rate, T (1 in equilibrium: a check
  that the column has relaxed) and the centre of mass height.

Each quantity is the mean over ``--blocks`` blocks (each the average of its samples) with the
block standard error; the table gives each run and, per case, the difference of the two
values' seed-means in units of its combined error, from the block errors and from the
seeds' scatter (slow fluctuations that one run's blocks miss show up only in the latter).
Every run lists its collisions, list rebuilds, renumberings and CPU time.
"""
import argparse
import os
import time

import numpy as np

from granular.engine import Boundaries, HardDiskSystem
from granular.engine import kernels as K
from granular.engine.initial import fill_box, thermal_velocities, triangular

G_COLUMN = 0.05
#: the options this check compares, and how a value given on the command line is read
OPTIONS = dict(sort_every=float, history_shell=lambda v: bool(int(v)), round_shell=lambda v: bool(int(v)),
               exact_square_lists=lambda v: bool(int(v)), comoving_shells=lambda v: bool(int(v)))
WALL_Y_HIGH = 3  # wall index of the lid (x_low, x_high, y_low, y_high)


def periodic_case(N, seed, options, nu=0.80):
    lat = triangular(N, nu)
    v = thermal_velocities(lat.N, 1.0, np.random.default_rng(seed))
    return HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, seed=seed, moments=True, **options)


def leidenfrost_case(N, seed, options, nu=None):
    """The Leidenfrost Fig. 7 box at the default config's size (N is the config's), its cluster
    bobbing; the system rebuilt from the scene's start with the engine options."""
    import sys

    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from engine_speed import ROOT, scene_specs, scene_system

    spec_args = argparse.Namespace(sizes="default", scenes="leidenfrost", equilibrate=0.0, repeats=1, collisions=1e6)
    spec = [x for x in scene_specs(os.path.join(ROOT, "config", "config.yaml"), spec_args)
            if x["label"] == "leidenfrost fig7"][0]
    sc, s0 = scene_system("leidenfrost", dict(spec["params"], seed=seed))
    return HardDiskSystem(s0.positions_now.copy(), s0.velocities_now.copy(), s0.Lx, s0.Ly, s0.boundaries,
                          g=s0.g, r=float(sc.p["r"]), tc=s0.tc, seed=seed, **options)


def column_case(N, seed, options, nu=None):
    Lx = np.sqrt(N / 1.25)  # height twice the width: mean area fraction pi/4 / 1.6 = 0.49
    Ly = 2.0 * Lx
    pos = fill_box(N, Lx, Ly, walls_y=True)
    v = thermal_velocities(N, 1.0, np.random.default_rng(seed))
    b = Boundaries(y_low="thermal", y_high="elastic", T_y_low=1.0)
    return HardDiskSystem(pos, v, Lx, Ly, b, g=G_COLUMN, seed=seed, **options)


def measure(s, case, equilibrate, blocks, samples, per_sample):
    """Blocks of ``samples`` samples, ``per_sample`` pair collisions per particle apart (a time
    step fixed from the equilibration's rate, so that every run samples at the same times)."""
    cpu0 = time.process_time()
    s.advance_collisions(int(equilibrate * s.N))
    dt = per_sample * s.N / (s.pair_collisions / s.time)
    rows, renumbered = [], 0
    for _ in range(blocks):
        vals = []
        for _ in range(samples):
            t0, c0, last = s.time, s.pair_collisions, int(s.ctr[K.C_LAST_REORDER])
            w0 = s.virial() if case == "periodic" else None
            i0 = s.wall_impulse(WALL_Y_HIGH)
            s.advance_by(dt)
            renumbered += int(s.ctr[K.C_LAST_REORDER]) != last
            span = s.time - t0
            T = s.temperature()
            rate = (s.pair_collisions - c0) / (s.N * span)
            if case == "periodic":
                w1 = s.virial()
                Z = 1.0 + (w1[0] - w0[0] + w1[1] - w0[1]) / (2.0 * s.N * T * span)
                vals.append((Z, rate, T))
            else:
                p_lid = (s.wall_impulse(WALL_Y_HIGH) - i0) / (s.Lx * span)
                vals.append((p_lid, rate, T, float(s.y.mean())))
        rows.append(np.mean(vals, axis=0))
    rows = np.array(rows)
    mean = rows.mean(axis=0)
    err = rows.std(axis=0, ddof=1) / np.sqrt(blocks)
    return mean, err, dict(collisions=s.pair_collisions, rebuilds=s.counters()["list_rebuilds"],
                           renumberings=renumbered, cpu=time.process_time() - cpu0)


def main():
    from granular.io import write_text_atomic

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--N", type=int, default=2000, help="disks in the periodic case")
    ap.add_argument("--column-N", dest="column_N", type=int, default=1000, help="disks in the gas column")
    ap.add_argument("--column-equilibrate", dest="column_equilibrate", type=float, default=4000.0,
                    help="pair collisions per particle before the column is measured (it starts packed at the floor)")
    ap.add_argument("--nu", type=float, default=0.80, help="area fraction of the periodic case")
    ap.add_argument("--periodic-equilibrate", dest="periodic_equilibrate", type=float, default=200.0,
                    help="pair collisions per particle before the periodic case is measured (it starts as a lattice)")
    ap.add_argument("--seeds", default="1,2")
    ap.add_argument("--option", default="sort_every", choices=sorted(OPTIONS), help="the engine option compared")
    ap.add_argument("--values", "--sort", dest="values", default="0,200",
                    help="its values (sort_every: collisions per particle, 0 = never; history_shell, round_shell, exact_square_lists: 0 or 1)")
    ap.add_argument("--blocks", type=int, default=20)
    ap.add_argument("--samples", type=int, default=10, help="samples per block")
    ap.add_argument("--per-sample", type=float, default=10.0, help="pair collisions per particle between samples")
    ap.add_argument("--cases", default="periodic,column", help="periodic, column, leidenfrost (the Fig. 7 box)")
    ap.add_argument("--leidenfrost-equilibrate", dest="leidenfrost_equilibrate", type=float, default=500.0)
    ap.add_argument("--out", default="results/benchmarks/engine_option_statistics.md")
    args = ap.parse_args()
    seeds = [int(v) for v in args.seeds.split(",")]
    cast = OPTIONS[args.option]
    values = [float(v) for v in args.values.split(",")]
    names = dict(periodic=("Z", "coll/particle/time", "T"), column=("lid pressure", "coll/particle/time", "T", "<y>"))
    names["leidenfrost"] = names["column"]
    equil = dict(periodic=args.periodic_equilibrate, column=args.column_equilibrate,
                 leidenfrost=args.leidenfrost_equilibrate)
    sizes = dict(periodic=args.N, column=args.column_N, leidenfrost=None)
    lines = []
    for case in args.cases.split(","):
        make = dict(periodic=periodic_case, column=column_case, leidenfrost=leidenfrost_case)[case]
        head = (f"| case | {args.option} | seed | " + " | ".join(names[case])
                + " | collisions | list rebuilds | renumberings | CPU s |")
        lines += [head, "|" + "---|" * (len(names[case]) + 7)]
        by_value = {}
        for value in values:
            for seed in seeds:
                system = make(sizes[case], seed, {args.option: cast(value)}, nu=args.nu)
                mean, err, info = measure(system, case, equil[case], args.blocks, args.samples, args.per_sample)
                by_value.setdefault(value, []).append((mean, err))
                cells = " | ".join(f"{m:.4f} +- {e:.4f}" for m, e in zip(mean, err))
                lines.append(f"| {case} | {value:g} | {seed} | {cells} | {info['collisions']:.3g} | "
                             f"{info['rebuilds']:.3g} | {info['renumberings']} | {info['cpu']:.0f} |")
                print(lines[-1], flush=True)
        # difference of the seed-means of the first two options, in units of its combined error:
        # from the block errors, and from the scatter of the seeds (which also holds the slow
        # fluctuations that blocks of one run miss; it needs two seeds or more)
        if len(values) >= 2:
            a, b = (np.array(by_value[value]) for value in values[:2])  # (seed, mean/err, quantity)
            ma, mb = a[:, 0].mean(axis=0), b[:, 0].mean(axis=0)
            ea = np.sqrt((a[:, 1] ** 2).sum(axis=0)) / len(seeds)
            eb = np.sqrt((b[:, 1] ** 2).sum(axis=0)) / len(seeds)
            z = (mb - ma) / np.sqrt(ea ** 2 + eb ** 2)
            cells = " | ".join(f"{v:+.2f}" for v in z)
            lines.append(f"| {case} | {values[1]:g} - {values[0]:g} (block errors) | all | {cells} | | | | |")
            if len(seeds) >= 2:
                sa = a[:, 0].std(axis=0, ddof=1) / np.sqrt(len(seeds))
                sb = b[:, 0].std(axis=0, ddof=1) / np.sqrt(len(seeds))
                with np.errstate(invalid="ignore", divide="ignore"):
                    zs = (mb - ma) / np.sqrt(sa ** 2 + sb ** 2)
                cells = " | ".join(f"{v:+.2f}" for v in zs)
                lines.append(f"| {case} | {values[1]:g} - {values[0]:g} (seed scatter) | all | {cells} | | | | |")
            print("\n".join(lines[-2:]), flush=True)
        lines.append("")
    lines.append(f"N = {args.N} (periodic, nu = {args.nu:g}, after {args.periodic_equilibrate:g} collisions per "
                 f"particle), {args.column_N} (column, after {args.column_equilibrate:g} collisions "
                 f"per particle); {args.blocks} blocks of {args.samples} samples, {args.per_sample:g} pair collisions "
                 f"per particle apart; load average {' '.join(f'{v:.1f}' for v in os.getloadavg())}.")
    text = "\n".join(lines)
    print(text)
    write_text_atomic(args.out, text + "\n")


if __name__ == "__main__":
    main()
