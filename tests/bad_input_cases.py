"""The bad-input cases of every entry point and of the workflow's config, what each must give, and
the writer of docs/bad-input.md.

Each case is a command of an entry point (``scripts/X.py ARGS``, run in this process through its
``main`` as ``entry.run`` would run it) or a change to config/tiny.yaml (checked as
``snakemake -n`` checks it, ``config_check.check_all``), with the exit status it must end with and
words its one line must hold. tests/unit/test_bad_input.py runs every case and checks both, and
fails when docs/bad-input.md differs from what the cases give now;

    python tests/bad_input_cases.py            # rewrites docs/bad-input.md from the cases

so the document's table is measured, never typed. The cases run in a scratch folder (paths are
shown relative to it) with the machine's available memory fixed at ``MEMORY`` bytes, so the
messages are the same on every machine.
"""
from __future__ import annotations

import contextlib
import dataclasses
import importlib.util
import io
import os
import re
import shlex
import sys
import tempfile
from typing import Callable
from unittest import mock

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIPTS = os.path.join(REPO, "scripts")
DOC = os.path.join(REPO, "docs", "bad-input.md")
#: the available memory the cases see (bytes): a machine-independent table
MEMORY = 16e9
TINY = os.path.join(REPO, "config", "tiny.yaml")
#: a short eos run (the checkpoint cases resume it); eos needs >= 16 samples
EOS_SHORT = "eos --nu 0.7 --N 100 --collisions 4 --equilibrate 2 --blocks 4 --samples 4 --quiet"
LEID = "leidenfrost --R 20 --F 0.5 --f 0.43 --r 0.99 --N 300"


@dataclasses.dataclass
class Case:
    """One bad input: ``script`` (``simulate``, ...; None for a config change) with ``args``, or
    ``config`` (a function changing the tiny config in place); the status it must exit with and words
    its one line must hold; ``pick`` selects the documented line where a run prints more (a warning
    before its summary); ``patches`` (target, value) emulate a fault (a full disk);
    ``normalise`` (regex, replacement) hides what changes between runs (times)."""

    group: str
    label: str
    status: int
    words: tuple
    script: str | None = None
    args: str = ""
    config: Callable | None = None
    pick: str | None = None
    patches: tuple = ()
    normalise: tuple = ()


def _set(path, value):
    """A config change: set the dotted ``path`` of the config to ``value``."""
    def change(c):
        node = c
        keys = path.split(".")
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
    return change


def _enospc_npz(*a, **k):
    raise OSError(28, "No space left on device")


def _hdf_error(*a, **k):
    raise RuntimeError("NetCDF: HDF error")


SIM = "simulate"
SECTIONS = {
    "simulate": "Command line: `simulate.py`",
    "ecmc": "Command line: `ecmc_pressure.py`",
    "solve": "Command line: `solve_leidenfrost.py`",
    "steps": "The workflow's other entry points",
    "config": "Workflow configuration (`snakemake -n`; `check_config.py`)",
}

