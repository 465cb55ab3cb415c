"""Fixtures shared by the unit tests (tests/unit/, one file or more per package) and the
workflow tests (tests/workflow/: Snakemake dry runs and the tiny end-to-end run)."""
import importlib.util
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def repo():
    """The repository's root folder."""
    return REPO


@pytest.fixture(scope="session")
def shipped_config():
    """``shipped_config(name)``: config/<name>.yaml as the workflow sees it (extends: chain resolved,
    the schema's defaults filled in), a fresh copy on every call."""
    from granular.workflow import configs

    return lambda name: configs.load(str(REPO / "config" / f"{name}.yaml"))


@pytest.fixture(scope="session")
def load_script():
    """``load_script(name)``: the entry point scripts/<name>.py as a module (its ``main``, ``parser``)."""
    def load(name):
        spec = importlib.util.spec_from_file_location(f"script_{name}", REPO / "scripts" / f"{name}.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        return mod
    return load
