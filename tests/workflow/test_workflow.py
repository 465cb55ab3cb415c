"""Tests of the Snakemake workflow: dry runs of every config, lint, config
validation messages, target rules, and (marked slow) the tiny config end to end
with checks of every dataset, table and figure, the report, and that extending
a sweep or changing a plot option reruns only what it must.

Every Snakemake call runs with ``--directory`` in a temporary folder, so the
tests never touch the checkout's results/ or .snakemake/.
"""
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
import yaml

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # tests/workflow/ -> repo
SNAKEFILE = os.path.join(REPO, "Snakefile")
CONFIGS = {name: os.path.join(REPO, "config", f"{name}.yaml") for name in ("config", "paper", "tiny")}


def snakemake(workdir, *args, timeout=900):
    exe = shutil.which("snakemake")
    cmd = ([exe] if exe else [sys.executable, "-m", "snakemake"]) + [
        "--snakefile", SNAKEFILE, "--directory", str(workdir), *map(str, args)]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def job_counts(output):
    """{rule: count} from the 'Job stats' table of a Snakemake (dry) run."""
    counts = {}
    lines = output.splitlines()
    try:
        start = next(i for i, line in enumerate(lines) if line.strip() == "Job stats:")
    except StopIteration:
        return counts
    for line in lines[start + 3:]:
        m = re.match(r"^(\S+)\s+(\d+)$", line.strip())
        if not m or m.group(1) == "total":
            break
        counts[m.group(1)] = int(m.group(2))
    return counts


def write_config(path, base="tiny", **changes):
    with open(CONFIGS[base]) as fh:
        cfg = yaml.safe_load(fh)
    for dotted, value in changes.items():
        node = cfg
        keys = dotted.split(".")
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
    with open(path, "w") as fh:
        yaml.safe_dump(cfg, fh, sort_keys=False)
    return path


# ------------------------------------------------------------------ fast checks
@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_dry_run_succeeds_for_every_config(tmp_path, name):
    res = snakemake(tmp_path, "-n", "--configfile", CONFIGS[name])
    assert res.returncode == 0, res.stdout + res.stderr
    jobs = job_counts(res.stdout + res.stderr)
    for rule in ("run_eos", "run_cooling", "run_conduction", "run_leidenfrost", "solve_leidenfrost",
                 "fit_kappa", "error_vs_time_md", "solver_convergence", *[f"plot_fig{i}" for i in range(1, 8)],
                 "run_leidenfrost_sweep", "leidenfrost_sweep", "plot_leidenfrost_sweep", "plot_oscillation",
                 "table_oscillation", "table_modes", "plot_modes"):
        assert jobs.get(rule, 0) >= 1, (rule, jobs)


def test_default_config_is_used_without_configfile(tmp_path):
    res = snakemake(tmp_path, "-n")
    assert res.returncode == 0, res.stderr
    with open(CONFIGS["config"]) as fh:
        cfg = yaml.safe_load(fh)
    rep = cfg["error_vs_time"]["replicas"]
    rep = rep["eos"] if isinstance(rep, dict) else rep
    # one run per point, the representative point's replicas, and the melting points' own seeds (eos.by_nu)
    seeds = cfg["eos"]["seeds"]
    own = sum(len(v.get("seeds", seeds)) - len(seeds) for v in (cfg["eos"].get("by_nu") or {}).values())
    assert job_counts(res.stdout)["run_eos"] == len(cfg["eos"]["nu"]) + rep - 1 + own


def test_lint_reports_only_missing_conda_environments(tmp_path):
    res = snakemake(tmp_path, "--lint")
    titles = re.findall(r"^\s+\* (.+?):?$", res.stdout + res.stderr, flags=re.M)
    assert titles, res.stdout + res.stderr
    others = {t for t in titles if not t.startswith("Specify a conda environment or container")}
    assert not others, others


