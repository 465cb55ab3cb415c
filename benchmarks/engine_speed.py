#!/usr/bin/env python
"""Engine speed: collisions per CPU-second of the periodic benchmark and of every scene.

    python benchmarks/engine_speed.py [--quick] [--repeats 3] [--before PATH/scripts]
                                      [--baseline PATH/scripts] [--nus 0.70,0.80,0.90] [--Ns 1000,...]
                                      [--out results/benchmarks/engine_speed.md]

* Periodic elastic disks at nu in {0.70, 0.80, 0.90} and N in {1e3, 1e4, 4e4, 1.6e5}
  (the loss from the smallest to the largest N, and against nu = 0.80).
* Each scene at the representative point of the workflow (``error_vs_time.points``),
  at the default config's size and at the paper config's size, with the arguments the
  workflow gives it; beside it, in the same process and alternating with it, a periodic
  elastic system of the same N and mean area fraction: the ratio is the figure of merit.
  The scene's event profile (events, stale events, list rebuilds, wall events per collision)
  and the share of CPU spent outside the event loop by a run's sampling are printed too.
  The Helfand runs are timed at the same point (or their sweep's middle area fraction), and
  each Leidenfrost sweep (F, R) at its first, middle and last value.
* Two processes of each default-size scene side by side (the workflow runs two).
* ``--baseline PATH/scripts``: every periodic case and every scene is also timed on another
  checkout (its ``scripts`` folder, e.g. the commit before a change), alternating fresh processes
  of the two, and the tables gain the baseline's rate and the ratio. An older checkout builds each
  scene from the same parameters less the ones that only set how long a run lasts
  (``RUN_LENGTH_KEYS``), which it may not know.
* ``--before``: the periodic rate at N = 1e4, nu = 0.80 of another checkout (its
  ``scripts`` folder), measured alternately with this one in fresh processes.

Every rate is CPU time (process_time) of the event loop, the median of ``--repeats``
timed chunks; the machine may be shared, so compare the ratios, which are measured side
by side, and read the load (``uptime``) printed with them. With ``--baseline`` the periodic
table also gives the ratio of the two checkouts' fastest processes: another load slows a
process and never speeds it up, and on the 2-core machine this was written on it slowed the
faster engine more (``studies/engine_look_ahead.md``), so there the median ratio fell with the
load while the fastest processes estimate each checkout alone. It is an extreme of --repeats
processes: read it beside the median, not instead. Writes a markdown table and a
JSON file of rates per run kind, the slowest point of each (``scripts/estimate_budget.py
--from-benchmark`` reads it).
"""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SCENE_POINTS = (("eos", None), ("cooling", None), ("conduction", None), ("leidenfrost", "fig5"),
                ("leidenfrost", "fig7"), ("helfand", None))
#: the Leidenfrost sweeps (run kind leidenfrost_sweep) are timed at their first, middle and last value:
#: the state, and with it the speed, changes along a sweep (more gas at large F or small R)
SWEEP_NAMES = ("F", "R")
#: scene parameters that decide how long a run lasts and when it stops, not the system it builds:
#: left out when an older checkout (``--baseline``) builds a scene
RUN_LENGTH_KEYS = ("target_error", "min_collisions", "max_collisions", "equilibration")


# -- workers: run in a subprocess, use only the engine's public interface (works on older checkouts) --
def periodic(N, nu, seed=1):
    """Periodic elastic disks."""
    from granular.engine import HardDiskSystem
    from granular.engine.initial import thermal_velocities, triangular

    lat = triangular(N, nu)
    v = thermal_velocities(lat.N, 1.0, np.random.default_rng(seed))
    return HardDiskSystem(lat.positions, v, lat.Lx, lat.Ly, seed=seed)


def scene_system(scene, params):
    from granular.scenes import make_scene

    sc = make_scene(scene, **params)
    s = sc.build()
    if sc.equilibration_r is not None:
        s.set_restitution(sc.equilibration_r)
    return sc, s


def timed(system, n_coll):
    c0 = system.pair_collisions
    k0 = system.counters()
    t0 = time.process_time()
    system.advance_collisions(n_coll)
    dt = time.process_time() - t0
    k1 = system.counters()
    return (system.pair_collisions - c0) / dt, {k: k1[k] - k0[k] for k in k1}


def profile_of(deltas):
    p = max(deltas["pair_collisions"], 1)
    return {k: deltas[k] / p for k in ("events", "stale_events", "list_rebuilds", "wall_events")}


