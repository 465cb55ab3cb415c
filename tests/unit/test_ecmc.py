"""Event-chain Monte Carlo pressure (granular.ecmc): dilute limit, no overlaps, reproducibility, and
agreement with the EDMD virial in the same box (two independent algorithms for one number)."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from granular import closures, ecmc
from granular.engine import HardDiskSystem
from granular.engine.initial import thermal_velocities, triangular

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"


def _cells_consistent(mc):
    w = mc.box / mc.ncell
    for i, (x, y) in enumerate(mc.pos):
        c = min(int(y / w[1]), mc.ncell[1] - 1) * mc.ncell[0] + min(int(x / w[0]), mc.ncell[0] - 1)
        assert mc.cell_of[i] == c
        assert mc.cell_list[c, mc.slot[i]] == i
    assert mc.cell_n.sum() == mc.N


def test_dilute_gas_pressure_is_the_virial_series():
    # Henderson's Z = 1 + 2 nu (1 - 7 nu/16)/(1 - nu)^2 (Eq. 1 below melting) is exact to ~1e-4 at nu = 0.2
    r = ecmc.pressure(0.2, 200, sweeps=400, equilibrate=20, blocks=20, ell=2.0, seed=3)
    assert abs(r["Z"] - float(closures.Z(0.2))) < 4 * r["Z_err"]
    assert r["Z_err"] < 0.01  # the test resolves the second virial coefficient (2 nu = 0.4) to 2.5%


def test_chains_leave_no_overlap_and_keep_the_grid():
    lat = triangular(300, 0.85)
    mc = ecmc.EventChainDisks(lat.positions, lat.Lx, lat.Ly, ell=3.0, seed=2)
    z = mc.run(20 * mc.N)
    assert np.all(z >= 1.0)  # a chain's estimate is ell plus lifts, over ell
    assert ecmc.min_distance(mc.pos, mc.box) > 1.0 - 1e-9
    assert np.all((mc.pos >= 0) & (mc.pos < mc.box))
    _cells_consistent(mc)
    assert mc.lifts > 0 and mc.chains_done == 20 * mc.N


def test_a_run_is_reproducible_from_its_seed():
    a = ecmc.pressure(0.78, 120, sweeps=5, equilibrate=2, blocks=5, seed=7)
    b = ecmc.pressure(0.78, 120, sweeps=5, equilibrate=2, blocks=5, seed=7)
    c = ecmc.pressure(0.78, 120, sweeps=5, equilibrate=2, blocks=5, seed=8)
    assert np.array_equal(a["block_means"], b["block_means"])
    assert not np.array_equal(a["block_means"], c["block_means"])


def test_ecmc_and_the_edmd_virial_agree_in_the_same_box():
    # the same N disks in the same periodic box: both sample the uniform distribution of allowed
    # configurations; MD's fixed total momentum leaves N - 1 particles' worth of kinetic energy at
    # T = KE / N, so its collisional part is (N / (N - 1)) times the canonical one (0.45% of Z here)
    nu, N = 0.80, 224
    mc = ecmc.pressure(nu, N, sweeps=200, equilibrate=20, blocks=20, seed=1)
    lat = triangular(N, nu)
    assert mc["N"] == lat.N
    s = HardDiskSystem(lat.positions, thermal_velocities(lat.N, 1.0, np.random.default_rng(1)), lat.Lx, lat.Ly,
                       moments=True)
    s.advance_collisions(50 * lat.N)
    zs = []
    for _ in range(20):
        w0, t0 = sum(s.virial()), s.time
        s.advance_collisions(100 * lat.N)
        zs.append(1.0 + (sum(s.virial()) - w0) / (2.0 * lat.N * s.temperature() * (s.time - t0)))
    z_md, e_md = np.mean(zs), np.std(zs, ddof=1) / np.sqrt(len(zs))
    z_canonical = ecmc.canonical_from_md(z_md, lat.N)
    err = np.hypot(mc["Z_err"], e_md)
    assert abs(mc["Z"] - z_canonical) < 4 * err
    assert abs(mc["Z"] - z_md) > 4 * err  # without the momentum correction they differ, so it is resolved
    assert err < 0.001 * z_md


@pytest.mark.parametrize("kw, name", [(dict(nu=0.91), "nu"), (dict(nu=0.0), "nu"), (dict(ell=100.0), "ell")])
def test_bad_input_names_the_parameter(kw, name):
    args = dict(nu=0.8, N=200, sweeps=1, equilibrate=0, ell=None)
    args.update(kw)
    with pytest.raises(ValueError, match=name):
        ecmc.pressure(**args)


def test_command_line_writes_a_file_and_rejects_bad_input(tmp_path):
    out = tmp_path / "z.nc"
    ok = subprocess.run([sys.executable, str(SCRIPTS / "ecmc_pressure.py"), "--nu", "0.8", "--N", "100",
                         "--sweeps", "4", "--equilibrate", "1", "--blocks", "4", "--out", str(out)],
                        capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    import xarray as xr

    with xr.open_dataset(out) as ds:
        assert ds["Z"].attrs["units"] == "1" and ds.attrs["seed"] == 1 and ds.attrs["lifts"] > 0
        assert ds.attrs["cpu_seconds"] > 0 and "package_version" in ds.attrs
    bad = subprocess.run([sys.executable, str(SCRIPTS / "ecmc_pressure.py"), "--nu", "0.95", "--out", str(out)],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "--nu" in bad.stderr


def test_comparison_table_matches_the_same_box_and_refers_md_to_the_canonical_ensemble():
    import pandas as pd
    import xarray as xr

    from granular.analysis import eos_ecmc

    runs = pd.DataFrame(dict(nu=[0.75, 0.75, 0.81], N=[2016, 2016, 2016], Lx=[46.18, 46.18, 44.0], seed=[1, 2, 1],
                             Z=[11.640, 11.642, 18.69], Z_err=[0.003, 0.003, 0.003], lifts=[1e7] * 3,
                             cpu_seconds=[10.0] * 3, sweeps=[100.0] * 3, file=["a", "b", "c"]))
    # MD at 0.75 in the same box, and at 0.81 in another box (another Lx): only 0.75 is compared
    eos = xr.Dataset({"nu": ("run", [0.75, 0.81]), "N": ("run", [2016, 2016]), "Lx": ("run", [46.18, 44.5]),
                      "Z": ("run", [11.6463, 18.70]), "Z_err": ("run", [0.002, 0.001])})
    t = eos_ecmc.compare(runs, eos).set_index("nu")
    assert t.loc[0.75, "n_seeds"] == 2 and t.loc[0.75, "Z_ecmc"] == pytest.approx(11.641, abs=1e-3)
    assert t.loc[0.75, "Z_md_canonical"] == pytest.approx(1 + 10.6463 * 2015 / 2016)
    assert t.loc[0.75, "agree"]
    assert np.isnan(t.loc[0.81, "Z_md"])  # no MD run in that box
    assert t.loc[0.75, "reference"] == "Alder-Hoover-Young"
    assert t.loc[0.75, "dev_ahy"] == pytest.approx(t.loc[0.75, "Z_ecmc"] / float(closures.Z_alder_hoover_young(0.75)) - 1)


def test_config_check_names_a_misplaced_ecmc_point():
    import copy

    from granular.workflow import config_check, configs

    cfg = configs.load(str(Path(__file__).resolve().parents[2] / "config" / "config.yaml"))  # with the defaults
    bad = copy.deepcopy(cfg)
    bad["eos"]["ecmc"]["by_nu"] = {"0.777": {"sweeps": 5}}
    with pytest.raises(config_check.ConfigError, match="eos.ecmc.by_nu"):
        config_check.check(bad)
    bad = copy.deepcopy(cfg)
    bad["eos"]["ecmc"]["nu"] = ["0.95"]
    with pytest.raises(config_check.ConfigError, match=r"eos.ecmc.nu\[0\]"):
        config_check.check(bad)
    ok = copy.deepcopy(cfg)
    ok["eos"]["ecmc"]["nu"] = ["0.777"]
    ok["eos"]["ecmc"]["by_nu"] = {}
    ok["error_vs_time"]["points"]["ecmc"] = "0.777"  # the error-against-time point follows the sweep
    assert any("eos.ecmc" in w for w in config_check.check(ok))
