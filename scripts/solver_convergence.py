"""The hydrodynamic solver's error against solve time (for the error-vs-run-time study).

    python scripts/solver_convergence.py --run results/runs/leidenfrost/fig7_....nc --levels 6 \
        --out results/error_vs_time/solver.csv

Solves the Leidenfrost problem with the (R, F, f) measured in ``--run`` at
``--levels`` mesh tolerances tol = 1e-2 ... 1e-(levels+1) and takes the finest
solve as the reference; the error of a level is the largest relative
difference of T and of n from the reference, on the reference's grid. Rows:
case, level, tol, nodes, solve_seconds (median of --repeat solves), error, converged.
"""
import argparse
import os
import time

import numpy as np
import pandas as pd

from granular.analysis import entry


def parser():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--run", required=True, help="Leidenfrost MD run (its R, F, f are solved)")
    p.add_argument("--levels", type=int, default=6)
    p.add_argument("--repeat", type=int, default=3, help="solves per level; the median time is reported")
    p.add_argument("--case", default="")
    p.add_argument("--out", required=True)
    return p


def _profiles(sol):
    """(y, T, n) arrays of a solution object or dataset."""
    get = (lambda k: np.asarray(sol[k].values)) if hasattr(sol, "data_vars") else (lambda k: np.asarray(getattr(sol, k)))
    return get("y"), get("T"), get("n")


def main(argv=None):
    args = parser().parse_args(argv)
    from granular import leidenfrost_hydro as lh
    from granular.analysis import runio

    ds = runio.open_run(args.run)
    R, F, f = float(ds["R"]), float(ds["F"]), float(ds["f"])
    tols = [10.0 ** -(k + 2) for k in range(args.levels)]
    sols, times = [], []
    for tol in tols:
        elapsed = []
        for _ in range(max(1, args.repeat)):
            t0 = time.process_time()
            sol = lh.solve_leidenfrost(R, F, f, tol=tol)
            elapsed.append(time.process_time() - t0)
        sols.append(sol)
        times.append(float(np.median(elapsed)))
        print(f"tol {tol:.0e}: {np.median(elapsed):.3g} CPU s, {len(_profiles(sol)[0])} nodes")
    yr, Tr, nr = _profiles(sols[-1])
    rows = []
    for k, (tol, sol, t) in enumerate(zip(tols, sols, times)):
        y, T, n = _profiles(sol)
        Ti = np.exp(np.interp(yr, y, np.log(T)))  # T spans decades: interpolate its logarithm
        ni = np.interp(yr, y, n)
        err = float(max(np.max(np.abs(Ti / Tr - 1)), np.max(np.abs(ni - nr)) / np.max(nr)))
        rows.append({"case": args.case or os.path.basename(args.run), "level": k, "tol": tol, "nodes": len(y),
                     "solve_seconds": t, "error": err if k < len(tols) - 1 else 0.0,
                     "converged": int(bool(getattr(sol, "converged", True))),
                     "R": R, "F": F, "f": f})
    df = pd.DataFrame(rows)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)) or ".", exist_ok=True)
    df.to_csv(args.out + ".tmp", index=False, float_format="%.6g")
    os.replace(args.out + ".tmp", args.out)
    print(df.to_string(index=False))


def from_snakemake(smk):
    return ["--run", smk.input.run, "--levels", smk.params.levels, "--case", smk.params.case,
            "--out", smk.output[0]]


if __name__ == "__main__":
    entry.run(main, globals(), from_snakemake)
