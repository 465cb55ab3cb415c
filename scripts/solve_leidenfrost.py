"""Solve the static granular Leidenfrost hydrodynamics (paper Eqs. 8) and write a netCDF profile.

    python scripts/solve_leidenfrost.py --R 289.3066 --F 0.6793 --f 0.5543 --out profile.nc
    python scripts/solve_leidenfrost.py --from-run results/runs/leidenfrost/RUN.nc --out hydro.nc

With ``--from-run`` the (R, F, f) measured in a finished Leidenfrost MD run are used
(T_b = the gas temperature measured next to the wall; docs/run-outputs.md); explicit
--R/--F/--f override single values.  The output holds the profiles at the solver's
nodes (dim ``node``: y, n, nu, gap, T, log_T, P, log_P, q) and on a uniform grid
(dim ``y_uniform``), with units, and the parameters, diagnostics (converged, residual,
verification, error estimate, mesh size, run time) and provenance as attributes.
It is written atomically (temporary name, then rename).  A solve that does not
converge still writes the file (converged = 0, message says why, no profiles) and
exits with status 3; bad input (a parameter or option out of range, a --from-run file
that is not a Leidenfrost MD run, an --out that cannot be written, a --n-uniform grid
too big for the memory) exits with status 2 and one message naming it, before any
work; an output that cannot be written (disk full) exits with 4 (docs/bad-input.md).
``--time-limit`` counts the command's wall-clock time from its start (imports
included) to the end of the solve; writing the file follows.

Under Snakemake's ``script:`` directive: input ``run`` (optional), output[0], params
``R``, ``F``, ``f``, ``tol`` (optional), log[0] (optional).
"""
from __future__ import annotations

import argparse
import os
import shlex
import sys
import time


def parser():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--R", type=float, help="heat-loss parameter R = (1 - r) H^2 / d^2 (>= 0)")
    p.add_argument("--F", type=float, help="gravity parameter F = m g H / T_b (>= 0)")
    p.add_argument("--f", type=float, help="filling f = mean(nu) / nu_c, 0 < f < 1")
    p.add_argument("--from-run", dest="from_run", help="Leidenfrost MD run (netCDF) to take R, F, f from")
    p.add_argument("--tol", type=float, default=1e-6, help="collocation residual tolerance (default 1e-6)")
    p.add_argument("--n-uniform", type=int, default=1001, help="points of the uniform-y resampling")
    p.add_argument("--time-limit", type=float, default=300.0,
                   help="give up after this many seconds of wall-clock time since the command started")
    p.add_argument("--out", required=True, help="output netCDF path")
    return p


def check_options(args):
    """The solver's own options, before any work; ValueError naming the option."""
    import math

    if not (math.isfinite(args.tol) and 0.0 < args.tol < 1.0):
        raise ValueError(f"--tol={args.tol:g}: the residual tolerance must satisfy 0 < tol < 1 (e.g. 1e-6)")
    if args.n_uniform < 2:
        raise ValueError(f"--n-uniform={args.n_uniform}: the uniform grid needs at least 2 points")
    if not (math.isfinite(args.time_limit) and args.time_limit > 0):
        raise ValueError(f"--time-limit={args.time_limit:g}: must be a positive number of seconds")
    check_uniform_grid(args.n_uniform)


#: bytes per point of the uniform resampling: the interpolation's temporaries, nine profiles in the
#: dataset and the netCDF writer's copy (measured: 400-730 B per point at 1e5-4e5 points)
BYTES_PER_UNIFORM_POINT = 800


def check_uniform_grid(n_uniform, available=None):
    """A --n-uniform grid whose resampling would not fit in this machine's free memory: ValueError
    naming the option (before the solve)."""
    from granular.engine import footprint

    have = footprint.available_bytes() if available is None else available
    need = BYTES_PER_UNIFORM_POINT * float(n_uniform)
    if have is not None and need > have:
        raise ValueError(f"--n-uniform={n_uniform}: the uniform grid needs about {footprint.human(need)} of memory "
                         f"({BYTES_PER_UNIFORM_POINT} B per point), more than the {footprint.human(have)} available; "
                         f"use at most about {int(have / BYTES_PER_UNIFORM_POINT)} points")


