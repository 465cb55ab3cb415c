"""Bad or extreme input gets one clear message naming the parameter or file, before any work.

Sizes the machine cannot hold, lattices that would change N, output and checkpoint paths,
corrupt checkpoints, files that are not MD runs, solver and runner options, configs that
would fail only inside a job, unknown config keys, and inelastic collapse.
"""
import importlib.util
import os
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

import bad_input_cases as cases  # tests/bad_input_cases.py: tests/ is on the path (the root conftest's folder)
from granular.engine import system as engine_system
from granular.engine.initial import triangular
from granular.scenes import ParameterError, make_scene
from granular.scenes import runner

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # tests/unit/ -> repo
SIMULATE = os.path.join(ROOT, "scripts", "simulate.py")
SHORT = dict(collisions=4, equilibrate=2, blocks=4, samples=4)  # eos needs >= 16 samples
EOS_ARGS = ["eos", "--nu", "0.7", "--N", "100", "--collisions", "4", "--equilibrate", "2", "--blocks", "4",
            "--samples", "4", "--quiet"]


def _load_script(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(ROOT, "scripts", f"{name}.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture
def simulate(monkeypatch):
    """simulate.py's main in-process, with the runner replaced: any call means work started."""
    mod = _load_script("simulate")

    def no_run(*a, **k):
        raise AssertionError("the run started on bad input")

    monkeypatch.setattr(runner, "run_scene", no_run)
    return mod.main


def _one_error_line(capsys, *words):
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("simulate.py: error: "), err
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


# ------------------------------------------------------------------ sizes
def test_run_bigger_than_memory_is_refused_before_allocating(monkeypatch):
    from granular.engine import footprint

    monkeypatch.setattr(footprint, "available_bytes", lambda: 50e6)

    def no_lattice(*a, **k):
        raise AssertionError("the lattice was built for a run that does not fit")

    monkeypatch.setattr("granular.scenes.eos.triangular", no_lattice)
    with pytest.raises(ParameterError, match=r"N=200000: the run needs about .* available; use a smaller N"):
        make_scene("eos", nu=0.8, N=200000)
    with pytest.raises(ParameterError, match="fewer --blocks x --samples"):
        make_scene("eos", nu=0.8, N=200, blocks=10 ** 5, samples=10 ** 3)
    with pytest.raises(ParameterError, match="raise nu"):  # a dilute box: its cells, not its disks
        make_scene("cooling", nu=1e-6, N=1000)


def test_cli_refuses_a_billion_disks(simulate, capsys):
    # ~800 B per disk: no machine this project runs on has 800 GB free
    assert simulate(["eos", "--nu", "0.8", "--N", "1000000000", "--out", "x.nc"]) == 2
    _one_error_line(capsys, "N=1000000000", "memory", "GB")


def test_memory_estimate_counts_the_engine_and_bounds_a_real_run(tmp_path):
    import tracemalloc

    from granular.engine import footprint
    from granular.scenes.base import estimate_memory

    scene = make_scene("eos", nu=0.8, N=20000, collisions=0.5, equilibrate=0, blocks=4, samples=4)
    est = sum(estimate_memory(scene).values())
    # the engine's own arrays, counted independently
    s = make_scene("eos", nu=0.8, N=2000).build()
    eng = footprint.engine_bytes(s.N, s.Lx * s.Ly)
    assert sum(eng.values()) == pytest.approx(s.nbytes(), rel=0.1)
    # compile the kernels and import the writers outside the traced span (a cold numba cache)
    runner.run_scene(make_scene("eos", nu=0.8, N=200, **SHORT), out=str(tmp_path / "warm.nc"),
                     checkpoint_every=0.0, progress=False)
    tracemalloc.start()
    runner.run_scene(scene, out=str(tmp_path / "run.nc"), checkpoint_every=0.0, progress=False)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < est < 3 * peak


def test_more_disks_than_32_bit_indices():
    with pytest.raises(ParameterError, match=r"N=3000000000: .*32-bit"):
        make_scene("eos", nu=0.8, N=3_000_000_000)


@pytest.mark.parametrize("scene", ["eos", "cooling", "conduction"])
def test_lattice_that_would_change_N_is_refused(scene, monkeypatch):
    monkeypatch.setattr("granular.scenes.base.check_memory", lambda s: None)
    for aspect, got in ((100.0, 456), (1e6, None)):
        with pytest.raises(ParameterError, match=r"N=200: at aspect=.* holds \d+ disks.*within 10%") as e:
            make_scene(scene, nu=0.8, N=200, aspect=aspect)
        if got:
            assert f"holds {got} disks" in str(e.value)
    ok = make_scene(scene, nu=0.8, N=200, aspect=2.0)
    assert abs(ok.lattice.N - 200) <= 20


def test_leidenfrost_keeps_N_exactly():
    for aspect in (0.5, 4.0, 20.0):
        s = make_scene("leidenfrost", nu=0.3, N=203, r=0.99, g=1.0, T_wall=10.0, aspect=aspect)
        assert s._positions.shape == (203, 2)
    with pytest.raises(ParameterError, match="aspect="):
        make_scene("leidenfrost", nu=0.3, N=200, r=0.99, g=1.0, T_wall=10.0, aspect=1e6)


def test_lattice_shape_is_the_lattice_built():
    from granular.engine.initial import lattice_shape
    for walls in (None, "x", "y"):
        for N, aspect in ((200, 1.0), (1000, 3.0), (77, 0.3)):
            rows, layers = lattice_shape(N, 0.75, aspect, walls)
            lat = triangular(N, 0.75, aspect, walls_along=walls)
            assert (lat.n_rows, lat.n_layers, lat.N) == (rows, layers, rows * layers)


# ------------------------------------------------------------------ output and checkpoint paths
def test_output_paths_are_checked_before_the_run(simulate, capsys, tmp_path):
    folder = tmp_path / "folder"
    folder.mkdir()
    regular = tmp_path / "file.txt"
    regular.write_text("x")
    cases = [
        (["--out", ""], "--out=''"),
        (["--out", str(folder)], "is a folder"),
        (["--out", str(folder) + os.sep], "is a folder"),
        (["--out", str(regular / "run.nc")], "is a regular file, not a folder"),
        (["--out", str(tmp_path / "a.nc"), "--checkpoint", ""], "--checkpoint=''"),
        (["--out", str(tmp_path / "a.nc"), "--checkpoint", str(folder)], "--checkpoint="),
        (["--out", str(tmp_path / "a.nc"), "--checkpoint", str(regular / "c.npz")], "regular file"),
        (["--out", str(tmp_path / "a.nc"), "--checkpoint", str(tmp_path / "a.nc")], "the same file as --out"),
    ]
    if os.path.isdir("/proc"):
        cases.append((["--out", "/proc/granular-run.nc"], "cannot write in the folder /proc"))
    if os.geteuid() != 0:  # permission bits do not bind root
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        cases.append((["--out", str(ro / "run.nc")], "cannot write in the folder"))
    for extra, word in cases:
        assert simulate(EOS_ARGS + extra) == 2, extra
        _one_error_line(capsys, word)
    assert sorted(os.listdir(tmp_path)) == sorted(["folder", "file.txt"] + (["ro"] if os.geteuid() != 0 else []))


def test_runner_options_are_validated(simulate, capsys, tmp_path):
    for opt, value, word in (("--checkpoint-every", "0", "--checkpoint-every=0"),
                             ("--checkpoint-every", "-5", "--checkpoint-every=-5"),
                             ("--checkpoint-every", "nan", "--checkpoint-every=nan"),
                             ("--progress-every", "-1", "--progress-every=-1")):
        assert simulate(EOS_ARGS + ["--out", str(tmp_path / "a.nc"), opt, value]) == 2
        _one_error_line(capsys, word, "seconds")


# ------------------------------------------------------------------ checkpoints
def _checkpoint(tmp_path, **params):
    out = str(tmp_path / "ck.nc")
    with pytest.raises(KeyboardInterrupt):
        runner.run_scene(make_scene("eos", **params), out=out, progress=False, abort_after_steps=3)
    with open(out + ".ckpt.npz", "rb") as fh:
        return fh.read()


def _damaged(good, damage):
    """A checkpoint's bytes cut short, emptied or replaced by text, or with its engine state in another
    layout: an older engine's (the kinematics as one array per column, its options stored), one with a
    key this engine does not know, or one whose grid of cells is not that of the scene's box."""
    import io

    if damage in ("truncated", "empty", "text"):
        return {"truncated": good[: len(good) // 2], "empty": b"", "text": b"hello\n"}[damage]
    with np.load(io.BytesIO(good)) as z:
        arrays = {k: z[k] for k in z.files}
    if damage == "columns":
        kin = arrays.pop("sys__kin")
        for c, name in enumerate(("x", "y", "vx", "vy", "tl", "cx0", "cy0", "sh")):
            arrays["sys__" + name] = kin[:, c].copy()
        arrays["sys__sort_every"] = np.array(200.0)
    elif damage == "unknown key":
        arrays["sys__round_shell"] = np.array(True)
    else:
        arrays["sys__cell_n"] = arrays["sys__cell_n"][:-1]
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


LAYOUT = "cannot be read (ValueError: not a checkpoint of this engine's layout"


@pytest.mark.parametrize("damage, why", [
    ("truncated", "cannot be read"), ("empty", "cannot be read"), ("text", "cannot be read"),
    ("columns", LAYOUT), ("unknown key", LAYOUT), ("grid", "cannot be restored (ValueError: checkpoint array cell_n"),
])
def test_corrupt_checkpoint_is_set_aside_and_the_run_starts_afresh(tmp_path, capsys, damage, why):
    params = dict(nu=0.7, N=100, **SHORT)
    content = _damaged(_checkpoint(tmp_path, **params), damage)
    out = str(tmp_path / "run.nc")
    ckpt = out + ".ckpt.npz"
    with open(ckpt, "wb") as fh:
        fh.write(content)
    capsys.readouterr()
    ds = runner.run_scene(make_scene("eos", **params), out=out, progress=False)
    err = capsys.readouterr().err
    assert f"checkpoint {ckpt} {why}" in err and f"moved it to {ckpt}.corrupt" in err
    with open(ckpt + ".corrupt", "rb") as fh:
        assert fh.read() == content  # kept as it was
    ref = runner.run_scene(make_scene("eos", **params), progress=False)
    np.testing.assert_array_equal(ds["pressure"].values, ref["pressure"].values)
    # a second corrupt checkpoint does not overwrite the first one set aside
    with open(ckpt, "wb") as fh:
        fh.write(b"")
    runner.run_scene(make_scene("eos", **params), out=out, progress=False)
    assert os.path.exists(ckpt + ".corrupt.1")


def test_checkpoint_of_other_parameters_is_named_and_kept(tmp_path, capsys):
    good = _checkpoint(tmp_path, nu=0.7, N=100, **SHORT)
    out = str(tmp_path / "run.nc")
    with open(out + ".ckpt.npz", "wb") as fh:
        fh.write(good)
    capsys.readouterr()
    runner.run_scene(make_scene("eos", nu=0.72, N=100, **SHORT), out=out, progress=False)
    err = capsys.readouterr().err
    assert "was written by a run with other parameters (nu 0.7 -> 0.72)" in err
    assert os.path.exists(out + ".ckpt.npz.other-parameters") and os.path.exists(out)


# ------------------------------------------------------------------ files that are not MD runs
@pytest.fixture
def solve():
    return _load_script("solve_leidenfrost").main


def test_files_that_are_not_md_runs(tmp_path, capsys, solve, monkeypatch):
    from granular import hydro as lh

    text = tmp_path / "notes.txt"
    text.write_text("not a run\n")
    empty = tmp_path / "empty.nc"
    empty.write_bytes(b"")
    folder = tmp_path / "folder"
    folder.mkdir()
    run = tmp_path / "eos.nc"
    runner.run_scene(make_scene("eos", nu=0.7, N=100, **SHORT), out=str(run), progress=False)
    truncated = tmp_path / "truncated.nc"
    truncated.write_bytes(run.read_bytes()[: run.stat().st_size // 2])
    hydro = tmp_path / "hydro.nc"
    assert solve(["--R", "2", "--F", "0.5", "--f", "0.3", "--out", str(hydro)]) == 0
    with xr.open_dataset(hydro) as ds:
        assert ds["node"].attrs["units"] == "1" and "node" in ds["node"].attrs["long_name"]
    capsys.readouterr()

    def no_work(*a, **k):
        raise AssertionError("solved bad input")

    monkeypatch.setattr(lh, "solve_leidenfrost", no_work)
    for path, words in ((text, "is not a netCDF file"), (empty, "is empty"), (folder, "is a folder"),
                        (truncated, "is truncated or damaged"),
                        (hydro, "is a hydrodynamic solution written by solve_leidenfrost.py, not an MD run"),
                        (run, "is a 'eos' run, not a leidenfrost run"),
                        (tmp_path / "missing.nc", "does not exist")):
        assert solve(["--from-run", str(path), "--out", str(tmp_path / "o.nc")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and words in err[0] and str(path) in err[0], (path, err)
    assert not (tmp_path / "o.nc").exists()


def test_solver_options_are_validated_before_solving(tmp_path, capsys, solve, monkeypatch):
    from granular import hydro as lh

    def no_work(*a, **k):
        raise AssertionError("solved bad input")

    monkeypatch.setattr(lh, "solve_leidenfrost", no_work)
    regular = tmp_path / "file.txt"
    regular.write_text("x")
    base = ["--R", "2", "--F", "0.5", "--f", "0.3"]
    for extra, word in ((["--tol", "0"], "--tol=0"), (["--tol", "-1"], "--tol=-1"), (["--tol", "nan"], "--tol=nan"),
                        (["--tol", "2"], "--tol=2"), (["--n-uniform", "0"], "--n-uniform=0"),
                        (["--time-limit", "0"], "--time-limit=0")):
        assert solve(base + extra + ["--out", str(tmp_path / "o.nc")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and word in err[0] and "solving" not in err[0], err
    for out, word in (("", "--out=''"), (str(tmp_path), "is a folder"), (str(regular / "o.nc"), "regular file")):
        assert solve(base + ["--out", out]) == 2
        assert word in capsys.readouterr().err


# ------------------------------------------------------------------ configs
def _config(name="tiny"):
    from granular.workflow import configs  # a config may extend another (paper.yaml)
    return configs.load(os.path.join(ROOT, "config", f"{name}.yaml"))


def test_config_runs_get_their_scene_checks():
    from granular.workflow import config_check as cc

    c = _config()
    c["conduction"]["N"] = 40
    with pytest.raises(cc.ConfigError, match=r"conduction.nu '0.800' \(N = 40\): fit_skip=.*windows overlap"):
        cc.check(c)
    c = _config()
    c["leidenfrost"]["cases"]["fig7"]["f"] = "0.97"
    with pytest.raises(cc.ConfigError, match=r"leidenfrost.cases.fig7 \(N = 300.*do not fit"):
        cc.check(c)
    c = _config()
    c["validation"] = {"finite_size": {"conduction": {"nu": ["0.800"], "N": [40]}}}
    with pytest.raises(cc.ConfigError, match=r"validation finite size conduction run .*N = 40.*overlap"):
        cc.check(c)
    c = _config()
    c["eos"]["aspect"] = "100"
    with pytest.raises(cc.ConfigError, match=r"eos.nu '0.750' \(N = 200\): N=200: at aspect=100"):
        cc.check(c)
    for name in ("tiny", "config", "paper"):
        cc.check(_config(name))  # every shipped config passes


def test_unknown_config_keys_are_named_with_the_nearest_known_one():
    from granular.workflow import config_check as cc

    schema = os.path.join(ROOT, "workflow", "schemas", "config.schema.yaml")
    for change, words in ((("eso", None), "unknown section 'eso'; did you mean 'eos'?"),
                          (("cooling", "colisions"), "unknown key 'cooling.colisions'; did you mean 'collisions'?"),
                          (("plots", "fig8"), "unknown key 'plots.fig8'; did you mean 'fig"),
                          (("zzz", None), "unknown section 'zzz'; known: budget")):
        c = _config()
        section, key = change
        if key is None:
            c[section] = {"N": 1}
        else:
            c[section][key] = 1
        with pytest.raises(cc.ConfigError) as e:
            cc.check_keys(c, schema)
        assert words in str(e.value) and "\n" not in str(e.value)
    cc.check_keys(_config(), schema)
    c = _config()
    c["leidenfrost"]["cases"]["fig5"]["Tw"] = "1"
    with pytest.raises(cc.ConfigError, match=r"'leidenfrost.cases.fig5.Tw'; did you mean 'T_wall'"):
        cc.check_keys(c, schema)


# ------------------------------------------------------------------ inelastic collapse
@pytest.mark.parametrize("nu, seed", [("0.5", "1"),
                                      # hung inside the kernel on a pair that overlapped and approached by
                                      # round-off (predicted to touch now, processed as receding, for ever)
                                      ("0.3", "2")])
def test_inelastic_collapse_stops_with_a_message_naming_r(tmp_path, nu, seed):
    """Cases that used to hang: a gas at r = 0.3 without the TC model."""
    cmd = [sys.executable, SIMULATE, "cooling", "--nu", nu, "--N", "500", "--r", "0.3", "--collisions", "200",
           "--equilibrate", "10", "--seed", seed, "--quiet", "--out", str(tmp_path / "run.nc")]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 3 and len(lines) == 1, p.stderr  # no result (docs/bad-input.md)
    assert "inelastic collapse" in lines[0] and "r = 0.3" in lines[0] and "--tc" in lines[0]


def test_tc_model_prevents_the_collapse():
    ds = runner.run_scene(make_scene("cooling", nu=0.5, N=500, r=0.3, collisions=20, equilibrate=10, tc=1e-3),
                          progress=False)
    assert ds.attrs["tc_elastic_collisions"] > 0 and np.isfinite(float(ds["t0"]))


def _cooling_system():
    s = make_scene("cooling", nu=0.5, N=300, r=0.9, **SHORT).build()
    s.set_restitution(0.9)
    return s


def test_chunked_event_loop_is_bit_identical(monkeypatch):
    def evolve():
        s = _cooling_system()
        s.advance_collisions(3000)
        s.advance_by(5.0)
        return s.state_dict()

    chunked = evolve()
    monkeypatch.setattr(engine_system, "CHUNK_MIN", 10 ** 15)  # one chunk per call: the old loop
    single = evolve()
    for k in chunked:
        np.testing.assert_array_equal(chunked[k], single[k], err_msg=k)


def test_progress_is_called_between_chunks_with_advancing_time():
    s = _cooling_system()
    times = []
    s.chunk_callback = times.append
    s.advance_by(5.0)
    assert len(times) >= 3 and np.all(np.diff(times) > 0) and times[-1] <= s.time


def test_collapse_detector_sees_a_stalled_clock():
    s = _cooling_system()
    s.advance_collisions(3000)  # a mean rate to compare with
    n = engine_system.CHUNK_MIN
    s._check_collapse(n, s.pair_collisions, 0.0, 1.0)  # an ordinary chunk passes
    with pytest.raises(engine_system.InelasticCollapseError, match=r"r = 0.9, no TC model.*--tc"):
        s._check_collapse(n, s.pair_collisions, 0.0, 0.0)


@pytest.mark.parametrize("scene, params, words", [
    ("eos", dict(nu=0.8, seed=2 ** 70), "seed=1180591620717411303424: must be below 2^63"),
    ("conduction", dict(nu=0.8, bin_width=0.0), "bin_width=0.0: must be > 0"),
    ("leidenfrost", dict(nu=0.88, N=300, r=0.99, g=1.0, T_wall=10.0), "N=300: the disks do not fit"),
])
def test_more_parameters_are_named(scene, params, words):
    with pytest.raises(ParameterError) as e:
        make_scene(scene, **params)
    assert words in str(e.value)


def test_short_conduction_box_finishes():
    """A box lower than the smoothing kernel (8 sigma = 16 d) used to fail only at the end of the run."""
    from granular.scenes import profiles

    assert profiles.gaussian_smooth(np.ones(50), 0.05, 2.0).shape == (50,)
    ds = runner.run_scene(make_scene("conduction", nu=0.8, N=200, **SHORT), progress=False)
    assert ds.attrs["H"] < 16 and np.isfinite(float(ds["kappa"]))


# ------------------------------------------------------------------ every case of docs/bad-input.md
@pytest.fixture(scope="module")
def case_results(tmp_path_factory):
    """Every case of tests/bad_input_cases.py, run once (in this process, seconds): {label: Result}."""
    results = cases.run_all(str(tmp_path_factory.mktemp("cases")))
    return {f"{r.case.group}: {r.case.label}": r for r in results}


@pytest.mark.parametrize("case", cases.CASES, ids=[f"{c.group}: {c.label}" for c in cases.CASES])
def test_case_gives_its_status_and_one_line(case, case_results):
    r = case_results[f"{case.group}: {case.label}"]
    assert r.status == case.status, (r.status, r.lines)
    for w in case.words:
        assert w in r.line, (w, r.line)
    if case.status != 0 and case.pick is None:
        # one line: no traceback, nothing else (argparse adds its usage lines before its one)
        others = [line for line in r.lines if not line.startswith(("usage:", " "))]
        assert others == [r.line], r.lines
    assert "Traceback" not in "\n".join(r.lines), r.lines


def test_bad_input_doc_is_what_the_cases_give(case_results):
    """docs/bad-input.md is written by `python tests/bad_input_cases.py`: regenerate it when this fails."""
    text = cases.document(list(case_results.values()), cases.collapse_table())
    with open(cases.DOC) as fh:
        assert fh.read() == text, "docs/bad-input.md is stale: run `python tests/bad_input_cases.py`"


# ------------------------------------------------------------------ progress and run lengths
def test_progress_eta_of_an_endless_run_prints_years():
    assert runner.format_duration(1e30) == "3.17e+22 years"
    assert runner.format_duration(3661.5) == "1:01:01" and runner.format_duration(float("nan")) == "?"
    out = []

    class Sink:
        def write(self, s):
            out.append(s)

        def flush(self):
            pass

    prog = runner.Progress("eos", every=0.0, stream=Sink())
    prog.t_start -= 10.0
    prog.update(1e-15, 10, 1.0, "measure")  # 1e16 s to go: a timedelta would overflow
    assert "years" in "".join(out)


def test_run_length_beyond_the_counters_is_refused():
    with pytest.raises(ParameterError, match=r"collisions=1e\+18: .*64-bit"):
        make_scene("eos", nu=0.7, N=200, collisions=1e18)
    make_scene("eos", nu=0.7, N=200, collisions=1e15)  # long, but countable: the ETA says how long


# ------------------------------------------------------------------ a full disk, for real
@pytest.fixture
def small_tmpfs(tmp_path):
    """A 160 kB tmpfs (root only; the tests fill it), skipped with the reason where it cannot be mounted."""
    mnt = tmp_path / "tmpfs"
    mnt.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=160k", "tmpfs", str(mnt)], capture_output=True, text=True)
    if res.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {res.stderr.strip() or res.returncode}")
    yield mnt
    subprocess.run(["umount", str(mnt)], check=False)


def _fill(path):
    """Write ``path`` until the file system is full."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT)
    try:
        while True:
            os.write(fd, b"x" * 512)
    except OSError:
        pass
    finally:
        os.close(fd)


def test_disk_full_keeps_the_last_checkpoint_and_leaves_no_partial_file(small_tmpfs, tmp_path, capsys):
    mod = _load_script("simulate")
    args = EOS_ARGS + ["--out", str(small_tmpfs / "run.nc"), "--checkpoint", str(small_tmpfs / "c.npz")]
    # a good checkpoint of this very run (its scene from the same arguments) on the small disk, then
    # the disk filled up
    from granular.scenes.cli import scene_from_argv

    with pytest.raises(KeyboardInterrupt):
        runner.run_scene(scene_from_argv(args), checkpoint=str(tmp_path / "c.npz"), progress=False,
                         abort_after_steps=3)
    good = (tmp_path / "c.npz").read_bytes()
    (small_tmpfs / "c.npz").write_bytes(good)
    filler = small_tmpfs / "filler"
    _fill(filler)
    capsys.readouterr()
    assert mod.main(args + ["--checkpoint-every", "1e-9"]) == 4
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    errors = [line for line in err if "error" in line]
    assert len(errors) == 1 and "disk is full" in errors[0] and "run.nc" in errors[0], err
    assert "a rerun resumes from the checkpoint" in errors[0]
    assert any("warning: checkpoint at step" in line and "disk is full" in line for line in err), err
    assert not any("Traceback" in line for line in err)
    assert (small_tmpfs / "c.npz").read_bytes() == good  # the last good checkpoint, as it was
    assert sorted(os.listdir(small_tmpfs)) == ["c.npz", "filler"]  # no partial output, no temporary file
    # space again: the rerun resumes from that checkpoint and finishes
    filler.unlink()
    assert mod.main(args) == 0 and (small_tmpfs / "run.nc").exists()
    assert "resumed from" in capsys.readouterr().err


def test_solver_output_on_a_full_disk(small_tmpfs, capsys, solve):
    _fill(small_tmpfs / "filler")
    assert solve(["--R", "2", "--F", "0.5", "--f", "0.3", "--out", str(small_tmpfs / "h.nc")]) == 4
    err = capsys.readouterr().err.strip().splitlines()
    assert "disk is full" in err[-1] and "h.nc" in err[-1] and not any("Traceback" in line for line in err)
    assert sorted(os.listdir(small_tmpfs)) == ["filler"]


# ------------------------------------------------------------------ the solver's clock
def test_time_limit_holds_on_a_hard_case():
    """R = 1e12 takes minutes; a 3 s limit stops the whole solve (every continuation attempt, the
    final and refined solves share one clock) within one Newton iteration of it."""
    import time

    from granular import hydro

    limit = 3.0
    t0 = time.perf_counter()
    sol = hydro.solve_leidenfrost(1e12, 0.5, 0.4, time_limit=limit, raise_on_failure=False)
    took = time.perf_counter() - t0
    assert not sol.converged and sol.message.startswith(f"time limit of {limit:g} s reached"), sol.message
    assert took <= 1.2 * limit + 1.0, took  # a behaviour bound (one iteration of slack), not a speed test


def test_time_limit_counts_from_the_command_start(solve, tmp_path, capsys):
    import re
    import time

    # compile the solver's kernels first (a cold numba cache takes longer than the limit): the limit
    # bounds the solve, and compiling is not part of it
    assert solve(["--R", "20", "--F", "0.5", "--f", "0.4", "--out", str(tmp_path / "warm.nc")]) == 0
    capsys.readouterr()
    t0 = time.perf_counter()
    assert solve(["--R", "1e12", "--F", "0.5", "--f", "0.4", "--time-limit", "3", "--out", str(tmp_path / "t.nc")]) == 3
    took = time.perf_counter() - t0
    line = capsys.readouterr().err.strip().splitlines()[-1]
    since = float(re.search(r"after ([0-9.]+) s since the start", line).group(1))
    # the solver's own clock says when it stopped; the command's wall time adds writing the diagnostics
    assert since <= 1.2 * 3 + 1.0 and took <= since + 10.0, (since, took, line)
    with xr.open_dataset(tmp_path / "t.nc") as ds:
        assert ds.attrs["converged"] == 0 and "time limit of 3 s" in ds.attrs["message"]


# ------------------------------------------------------------------ ECMC's memory estimate
def test_ecmc_memory_estimate_bounds_a_real_run():
    import tracemalloc

    from granular import ecmc

    ecmc.pressure(0.7, 200, 2, 0, blocks=2)  # compile outside the traced span
    nu, N, sweeps, blocks = 0.7, 20000, 4, 2
    est = sum(ecmc.memory_bytes(nu, N, sweeps, blocks).values())
    tracemalloc.start()
    ecmc.pressure(nu, N, sweeps, 0, blocks=blocks)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < est < 3 * peak, (peak, est)


@pytest.mark.parametrize("nu", [0.3, 0.7, 0.85])
def test_ecmc_expected_lifts_match_a_run(nu):
    from granular import ecmc

    # equilibrated (a dilute lattice start lifts less until it melts)
    r = ecmc.pressure(nu, 200, 4, 20, blocks=2, ell=2.0)
    per_chain = r["lifts"] / r["chains"]  # equilibration included
    expected = ecmc.expected_lifts_per_block(nu, r["N"], 4, 2, 2.0) / ecmc.chains_per_block(r["N"], 4, 2)
    assert 0.5 * per_chain < expected < 1.5 * per_chain, (expected, per_chain)


# ------------------------------------------------------------------ the workflow runs its checkout's code
def test_a_decoy_package_first_on_the_path_is_detected(tmp_path):
    from granular.workflow import checkout

    decoy = tmp_path / "decoy"
    (decoy / "granular").mkdir(parents=True)
    (decoy / "granular" / "__init__.py").write_text("")  # imports fine: another checkout's package
    scripts = os.path.join(ROOT, "scripts")
    env = dict(os.environ, PYTHONPATH=str(decoy))
    with pytest.raises(checkout.CheckoutMismatch, match=r"imports granular from .*decoy/granular, not this checkout's"):
        checkout.jobs_import(sys.executable, scripts, env)
    checkout.use_checkout(scripts, env)  # what the Snakefile does: the checkout first
    assert env["PYTHONPATH"].split(os.pathsep) == [scripts, str(decoy)]
    checkout.jobs_import(sys.executable, scripts, env)
    note = checkout.installed_elsewhere(sys.executable, scripts, env)
    assert note is None or ("installed package granular is" in note and "\n" not in note)
