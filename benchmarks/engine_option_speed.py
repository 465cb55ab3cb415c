#!/usr/bin/env python
"""The speed of an engine option, its values timed from the same states in one process.

    python benchmarks/engine_option_speed.py --option comoving_shells --values 0,1
                                             --scene "leidenfrost fig7" [--size default|paper]
                                             [--states 16] [--span 30]

The engine's one option, ``comoving_shells`` (shells that move along y with the dense regions,
under gravity; on in the Leidenfrost scene), runs the same compiled code whatever its value, so
the values can be compared in one process without the build-order effect that ``engine_ab.py``
has to average out. A state-dependent rate (a Leidenfrost cluster bobs, and the speed with it:
0.45 to 0.70 M coll/CPU-s within one run of the Fig. 7 box) needs more: one base system runs on,
and every ``--gap`` collisions per particle its checkpoint starts one copy per value (alternating
which goes first) with that value, every list and event rebuilt from the checkpoint's list
centres and shells, so that the copies start from the same state, adapted shells included; each
is timed over ``--span``. The ratio to the first value is taken state by state; the table gives
its median, geometric mean and 10-90 % range, with the rebuilds, events and list length per
collision of each value. (The options this script compared before, since removed from the
engine, and what it measured: studies/engine-options.md.)

``--scene`` takes a scene point of ``benchmarks/engine_speed.py`` (with the arguments the
workflow passes at ``--size``); without it, periodic elastic disks at ``--N`` and ``--nu``
(for an option of straight flights).
"""
import argparse
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, HERE)

OPTIONS = dict(comoving_shells=lambda v: bool(int(v)))


def base_system(args):
    """The system whose states are timed (equilibrated as ``engine_speed.py`` does), and its label."""
    from engine_speed import periodic, scene_specs, scene_system

    if args.scene is None:
        s = periodic(int(args.N), args.nu)
        s.advance_collisions(int(args.equilibrate * s.N))
        return s, f"periodic N={s.N} nu={args.nu}"
    config = os.path.join(ROOT, "config", "config.yaml" if args.size == "default" else "paper.yaml")
    spec_args = argparse.Namespace(sizes=args.size, scenes=args.scene.split()[0], equilibrate=args.equilibrate,
                                   repeats=1, collisions=1e6)
    for spec in scene_specs(config, spec_args):
        if spec["label"] == args.scene:
            sc, s = scene_system(spec["scene"], spec["params"])
            s.advance_collisions(int(args.equilibrate * s.N))
            if sc.equilibration_r is not None:
                s.set_restitution(float(sc.p["r"]))
            return s, f"{args.scene} ({args.size} size, N={s.N})"
    raise SystemExit(f"--scene {args.scene!r}: not a scene point of benchmarks/engine_speed.py")


def copy_with(base, option, value):
    """A copy of ``base`` (its checkpoint) with ``option`` set to ``value``, its lists and events
    rebuilt under that value."""
    from granular.engine import HardDiskSystem
    from granular.engine import kernels as K
    from granular.engine.system import FRAME_ROWS

    d = base.state_dict()
    d[option] = np.array(value)
    # comoving shells have rows of cells beyond the walls: empty cells of the copy's grid (filled
    # when its lists are rebuilt below), and without them the frame at rest in the box
    cells = base.ncx * (base.ncy + 2 * FRAME_ROWS * (int(bool(d["comoving_shells"])) - int(base.comoving_shells)))
    d.update(cell_n=np.zeros(cells, np.int32), cell_list=np.zeros((cells, K.CELL_CAPACITY), np.int32),
             cell_smax=np.zeros(cells))
    if not d["comoving_shells"]:
        d.update(frame_d=np.array(0.0), frame_w=np.array(0.0))
    s = HardDiskSystem.from_state_dict(d, base.Lx, base.Ly, base.boundaries, base.g, base.r, base.tc, base.seed)
    s._settle(K.latest_clock(s.tl))
    if s._init_all_events() != 0:
        raise RuntimeError("rebuilding the lists failed")
    if s.comoving_shells:
        s._move_frame(0.0)  # the frame's velocity now, not after its first interval
    return s


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--option", required=True, choices=sorted(OPTIONS))
    ap.add_argument("--values", default="0,1", help="comma-separated; the first is the reference")
    ap.add_argument("--scene", default=None, help='a scene point, e.g. "leidenfrost fig7" or "conduction nu=0.870"')
    ap.add_argument("--size", default="default", choices=("default", "paper"))
    ap.add_argument("--N", type=float, default=1e4)
    ap.add_argument("--nu", type=float, default=0.80)
    ap.add_argument("--equilibrate", type=float, default=300.0, help="collisions per particle before the first state")
    ap.add_argument("--states", type=int, default=16)
    ap.add_argument("--gap", type=float, default=40.0, help="collisions per particle of the base run between states")
    ap.add_argument("--span", type=float, default=30.0, help="timed collisions per particle from each state")
    args = ap.parse_args()
    cast = OPTIONS[args.option]
    values = [cast(v) for v in args.values.split(",")]
    base, label = base_system(args)
    rows = {k: [] for k in range(len(values))}
    for n in range(args.states):
        base.advance_collisions(int(args.gap * base.N))
        order = list(range(len(values)))[::(-1 if n % 2 else 1)]
        for k in order:
            s = copy_with(base, args.option, values[k])
            k0, c0, t0 = s.counters(), s.pair_collisions, time.process_time()
            s.advance_collisions(int(args.span * s.N))
            dt, k1, c = time.process_time() - t0, s.counters(), s.pair_collisions - c0
            rows[k].append((c / dt / 1e6, (k1["list_rebuilds"] - k0["list_rebuilds"]) / c,
                            (k1["events"] - k0["events"]) / c, float(np.mean(s.nl_n))))
    print(f"{label}: --option {args.option}, {args.states} states, {args.span:g} collisions per particle timed from each\n")
    print("| value | M coll/CPU-s (median) | ratio to the first (median) | geometric mean | 10-90 % | rebuilds/coll | events/coll | list length |")
    print("|---|---|---|---|---|---|---|---|")
    ref = np.array([r[0] for r in rows[0]])
    for k, v in enumerate(values):
        a = np.array(rows[k])
        q = a[:, 0] / ref
        print(f"| {v} | {np.median(a[:, 0]):.3f} | {np.median(q):.3f} | {np.exp(np.mean(np.log(q))):.3f} | "
              f"{np.percentile(q, 10):.2f}-{np.percentile(q, 90):.2f} | {a[:, 1].mean():.3f} | {a[:, 2].mean():.3f} | "
              f"{a[:, 3].mean():.2f} |", flush=True)


if __name__ == "__main__":
    main()