def main(argv=None):
    t_start = time.perf_counter()  # --time-limit counts from here: imports and checks included
    args = parser().parse_args(argv)
    from granular import hydro as lh
    from granular.io import OutputWriteError, check_output_path
    from granular.workflow.entry import EXIT_BAD_INPUT, EXIT_NO_RESULT, EXIT_WRITE_FAILED

    provenance = {"command": " ".join(["python", "scripts/solve_leidenfrost.py"]
                                      + [shlex.quote(a) for a in (argv if argv is not None else sys.argv[1:])])}
    params = {}
    try:
        if args.from_run:
            params = lh.params_from_md_run(args.from_run)
            provenance["md_run"] = os.path.abspath(args.from_run)
            provenance["md_params"] = {k: v for k, v in params.items() if k not in ("R", "F", "f")}
        for k in ("R", "F", "f"):
            if getattr(args, k) is not None:
                params[k] = getattr(args, k)
        missing = [k for k in ("R", "F", "f") if k not in params]
        if missing:
            raise lh.LeidenfrostError("missing parameter(s) " + ", ".join(missing)
                                      + ": give --R/--F/--f or --from-run")
        R, F, f = lh.validate_parameters(params["R"], params["F"], params["f"])
        check_options(args)
        check_output_path(args.out, "--out")
    except (ValueError, FileNotFoundError, OSError) as exc:
        print(f"solve_leidenfrost.py: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(f"solving R = {R:.8g}, F = {F:.8g}, f = {f:.8g} (tol {args.tol:g})", file=sys.stderr)
    from granular.io import write_netcdf_atomic  # imported before the solve: inside the time limit
    sol = lh.solve_leidenfrost(R, F, f, tol=args.tol, time_limit=args.time_limit, clock_start=t_start,
                               raise_on_failure=False)
    dt = time.perf_counter() - t_start
    ds = lh.solution_to_dataset(sol, n_uniform=args.n_uniform, provenance=provenance)
    try:
        write_netcdf_atomic(ds, args.out)
    except OutputWriteError as exc:
        print(f"solve_leidenfrost.py: error: {exc}", file=sys.stderr)
        return EXIT_WRITE_FAILED
    if sol.converged:
        print(f"converged in {sol.run_time:.2f} s: {sol.mesh_size} nodes, residual {sol.residual:.2g}, "
              f"error estimate {sol.error_estimate:.2g}, nu_max {sol.nu_max:.6f} at y = "
              f"{sol.y_nu_max:.4f}, cluster top y = {sol.y_cluster_top:.4f}, ln P_lid = "
              f"{sol.log_P_lid:.6g}, wall heat flux {sol.heat_flux_wall:.6g}", file=sys.stderr)
        for w in sol.warnings:
            print("warning: " + w, file=sys.stderr)
        print(f"wrote {args.out}", file=sys.stderr)
        return 0
    print(f"NOT CONVERGED after {dt:.2f} s since the start: {sol.message}; wrote diagnostics to {args.out}",
          file=sys.stderr)
    return EXIT_NO_RESULT


def _argv_from_snakemake(smk):
    argv = ["--out", str(smk.output[0])]
    if "run" in smk.input.keys():
        argv += ["--from-run", str(smk.input.run)]
    for k in ("R", "F", "f", "tol"):
        if k in smk.params.keys():
            argv += [f"--{k}", str(smk.params[k])]
    return argv


if __name__ == "__main__":
    if "snakemake" in globals():
        smk = globals()["snakemake"]
        log = smk.log[0] if len(smk.log) else None
        if log:
            os.makedirs(os.path.dirname(os.path.abspath(log)) or ".", exist_ok=True)
            sys.stderr = sys.stdout = open(log, "w", buffering=1)
        code = main(_argv_from_snakemake(smk))
        if code not in (0, 3):  # no convergence is a result: the file says why
            raise SystemExit(code)
    else:
        raise SystemExit(main())