CASES = [
    # ------------------------------------------------------------ simulate.py: sizes and lattices
    Case("simulate", "eos --N 1000000000", 2, ("N=1000000000", "memory"), SIM, "eos --nu 0.8 --N 1000000000 --out o.nc"),
    Case("simulate", "eos --N 3000000000 (beyond int32)", 2, ("32-bit",), SIM, "eos --nu 0.8 --N 3000000000 --out o.nc"),
    Case("simulate", "eos --nu 1e-7 --N 2000 (dilute: huge box)", 2, ("raise nu",), SIM,
         "eos --nu 1e-7 --N 2000 --out o.nc"),
    Case("simulate", "eos --blocks 1000000 --samples 100000", 2, ("fewer --blocks x --samples",), SIM,
         "eos --nu 0.7 --blocks 1000000 --samples 100000 --out o.nc"),
    Case("simulate", "conduction --bins 1000000000000", 2, ("fewer --bins",), SIM,
         "conduction --nu 0.8 --N 300 --bins 1000000000000 --out o.nc"),
    Case("simulate", "eos --nu 0.8 --N 200 --aspect 1e6", 2, ("aspect=1000000.0",), SIM,
         "eos --nu 0.8 --N 200 --aspect 1e6 --out o.nc"),
    Case("simulate", "eos --nu 0.8 --N 200 --aspect 100", 2, ("holds 456 disks",), SIM,
         "eos --nu 0.8 --N 200 --aspect 100 --out o.nc"),
    Case("simulate", "cooling --nu 0.5 --N 200 --aspect 100", 2, ("holds 456 disks",), SIM,
         "cooling --nu 0.5 --N 200 --aspect 100 --out o.nc"),
    Case("simulate", "conduction --nu 0.8 --N 300 --aspect 100", 2, ("86% off",), SIM,
         "conduction --nu 0.8 --N 300 --aspect 100 --out o.nc"),
    Case("simulate", "conduction --nu 0.8 --N 300 --aspect 1e-3", 2, ("fit_skip=2.0", "overlap"), SIM,
         "conduction --nu 0.8 --N 300 --aspect 1e-3 --out o.nc"),
    Case("simulate", "leidenfrost --aspect 1e6 (N exact; box too narrow)", 2, ("narrower than 3 diameters",), SIM,
         "leidenfrost --nu 0.3 --N 300 --r 0.99 --g 1 --T-wall 1 --aspect 1e6 --out o.nc"),
    Case("simulate", "leidenfrost --nu 0.88 (disks do not fit)", 2, ("do not fit",), SIM,
         "leidenfrost --nu 0.88 --N 300 --r 0.99 --g 1 --T-wall 1 --out o.nc"),
    Case("simulate", "conduction --N 50 (wall-fit windows overlap)", 2, ("overlap",), SIM,
         "conduction --nu 0.8 --N 50 --out o.nc"),
    # ------------------------------------------------------------ simulate.py: parameters found by the study
    Case("simulate", "leidenfrost --nu 0.5 without --r", 2, ("r:", "needs --r"), SIM,
         "leidenfrost --nu 0.5 --out o.nc"),
    Case("simulate", "eos --collisions 1e18 (beyond the 64-bit counters)", 2, ("collisions=1e+18", "64-bit"), SIM,
         "eos --nu 0.7 --N 200 --collisions 1e18 --out o.nc"),
    Case("simulate", "conduction --bins 1 (no bins in the wall fit's window)", 2, ("bins=1", "--bin-width", "--fit-window"),
         SIM, "conduction --nu 0.8 --N 1000 --bins 1 --collisions 1500 --equilibrate 50 --out o.nc"),
    Case("simulate", "conduction --bin-width 1e6", 2, ("bin_width=1e+06", "--fit-window"), SIM,
         "conduction --nu 0.8 --N 1000 --bin-width 1e6 --collisions 1500 --equilibrate 50 --out o.nc"),
    Case("simulate", "cooling --T0 1e300", 2, ("T0=1e+300", "temperature"), SIM,
         "cooling --nu 0.5 --N 200 --T0 1e300 --out o.nc"),
    Case("simulate", "cooling --T0 1e-300", 2, ("T0=1e-300",), SIM, "cooling --nu 0.5 --N 200 --T0 1e-300 --out o.nc"),
    Case("simulate", "leidenfrost --probe-samples 100000000", 2, ("probe_samples=100000000", "at most 1425"), SIM,
         f"{LEID} --probe-samples 100000000 --out o.nc"),
    Case("simulate", "leidenfrost --bins 1 (T_b would be the whole box's)", 2, ("bins=1", "T_b", "at least 8 bins"), SIM,
         f"{LEID} --bins 1 --out o.nc"),
    Case("simulate", "leidenfrost --F 100 --T-wall 60 (F beyond the gas's scale height)", 2,
         ("F=100", "scale height", "levitation"), SIM,
         "leidenfrost --R 20 --F 100 --f 0.5543 --r 0.98815 --g 1 --N 300 --T-wall 60 --bin-width 1 --out o.nc"),
    Case("simulate", "leidenfrost --F with --T-wall (the fixed wall wins)", 0, ("warning", "T_wall=1.3", "not steered"),
         SIM, "leidenfrost --R 20 --F 0.1414 --f 0.433 --r 0.992 --N 300 --bin-width 1 --T-wall 1.3 "
              "--collisions 2 --equilibrate 2 --samples 2 --blocks 2 --quiet --out fixed.nc",
         pick="warning"),
    Case("simulate", "--bins with --bin-width (the count wins)", 0, ("bins=10 sets the profile bins",), SIM,
         f"{LEID} --bins 10 --bin-width 2 --collisions 1 --equilibrate 1 --quiet --out bins.nc", pick="bins=10"),
    Case("simulate", "leidenfrost --bin-width 1e6 (at least 8 bins)", 0, ("wider than H/8",), SIM,
         f"{LEID} --bin-width 1e6 --collisions 1 --equilibrate 1 --quiet --out wide.nc", pick="wider than"),
    Case("simulate", "a short leidenfrost run with the default --probe-samples", 0, ("(the default)", "takes 57"), SIM,
         f"{LEID} --collisions 1 --equilibrate 1 --quiet --out probe.nc", pick="probe_samples"),
    # ------------------------------------------------------------ simulate.py: paths and runner options
    Case("simulate", "--out ''", 2, ("--out=''",), SIM, f"{EOS_SHORT} --out ''"),
    Case("simulate", "--out an existing folder", 2, ("is a folder",), SIM, f"{EOS_SHORT} --out dir"),
    Case("simulate", "--out under a regular file", 2, ("regular file",), SIM, f"{EOS_SHORT} --out file.txt/run.nc"),
    Case("simulate", "--out in a read-only file system (/proc)", 2, ("cannot write in the folder /proc",), SIM,
         f"{EOS_SHORT} --out /proc/run.nc"),
    Case("simulate", "--out 'folder/' (trailing slash)", 2, ("is a folder",), SIM, f"{EOS_SHORT} --out newdir/"),
    Case("simulate", "--checkpoint ''", 2, ("--checkpoint=''",), SIM, f"{EOS_SHORT} --out o.nc --checkpoint ''"),
    Case("simulate", "--checkpoint an existing folder", 2, ("--checkpoint=dir",), SIM,
         f"{EOS_SHORT} --out o.nc --checkpoint dir"),
    Case("simulate", "--checkpoint the same file as --out", 2, ("the same file as --out",), SIM,
         f"{EOS_SHORT} --out o8.nc --checkpoint o8.nc"),
    Case("simulate", "--checkpoint under a regular file", 2, ("regular file",), SIM,
         f"{EOS_SHORT} --out o.nc --checkpoint file.txt/c.npz"),
    Case("simulate", "--checkpoint-every 0", 2, ("--checkpoint-every=0",), SIM, f"{EOS_SHORT} --out o.nc --checkpoint-every 0"),
    Case("simulate", "--checkpoint-every -5", 2, ("--checkpoint-every=-5",), SIM,
         f"{EOS_SHORT} --out o.nc --checkpoint-every -5"),
    Case("simulate", "--checkpoint-every nan", 2, ("--checkpoint-every=nan",), SIM,
         f"{EOS_SHORT} --out o.nc --checkpoint-every nan"),
    Case("simulate", "--progress-every -1", 2, ("--progress-every=-1",), SIM, f"{EOS_SHORT} --out o.nc --progress-every -1"),
    Case("simulate", "--seed -1", 2, ("seed=-1",), SIM, f"{EOS_SHORT} --out o.nc --seed -1"),
    Case("simulate", "an unknown option (argparse)", 2, ("unrecognized arguments: --colisions",), SIM,
         f"{EOS_SHORT} --out o.nc --colisions 4"),
    # ------------------------------------------------------------ simulate.py: checkpoints, faults of the run
    Case("simulate", "truncated checkpoint", 0, ("cannot be read", "starting afresh"), SIM, f"{EOS_SHORT} --out c_trunc/run.nc"),
    Case("simulate", "empty checkpoint", 0, ("cannot be read",), SIM, f"{EOS_SHORT} --out c_empty/run.nc"),
    Case("simulate", "text file as checkpoint", 0, ("cannot be read",), SIM, f"{EOS_SHORT} --out c_text/run.nc"),
    Case("simulate", "checkpoint of other parameters (N 100 -> 120)", 0, ("other parameters (N 100 -> 120)",), SIM,
         EOS_SHORT.replace("--N 100", "--N 120") + " --out c_other/run.nc"),
    Case("simulate", "cooling --nu 0.5 --N 500 --r 0.3 --collisions 200 --equilibrate 10 (inelastic collapse)", 3,
         ("inelastic collapse", "r = 0.3", "--tc"), SIM,
         "cooling --nu 0.5 --N 500 --r 0.3 --collisions 200 --equilibrate 10 --quiet --out collapse.nc"),
    Case("simulate", "disk full while writing the output (emulated: netCDF's 'HDF error' with no space left)", 4,
         ("disk is full", "nothing was written", "checkpoint"), SIM, f"{EOS_SHORT} --out full/run.nc",
         patches=(("xarray.Dataset.to_netcdf", _hdf_error), ("granular.io._free_bytes", lambda d: 0))),
    Case("simulate", "disk full while writing a checkpoint (emulated: ENOSPC): the run goes on", 0,
         ("warning: checkpoint at step", "disk is full", "the run goes on"), SIM,
         f"{EOS_SHORT} --out ckfull/run.nc --checkpoint-every 1e-9",
         patches=(("numpy.savez", _enospc_npz), ("granular.io._free_bytes", lambda d: 0)), pick="warning"),
    # ------------------------------------------------------------ ecmc_pressure.py
    Case("ecmc", "--nu 0.7 --N 3000000000", 2, ("--N=3000000000", "memory"), "ecmc_pressure",
         "--nu 0.7 --N 3000000000 --out o.nc"),
    Case("ecmc", "--nu 1e-7 --N 2000 (dilute: huge grid)", 2, ("--nu=1e-07", "raise --nu"), "ecmc_pressure",
         "--nu 1e-7 --N 2000 --out o.nc"),
    Case("ecmc", "--sweeps 1e9", 2, ("--sweeps=1e+09", "more --blocks"), "ecmc_pressure",
         "--nu 0.7 --N 2000 --sweeps 1e9 --out o.nc"),
    Case("ecmc", "--ell 1e-12 (chains too short to lift)", 2, ("--ell=1e-12", "lifts per block"), "ecmc_pressure",
         "--nu 0.7 --N 200 --sweeps 4 --blocks 2 --ell 1e-12 --equilibrate 0 --out o.nc"),
    Case("ecmc", "--seed -1", 2, ("--seed=-1",), "ecmc_pressure", "--nu 0.7 --seed -1 --out o.nc"),
    Case("ecmc", "--sweeps inf", 2, ("--sweeps=inf",), "ecmc_pressure", "--nu 0.7 --sweeps inf --out o.nc"),
    Case("ecmc", "--nu 0.95 (beyond close packing)", 2, ("--nu=0.95",), "ecmc_pressure", "--nu 0.95 --out o.nc"),
    Case("ecmc", "--out under a regular file", 2, ("regular file",), "ecmc_pressure", "--nu 0.7 --out file.txt/o.nc"),
    # ------------------------------------------------------------ solve_leidenfrost.py
    Case("solve", "--from-run a text file", 2, ("is not a netCDF file",), "solve_leidenfrost", "--from-run file.txt --out h.nc"),
    Case("solve", "--from-run an empty file", 2, ("is empty",), "solve_leidenfrost", "--from-run empty.nc --out h.nc"),
    Case("solve", "--from-run a folder", 2, ("is a folder",), "solve_leidenfrost", "--from-run dir --out h.nc"),
    Case("solve", "--from-run a truncated netCDF", 2, ("truncated or damaged",), "solve_leidenfrost",
         "--from-run trunc.nc --out h.nc"),
    Case("solve", "--from-run the solver's own output", 2, ("hydrodynamic solution",), "solve_leidenfrost",
         "--from-run hydro.nc --out h.nc"),
    Case("solve", "--from-run an eos run", 2, ("is a 'eos' run",), "solve_leidenfrost", "--from-run eos.nc --out h.nc"),
    Case("solve", "--from-run a missing file", 2, ("does not exist",), "solve_leidenfrost", "--from-run nope.nc --out h.nc"),
    Case("solve", "--tol 0", 2, ("--tol=0",), "solve_leidenfrost", "--R 2 --F 0.5 --f 0.3 --tol 0 --out h.nc"),
    Case("solve", "--tol -1", 2, ("--tol=-1",), "solve_leidenfrost", "--R 2 --F 0.5 --f 0.3 --tol -1 --out h.nc"),
    Case("solve", "--tol nan", 2, ("--tol=nan",), "solve_leidenfrost", "--R 2 --F 0.5 --f 0.3 --tol nan --out h.nc"),
    Case("solve", "--n-uniform 0", 2, ("--n-uniform=0",), "solve_leidenfrost", "--R 2 --F 0.5 --f 0.3 --n-uniform 0 --out h.nc"),
    Case("solve", "--n-uniform 1000000000 (beyond the memory)", 2, ("--n-uniform=1000000000", "memory"),
         "solve_leidenfrost", "--R 20 --F 0.5 --f 0.4 --n-uniform 1000000000 --out h.nc"),
    Case("solve", "--time-limit 0", 2, ("--time-limit=0",), "solve_leidenfrost", "--R 2 --F 0.5 --f 0.3 --time-limit 0 --out h.nc"),
    Case("solve", "--out under a regular file", 2, ("regular file",), "solve_leidenfrost",
         "--R 2 --F 0.5 --f 0.3 --out file.txt/t.nc"),
    Case("solve", "--out an existing folder", 2, ("is a folder",), "solve_leidenfrost", "--R 2 --F 0.5 --f 0.3 --out dir"),
    Case("solve", "--f 1.5", 2, ("parameter f",), "solve_leidenfrost", "--R 2 --F 0.5 --f 1.5 --out h.nc"),
    Case("solve", "--R abc (argparse: the same status as every bad input)", 2, ("argument --R",), "solve_leidenfrost",
         "--R abc --F 0.5 --f 0.3 --out h.nc"),
    Case("solve", "--R 20 --F 100 --f 0.4 (far beyond levitation: a solution)", 0, ("converged",), "solve_leidenfrost",
         "--R 20 --F 100 --f 0.4 --out h100.nc", pick="converged", normalise=((r"converged in .*", "converged in ... s: ..."),)),
    Case("solve", "--R 20 --F 1000 --f 0.4", 0, ("converged",), "solve_leidenfrost", "--R 20 --F 1000 --f 0.4 --out h1000.nc",
         pick="converged", normalise=((r"converged in .*", "converged in ... s: ..."),)),
    Case("solve", "--R 1e12 --F 0.5 --f 0.4 --time-limit 2 (no result within the limit)", 3,
         ("NOT CONVERGED", "time limit of 2 s"), "solve_leidenfrost", "--R 1e12 --F 0.5 --f 0.4 --time-limit 2 --out tl.nc",
         pick="NOT CONVERGED", normalise=((r"after [0-9.]+ s", "after ... s"),)),
    # ------------------------------------------------------------ the workflow's other steps
    Case("steps", "collect_runs.py with a truncated run file", 2, ("trunc.nc", "truncated or damaged", "snakemake --cores 1 --force"),
         "collect_runs", "--scene eos --out ds.nc eos.nc trunc.nc"),
    Case("steps", "collect_runs.py with a run of another scene", 2, ("expected 'cooling'",), "collect_runs",
         "--scene cooling --out ds.nc eos.nc"),
    Case("steps", "leidenfrost_sweep.py --f 1.5", 2, ("--f 1.5",), "leidenfrost_sweep",
         "--sweep F --R 20 --f 1.5 --values 0.3 --out s.nc"),
    Case("steps", "plot_figure.py fig1 without its dataset", 2, ("needs --dataset",), "plot_figure", "fig1 --out f.png"),
    Case("steps", "check_config.py with malformed YAML", 2, ("bad.yaml:3:", "not valid YAML"), "check_config", "bad.yaml"),
    # ------------------------------------------------------------ the workflow's configuration
    Case("config", "conduction.N: 40", 2, ("fit_skip=2.0", "overlap"), config=_set("conduction.N", 40)),
    Case("config", 'leidenfrost.cases.fig7.f: "0.97"', 2, ("do not fit",), config=_set("leidenfrost.cases.fig7.f", "0.97")),
    Case("config", "validation.finite_size.conduction N: [40]", 2, ("validation finite size",),
         config=_set("validation.finite_size.conduction", {"nu": ["0.870"], "N": [40]})),
    Case("config", 'eos.aspect: "100"', 2, ("holds 456 disks",), config=_set("eos.aspect", "100")),
    Case("config", "a section `eso:`", 2, ("did you mean 'eos'?",), config=_set("eso", {"N": 200})),
    Case("config", "cooling.colisions", 2, ("did you mean 'collisions'?",), config=_set("cooling.colisions", 100)),
    Case("config", "leidenfrost.cases.fig5.Tw", 2, ("did you mean 'T_wall'?",), config=_set("leidenfrost.cases.fig5.Tw", "1")),
    Case("config", "eos.seeds: [2^70]", 2, ("must be below 2^63",), config=_set("eos.seeds", [2 ** 70])),
    Case("config", "conduction.N: -5 (the schema)", 2, ("conduction.N", "minimum"), config=_set("conduction.N", -5)),
    Case("config", 'leidenfrost.sweeps.F.values: ["0.3", "1000"]', 2, ("sweeps.F", "F=1000", "levitation"),
         config=_set("leidenfrost.sweeps.F.values", ["0.3", "1000"])),
    Case("config", "results: /etc/passwd", 2, ("results = '/etc/passwd'", "not a folder"),
         config=_set("results", "/etc/passwd")),
    Case("config", 'leidenfrost.cases.fig5.F: "100" with T_wall: "60"', 2, ("fig5", "F=100", "scale height"),
         config=_set("leidenfrost.cases.fig5.F", "100")),
    Case("config", 'config/tiny.yaml as shipped (fig5 gives F and T_wall: the wall wins)', 0, ("config warning", "not steered"),
         config=lambda c: None),
]


