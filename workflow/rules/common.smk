# Configuration, validation and path helpers shared by every rule file.
import json
import os
import sys

from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version

min_version("9.0")

# The jobs run this checkout's code. The Snakefile imports it from here, and every job (shell and
# script rules alike) finds it first on PYTHONPATH; an installed package of another checkout is
# named in one line, a job environment that would still import another is an error.
SCRIPTS = os.path.join(workflow.basedir, "scripts")
sys.path.insert(0, SCRIPTS)
from granular.workflow import checkout, config_check, configs, sweep  # noqa: E402
from granular.workflow.entry import stop  # noqa: E402 - bad input: one line, the status of bad input

checkout.use_checkout(SCRIPTS)
try:
    checkout.jobs_import(sys.executable, SCRIPTS)
except checkout.CheckoutMismatch as _exc:
    stop(str(_exc))
_note = checkout.installed_elsewhere(sys.executable, SCRIPTS)
if _note:
    print(_note, file=sys.stderr)

try:
    # a config may state only what differs from another (extends: config.yaml; docs/workflow.md)
    configs.resolve_in_place(config, workflow.config_settings.configfiles)
    # unknown keys, the schema (its defaults filled in), then the physics of every run
    for _warning in config_check.check_all(config):
        print(f"config warning: {_warning}", file=sys.stderr)
except (configs.ConfigInheritanceError, configs.ConfigFileError, config_check.ConfigError) as _exc:
    stop(str(_exc))

OUT = config["results"]
PYTHON = sys.executable
SIMULATE = os.path.join(workflow.basedir, "scripts", "simulate.py")
SOLVE = os.path.join(workflow.basedir, "scripts", "solve_leidenfrost.py")
MD_THREADS = int(config["md"]["threads"])


wildcard_constraints:
    nu=r"[0-9.eE+-]+",
    g=r"[0-9.eE+-]+|rule",
    N=r"\d+",
    seed=r"\d+",
    case=r"[A-Za-z0-9]+",
    tc=r"[0-9.eE+-]+",
    sweep=r"F|R",
    value=r"[0-9.eE+-]+",


def out(path):
    """A path under the results root."""
    return os.path.join(OUT, path)


def runs_of(scene, **select):
    """Run files of ``scene`` in sweep order, optionally selected by wildcard values."""
    return [out(p) for p in sweep.run_paths(config, scene, **select)]


def dataset(scene):
    """The dataset collecting a scene's runs."""
    return out(f"datasets/{scene}.nc")


def logfile(rule, stem):
    return out(f"logs/{rule}/{stem}.log")


def benchfile(rule, stem):
    return out(f"benchmarks/{rule}/{stem}.tsv")


def stem(pattern):
    """A file pattern's name without folder and extension: the log and benchmark name of its job."""
    return os.path.splitext(os.path.basename(pattern))[0]


_MD_COMMANDS = {}


def md_command(kind, scope):
    """The shell command of the ``run_<kind>`` rules, ``scripts/simulate.py SCENE`` (numba follows the job's threads).

    Snakemake evaluates a ``shell:`` expression twice: when the rule is defined and again when its job
    runs, inside a function whose argument ``rule`` is the rule's name. In md.smk's loop the second
    evaluation would see the loop variable's last value, so then (``scope``, the caller's ``locals()``,
    holds ``rule``) the command is the one recorded under the rule's name at definition.
    """
    name = scope.get("rule")
    if isinstance(name, str) and name in _MD_COMMANDS:
        return _MD_COMMANDS[name]
    scene = sweep.SCENE_OF.get(kind, kind)
    cmd = f"NUMBA_NUM_THREADS={{threads}} {{params.python}} {{params.simulate}} {scene} {{params.opts}} --out {{output}} 2> {{log}}"
    _MD_COMMANDS[f"run_{kind}"] = cmd
    return cmd


#: scheduler requests of the cheap steps (runtime in minutes, memory in MB); an MD run's follow from its cost
SMALL_JOB = {"runtime": 5, "mem_mb": 1000}  # a table, a figure, a fit
MEDIUM_JOB = {"runtime": 10, "mem_mb": 2000}  # a dataset, the validation report

#: the rules that compute (MD runs, hydrodynamic solutions): cluster jobs under an executor plugin.
#: Every other rule runs where Snakemake runs (the Snakefile's localrules; docs/slurm.md). The MD
#: run rules add themselves (md.smk).
COMPUTE_RULES = {"run_restitution", "solve_leidenfrost", "leidenfrost_sweep", "solver_convergence"}


def plot_options(figure):
    """Plot options of one figure: plots.common merged with plots.<figure>."""
    plots = config.get("plots") or {}
    merged = {**(plots.get("common") or {}), **(plots.get(figure) or {})}
    # sorted: Snakemake's params trigger compares the rendered value, so key order must not matter
    return dict(sorted(merged.items()))


