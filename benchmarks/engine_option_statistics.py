#!/usr/bin/env python
"""An engine option that changes the event order, not the statistics: the check.

    python benchmarks/engine_option_statistics.py [--option comoving_shells] [--values 0,1]
                                                  [--seeds 1,2] [--cases column,leidenfrost]
                                                  [--out results/benchmarks/engine_option_statistics.md]
    python benchmarks/engine_option_statistics.py --engines BEFORE/scripts,AFTER/scripts
                                                  [--cases periodic70,periodic80,leidenfrost] ...

``--option`` is a ``HardDiskSystem`` keyword that decides the order in which events are found
but not the dynamics: ``comoving_shells`` (values 0/1: shells that move along y with the dense
regions leave them at other times; under gravity only). With another event order the trajectory
leaves the one without it (round-off, then chaos), so the check is statistical. (The options
this script checked before, since removed from the engine, and what it found:
studies/engine-options.md.) Two cases, each with every value and every seed (same seed: same
start):

* a gas column: thermal floor T_w = 1, elastic lid, gravity g = 0.05, mean area fraction 0.49
  (height twice the width; it starts packed at the floor, so it is equilibrated longer): the lid
  pressure (impulse per unit time and length), the collision rate, T (1 in equilibrium: a check
  that the column has relaxed) and the centre of mass height;
* the Leidenfrost Fig. 7 box at the default config's size, from the scene's start: the same
  quantities.

* periodic elastic disks at nu = 0.70 and 0.80 (``periodic70``, ``periodic80``; N = ``--periodic-N``
  from a triangular lattice): Z from the collision rate (for elastic hard disks in equilibrium
  Z = 1 + sqrt(pi) omega / (4 sqrt(T)) exactly, omega the collisions per particle per unit time,
  since both are set by the contact value of g(r)), the rate and T.

``--engines A,B`` compares two engines instead of two option values: the ``scripts`` folders of two
checkouts (before and after a change to the event loop). Each run is then a fresh process whose
``granular`` package is that checkout's; the starts are built here, by this checkout, and handed to
both, so that the two engines run from the same state with the same seed.

Each quantity is the mean over ``--blocks`` blocks (each the average of its samples) with the
block standard error; the table gives each run and, per case, the difference of the two
values' seed-means in units of its combined error, from the block errors and from the
seeds' scatter (slow fluctuations that one run's blocks miss show up only in the latter).
Every run lists its collisions, list rebuilds, renumberings and CPU time.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from granular.engine import Boundaries, HardDiskSystem
from granular.engine import kernels as K
from granular.engine.initial import fill_box, thermal_velocities

G_COLUMN = 0.05
#: the options this check compares, and how a value given on the command line is read
OPTIONS = dict(comoving_shells=lambda v: bool(int(v)))
WALL_Y_HIGH = 3  # wall index of the lid (x_low, x_high, y_low, y_high)


def leidenfrost_case(N, seed, options):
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


def column_case(N, seed, options):
    Lx = np.sqrt(N / 1.25)  # height twice the width: mean area fraction pi/4 / 1.6 = 0.49
    Ly = 2.0 * Lx
    pos = fill_box(N, Lx, Ly, walls_y=True)
    v = thermal_velocities(N, 1.0, np.random.default_rng(seed))
    b = Boundaries(y_low="thermal", y_high="elastic", T_y_low=1.0)
    return HardDiskSystem(pos, v, Lx, Ly, b, g=G_COLUMN, seed=seed, **options)


def periodic_case(nu):
    """Periodic elastic disks at area fraction nu from a triangular lattice (N: about that many)."""
    from granular.engine.initial import triangular

    def make(N, seed, options):
        lat = triangular(N, nu)
        v = thermal_velocities(lat.N, 1.0, np.random.default_rng(seed))
        return HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, seed=seed, **options)
    return make


#: what each case measures (``measure``'s columns); the periodic cases have no lid, and there the
#: first column is Z from the collision rate
QUANTITIES = dict(column=("lid pressure", "coll/particle/time", "T", "<y>"),
                  leidenfrost=("lid pressure", "coll/particle/time", "T", "<y>"),
                  periodic70=("Z (collision rate)", "coll/particle/time", "T"),
                  periodic80=("Z (collision rate)", "coll/particle/time", "T"))


def start_of(system):
    """What a fresh process needs to build the same system with another engine."""
    b = system.boundaries
    return dict(positions=system.positions_now.tolist(), velocities=system.velocities_now.tolist(),
                Lx=system.Lx, Ly=system.Ly, g=system.g, r=system.r, tc=system.tc, seed=system.seed,
                boundaries={f: getattr(b, f) for f in ("x_low", "x_high", "y_low", "y_high", "T_x_low",
                                                        "T_x_high", "T_y_low", "T_y_high", "resample_tangential")})


def system_from(start):
    return HardDiskSystem(np.array(start["positions"]), np.array(start["velocities"]), start["Lx"], start["Ly"],
                          Boundaries(**start["boundaries"]), g=start["g"], r=start["r"], tc=start["tc"],
                          seed=start["seed"])


def measure_in(scripts, start, case, equilibrate, blocks, samples, per_sample):
    """``measure`` in a fresh process whose engine is the checkout ``scripts``."""
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(dict(start=start, case=case, equilibrate=equilibrate, blocks=blocks, samples=samples,
                       per_sample=per_sample), f)
    try:
        out = subprocess.run([sys.executable, os.path.abspath(__file__), "--run-case", f.name], check=True,
                             capture_output=True, text=True, env=dict(os.environ, PYTHONPATH=scripts)).stdout
    finally:
        os.unlink(f.name)
    r = json.loads(out.strip().splitlines()[-1])
    return np.array(r["mean"]), np.array(r["err"]), r["info"]


def measure(s, equilibrate, blocks, samples, per_sample, case="column"):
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
            i0 = s.wall_impulse(WALL_Y_HIGH)
            s.advance_by(dt)
            renumbered += int(s.ctr[K.C_LAST_REORDER]) != last
            span = s.time - t0
            T = s.temperature()
            rate = (s.pair_collisions - c0) / (s.N * span)
            p_lid = (s.wall_impulse(WALL_Y_HIGH) - i0) / (s.Lx * span)
            if case.startswith("periodic"):
                vals.append((1.0 + np.sqrt(np.pi) * rate / (4.0 * np.sqrt(T)), rate, T))
            else:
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
    ap.add_argument("--column-N", dest="column_N", type=int, default=1000, help="disks in the gas column")
    ap.add_argument("--column-equilibrate", dest="column_equilibrate", type=float, default=4000.0,
                    help="pair collisions per particle before the column is measured (it starts packed at the floor)")
    ap.add_argument("--seeds", default="1,2")
    ap.add_argument("--option", default="comoving_shells", choices=sorted(OPTIONS), help="the engine option compared")
    ap.add_argument("--values", default="0,1", help="its values (comoving_shells: 0 or 1)")
    ap.add_argument("--blocks", type=int, default=20)
    ap.add_argument("--samples", type=int, default=10, help="samples per block")
    ap.add_argument("--per-sample", type=float, default=10.0, help="pair collisions per particle between samples")
    ap.add_argument("--cases", default="column,leidenfrost",
                    help="column, leidenfrost (the Fig. 7 box), periodic70, periodic80")
    ap.add_argument("--engines", help="two checkouts' scripts folders (comma-separated): their engines compared")
    ap.add_argument("--periodic-N", dest="periodic_N", type=int, default=2000)
    ap.add_argument("--periodic-equilibrate", dest="periodic_equilibrate", type=float, default=200.0)
    ap.add_argument("--run-case", dest="run_case", help=argparse.SUPPRESS)
    ap.add_argument("--leidenfrost-equilibrate", dest="leidenfrost_equilibrate", type=float, default=500.0)
    ap.add_argument("--out", default="results/benchmarks/engine_option_statistics.md")
    args = ap.parse_args()
    if args.run_case:  # a worker: one run on the engine PYTHONPATH points at
        spec = json.load(open(args.run_case))
        mean, err, info = measure(system_from(spec["start"]), spec["equilibrate"], spec["blocks"], spec["samples"],
                                  spec["per_sample"], spec["case"])
        info = {k: float(v) for k, v in info.items()}
        print(json.dumps(dict(mean=mean.tolist(), err=err.tolist(), info=info)))
        return
    seeds = [int(v) for v in args.seeds.split(",")]
    if args.engines:
        engines = args.engines.split(",")
        if len(engines) != 2:
            raise SystemExit(f"--engines {args.engines}: give two scripts folders, comma-separated")
        values, label = [0.0, 1.0], "engine"
    else:
        cast = OPTIONS[args.option]
        values, label = [float(v) for v in args.values.split(",")], args.option
    equil = dict(column=args.column_equilibrate, leidenfrost=args.leidenfrost_equilibrate,
                 periodic70=args.periodic_equilibrate, periodic80=args.periodic_equilibrate)
    sizes = dict(column=args.column_N, leidenfrost=None, periodic70=args.periodic_N, periodic80=args.periodic_N)
    lines = []
    if args.engines:
        lines += [f"Engines: 0 = {engines[0]}, 1 = {engines[1]}.", ""]
    for case in args.cases.split(","):
        make = dict(column=column_case, leidenfrost=leidenfrost_case, periodic70=periodic_case(0.70),
                    periodic80=periodic_case(0.80))[case]
        names = QUANTITIES[case]
        head = (f"| case | {label} | seed | " + " | ".join(names)
                + " | collisions | list rebuilds | renumberings | CPU s |")
        lines += [head, "|" + "---|" * (len(names) + 7)]
        by_value = {}
        for k, value in enumerate(values):
            for seed in seeds:
                if args.engines:
                    start = start_of(make(sizes[case], seed, {}))
                    mean, err, info = measure_in(engines[k], start, case, equil[case], args.blocks, args.samples,
                                                 args.per_sample)
                else:
                    system = make(sizes[case], seed, {args.option: cast(value)})
                    mean, err, info = measure(system, equil[case], args.blocks, args.samples, args.per_sample, case)
                by_value.setdefault(value, []).append((mean, err))
                cells = " | ".join(f"{m:.4f} +- {e:.4f}" for m, e in zip(mean, err))
                lines.append(f"| {case} | {value:g} | {seed} | {cells} | {info['collisions']:.3g} | "
                             f"{info['rebuilds']:.3g} | {info['renumberings']:.0f} | {info['cpu']:.0f} |")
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
    lines.append(f"N = {args.column_N} (column, after {args.column_equilibrate:g} collisions per particle), the "
                 f"Leidenfrost box after {args.leidenfrost_equilibrate:g}, periodic N = {args.periodic_N} after "
                 f"{args.periodic_equilibrate:g}; {args.blocks} blocks of {args.samples} "
                 f"samples, {args.per_sample:g} pair collisions per particle apart; load average "
                 f"{' '.join(f'{v:.1f}' for v in os.getloadavg())}.")
    text = "\n".join(lines)
    print(text)
    write_text_atomic(args.out, text + "\n")


if __name__ == "__main__":
    main()