# ------------------------------------------------------------------ files the cases read
def make_files(work):
    """The files and folders the cases name, in the scratch folder ``work``."""
    from granular import hydro
    from granular.scenes import make_scene, runner

    os.makedirs(os.path.join(work, "dir"))
    with open(os.path.join(work, "file.txt"), "w") as fh:
        fh.write("not a run\n")
    open(os.path.join(work, "empty.nc"), "wb").close()
    with open(os.path.join(work, "bad.yaml"), "w") as fh:
        fh.write("eos:\n  nu: [0.7\n  N: 3\n")
    eos = os.path.join(work, "eos.nc")
    short = dict(nu=0.7, N=100, collisions=4, equilibrate=2, blocks=4, samples=4)
    runner.run_scene(make_scene("eos", **short), out=eos, progress=False)
    with open(eos, "rb") as fh:
        data = fh.read()
    with open(os.path.join(work, "trunc.nc"), "wb") as fh:
        fh.write(data[: len(data) // 2])
    sol = hydro.solve_leidenfrost(2.0, 0.5, 0.3)
    from granular.io import write_netcdf_atomic
    write_netcdf_atomic(hydro.solution_to_dataset(sol), os.path.join(work, "hydro.nc"))
    # a good checkpoint of EOS_SHORT, then damaged copies of it, each where its case's run looks
    ck = os.path.join(work, "ck.nc")
    try:
        runner.run_scene(make_scene("eos", **short), out=ck, progress=False, abort_after_steps=3)
    except KeyboardInterrupt:
        pass
    with open(ck + ".ckpt.npz", "rb") as fh:
        good = fh.read()
    for name, content in (("c_trunc", good[: len(good) // 2]), ("c_empty", b""), ("c_text", b"hello\n"),
                          ("c_other", good)):
        os.makedirs(os.path.join(work, name))
        with open(os.path.join(work, name, "run.nc.ckpt.npz"), "wb") as fh:
            fh.write(content)


# ------------------------------------------------------------------ running a case
_MODULES = {}


def _script(name):
    if name not in _MODULES:
        spec = importlib.util.spec_from_file_location(f"bad_input_{name}", os.path.join(SCRIPTS, f"{name}.py"))
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        _MODULES[name] = mod
    return _MODULES[name]


@dataclasses.dataclass
class Result:
    case: Case
    status: int
    lines: list  # every non-empty line on stderr, normalised
    line: str  # the documented line


def _normalise(text, work, case):
    for path in {os.path.realpath(work), work}:
        text = text.replace(path + os.sep, "").replace(path, ".")
    text = text.replace(REPO, "<checkout>").replace(sys.executable, "python")
    for pattern, repl in case.normalise:
        text = re.sub(pattern, repl, text)
    return text


def _run_command(case):
    from granular.workflow import entry

    mod = _script(case.script)
    argv = shlex.split(case.args)
    path = os.path.join(SCRIPTS, f"{case.script}.py")
    try:
        with mock.patch.object(sys, "argv", [path] + argv):  # argparse names the script from argv[0]
            return entry._call(mod.main, argv, f"{case.script}.py")
    except SystemExit as e:  # argparse
        return e.code if isinstance(e.code, int) else 1


def _run_config(case):
    import yaml

    from granular.workflow import config_check, configs

    with open(TINY) as fh:
        config = yaml.safe_load(fh)
    case.config(config)
    try:
        config = configs.resolve(config, os.path.dirname(TINY))
        for w in config_check.check_all(config):
            print(f"config warning: {w}", file=sys.stderr)
    except (configs.ConfigInheritanceError, configs.ConfigFileError, config_check.ConfigError) as e:
        print(str(e), file=sys.stderr)
        return 2  # the Snakefile's stop(): entry.EXIT_BAD_INPUT
    return 0


def run_case(case, work):
    """Run ``case`` in the scratch folder ``work`` (made by :func:`make_files`): a Result."""
    from granular.engine import footprint

    err = io.StringIO()
    patches = [mock.patch.object(footprint, "available_bytes", lambda: MEMORY)]
    patches += [mock.patch(target, value) for target, value in case.patches]
    cwd = os.getcwd()
    with contextlib.ExitStack() as stack:
        for p in patches:
            stack.enter_context(p)
        stack.enter_context(contextlib.redirect_stderr(err))
        stack.enter_context(contextlib.redirect_stdout(io.StringIO()))
        os.chdir(work)
        try:
            status = _run_command(case) if case.script else _run_config(case)
        finally:
            os.chdir(cwd)
    lines = [_normalise(line, work, case) for line in err.getvalue().splitlines() if line.strip()]
    if case.pick:
        chosen = [line for line in lines if case.pick in line]
    elif status == 0:
        chosen = [line for line in lines if "warning" in line]
    else:
        chosen = [line for line in lines if not line.startswith(("usage:", " "))]
    return Result(case, status, lines, chosen[-1] if chosen else "")


def run_all(work=None):
    """Every case in a fresh scratch folder (a temporary one unless ``work`` is given): Results in order."""
    with contextlib.ExitStack() as stack:
        if work is None:
            work = stack.enter_context(tempfile.TemporaryDirectory(prefix="bad-input-"))
        make_files(work)
        return [run_case(case, work) for case in CASES]


# ------------------------------------------------------------------ where inelastic collapse sets in
#: the cooling runs of the collapse table: N = 500, 10 elastic collisions per particle of equilibration,
#: then a measurement as long as 200 collisions per particle at the initial rate, without the TC model
COLLAPSE_RUN = dict(N=500, collisions=200, equilibrate=10)
COLLAPSE_NU = (0.3, 0.5, 0.7)
COLLAPSE_R = (0.3, 0.5, 0.7, 0.9)
COLLAPSE_SEEDS = (1, 2)


def collapse_outcome(nu, r, seed):
    """'collapse at t = ...' (the detector's stop) or 'none, T/T0 = ...' for one cooling run."""
    from granular.engine.system import InelasticCollapseError
    from granular.scenes import make_scene, runner

    try:
        ds = runner.run_scene(make_scene("cooling", nu=nu, r=r, seed=seed, **COLLAPSE_RUN), progress=False)
    except InelasticCollapseError as e:
        return "collapse at t = " + re.search(r"at t = ([0-9.e+-]+)", str(e)).group(1)
    T = ds["temperature"].values
    return f"none, T/T0 = {T[-1] / T[0]:.2g}"


def collapse_table():
    """The markdown table of :func:`collapse_outcome` over COLLAPSE_NU x COLLAPSE_R, both seeds a cell."""
    head = "| nu \\ r | " + " | ".join(f"{r:g}" for r in COLLAPSE_R) + " |"
    rows = [head, "|---" * (len(COLLAPSE_R) + 1) + "|"]
    for nu in COLLAPSE_NU:
        cells = ["; ".join(f"seed {s}: {collapse_outcome(nu, r, s)}" for s in COLLAPSE_SEEDS) for r in COLLAPSE_R]
        rows.append(f"| {nu:g} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


COLLAPSE_TEXT = """
## Inelastic collapse without the TC model: where it sets in

Cooling runs of N = {N}, {equilibrate} elastic collisions per particle of equilibration, then a
measurement as long as {collisions} collisions per particle at the initial rate, without the TC model
(`simulate.py cooling --nu NU --N {N} --r R --collisions {collisions} --equilibrate {equilibrate} --seed S`).
"collapse at t": the run stopped with the message above (exit 3), the time in the run's units;
"none": it ended normally, the gas cooled to T/T0. Every run of the grid ends one way or the
other: none hangs ([run-outputs.md](run-outputs.md), "Inelastic collapse", says how the detector
sees a collapse). The TC model (`--tc 1e-3`) removes the collapse.

{table}
"""


# ------------------------------------------------------------------ the document
INTRO = """# Bad input: what each case gets

<!-- Written by `python tests/bad_input_cases.py` from the cases in tests/bad_input_cases.py;
tests/unit/test_bad_input.py fails when this file differs from what they give. Do not edit. -->

Every entry point checks its input before allocating or computing anything and answers bad
input with one line naming the parameter, option, config entry or file and what was expected.
The exit status means the same for every entry point (`scripts/*.py`) and for the workflow
(`snakemake -n` stops with the status of bad input and one line `config error: ...` naming the
config entry):

| status | meaning |
|---|---|
{statuses}

A damaged checkpoint is not an error: it is set aside with a warning and the run starts afresh.
Options one of which wins by design (a fixed `--T-wall` with a requested `--F`) run with a
warning at the start. A failed write (disk full, permission lost) leaves nothing under the final
name; a failed checkpoint is a warning and the run goes on, keeping the last checkpoint saved.
The options and checks are described in [run-outputs.md](run-outputs.md),
[hydrodynamics.md](hydrodynamics.md) and [workflow.md](workflow.md).

The tables below are measured: each case ran in a scratch folder (paths relative to it), with
the machine's available memory taken as {memory} so that the size messages are the same on every
machine, and times shown as `...`. Snakemake reads a `--configfile` itself before the workflow
starts and answers a file that is not valid YAML with "Config file is not valid JSON or YAML"
(no file, no line, status 1): `python scripts/check_config.py FILE` makes every check of
`snakemake -n` and names the line.

A damaged file under `results/` (a truncated run) stops the step that reads it with one line
naming the file and the command that remakes it (`snakemake --cores 1 --force FILE`); deleted,
it is planned again by the next `snakemake`. Every job runs the code of the checkout whose
Snakefile runs: the workflow puts that checkout's `scripts/` first on `PYTHONPATH` for shell and
`script:` rules alike, checks at start-up which `granular` a job's Python imports (another one
stops the workflow, status 2, naming both folders), and names an installed package of another
checkout (`pip install -e` of a second clone) in one line, `checkout note: ...`.
"""


def _cell(text, limit=320):
    text = text.replace("|", "\\|")
    return text if len(text) <= limit else text[: limit - 4] + " ..."


def document(results, collapse):
    """The text of docs/bad-input.md for ``results`` (run_all's) and ``collapse`` (collapse_table's)."""
    from granular.engine.footprint import human
    from granular.workflow.entry import EXIT_STATUSES

    statuses = "\n".join(f"| {code} | {meaning} |" for code, meaning in sorted(EXIT_STATUSES.items()))
    out = [INTRO.format(statuses=statuses, memory=human(MEMORY))]
    for group, title in SECTIONS.items():
        rows = [r for r in results if r.case.group == group]
        if not rows:
            continue
        first = "change to config/tiny.yaml" if group == "config" else "case"
        out.append(f"\n## {title}\n\n| {first} | exit | message |\n|---|---|---|")
        for r in rows:
            out.append(f"| {_cell(r.case.label, 120)} | {r.status} | {_cell(r.line)} |")
    out.append(COLLAPSE_TEXT.format(table=collapse, **COLLAPSE_RUN).rstrip())
    return "\n".join(out) + "\n"


def main():
    sys.path.insert(0, SCRIPTS)
    text = document(run_all(), collapse_table())
    with open(DOC, "w") as fh:
        fh.write(text)
    print(f"wrote {DOC}")


if __name__ == "__main__":
    main()