@pytest.mark.parametrize("changes,message", [
    ({"eos.nu": ["0.750", "0.910"]}, "eos.nu[1] = '0.910' must satisfy 0 < nu < nu_c"),
    ({"conduction.N": -5}, "-5 is less than the minimum of 1"),
    ({"cooling.colisions": 100}, "unknown key 'cooling.colisions'; did you mean 'collisions'?"),
    ({"eso": {"N": 200}}, "unknown section 'eso'; did you mean 'eos'?"),
    ({"conduction.N": 40}, "conduction.nu '0.800' (N = 40): fit_skip=2.0: the wall fit windows overlap"),
    ({"leidenfrost.cases.fig7.f": "0.97"}, "leidenfrost.cases.fig7 (N = 300, tc = '0'): N=300: the disks do not fit"),
    ({"leidenfrost.cases.fig5.r": "1.5"}, "leidenfrost.cases.fig5.r = '1.5' must satisfy 0 < r < 1"),
    ({"conduction.nu": [0.87]}, "0.87 is not of type 'string'"),
    ({"leidenfrost.cases.sweep": {"R": "20", "F": "0.3", "f": "0.5", "r": "0.99", "N": 300, "tc": ["0"], "seeds": [1]}},
     "leidenfrost.cases.sweep: the case's figure would be named leidenfrost_sweep"),
])
def test_bad_config_stops_with_a_message_naming_it(tmp_path, changes, message):
    cfg = write_config(tmp_path / "bad.yaml", **changes)
    res = snakemake(tmp_path, "-n", "--configfile", cfg)
    assert res.returncode != 0
    assert message in res.stdout + res.stderr, res.stdout + res.stderr


def _lines(res):
    """Snakemake's output lines without the note a second checkout of the package prints."""
    return [line for line in (res.stdout + res.stderr).splitlines()
            if line.strip() and not line.startswith("checkout note:")]


@pytest.mark.parametrize("changes,message", [
    # a sweep value far beyond the levitation range: stopped here, not after its MD runs
    ({"leidenfrost.sweeps.F.values": ["0.3", "1000"]}, "leidenfrost.sweeps.F value '1000' (N = 200): F=1000: the gas"),
    ({"results": "/etc/passwd"}, "config error: results = '/etc/passwd' is a regular file, not a folder"),
    ({"results": "/etc/passwd/results"}, "config error: results = '/etc/passwd/results': /etc/passwd is a regular file"),
    ({"leidenfrost.cases.fig5.F": "100"}, "leidenfrost.cases.fig5 (N = 300, tc = '0'): F=100: the gas"),
    ({"leidenfrost.bins": 1}, "config error: leidenfrost.bins: 1 is less than the minimum of 8"),
])
def test_bad_config_is_one_line_with_the_status_of_bad_input(tmp_path, changes, message):
    cfg = write_config(tmp_path / "bad.yaml", **changes)
    res = snakemake(tmp_path, "-n", "--configfile", cfg)
    assert res.returncode == 2, res.stdout + res.stderr  # every entry point's status for bad input
    lines = _lines(res)
    assert len(lines) == 1 and message in lines[0], lines


def test_fixed_wall_with_a_requested_F_warns_at_the_start(tmp_path):
    res = snakemake(tmp_path, "-n", "--configfile", CONFIGS["tiny"])
    warn = [line for line in _lines(res) if line.startswith("config warning:")]
    assert res.returncode == 0 and len(warn) == 1, warn
    assert "leidenfrost.cases.fig5" in warn[0] and "T_wall=60 fixes the wall temperature" in warn[0]


