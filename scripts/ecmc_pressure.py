"""Hard-disk pressure by event-chain Monte Carlo, one netCDF file (a check independent of the EDMD engine).

    python scripts/ecmc_pressure.py --nu 0.75 --N 2000 --sweeps 100 --equilibrate 50 --seed 1 --out ecmc.nc

Samples the same periodic box as the EDMD equation-of-state scene (a strain-free triangular lattice
of about N disks at exactly nu, its start) with straight event chains, and measures
Z = beta P / rho from the chains' lifts (``granular.ecmc``, docs/validation.md). A sweep is N chains,
each of total displacement ``--ell`` (default sqrt(N)/4 diameters); ``--equilibrate`` sweeps are
discarded, ``--sweeps`` are measured in ``--blocks`` blocks, and Z's error is the block means'
standard error. The file holds Z, Z_err, the block means, the lifts and the CPU time, with the
parameters, seed and package version as attributes. Runs take seconds to a few minutes, so there is
no checkpoint: a killed run is rerun from the start, and the seed makes it end with the same bits.
Bad input (an option out of range, a run too big for the memory, chains too short to lift)
exits with status 2 and a message naming the option, before any sampling (docs/bad-input.md).
"""
import argparse
import datetime as _dt
import json
import sys
import time

import numpy as np

from granular.workflow import entry


def parser():
    from granular import ecmc

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--nu", type=float, required=True, help="area fraction, 0 < nu < nu_c")
    p.add_argument("--N", type=int, default=2000, help="about this many disks (rounded to a whole lattice)")
    p.add_argument("--sweeps", type=float, default=float(ecmc.SWEEPS), help="measured sweeps (N chains each)")
    p.add_argument("--equilibrate", type=int, default=ecmc.EQUILIBRATE, help="sweeps discarded first")
    p.add_argument("--blocks", type=int, default=ecmc.BLOCKS, help="blocks of the measurement (their scatter is the error)")
    p.add_argument("--ell", type=float, default=None, help="chain displacement in diameters (default sqrt(N)/4)")
    p.add_argument("--aspect", type=float, default=1.0, help="box height over width (the eos scene's aspect)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", required=True)
    return p


def check(args):
    """A message naming the first bad option, or None."""
    import math

    from granular.closures import NU_C

    if not (0.0 < args.nu < NU_C):
        return f"--nu={args.nu}: the area fraction must lie in (0, nu_c = {NU_C:.6f})"
    if args.N < 9:
        return f"--N={args.N}: at least 9 disks (a periodic box of at least 3 x 3 diameters)"
    if not (math.isfinite(args.sweeps) and args.sweeps > 0):
        return f"--sweeps={args.sweeps}: must be a positive number"
    if args.equilibrate < 0:
        return f"--equilibrate={args.equilibrate}: must be >= 0"
    if args.blocks < 2:
        return f"--blocks={args.blocks}: at least 2 (their scatter is the error)"
    if args.ell is not None and not (math.isfinite(args.ell) and args.ell > 0):
        return f"--ell={args.ell}: the chain displacement must be a positive number"
    if not (math.isfinite(args.aspect) and args.aspect > 0):
        return f"--aspect={args.aspect}: must be a positive number"
    if not 0 <= args.seed < 2 ** 63:
        return f"--seed={args.seed}: must be an integer in [0, 2^63)"
    return check_size(args) or check_lifts(args)


#: a box whose grid cells need this many times the bytes of its disks is dilute (nu below ~0.01)
DILUTE_CELLS_PER_DISKS = 100.0


def check_size(args, available=None):
    """The run's memory (disks, the grid's cells, one number per chain of a block) against what
    this machine has, before the lattice is built; a message naming the option that dominates."""
    from granular import ecmc
    from granular.engine import footprint

    parts = ecmc.memory_bytes(args.nu, args.N, args.sweeps, args.blocks, args.aspect)
    have = footprint.available_bytes() if available is None else available
    need = sum(parts.values())
    if have is None or need <= have:
        return None
    h = footprint.human
    biggest = max(parts, key=parts.get)
    if biggest == "cells" and parts["cells"] < DILUTE_CELLS_PER_DISKS * parts["disks"]:
        biggest = "disks"  # a dense box's cells grow with N like its disks: N is what to change
    option, advice = {
        "disks": ("--N", f"use a smaller --N (about {int(have / (need / args.N))} fits)"),
        "cells": ("--nu", f"at nu={args.nu:g} the box is so dilute that its grid cells need most of it: raise --nu "
                          "or lower --N"),
        "chains": ("--sweeps", "use more --blocks or fewer --sweeps (each block keeps one number per chain)"),
    }[biggest]
    value = {"--N": str(args.N), "--nu": f"{args.nu:g}", "--sweeps": f"{args.sweeps:g}"}[option]
    return (f"{option}={value}: the run needs about {h(need)} of memory ({h(parts['disks'])} for the disks, "
            f"{h(parts['cells'])} for the grid's cells, {h(parts['chains'])} for a block's chains), more than the "
            f"{h(have)} available; {advice}")


