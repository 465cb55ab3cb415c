"""The command line of ``scripts/simulate.py``, shared with the workflow's config check.

The config check parses every run's options with this same parser and builds its
scene (which validates without simulating), so a sweep point the scene would refuse
stops ``snakemake -n`` instead of failing inside its job.
"""
import argparse
import math

from .base import ParameterError
from .leidenfrost import Leidenfrost
from .wall_feedback import INITIAL_RATIO

#: options of the runner, not of the scene
RUNNER_OPTIONS = ("scene", "out", "checkpoint", "checkpoint_every", "progress_every", "quiet")


class _RaisingParser(argparse.ArgumentParser):
    """A parser that raises ParameterError instead of printing usage and exiting."""

    def error(self, message):
        raise ParameterError(message)


def build_parser(description=None, raising=False):
    cls = _RaisingParser if raising else argparse.ArgumentParser
    ap = cls(description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
    # One add_argument per option, alike by design: this list is the command line's reference
    # (--help prints it), and a table would hide the few options that differ (dest, choices, action).
    ap.add_argument("scene", help="eos, cooling, conduction, leidenfrost or helfand")
    ap.add_argument("--out", required=True, help="output netCDF path (written atomically)")
    ap.add_argument("--N", type=int, help="number of disks")
    ap.add_argument("--nu", type=float, help="area fraction")
    ap.add_argument("--r", type=float, help="restitution coefficient in (0, 1]")
    ap.add_argument("--seed", type=int, help="random seed")
    ap.add_argument("--collisions", type=float, help="measurement length, collisions per particle")
    ap.add_argument("--equilibrate", type=float, help="equilibration length, collisions per particle (with "
                    "--equilibration detect: the cap)")
    ap.add_argument("--equilibration", choices=("fixed", "detect"),
                    help="fixed: equilibrate for --equilibrate; detect: until the scene's stationarity test passes "
                         "(at most --equilibrate; docs/precision.md)")
    ap.add_argument("--target-error", dest="target_error", type=float,
                    help="measure until the headline quantity's relative standard error is at most this "
                         "(instead of --collisions; docs/precision.md)")
    ap.add_argument("--min-collisions", dest="min_collisions", type=float,
                    help="with --target-error: measure at least this long (collisions per particle; default 2%% of the maximum)")
    ap.add_argument("--max-collisions", dest="max_collisions", type=float,
                    help="with --target-error: measure at most this long (collisions per particle; default 10000)")
    ap.add_argument("--blocks", type=int, help="number of blocks for standard errors")
    ap.add_argument("--samples", type=int, help="samples per block")
    ap.add_argument("--bins", type=int, help="number of profile bins")
    ap.add_argument("--tc", type=float, help="TC-model time t_c (0 = off)")
    ap.add_argument("--aspect", type=float, help="box aspect ratio H/L")
    ap.add_argument("--g", type=float, help="gravity (conduction: default from the hydrostatic gravity rule (docs/conventions.md))")
    ap.add_argument("--T-hot", dest="T_hot", type=float, help="conduction: bottom wall temperature")
    ap.add_argument("--T-cold", dest="T_cold", type=float, help="conduction: top wall temperature")
    ap.add_argument("--T-wall", dest="T_wall", type=float,
                    help="leidenfrost: a fixed thermal wall temperature (default with --F: found by feedback)")
    ap.add_argument("--R", type=float, help="leidenfrost: heat-loss parameter (1 - r) H^2 (with --f: the box)")
    ap.add_argument("--F", type=float, help="leidenfrost: requested F = g H / T_b (T_wall found by feedback)")
    ap.add_argument("--f", type=float, help="leidenfrost: filling nu_mean / nu_c (with --R: the box)")
    ap.add_argument("--F-tol", dest="F_tol", type=float, help=f"leidenfrost: feedback tolerance on F ({Leidenfrost.defaults['F_tol']:g})")
    ap.add_argument("--T-wall-start", dest="T_wall_start", type=float,
                    help=f"leidenfrost: the feedback's starting wall temperature (default T_b / {INITIAL_RATIO:g})")
    ap.add_argument("--probe-samples", dest="probe_samples", type=int,
                    help=f"leidenfrost: feedback samples of T_b per equilibration chunk ({Leidenfrost.defaults['probe_samples']})")
    ap.add_argument("--T0", type=float, help="eos/cooling/helfand: initial temperature")
    ap.add_argument("--lag-min", dest="lag_min", type=float, help="helfand: start of the lag window (collisions per particle)")
    ap.add_argument("--lag-max", dest="lag_max", type=float, help="helfand: end of the lag window (collisions per particle)")
    ap.add_argument("--boundary", choices=("periodic", "walls"),
                    help="eos: periodic box with the virial pressure (default) or elastic walls along x")
    ap.add_argument("--start", choices=("triangular", "square"),
                    help="eos: initial positions, the strain-free triangular crystal (default) or a square lattice "
                         "in the same box (melts at once: the state is approached from the disordered side)")
    ap.add_argument("--fit-window", dest="fit_window", type=float, help="conduction: wall-fit window, fraction of H")
    ap.add_argument("--fit-skip", dest="fit_skip", type=float, help="conduction: diameters next to each wall left out of the fit")
    ap.add_argument("--bin-width", dest="bin_width", type=float, help="conduction/leidenfrost: profile bin width (d)")
    ap.add_argument("--resample-tangential", dest="resample_tangential", action="store_true", default=None,
                    help="thermal walls also redraw the tangential velocity")
    ap.add_argument("--checkpoint", help="checkpoint path (default OUT.ckpt.npz)")
    ap.add_argument("--checkpoint-every", dest="checkpoint_every", type=float, default=300.0,
                    help="wall seconds between checkpoints (> 0)")
    ap.add_argument("--progress-every", dest="progress_every", type=float, default=10.0,
                    help="seconds between progress lines on stderr (0: every step)")
    ap.add_argument("--quiet", action="store_true", help="no progress lines")
    return ap


def scene_params(args):
    """The scene's parameters from parsed arguments (runner options and unset options left out)."""
    return {k: v for k, v in vars(args).items() if k not in RUNNER_OPTIONS and v is not None}


def check_runner_options(args):
    """The runner's own numbers: finite and positive; raises ParameterError naming the option."""
    v = args.checkpoint_every
    if not (math.isfinite(v) and v > 0):
        raise ParameterError(f"--checkpoint-every={v:g}: must be a positive number of seconds")
    v = args.progress_every
    if not (math.isfinite(v) and v >= 0):
        raise ParameterError(f"--progress-every={v:g}: must be a number of seconds >= 0 (0: every step)")


def scene_from_argv(argv, check_memory_here=True):
    """Parse ``simulate.py``'s arguments (without running anything) and build the scene: the
    checks a run makes before its first step. Raises ParameterError naming the parameter.
    ``check_memory_here=False``: the run is meant for another machine (a cluster node)."""
    from . import make_scene

    args = build_parser(raising=True).parse_args(list(argv))
    check_runner_options(args)
    return make_scene(args.scene, check_memory_here=check_memory_here, **scene_params(args))