def test_malformed_yaml_is_named_by_the_config_check(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("eos:\n  nu: [0.7\n  N: 3\n")
    res = snakemake(tmp_path, "-n", "--configfile", bad)
    # Snakemake reads --configfile before the workflow starts: its own message, without the line
    assert res.returncode != 0 and "not valid JSON or YAML" in res.stdout + res.stderr
    check = subprocess.run([sys.executable, os.path.join(REPO, "scripts", "check_config.py"), str(bad)],
                           capture_output=True, text=True, timeout=120)
    assert check.returncode == 2 and check.stderr.strip() == (
        f"check_config.py: error: {bad}:3:4: not valid YAML (expected ',' or ']', but got ':')"), check.stderr
    base = tmp_path / "base.yaml"  # a base a config extends is read by the workflow: named there
    base.write_text("eos: [\n")
    child = tmp_path / "child.yaml"
    child.write_text("extends: base.yaml\n")
    res = snakemake(tmp_path, "-n", "--configfile", child)
    assert res.returncode == 2 and f"config error: {base}:2:1: not valid YAML" in _lines(res)[0], _lines(res)


def _eos_run_files(workdir, damaged=None):
    """The tiny config's eos run files, made by one short run (collect reads scene and variables),
    the one named ``damaged`` truncated."""
    from granular.scenes import make_scene, runner
    from granular.workflow import configs, sweep

    paths = [workdir / "results" / p for p in sweep.run_paths(configs.load(CONFIGS["tiny"]), "eos")]
    ds = runner.run_scene(make_scene("eos", nu=0.75, N=100, collisions=4, equilibrate=2, blocks=4, samples=4),
                          progress=False)
    paths[0].parent.mkdir(parents=True, exist_ok=True)
    for p in paths:
        ds.to_netcdf(p)
    if damaged is not None:
        data = paths[damaged].read_bytes()
        paths[damaged].write_bytes(data[: len(data) // 2])
    return paths


def test_script_rules_run_the_checkout_and_a_damaged_run_is_named_and_remade(tmp_path):
    """A decoy package first on PYTHONPATH (it raises on import): the script: rule collect_eos still
    imports this checkout's code. A truncated run file stops it with one line naming the file and
    the command that remakes it, and once deleted the run is planned again."""
    decoy = tmp_path / "decoy" / "granular"
    decoy.mkdir(parents=True)
    (decoy / "__init__.py").write_text("raise ImportError('the decoy package was imported')\n")
    env = dict(os.environ, PYTHONPATH=str(decoy.parent))
    work = tmp_path / "work"
    work.mkdir()
    paths = _eos_run_files(work, damaged=1)
    target = "results/datasets/eos.nc"
    exe = shutil.which("snakemake")
    base = ([exe] if exe else [sys.executable, "-m", "snakemake"]) + [
        "--snakefile", SNAKEFILE, "--directory", str(work), "--configfile", CONFIGS["tiny"], "--rerun-triggers", "mtime"]
    res = subprocess.run(base + ["--cores", "1", target], capture_output=True, text=True, env=env, timeout=600)
    assert res.returncode != 0, res.stdout + res.stderr
    log = (work / "results" / "logs" / "collect_eos" / "eos.log").read_text()
    assert "decoy" not in log and "Traceback" not in log, log
    rel = os.path.relpath(paths[1], work)
    errors = [line for line in log.splitlines() if "error:" in line]
    assert len(errors) == 1 and f"'{rel}' is truncated or damaged" in errors[0], log
    assert f"snakemake --cores 1 --force {rel}" in errors[0]
    paths[1].unlink()
    res = subprocess.run(base + ["-n", target], capture_output=True, text=True, env=env, timeout=300)
    assert job_counts(res.stdout) == {"run_eos": 1, "collect_eos": 1}, res.stdout + res.stderr
    _eos_run_files(work)  # the run remade (here by hand: a short one): the step runs this checkout's code
    res = subprocess.run(base + ["--cores", "1", target], capture_output=True, text=True, env=env, timeout=600)
    assert res.returncode == 0 and (work / target).exists(), res.stdout + res.stderr


def test_misspelt_section_is_one_short_message(tmp_path):
    cfg = write_config(tmp_path / "bad.yaml", eso={"N": 200})
    res = snakemake(tmp_path, "-n", "--configfile", cfg)
    out = res.stdout + res.stderr
    assert res.returncode != 0 and "unknown section 'eso'; did you mean 'eos'?" in out
    assert len(out.splitlines()) < 15 and "additionalProperties" not in out, out


def test_figure_target_needs_only_its_scene(tmp_path):
    res = snakemake(tmp_path, "fig4", "-n", "--configfile", CONFIGS["tiny"])
    jobs = job_counts(res.stdout)
    assert res.returncode == 0, res.stderr
    # Fig. 4 also draws the equilibrium (Einstein-Helfand) kappa: its runs and dataset, nothing else
    assert set(jobs) == {"run_conduction", "collect_conduction", "fit_kappa", "run_helfand", "collect_helfand",
                         "plot_fig4", "fig4"}, jobs
    res = snakemake(tmp_path, "fig3", "-n", "--configfile", CONFIGS["tiny"])
    assert job_counts(res.stdout) == {"run_conduction": 1, "plot_fig3": 1, "fig3": 1}


def test_every_leidenfrost_case_draws_its_profile_figure(tmp_path):
    third = {"R": "20", "F": "0.3", "f": "0.5", "r": "0.99", "N": 300, "tc": ["0"], "seeds": [1]}
    cfg = write_config(tmp_path / "third.yaml", **{"leidenfrost.cases.dense": third})
    res = snakemake(tmp_path, "leidenfrost_dense", "-n", "--configfile", cfg)
    assert res.returncode == 0, res.stdout + res.stderr
    assert job_counts(res.stdout) == {"run_leidenfrost": 1, "solve_leidenfrost": 1, "plot_leidenfrost_dense": 1,
                                      "leidenfrost_dense": 1}, res.stdout
    assert "results/figures/leidenfrost_dense.png" in res.stdout
    # `all` draws it beside the paper's two, which keep their names, and gives it a row of the oscillation
    res = snakemake(tmp_path, "-n", "--configfile", cfg)
    jobs = job_counts(res.stdout)
    assert res.returncode == 0 and jobs["plot_leidenfrost_dense"] == jobs["plot_fig5"] == jobs["plot_fig7"] == 1
    oscillation = res.stdout[res.stdout.index("rule plot_oscillation:"):]
    assert "runs/leidenfrost/dense_N300_tc0_s1.nc" in oscillation.split("output:")[0]


def test_all_writes_the_run_cost_and_the_paper_estimate(tmp_path):
    res = snakemake(tmp_path, "-n", "--configfile", CONFIGS["tiny"])
    jobs = job_counts(res.stdout)
    assert jobs.get("report_cost") == 1 and jobs.get("paper_estimate") == 1, jobs
    assert "engine_speed" not in jobs   # it times every run kind on a quiet machine: its own target


# ------------------------------------------------------------------ tiny config end to end
@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("tiny")
    res = snakemake(workdir, "all", "validation", "--cores", "2", "--configfile", CONFIGS["tiny"], timeout=1500)
    if res.returncode != 0:
        logs = []
        for root, _, files in os.walk(workdir / "results" / "logs"):
            for f in files:
                with open(os.path.join(root, f)) as fh:
                    text = fh.read()
                if "Traceback" in text or "rror" in text:
                    logs.append(f"--- {f}\n{text[-3000:]}")
        pytest.fail("tiny workflow failed:\n" + res.stderr[-5000:] + "\n".join(logs))
    return workdir


@pytest.mark.slow
def test_tiny_produces_every_figure(tiny_run):
    for name in ("fig1", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "error_vs_time", "leidenfrost_oscillation",
                 "leidenfrost_sweep_F", "leidenfrost_modes"):
        for ext, magic in (("png", b"\x89PNG"), ("pdf", b"%PDF")):
            path = tiny_run / "results" / "figures" / f"{name}.{ext}"
            assert path.stat().st_size > 5000, path
            with open(path, "rb") as fh:
                assert fh.read(4) == magic, path


@pytest.mark.slow
@pytest.mark.parametrize("scene,variables", [
    ("eos", ["pressure", "Z", "nu_bulk"]),
    ("cooling", ["t0", "I_haff", "I_direct"]),
    ("conduction", ["heat_flux_bottom", "heat_flux_top", "T15", "n"]),
    ("leidenfrost", ["T_b", "R", "F", "f", "n", "T"]),
])
def test_tiny_datasets_have_coordinates_units_and_finite_values(tiny_run, scene, variables):
    with xr.open_dataset(tiny_run / "results" / "datasets" / f"{scene}.nc") as ds:
        for coord in ("nu", "g", "seed"):
            assert coord in ds.coords and ds[coord].dims == ("run",)
        assert ds.sizes["run"] >= 2
        for v in variables:
            assert "units" in ds[v].attrs, v
            vals = ds[v].values
            assert np.isfinite(vals[np.isfinite(ds["y"].values)] if ds[v].ndim == 2 else vals).all(), v
            if ds[v].ndim == 1 and f"{v}_err" in ds:
                err = ds[f"{v}_err"].values
                assert np.all(np.isfinite(err) & (err >= 0)), v
        assert np.all(ds["cpu_seconds"].values > 0) and np.all(ds["collisions"].values > 0)


@pytest.mark.slow
def test_tiny_fits_and_tables(tiny_run):
    res = tiny_run / "results"
    with xr.open_dataset(res / "fits" / "kappa_walls.nc") as w:
        for v in ("kappa", "kappa_bottom", "kappa_top", "slope_bottom", "slope_top"):
            assert np.all(np.isfinite(w[v].values)) and "units" in w[v].attrs
        assert np.all(w["kappa"].values > 0)
    with xr.open_dataset(res / "fits" / "kappa_fit.nc") as f:
        assert np.all(np.isfinite(f["rel_residual_eq5"].values))
        assert "c1" in f.attrs and "c2" in f.attrs
    import pandas as pd
    for scene in ("eos", "cooling", "conduction", "leidenfrost"):
        df = pd.read_csv(res / "tables" / f"{scene}.csv")
        for col in ("value", "stderr", "closure", "rel_dev", "collisions", "cpu_seconds"):
            assert col in df, (scene, col)
        assert np.isfinite(df["value"]).all() and (df["cpu_seconds"] > 0).all()
        assert (res / "tables" / f"{scene}.html").stat().st_size > 500
    # the eos box by event-chain Monte Carlo, beside the EDMD virial in the same box (tiny: 2 seeds at 0.75)
    mc = pd.read_csv(res / "tables" / "eos_ecmc.csv")
    assert len(mc) == 1 and mc["n_seeds"].iloc[0] == 2 and mc["N"].iloc[0] > 100
    assert np.isfinite(mc[["Z_ecmc", "Z_ecmc_err", "Z_md", "Z_md_canonical", "pull", "dev_ahy"]]).all().all()
    assert mc["Z_ecmc_err"].iloc[0] > 0 and mc["cpu_seconds"].iloc[0] > 0
    evt = pd.read_csv(res / "tables" / "error_vs_time.csv")
    md = evt[evt["kind"] == "MD"]
    assert set(md["scene"]) == {"eos", "cooling", "conduction", "leidenfrost"}
    assert (evt["kind"] == "solver").any()
    # what precision costs: a fitted law per quantity, and the seeds checked along the curve
    assert np.isfinite(md["alpha_cpu"]).any() and (md["replica_lengths"] >= 2).any()


@pytest.mark.slow
def test_tiny_validation_report(tiny_run):
    import pandas as pd

    res = tiny_run / "results"
    text = (res / "report" / "validation.md").read_text()
    for heading in ("## Fig. 1", "### Fig. 1 by a second algorithm", "## Fig. 2", "## Figs. 3-4", "## Figs. 5 and 7",
                    "## Appendix"):
        assert heading in text, heading
    assert "met" in text or "MISSED" in text
    assert "python scripts/simulate.py" in text  # every run's command
    with open(res / "figures" / "validation_finite_size.png", "rb") as fh:
        assert fh.read(4) == b"\x89PNG"
    tables = res / "tables" / "validation"
    eos = pd.read_csv(tables / "eos.csv")
    assert eos["N"].nunique() == 2 and np.isfinite(eos[["Z", "Z_err", "Z_ahy", "Z_ref"]]).all().all()
    assert set(eos["boundary"]) == {"periodic"}
    walls = pd.read_csv(tables / "eos_walls.csv")
    assert len(walls) == 1 and np.isfinite(walls[["Z_walls", "Z_virial", "virial_wall_pull"]]).all().all()
    rep = pd.read_csv(tables / "replica_ratios.csv")
    assert set(rep["scene"]) == {"eos", "cooling", "conduction", "leidenfrost"}
    assert np.isfinite(rep["ratio"]).all() and "## Error bars against independent replicas" in text
    cool = pd.read_csv(tables / "cooling.csv")
    assert np.isfinite(cool.loc[cool["nu"] < 0.8, "fluct_max_ratio"]).all()  # a tiny crystal can have none
    assert set(pd.read_csv(tables / "restitution_kappa.csv")["r"]) == {0.9999, 0.99999}
    assert pd.read_csv(tables / "kappa_finite_size.csv")["N"].nunique() == 2  # the lattice rounds N
    lf = pd.read_csv(tables / "leidenfrost.csv")
    assert set(lf["tc"]) == {0.0, 0.001} and np.isfinite(lf[["F", "nu_max_md", "nu_max_hydro"]]).all().all()
    dense = pd.read_csv(tables / "kappa_dense_coefficient.csv")
    assert dense["fit"].str.startswith("dense prefactor").any()


@pytest.mark.slow
def test_tiny_leidenfrost_feedback_override_sweep_and_oscillation(tiny_run):
    import pandas as pd

    res = tiny_run / "results"
    with xr.open_dataset(res / "runs" / "leidenfrost" / "fig7_N300_tc0_s1.nc") as fb:
        assert fb.attrs["wall_feedback"] == 1 and fb["feedback_T_wall"].size == 10 and fb.attrs["F_target"] == 0.1414
    with xr.open_dataset(res / "runs" / "leidenfrost" / "fig5_N300_tc0_s1.nc") as fixed:  # T_wall given in the config
        assert fixed.attrs["wall_feedback"] == 0 and fixed.attrs["T_wall"] == 60.0
    with xr.open_dataset(res / "sweeps" / "leidenfrost_F.nc") as sw:
        assert sw.sizes["run"] == 2 and sw.sizes["grid"] == 4 and "levitation_F" in sw.attrs
        assert np.all(np.isfinite(sw["md_F"].values)) and np.all(sw["md_F_err"].values > 0)
        assert np.all(np.isfinite(sw["md_f0_H"].values)) and np.all(np.isfinite(sw["md_Q"].values))
    osc = pd.read_csv(res / "tables" / "leidenfrost_oscillation.csv")
    assert list(osc["case"]) == ["fig5", "fig7"] and np.isfinite(osc["f0"]).all() and (osc["rms"] > 0).all()
    modes = pd.read_csv(res / "tables" / "leidenfrost_modes.csv")
    assert list(modes["case"]) == ["fig5", "fig7"] and np.isfinite(modes[["md_f0_H", "theory_f0_H", "theory_Q"]]).all().all()
    with xr.open_dataset(res / "modes" / "leidenfrost_modes.nc") as m:
        assert m.sizes["run"] == 2 and m["curve_converged"].values.sum() >= 3


@pytest.mark.slow
def test_tiny_report_pages_give_the_run_cost_and_the_paper_estimate(tiny_run):
    report = tiny_run / "results" / "report"
    cost = (report / "run_cost.md").read_text()
    comparison = (report / "paper_comparison.md").read_text()
    assert "### Fig. 1" in comparison and "Eq. 5" in comparison and "fig7" in comparison
    rows = {line.split("|")[1].strip(): line for line in cost.splitlines() if line.startswith("| ")}
    assert {"run_eos", "run_leidenfrost", "plot_fig1", "all"} <= set(rows), cost
    assert float(rows["run_eos"].split("|")[6]) > 0  # its rate, M collisions per engine CPU second
    assert "Measured on " in cost
    estimate = (report / "paper_estimate.md").read_text()
    assert "config/paper.yaml" in estimate and "total MD CPU" in estimate and "conduction" in estimate


@pytest.mark.slow
def test_the_workflow_guides_xarray_snippet_runs_on_the_tiny_results(tiny_run):
    with open(os.path.join(REPO, "docs", "workflow.md")) as fh:
        guide = fh.read()
    snippet = guide[guide.index("## Opening the datasets"):].split("```python\n", 1)[1].split("```", 1)[0]
    res = subprocess.run([sys.executable, "-c", snippet], cwd=tiny_run, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert "Z_err" in res.stdout and "seed" in res.stdout


@pytest.mark.slow
def test_tiny_rerun_does_nothing_and_report_builds(tiny_run):
    res = snakemake(tiny_run, "-n", "--configfile", CONFIGS["tiny"])
    assert res.returncode == 0 and not job_counts(res.stdout), res.stdout
    res = snakemake(tiny_run, "--configfile", CONFIGS["tiny"], "--report", "report.html")
    assert res.returncode == 0, res.stderr
    assert "ERROR/" not in res.stdout + res.stderr, "a caption is not valid reStructuredText"
    assert (tiny_run / "report.html").stat().st_size > 10000


@pytest.mark.slow
def test_sweep_extension_reruns_only_the_new_point(tiny_run):
    with open(CONFIGS["tiny"]) as fh:
        nus = yaml.safe_load(fh)["eos"]["nu"]
    cfg = write_config(tiny_run / "extended.yaml", **{"eos.nu": nus + ["0.820"]})
    res = snakemake(tiny_run, "-n", "--configfile", cfg)
    jobs = job_counts(res.stdout)
    assert res.returncode == 0, res.stderr
    assert {r: n for r, n in jobs.items() if r.startswith(("run_", "solve_"))} == {"run_eos": 1}, jobs
    assert "nu0.820_N200_s1.nc" in res.stdout
    # the Monte Carlo table sets the eos dataset beside its own runs: it is redone, its runs are not
    assert set(jobs) == {"run_eos", "collect_eos", "table_eos", "table_eos_ecmc", "plot_fig1", "report_cost",
                         "paper_comparison", "all"}, jobs


@pytest.mark.slow
def test_plot_option_change_reruns_only_the_plot(tiny_run):
    cfg = write_config(tiny_run / "plotopt.yaml", **{"plots.fig7": {"logT": False, "inset": True}})
    res = snakemake(tiny_run, "-n", "--configfile", cfg)
    assert job_counts(res.stdout) == {"plot_fig7": 1, "report_cost": 1, "paper_comparison": 1, "all": 1}, res.stdout
    cfg = write_config(tiny_run / "fitopt.yaml", **{"kappa_fit.window": 0.35})
    res = snakemake(tiny_run, "-n", "--configfile", cfg)
    jobs = job_counts(res.stdout)
    assert not any(r.startswith("run_") for r in jobs), jobs
    assert {"fit_kappa", "plot_fig3", "plot_fig4"} <= set(jobs), jobs


@pytest.mark.slow
def test_validation_report_reruns_only_for_the_config_it_reads(tiny_run):
    # the report's params are the config parts it uses: a plot option leaves it alone
    cfg = write_config(tiny_run / "plotopt_report.yaml", **{"plots.fig7": {"logT": False, "inset": True}})
    res = snakemake(tiny_run, "validation", "-n", "--configfile", cfg)
    assert res.returncode == 0 and "validation_report" not in job_counts(res.stdout), res.stdout
    cfg = write_config(tiny_run / "fitwindows.yaml", **{"validation.fit_windows": [0.2, 0.25]})
    res = snakemake(tiny_run, "validation", "-n", "--configfile", cfg)
    assert job_counts(res.stdout) == {"validation_report": 1, "validation": 1}, res.stdout