def check_lifts(args):
    """Chains so short that a block expects fewer than ecmc.MIN_LIFTS_PER_BLOCK lifts give block means
    of about 1 and a scatter that says nothing (0 lifts: Z = 1 +- 0); a message naming --ell."""
    from granular import ecmc

    ell = ecmc.default_ell(args.N) if args.ell is None else args.ell
    lifts = ecmc.expected_lifts_per_block(args.nu, args.N, args.sweeps, args.blocks, ell)
    if lifts >= ecmc.MIN_LIFTS_PER_BLOCK:
        return None
    ell_min = ell * ecmc.MIN_LIFTS_PER_BLOCK / lifts if lifts > 0 else float("inf")
    return (f"--ell={ell:g}: chains this short expect about {lifts:.2g} lifts per block (ell (Z - 1) per chain, "
            f"{ecmc.chains_per_block(args.N, args.sweeps, args.blocks)} chains a block), too few for the blocks' "
            f"scatter to be Z's error (with no lift Z = 1 +- 0); use --ell >= {ell_min:.2g}, or more --sweeps "
            f"per block, for at least {ecmc.MIN_LIFTS_PER_BLOCK} lifts per block")


def main(argv=None):
    args = parser().parse_args(argv)
    from granular import __version__, ecmc
    from granular.io import OutputPathError, check_output_path, write_netcdf_atomic

    msg = check(args)
    if msg is None:
        try:
            check_output_path(args.out, "--out")
        except OutputPathError as e:
            msg = str(e)
    if msg is not None:
        print(f"ecmc_pressure.py: error: {msg}", file=sys.stderr)
        return entry.EXIT_BAD_INPUT
    import xarray as xr

    from granular.scenes.runner import format_duration

    t_wall = time.monotonic()
    state = {"last": -np.inf}

    def progress(done, total):
        now = time.monotonic()
        if now - state["last"] < 10.0 and done < total:
            return
        state["last"] = now
        el = now - t_wall
        eta = el * (total - done) / done
        print(f"[ecmc nu={args.nu:g}] measure {100 * done / total:5.1f}% | block {done}/{total} | "
              f"elapsed {el:.0f} s | ETA {format_duration(eta)}", file=sys.stderr, flush=True)

    try:
        r = ecmc.pressure(args.nu, args.N, args.sweeps, args.equilibrate, blocks=args.blocks, ell=args.ell,
                          seed=args.seed, aspect=args.aspect, progress=progress)
    except ValueError as e:
        print(f"ecmc_pressure.py: error: {e}", file=sys.stderr)
        return entry.EXIT_BAD_INPUT
    params = dict(nu=args.nu, N=args.N, sweeps=args.sweeps, equilibrate=args.equilibrate, blocks=args.blocks,
                  ell=r["ell"], aspect=args.aspect, seed=args.seed)
    ds = xr.Dataset(
        {"Z": ((), r["Z"], {"long_name": "compressibility factor beta P / rho", "units": "1"}),
         "Z_err": ((), r["Z_err"], {"long_name": "standard error of Z (block means)", "units": "1"}),
         "Z_block": (("block",), r["block_means"], {"long_name": "block means of Z", "units": "1"})},
        attrs=dict(method="straight event-chain Monte Carlo, pressure from the lifts (granular.ecmc)",
                   package_version=__version__, nu=r["nu"], nu_requested=args.nu, N=r["N"], Lx=r["Lx"], Ly=r["Ly"],
                   ell=r["ell"], seed=args.seed, sweeps=args.sweeps, equilibrate=args.equilibrate, blocks=args.blocks,
                   chains=r["chains"], lifts=r["lifts"], cpu_seconds=r["cpu_seconds"],
                   lifts_per_cpu_second=r["lifts"] / r["cpu_seconds"] if r["cpu_seconds"] > 0 else np.nan,
                   min_distance=r["min_distance"], parameters=json.dumps(params, sort_keys=True),
                   command="python scripts/ecmc_pressure.py " + " ".join(sys.argv[1:] if argv is None else argv),
                   created=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
                   units_convention="d = 1; Z = P / (n k_B T) is dimensionless"))
    write_netcdf_atomic(ds, args.out)
    print(f"ecmc nu = {r['nu']:.6g}, N = {r['N']}: Z = {r['Z']:.6f} +- {r['Z_err']:.2g} ({r['lifts']:.3g} lifts, "
          f"{r['cpu_seconds']:.1f} CPU s) -> {args.out}")
    return 0


def from_snakemake(smk):
    p = smk.params
    argv = ["--nu", p.nu, "--N", p.N, "--sweeps", p.sweeps, "--equilibrate", p.equilibrate, "--blocks", p.blocks,
            "--seed", p.seed, "--aspect", p.aspect, "--out", smk.output[0]]
    if p.get("ell") is not None:
        argv += ["--ell", p.ell]
    return argv


if __name__ == "__main__":
    sys.exit(entry.run(main, globals(), from_snakemake))