def mean_area_fraction(system):
    return system.N * np.pi / 4.0 / (system.Lx * system.Ly)


def sampling_share(sc, s, per_sample, budget=2e6):
    """Share of CPU spent in a scene's sampling (the sync of every particle and the profiles)
    at the workflow's sampling rate (``per_sample`` collisions between samples), over about
    ``budget`` collisions (at least 3 samples)."""
    n_samples = int(max(3, min(20, budget // per_sample)))
    m = sc.start_measurement(s, n_samples)
    dt = per_sample / (s.pair_collisions / s.time) if s.time > 0 else 1.0
    t_loop = t_sample = 0.0
    for k in range(1, n_samples + 1):
        t0 = time.process_time()
        s.advance_by(dt)
        t1 = time.process_time()
        sc.sample(s, m, k)
        t_sample += time.process_time() - t1
        t_loop += t1 - t0
    return t_sample / (t_loop + t_sample)


def worker(spec):
    """Measure one case and return a dict (printed as one JSON line)."""
    kind = spec["kind"]
    reps, n_coll = spec["repeats"], spec["collisions"]
    if kind == "periodic":
        s = periodic(spec["N"], spec["nu"])
        # melt the lattice, settle the event calendar and let the shells adapt to the state
        s.advance_collisions(int(spec.get("equilibrate", 5.0) * s.N))
        rates, prof = [], None
        for _ in range(reps):
            r, d = timed(s, max(n_coll, 2 * s.N))
            rates.append(r)
            prof = profile_of(d)
        return dict(spec, N=s.N, rates=rates, median=float(np.median(rates)), profile=prof,
                    bytes_per_particle=s.nbytes() / s.N if hasattr(s, "nbytes") else None)
    params = spec["params"]
    if spec.get("older"):
        params = {k: v for k, v in params.items() if k not in RUN_LENGTH_KEYS}
    sc, s = scene_system(spec["scene"], params)
    s.advance_collisions(int(spec["equilibrate"] * s.N))
    if sc.equilibration_r is not None:
        s.set_restitution(float(sc.p["r"]))
    out = dict(spec, N=s.N, nu_mean=mean_area_fraction(s))
    if spec.get("alone"):
        rates = [timed(s, max(n_coll, 2 * s.N))[0] for _ in range(reps)]
        return dict(out, rates=rates, median=float(np.median(rates)))
    ref = periodic(s.N, out["nu_mean"])
    ref.advance_collisions(5 * ref.N)
    ref80 = periodic(s.N, 0.80)
    ref80.advance_collisions(5 * ref80.N)
    rates, ref_rates, ref80_rates, deltas = [], [], [], None
    for _ in range(reps):  # alternate, so that all three see the same load
        r, d = timed(s, max(n_coll, 2 * s.N))
        rates.append(r)
        deltas = d if deltas is None else {k: deltas[k] + d[k] for k in d}
        ref_rates.append(timed(ref, max(n_coll, 2 * s.N))[0])
        ref80_rates.append(timed(ref80, max(n_coll, 2 * s.N))[0])
    share = sampling_share(sc, s, per_sample=spec["per_sample"] * s.N) if spec.get("per_sample") else None
    return dict(out, rates=rates, median=float(np.median(rates)), ref_rates=ref_rates,
                ref_median=float(np.median(ref_rates)), ratio=float(np.median(rates) / np.median(ref_rates)),
                ref80_median=float(np.median(ref80_rates)), ratio80=float(np.median(rates) / np.median(ref80_rates)),
                profile=profile_of(deltas), sampling_share=share)


def spawn(spec, pythonpath=None):
    env = dict(os.environ, PYTHONPATH=pythonpath or os.path.join(ROOT, "scripts"))
    return subprocess.Popen([sys.executable, os.path.abspath(__file__), "--worker", json.dumps(spec)],
                            stdout=subprocess.PIPE, env=env, text=True)


def collect(proc):
    out, _ = proc.communicate()
    if proc.returncode != 0:
        raise RuntimeError(f"benchmark worker failed (status {proc.returncode})")
    return json.loads(out.strip().splitlines()[-1])


def run_one(spec, pythonpath=None):
    return collect(spawn(spec, pythonpath))


# -- the plan ------------------------------------------------------------------------------
def scene_specs(config_path, args):
    """One spec per representative scene point, with the arguments the workflow would pass."""
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    from granular.workflow import configs, sweep
    from granular.scenes.cli import build_parser, scene_params

    config = configs.load(config_path)  # its extends: chain and the schema's defaults, as the workflow sees it
    points = config["error_vs_time"]["points"]
    chosen = []  # (run kind, wildcards, label)
    for scene, case in SCENE_POINTS:
        if case:
            wcs = [wc for wc in sweep.runs(config, scene) if wc.get("case") == case]
        else:
            wcs = sweep.runs(config, scene)
            nus = list(dict.fromkeys(wc["nu"] for wc in wcs))
            # the representative point of the error-against-time study, else the sweep's middle one
            nu = points.get(scene) if points.get(scene) in nus else (nus[len(nus) // 2] if nus else None)
            wcs = [wc for wc in wcs if wc["nu"] == nu]
        if wcs:
            chosen.append((scene, wcs[0], f"{scene} {case}" if case else f"{scene} nu={wcs[0]['nu']}"))
    for name in SWEEP_NAMES:
        wcs = [wc for wc in sweep.runs(config, "leidenfrost_sweep") if wc["sweep"] == name]
        values = list(dict.fromkeys(wc["value"] for wc in wcs))
        for value in dict.fromkeys(values[k] for k in (0, len(values) // 2, -1) if values):
            wc = next(w for w in wcs if w["value"] == value)
            chosen.append(("leidenfrost_sweep", wc, f"leidenfrost sweep {name}={value}"))
    specs = []
    for kind, wc, label in chosen:
        scene = sweep.SCENE_OF.get(kind, kind)
        opts = sweep.cli_options(config, kind, wc).split()
        params = scene_params(build_parser().parse_args([scene, "--out", "x"] + opts))
        # a run measured to a target error samples at the spacing of its minimum length
        shortest = params.get("collisions", params.get("min_collisions"))
        if shortest is None:
            shortest = 0.02 * float(params["max_collisions"])
        per_sample = float(shortest) / (params["blocks"] * params["samples"])
        specs.append(dict(kind="scene", scene=scene, run_kind=kind, label=label, params=params, per_sample=per_sample,
                          equilibrate=float(params["equilibrate"]) if args.equilibrate is None else args.equilibrate,
                          repeats=args.repeats, collisions=int(args.collisions)))
    return specs


def uptime():
    try:
        return open("/proc/loadavg").read().split()[:3]
    except OSError:
        return ["?"] * 3


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--quick", action="store_true", help="small sizes only: periodic N <= 1e4, default-size scenes")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--collisions", type=float, default=1e6, help="collisions per timed chunk")
    ap.add_argument("--equilibrate", type=float, default=None,
                    help="scene collisions per particle before timing (default: the scene's own equilibration, "
                         "as the workflow passes it; a Leidenfrost box bobs strongly in its first thousand)")
    ap.add_argument("--periodic-equilibrate", dest="periodic_equilibrate", type=float, default=5.0,
                    help="periodic collisions per particle before timing (from a lattice; shells adapt meanwhile)")
    ap.add_argument("--before", help="scripts folder of another checkout: its periodic rate at N=1e4, nu=0.80")
    ap.add_argument("--skip-periodic", action="store_true", help="no periodic size scan")
    ap.add_argument("--baseline", help="scripts folder of another checkout: every periodic case and scene timed on it too")
    ap.add_argument("--nus", default="0.70,0.80,0.90", help="periodic area fractions (comma-separated)")
    ap.add_argument("--Ns", help="periodic sizes (comma-separated; default 1e3,1e4,4e4,1.6e5, --quick 1e3,1e4)")
    ap.add_argument("--no-scenes", action="store_true", help="no scene measurements")
    ap.add_argument("--sizes", default="default,paper", help="scene sizes: default, paper or both (comma-separated)")
    ap.add_argument("--scenes", default="eos,cooling,conduction,leidenfrost,helfand,leidenfrost_sweep",
                    help="run kinds to measure (comma-separated; leidenfrost_sweep: the F and R sweeps)")
    ap.add_argument("--no-pairs", action="store_true", help="no two-process runs")
    ap.add_argument("--out", default="results/benchmarks/engine_speed.md")
    args = ap.parse_args()
    if args.worker:
        print(json.dumps(worker(json.loads(args.worker))))
        return
    # after the worker's return: a worker may run on an older checkout without this helper
    from granular.io import write_text_atomic

    lines, data = [], dict(load_start=uptime())
    print(f"load average at start: {' '.join(uptime())}", flush=True)

    # periodic: size and density scan (with --baseline: each case on both checkouts, alternating)
    if not args.skip_periodic:
        Ns = [int(float(n)) for n in args.Ns.split(",")] if args.Ns else (
            [1000, 10000] if args.quick else [1000, 10000, 40000, 160000])
        nus = [float(v) for v in args.nus.split(",")]
        per = []
        for nu in nus:
            for N in Ns:
                # with a baseline: one timed chunk per process, the processes of the two checkouts
                # alternating (which goes first alternates too), the median over --repeats processes each
                reps = 1 if args.baseline else args.repeats
                spec = dict(kind="periodic", N=N, nu=nu, repeats=reps, collisions=int(args.collisions),
                            equilibrate=args.periodic_equilibrate)
                now, base = [], []
                runs = [(now, None), (base, args.baseline)] if args.baseline else [(now, None)]
                for k in range(args.repeats if args.baseline else 1):
                    for out, path in (runs if k % 2 == 0 else runs[::-1]):
                        out.append(run_one(spec, path))
                r = dict(now[0], median=float(np.median([q["median"] for q in now])))
                if base:
                    r["baseline_median"] = float(np.median([q["median"] for q in base]))
                    # each process against the baseline process run next to it: the spread of the ratio
                    pair_ratios = [a["median"] / b["median"] for a, b in zip(now, base)]
                    r["pair_ratio_range"] = [float(min(pair_ratios)), float(max(pair_ratios))]
                    r["fastest_ratio"] = float(max(q["median"] for q in now) / max(q["median"] for q in base))
                per.append(r)
                extra = (f"  baseline {r['baseline_median'] / 1e6:.3f} M/s, ratio {r['median'] / r['baseline_median']:.2f}"
                         if base else "")
                print(f"periodic nu={nu:.2f} N={r['N']:>7d}  median {r['median'] / 1e6:.3f} M/s  "
                      f"{' '.join(f'{k}/coll {v:.3f}' for k, v in r['profile'].items())}{extra}", flush=True)
        data["periodic"] = per
        head = ("| periodic elastic | N | median M coll/CPU-s | events/coll | stale/coll | rebuilds/coll | vs N=1e3 | "
                "vs nu=0.80 |")
        rule = "|---|---|---|---|---|---|---|---|"
        if args.baseline:
            head += (" baseline M coll/CPU-s | baseline vs N=1e3 | baseline vs nu=0.80 | ratio to baseline | "
                     "ratio, range over process pairs | ratio of the fastest processes |")
            rule += "---|---|---|---|---|---|"
        lines += [head, rule]
        for r in per:
            first = next(q for q in per if q["nu"] == r["nu"])
            same_n = next((q for q in per if q["nu"] == 0.80 and q["N"] == r["N"]), None)
            p = r["profile"]
            row = (f"| nu={r['nu']:.2f} | {r['N']} | {r['median'] / 1e6:.3f} | {p['events']:.2f} | "
                   f"{p['stale_events']:.2f} | {p['list_rebuilds']:.3f} | {first['median'] / r['median']:.2f}x slower | "
                   + (f"{r['median'] / same_n['median']:.2f} |" if same_n else "- |"))
            if args.baseline:
                b = r["baseline_median"]
                row += (f" {b / 1e6:.3f} | {first['baseline_median'] / b:.2f}x slower | "
                        + (f"{b / same_n['baseline_median']:.2f}" if same_n else "-")
                        + f" | {r['median'] / b:.2f} | {r['pair_ratio_range'][0]:.2f}-{r['pair_ratio_range'][1]:.2f} | "
                        f"{r['fastest_ratio']:.2f} |")
            lines.append(row)
        lines.append("")

    # before / after at N = 1e4, nu = 0.80, alternating fresh processes
    if args.before:
        spec = dict(kind="periodic", N=10000, nu=0.80, repeats=args.repeats, collisions=int(args.collisions))
        now, before = [], []
        for _ in range(args.repeats):
            before.append(run_one(spec, args.before)["median"])
            now.append(run_one(spec)["median"])
        data["before_after"] = dict(before=before, now=now)
        lines.append(f"Periodic N=1e4, nu=0.80, this checkout against {args.before} (alternating processes): "
                     f"{np.median(now) / 1e6:.3f} against {np.median(before) / 1e6:.3f} M/s, "
                     f"{np.median(now) / np.median(before):.2f}x.")
        lines.append("")
        print(lines[-2], flush=True)

    # scenes at the default and the paper size, each against periodic at the same N and nu
    wanted = args.sizes.split(",")
    sizes = [(k, os.path.join(ROOT, "config", f)) for k, f in (("default", "config.yaml"), ("paper", "paper.yaml"))
             if k in wanted and not (args.quick and k == "paper") and not args.no_scenes]
    scenes = []
    lines += ["| scene | size | N | nu mean | M coll/CPU-s | periodic same N, nu | ratio | periodic same N, nu=0.80 | "
              "ratio | events/coll | stale/coll | rebuilds/coll | wall/coll | sampling share |"
              + (" baseline M coll/CPU-s | ratio to baseline |" if args.baseline else ""),
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|" + ("---|---|" if args.baseline else "")]
    for size, path in sizes:
        for spec in scene_specs(path, args):
            if spec["run_kind"] not in args.scenes.split(","):
                continue
            if args.baseline:  # the two checkouts' processes in turn, which goes first alternating
                if len(scenes) % 2 == 0:
                    r = run_one(dict(spec, size=size))
                    b = run_one(dict(spec, size=size, alone=True, older=True), args.baseline)
                else:
                    b = run_one(dict(spec, size=size, alone=True, older=True), args.baseline)
                    r = run_one(dict(spec, size=size))
                r["baseline_median"] = b["median"]
            else:
                r = run_one(dict(spec, size=size))
            scenes.append(r)
            p = r["profile"]
            row = (f"| {r['label']} | {size} | {r['N']} | {r['nu_mean']:.3f} | {r['median'] / 1e6:.3f} | "
                   f"{r['ref_median'] / 1e6:.3f} | {r['ratio']:.2f} | {r['ref80_median'] / 1e6:.3f} | {r['ratio80']:.2f} | "
                   f"{p['events']:.2f} | {p['stale_events']:.2f} | "
                   f"{p['list_rebuilds']:.3f} | {p['wall_events']:.3f} | {100 * r['sampling_share']:.1f}% |")
            if args.baseline:
                row += f" {r['baseline_median'] / 1e6:.3f} | {r['median'] / r['baseline_median']:.2f} |"
            lines.append(row)
            print(row, flush=True)
    data["scenes"] = scenes
    lines.append("")

    # two processes side by side (default size): rate of each against the rate alone
    pairs = []
    lines += ["| scene (default size) | alone M/s | two side by side M/s (each) | ratio |", "|---|---|---|---|"]
    for spec in ([] if args.no_pairs or args.no_scenes else scene_specs(os.path.join(ROOT, "config", "config.yaml"), args)):
        done = [r for r in scenes if r["label"] == spec["label"] and r["size"] == "default"]
        if not done:
            continue
        alone = done[0]["median"]
        procs = [spawn(dict(spec, alone=True)) for _ in range(2)]
        both = [collect(p)["median"] for p in procs]
        pairs.append(dict(label=spec["label"], alone=alone, pair=both))
        lines.append(f"| {spec['label']} | {alone / 1e6:.3f} | {' / '.join(f'{b / 1e6:.3f}' for b in both)} | "
                     f"{np.mean(both) / alone:.2f} |")
        print(lines[-1], flush=True)
    data["two_processes"] = pairs
    data["load_end"] = uptime()
    lines.append("")
    lines.append(f"Load average (1, 5, 15 min) at start {' '.join(data['load_start'])}, at end {' '.join(data['load_end'])} "
                 f"on {os.cpu_count()} cores.")
    text = "\n".join(lines)
    print(text)
    write_text_atomic(args.out, text + "\n")
    # per-scene rates (collisions per CPU second) by size: what a run of that scene costs
    rates = {}
    for r in scenes:
        rates.setdefault(r["size"], {}).setdefault(r["run_kind"], []).append(r["median"])
    # a kind's slowest point: the estimate it feeds should not promise too little CPU time
    data["scene_rates"] = {size: {k: float(min(v)) for k, v in d.items()} for size, d in rates.items()}
    jpath = os.path.splitext(args.out)[0] + ".json"
    write_text_atomic(jpath, json.dumps(data, indent=1))


if __name__ == "__main__":
    main()
