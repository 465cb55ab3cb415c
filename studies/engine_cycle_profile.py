#!/usr/bin/env python
"""Where a collision's cycles go: the event loop of a checkout, timed part by part.

    python studies/engine_cycle_profile.py SCRIPTS [--N 1e3] [--nu 0.70] [--equilibrate 40]
                                           [--collisions 1e6] [--repeats 1]

SCRIPTS is a checkout's ``scripts`` folder. Its ``granular`` package is copied to a temporary
folder and the copy's event loop is patched to read the processor's cycle counter (LLVM's
``llvm.readcyclecounter``, the time-stamp counter on x86) around the pop of the next event
(``tree_first``), the collision (``pair_event``), the list rebuild (``rebuild``), each prediction
(``predict``) and, inside the predictions, every update of the event tree (``tree_set``), and the
look-ahead's tree work where it is on (large systems). The counts are accumulated in spare
slots of the accumulator array. Periodic elastic disks from a triangular lattice, ``--equilibrate``
collisions per particle, then ``--collisions`` collisions are profiled; prints the cycles per
collision of each part, the tree updates per collision and the event profile.

The counter ticks at a fixed rate whatever the clock does, and on a shared machine it also counts
time the process waited: compare parts within one run, and runs only on a quiet machine. Each
read costs some tens of cycles, so the parts sum to more than the uninstrumented loop. The patch
matches the statements it wraps by their text; one it cannot find is reported and left out.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

RDTSC = '''

def _rdtsc_codegen(context, builder, signature, args):
    fnty = ir.FunctionType(ir.IntType(64), [])
    fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.readcyclecounter")
    return builder.call(fn, [])


@intrinsic
def rdtsc(typingctx):
    return types.int64(), _rdtsc_codegen
'''
#: the parts timed: accumulator slot, name, statement wrapped (as it reads in kernels.py)
PARTS = (
    (30, "pop", "i = tree_first(st, t)"),
    (31, "collision", "pair_event(i, j, t, st, perx, pery, grav, tcon, mom)"),
    (31, "collision", "pair_event(i, j, t, st, perx, pery, grav, tcon)"),
    (32, "rebuild", "err = rebuild(i, st, perx, pery, grav)"),
    (32, "rebuild", "err = rebuild(i, st, perx, pery)"),
    (33, "predictions", "predict(k, t, st, perx, pery, grav)"),
    (33, "predictions", "predict(k, t, st, perx, pery, grav, j if (q == 0 and look) else -1, t)"),
    (33, "predictions", "written = predict(k, t, st, perx, pery, grav, j if (q == 0 and look) else -1, t)"),
    (34, "  of which tree updates", "tree_set(st, j, tc)"),
    (34, "  of which tree updates", "tree_set(st, j, st.pair_scratch[0, q])"),
    (34, "  of which tree updates", "tree_set(st, i, tnow + best)"),
    # the look-ahead (kernels.P_LOOKAHEAD): the popped pair out of the tree, the next event found
    (36, "look-ahead", "tree_remove_pair(st, i, j)"),
    (36, "look-ahead", "nx = tree_first(st, st.tree_t[0])"),
    (36, "look-ahead", "nx = tree_first(st, t_nx)"),
)
N_TREE_SETS = 35
N_ACC_PATCHED = 40


def wrap(src, stmt, slot, count=None):
    """Every line that is exactly ``stmt`` (at any indent) between two counter reads."""
    pat = re.compile(r"^( *)" + re.escape(stmt) + r"$", re.M)

    def rep(m):
        ind = m.group(1)
        out = f"{ind}c0 = rdtsc()\n{ind}{stmt}\n{ind}st.acc[{slot}] += rdtsc() - c0"
        if count is not None:
            out += f"\n{ind}st.acc[{count}] += 1"
        return out
    return pat.subn(rep, src)


def patch(scripts, dst):
    shutil.copytree(os.path.join(scripts, "granular"), os.path.join(dst, "granular"),
                    ignore=shutil.ignore_patterns("__pycache__"))
    eng = os.path.join(dst, "granular", "engine")
    with open(os.path.join(eng, "prefetch.py"), "a") as f:
        f.write(RDTSC)
    path = os.path.join(eng, "kernels.py")
    src = open(path).read()
    src = src.replace("from .prefetch import prefetch", "from .prefetch import prefetch, rdtsc")
    src = re.sub(r"^N_ACC = \d+", f"N_ACC = {N_ACC_PATCHED}", src, flags=re.M)
    found = set()
    for slot, name, stmt in PARTS:
        src, n = wrap(src, stmt, slot, N_TREE_SETS if "tree" in name else None)
        if n:
            found.add(name)
    missing = sorted({name for _, name, _ in PARTS} - found)
    if missing:
        print(f"not timed (statement not found in this checkout): {', '.join(missing)}")
    open(path, "w").write(src)


WORKER = r'''
import sys, time, json
import numpy as np
from granular.engine import HardDiskSystem
from granular.engine.initial import thermal_velocities, triangular
N, nu, eq, ncoll = int(float(sys.argv[1])), float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
lat = triangular(N, nu)
s = HardDiskSystem(lat.positions, thermal_velocities(lat.N, 1.0, np.random.default_rng(1)), lat.Lx, lat.Ly, seed=1)
s.advance_collisions(int(eq * lat.N))
a0, k0, c0, t0 = s.acc.copy(), s.counters(), s.pair_collisions, time.process_time()
s.advance_collisions(int(ncoll))
cpu, k1, n = time.process_time() - t0, s.counters(), s.pair_collisions - c0
print(json.dumps(dict(N=lat.N, rate=n / cpu, acc=((s.acc - a0) / n).tolist(),
                      profile={k: (k1[k] - k0[k]) / n for k in ("events", "stale_events", "list_rebuilds")})))
'''


def main():
    import json

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scripts")
    ap.add_argument("--N", type=float, default=1e3)
    ap.add_argument("--nu", type=float, default=0.70)
    ap.add_argument("--equilibrate", type=float, default=40.0)
    ap.add_argument("--collisions", type=float, default=1e6)
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        patch(os.path.abspath(args.scripts), tmp)
        for _ in range(args.repeats):
            out = subprocess.run([sys.executable, "-c", WORKER, str(args.N), str(args.nu), str(args.equilibrate),
                                  str(args.collisions)], check=True, capture_output=True, text=True,
                                 env=dict(os.environ, PYTHONPATH=tmp, NUMBA_CACHE_DIR=os.path.join(tmp, "cache")))
            r = json.loads(out.stdout.strip().splitlines()[-1])
            acc = r["acc"]
            p = r["profile"]
            parts = {}
            for slot, name, _ in PARTS:
                parts[name] = acc[slot]
            print(f"N={r['N']} nu={args.nu:.2f}: {r['rate'] / 1e6:.3f} M coll/CPU-s (instrumented); per collision "
                  f"{p['events']:.3f} events, {p['stale_events']:.3f} stale, {p['list_rebuilds']:.3f} rebuilds, "
                  f"{acc[N_TREE_SETS]:.2f} tree updates")
            print("  cycles per collision: " + ", ".join(f"{k.strip()} {v:.0f}" for k, v in parts.items()))


if __name__ == "__main__":
    main()
