#!/usr/bin/env python
"""Run one MD scene and write one netCDF file.

    python scripts/simulate.py eos --nu 0.85 --N 2000 --collisions 200 --seed 1 --out run.nc
    python scripts/simulate.py leidenfrost --R 360 --F 0.1414 --f 0.433 --r 0.992 --g 0.00067 --N 3000 --out leid.nc

Run lengths are in collisions per particle (``--collisions`` measured,
``--equilibrate`` before). A rerun of a killed command resumes from its
checkpoint (OUT.ckpt.npz) and ends with the same result. See docs/run-outputs.md
for every option and output variable. Bad input (a parameter, a run too big for
the memory, an output or checkpoint path that cannot be written) exits with
status 2 and one message naming it, before any simulation; a run that stops on
inelastic collapse exits with 3, one whose output cannot be written (disk full)
with 4, keeping its last checkpoint (docs/bad-input.md).
"""
import os
import sys


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    from granular.scenes.cli import build_parser, check_runner_options, scene_params

    args = build_parser(description=__doc__).parse_args(argv)
    from granular.engine.system import InelasticCollapseError
    from granular.io import OutputPathError, check_output_path
    from granular.scenes import ParameterError, make_scene
    from granular.scenes.runner import run_scene
    from granular.workflow.entry import EXIT_BAD_INPUT, EXIT_NO_RESULT

    checkpoint = args.out + ".ckpt.npz" if args.checkpoint is None else args.checkpoint
    try:
        check_runner_options(args)
        scene = make_scene(args.scene, **scene_params(args))
        check_output_path(args.out, "--out")
        check_output_path(checkpoint, "--checkpoint")
        if os.path.abspath(checkpoint) == os.path.abspath(args.out):
            raise OutputPathError(f"--checkpoint={checkpoint}: the same file as --out")
    except (ParameterError, OutputPathError) as e:
        print(f"simulate.py: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    for w in scene.warnings:
        print(f"simulate.py: warning: {w}", file=sys.stderr)
    try:
        ds = run_scene(scene, out=args.out, checkpoint=checkpoint, checkpoint_every=args.checkpoint_every,
                       progress=not args.quiet, progress_every=args.progress_every,
                       command="python scripts/simulate.py " + " ".join(argv))
    except InelasticCollapseError as e:
        print(f"simulate.py: error: {e}", file=sys.stderr)
        return EXIT_NO_RESULT
    except OSError as e:
        return write_failed(e, checkpoint)
    if "F_target" in ds.attrs:
        print(leidenfrost_summary(ds), file=sys.stderr)
    for line in precision_summary(ds):
        print(line, file=sys.stderr)
    return 0


def write_failed(error, checkpoint):
    """The one line of a run whose output could not be written (disk full, permission lost), with
    what a rerun will resume from; returns the exit status."""
    from granular.io import OutputWriteError
    from granular.workflow.entry import EXIT_WRITE_FAILED

    if not isinstance(error, OutputWriteError):
        raise error
    kept = (f"a rerun resumes from the checkpoint {checkpoint}" if os.path.exists(checkpoint)
            else "no checkpoint was saved")
    print(f"simulate.py: error: {error}; {kept}", file=sys.stderr)
    return EXIT_WRITE_FAILED


def precision_summary(ds):
    """Lines on how the equilibration ended (detected) and why the measurement stopped (a target)."""
    from granular.estimators.measures import HEADLINE

    a, name, lines = ds.attrs, ds.attrs["scene"], []
    if a.get("equilibration") == "detect":
        eq = float(a["equilibration_collisions_per_particle"])
        cap = float(a["equilibration_cap_collisions_per_particle"])
        lines.append(f"[{name}] equilibration: " + (f"stationary after {eq:.4g} collisions per particle (cap {cap:.4g}; "
                     f"drift t-statistics {a['equilibration_test']})" if int(a["equilibration_detected"]) else
                     f"NOT stationary within its cap of {cap:.4g} collisions per particle"))
    if "target_error" in a:
        q = HEADLINE[name][0]
        rel = float(ds[f"{q}_err"]) / abs(float(ds[q]))
        lines.append(f"[{name}] stopped: {a['stop_reason']}: relative error of {q} {rel:.3g} "
                     f"{'<=' if rel <= float(a['target_error']) else '>'} target {float(a['target_error']):.3g} after "
                     f"{float(a['collisions_per_particle_measured']):.4g} collisions per particle "
                     f"({q} = {float(ds[q]):.6g} +- {float(ds[q + '_err']):.2g})")
    return lines


def leidenfrost_summary(ds):
    """One line: the F reached against the request, and how the wall temperature was found."""
    a = ds.attrs
    F, eF, Ft = float(ds["F"]), float(ds["F_err"]), float(a["F_target"])
    line = (f"[leidenfrost] F = {F:.5g} +- {eF:.2g} (requested {Ft:.5g}: {100 * (F / Ft - 1):+.2f}% "
            f"+- {100 * eF / Ft:.2f}%), T_b = {float(ds['T_b']):.5g} +- {float(ds['T_b_err']):.2g}")
    if int(a.get("wall_feedback", 0)):
        line += (f"; T_wall = {float(a['T_wall']):.6g} found by feedback from {float(a['T_wall_initial']):.6g} in "
                 f"{int(a['feedback_iterations'])} change(s), equilibration F = {float(a['F_equilibration']):.5g} "
                 f"+- {float(a['F_equilibration_err']):.2g} ({'converged' if int(a['feedback_converged']) else 'NOT within tolerance'})")
    else:
        line += f"; T_wall = {float(a['T_wall']):.6g} as given"
    return line + f"; {int(a['collisions'])} collisions, {float(a['cpu_seconds']):.0f} CPU s"


if __name__ == "__main__":
    sys.exit(main())