def wc_dict(wildcards):
    return {k: str(v) for k, v in wildcards.items()}


def md_runtime(scene):
    return lambda wildcards: sweep.runtime_minutes(config, scene, wc_dict(wildcards))


def md_mem(wildcards):
    return sweep.mem_mb(wc_dict(wildcards))


def md_options(scene):
    return lambda wildcards: sweep.cli_options(config, scene, wc_dict(wildcards))


def leidenfrost_hydro_of(case=None):
    """Hydrodynamic solution files, one per Leidenfrost run (in run order)."""
    sel = {} if case is None else {"case": case}
    return [out(p) for p in sweep.hydro_paths(config, **sel)]


def leidenfrost_cases():
    return [wc["case"] for wc in sweep.runs(config, "leidenfrost")]


def paper_targets(case=None):
    cases = config["leidenfrost"]["cases"]
    t = {c: {k: float(v[k]) for k in ("R", "F", "f")} for c, v in sorted(cases.items())}
    return t if case is None else t[case]


def sweep_params(name, key):
    sw = sweep.leidenfrost_sweep(config, name)
    if key == "fixed":
        other = sweep.LEIDENFROST_SWEEPS[name]
        return {other: sw[other], "f": sw["f"]}
    if key == "hydro_points":
        return int(sw["hydro_points"])
    return sw[key]


#: the Leidenfrost cases, in the config's order; each draws a profile figure and a row of the oscillation's
LEIDENFROST_CASES = list(config["leidenfrost"]["cases"])
#: cases named after a figure of the paper keep its file and target (figures/fig5.png, `snakemake fig5`)
PAPER_CASE_FIGURES = {"fig5": "Fig. 5", "fig7": "Fig. 7"}


def case_figure(case):
    """The profile figure of a Leidenfrost case: the paper's name (fig5, fig7) or leidenfrost_<case>."""
    return case if case in PAPER_CASE_FIGURES else f"leidenfrost_{case}"


for _case in LEIDENFROST_CASES:
    # leidenfrost_sweep is a rule, leidenfrost_oscillation and leidenfrost_modes figures: a case of that name
    # would take them
    if case_figure(_case) in ("leidenfrost_sweep", "leidenfrost_oscillation", "leidenfrost_modes"):
        raise WorkflowError(f"config error: leidenfrost.cases.{_case}: the case's figure would be named "
                            f"{case_figure(_case)}, which the workflow uses for another; rename the case")


def _oscillation_records():
    """The main run of every Leidenfrost case (first t_c, first seed)."""
    return [sweep.run_records(config, "leidenfrost", case=c, tc=config["leidenfrost"]["cases"][c]["tc"][0])[0]
            for c in LEIDENFROST_CASES]


def oscillation_runs():
    return [out(run.path) for run in _oscillation_records()]


def oscillation_hydro():
    return [out(run.hydro) for run in _oscillation_records()]


def representative_runs(scene):
    """The representative point's runs (main seed first, then the replicas): workflow.sweep.representative_records."""
    return [out(r["path"] if isinstance(r, dict) else r.path) for r in sweep.representative_records(config, scene)]


def precision_targets():
    """{scene: target_error} of the scenes measured to a precision (their cost is priced in the laws table)."""
    return {s: config[s]["target_error"] for s in ("eos", "cooling", "conduction", "helfand")
            if config.get(s) and config[s].get("target_error") is not None}


def ecmc_runs():
    """Every event-chain Monte Carlo run file the config asks for (eos.ecmc; none without it)."""
    return [out(run["path"]) for run in sweep.ecmc_runs(config)]


#: the Leidenfrost sweeps that have values (each draws a figure)
ACTIVE_SWEEPS = [name for name in sweep.LEIDENFROST_SWEEPS if sweep.leidenfrost_sweep(config, name)]
DATASETS = [dataset(scene) for scene in ("eos", "cooling", "conduction", "leidenfrost")]
#: the equilibrium (Einstein-Helfand) kappa is optional: Fig. 4 draws it when the config has a helfand section
HELFAND = [dataset("helfand")] if config.get("helfand") else []
DATASETS += HELFAND
TABLES = [out(f"tables/{name}.{ext}") for name in
          ("eos", "cooling", "conduction", "leidenfrost", "kappa_fit", "error_vs_time", "leidenfrost_oscillation",
           "leidenfrost_modes")
          for ext in ("csv", "html")]
FITS = [out("fits/kappa_walls.nc"), out("fits/kappa_fit.nc")]
#: the eos box by event-chain Monte Carlo against the virial (ecmc.smk, tables.smk), read by Fig. 1 and the
#: validation report, when the config asks for ECMC runs
ECMC_TABLE = [out("tables/eos_ecmc.csv")] if ecmc_runs() else []
TABLES += [out(f"tables/eos_ecmc.{ext}") for ext in ("csv", "html")] if ECMC_TABLE else []
