"""The hydrodynamic solver's error against solve time (for the error-vs-run-time study).

    python scripts/solver_convergence.py --run results/runs/leidenfrost/fig7_....nc --levels 6 \
        --out results/error_vs_time/solver.csv

Solves the Leidenfrost problem with the (R, F, f) measured in ``--run`` at
``--levels`` collocation tolerances tol = 1e-2 ... 1e-(levels+1) (continuation
at max(tol, 1e-4), no refined-mesh error estimate: this study measures the
error directly) and once more, as the reference, at tol/10 of the finest level
(tol/3 or the finest level itself if that fails) with the solver's default
continuation and its refined mesh (one more halving of every interval). The error of a
level is ``hydro.profile_difference`` against the reference:
max(max |ln T - ln T_ref|, integral |n - n_ref| dy / f, relative wall heat flux).
Solve time = median CPU seconds of ``--repeat`` solves (the continuation from the
isothermal profile is included: it is part of every solve).

Rows: case, level, tol, continuation_tol, nodes, solve_seconds, error, error_log_T,
error_n_L1, error_heat_flux, converged, R, F, f.
"""
import argparse
import os
import sys
import time

import numpy as np
import pandas as pd

from granular.workflow import entry
from granular.io import write_csv_atomic


def parser():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--run", required=True, help="Leidenfrost MD run (its R, F, f are solved)")
    p.add_argument("--levels", type=int, default=6)
    p.add_argument("--repeat", type=int, default=3, help="solves per level; the median CPU time is reported")
    p.add_argument("--case", default="")
    p.add_argument("--out", required=True)
    return p


def _timed_solve(lh, R, F, f, repeat, **kw):
    times, sol = [], None
    for _ in range(max(1, repeat)):
        t0 = time.process_time()
        sol = lh.solve_leidenfrost(R, F, f, raise_on_failure=False, **kw)
        times.append(time.process_time() - t0)
        if not sol.converged:
            break
    return sol, float(np.median(times))


def main(argv=None):
    args = parser().parse_args(argv)
    from granular import hydro as lh

    p = lh.params_from_md_run(args.run)
    R, F, f = float(p["R"]), float(p["F"]), float(p["f"])
    case = args.case or os.path.basename(args.run)
    tols = [10.0 ** -(k + 2) for k in range(args.levels)]
    for ref_tol in (tols[-1] / 10, tols[-1] / 3, tols[-1]):  # the finest tolerance that converges
        ref, ref_time = _timed_solve(lh, R, F, f, 1, tol=ref_tol)
        if ref.converged:
            break
        print(f"reference at tol {ref_tol:g} failed ({ref.message}); trying a coarser one")
    else:
        raise entry.NoResult(f"no reference solve converged: {ref.message}")
    print(f"{case}: R = {R:.6g}, F = {F:.6g}, f = {f:.6g}; reference tol {ref_tol:g}: "
          f"{ref.mesh_size} nodes, {ref_time:.2f} CPU s")
    rows = []
    for k, tol in enumerate(tols):
        ctol = max(tol, 1e-4)
        sol, dt = _timed_solve(lh, R, F, f, args.repeat, tol=tol, continuation_tol=ctol, estimate_error=False)
        row = {"case": case, "level": k, "tol": tol, "continuation_tol": ctol, "nodes": sol.mesh_size,
               "solve_seconds": dt, "converged": int(sol.converged), "R": R, "F": F, "f": f}
        if sol.converged:
            d = lh.profile_difference(sol, ref)
            row.update(error=d["error"], error_log_T=d["log_T"], error_n_L1=d["n_L1"],
                       error_heat_flux=d["heat_flux_wall"])
        else:
            row.update(error=np.nan, message=sol.message)
        rows.append(row)
        print(f"tol {tol:.0e}: {dt:.3g} CPU s, {sol.mesh_size} nodes, error {row['error']:.3g}")
    rows.append({"case": case, "level": len(tols), "tol": ref_tol, "continuation_tol": 1e-4,
                 "nodes": ref.mesh_size, "solve_seconds": ref_time, "converged": 1, "error": 0.0,
                 "R": R, "F": F, "f": f, "reference": 1})
    df = pd.DataFrame(rows)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)) or ".", exist_ok=True)
    write_csv_atomic(df, args.out)


def from_snakemake(smk):
    return ["--run", smk.input.run, "--levels", smk.params.levels, "--case", smk.params.case,
            "--out", smk.output[0]]


if __name__ == "__main__":
    sys.exit(entry.run(main, globals(), from_snakemake))
