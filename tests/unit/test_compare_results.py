"""benchmarks/compare_results.py, the one comparer of results trees (refactors; local against SLURM):
it finds a changed number, attribute, row, report line or file, and ignores what measures the machine."""
import importlib.util
import shutil

import numpy as np
import pytest
import xarray as xr


@pytest.fixture(scope="module")
def cr(repo):
    spec = importlib.util.spec_from_file_location("compare_results", repo / "benchmarks" / "compare_results.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _tree(root, kappa=1.5, cpu=2.0, attr="0.25", line="kappa = 1.500", path_attr="/a/run.nc"):
    (root / "runs").mkdir(parents=True)
    (root / "figures").mkdir()
    (root / "logs").mkdir()
    ds = xr.Dataset({"kappa": ("run", np.array([kappa, np.nan])), "cpu_seconds": ("run", np.array([cpu, cpu]))},
                    attrs={"fit_window": attr, "created": f"{cpu}", "md_run": path_attr})
    ds.to_netcdf(root / "runs" / "a.nc")
    (root / "table.csv").write_text(f"nu,kappa,cpu_seconds\n0.8,{kappa},{cpu}\n")
    (root / "report.md").write_text(f"# Report\n\nMade on 2026-01-0{int(cpu)} in {cpu} CPU s, tables in {root}/t.\n{line}\n\n"
                                    f"| nu | kappa | cpu_seconds |\n|---|---|---|\n| 0.8 | {kappa:.4g} | {cpu} |\n")
    (root / "figures" / "fig.png").write_bytes(b"png" * int(cpu))
    (root / "logs" / "run.log").write_text(f"took {cpu} s\n")


def test_trees_that_differ_only_in_time_and_folders_agree(cr, tmp_path):
    _tree(tmp_path / "a")
    _tree(tmp_path / "b", cpu=7.0, path_attr="/b/run.nc")
    lines = []
    assert cr.compare_trees(tmp_path / "a", tmp_path / "b", out=lines.append) == 0
    assert any("not compared" in x and "cpu_seconds" in x for x in lines)


@pytest.mark.parametrize("change, where", [
    (dict(kappa=1.5000001), "runs/a.nc: variable kappa values differ"),
    (dict(attr="0.3"), "attribute @fit_window"),
    (dict(line="kappa = 1.501"), "report.md: line 4"),
    (dict(kappa=1.25), "report.md: line 8"),  # a table's number (its CPU seconds are not compared)
])
def test_a_changed_number_attribute_or_report_line_is_a_difference(cr, tmp_path, change, where):
    _tree(tmp_path / "a")
    _tree(tmp_path / "b", **change)
    lines = []
    assert cr.compare_trees(tmp_path / "a", tmp_path / "b", out=lines.append) > 0
    assert any(where in x for x in lines if x.startswith("DIFF")), lines


def test_rtol_missing_and_empty_files(cr, tmp_path):
    _tree(tmp_path / "a")
    _tree(tmp_path / "b", kappa=1.5 * (1 + 1e-9))
    assert cr.compare_trees(tmp_path / "a", tmp_path / "b", out=lambda _: None) == 2  # the .nc and the .csv
    assert cr.compare_trees(tmp_path / "a", tmp_path / "b", rtol=1e-6, out=lambda _: None) == 0
    shutil.copytree(tmp_path / "a", tmp_path / "c")
    report = tmp_path / "c" / "report.md"  # a report names its own tree's folder
    report.write_text(report.read_text().replace(str(tmp_path / "a"), str(tmp_path / "c")))
    (tmp_path / "c" / "table.csv").unlink()
    (tmp_path / "c" / "figures" / "fig.png").write_bytes(b"")
    lines = []
    assert cr.compare_trees(tmp_path / "a", tmp_path / "c", out=lines.append) == 2
    assert any("table.csv: only in" in x for x in lines) and any("fig.png: empty" in x for x in lines)
    assert cr.main([str(tmp_path / "a"), str(tmp_path / "nowhere")]) == 2


def test_columns_named_for_cpu_or_wall_seconds_are_machine_but_a_wall_temperature_is_not(cr, tmp_path):
    for name, cpu in (("a", 2.0), ("b", 7.0)):
        (tmp_path / name).mkdir()
        (tmp_path / name / "laws.csv").write_text(f"quantity,A_cpu,alpha_cpu,cpu_to_1pct,T_wall\nF,{cpu},0.5,{cpu},1.5\n")
        rows = [f"| run_eos | 3 | {cpu} | {cpu} | {1 / cpu:.3f} |", "| run_cooling | 2 | 1 | 1 | 1 |"]
        # ranked by cost, which the machine sets: the rows may come in another order
        (tmp_path / name / "cost.md").write_text("| rule | jobs | job wall s | engine CPU s | M coll / engine CPU-s |\n"
                                                "|---|---|---|---|---|\n" + "\n".join(rows[::1 if name == "a" else -1]) + "\n")
    assert cr.compare_trees(tmp_path / "a", tmp_path / "b", out=lambda _: None) == 0
    (tmp_path / "b" / "laws.csv").write_text("quantity,A_cpu,alpha_cpu,cpu_to_1pct,T_wall\nF,7.0,0.5,7.0,1.6\n")
    lines = []
    assert cr.compare_trees(tmp_path / "a", tmp_path / "b", out=lines.append) == 1
    assert any("'T_wall' differs" in x for x in lines), lines
