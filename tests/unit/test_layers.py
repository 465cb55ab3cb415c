"""The package's layers: which part of ``granular`` may import which (docs/workflow.md, "Where
things are"). Every import is read from the source, lazy ones inside functions included, so a
shortcut taken anywhere fails here."""
import ast
import pathlib

import pytest

PACKAGE = pathlib.Path(__file__).resolve().parents[2] / "scripts" / "granular"

#: part -> the parts it may import. The bottom (closures, io, cluster, leidenfrost_parameters,
#: estimators) needs no simulation; scenes and analysis never see each other, so a run's numbers
#: and a dataset's are computed by the estimators they share; the workflow's plumbing sits above both.
BOTTOM = {"closures", "io", "cluster", "leidenfrost_parameters"}
ALLOWED = {
    "closures": set(),
    "io": set(),
    "cluster": set(),
    "leidenfrost_parameters": {"closures"},
    "estimators": {"closures", "cluster", "leidenfrost_parameters"},
    "engine": {"closures"},
    "scenes": BOTTOM | {"estimators", "engine"},
    "ecmc": BOTTOM | {"estimators", "engine"},
    "hydro": BOTTOM,
    "analysis": BOTTOM | {"estimators", "hydro", "ecmc"},
    "plotting": BOTTOM | {"estimators", "analysis"},
    "workflow": BOTTOM | {"estimators", "engine", "scenes", "ecmc", "hydro", "analysis", "plotting"},
}
#: third-party packages a numpy-only part must not pull into an MD job or a solve
HEAVY = {"xarray", "pandas", "matplotlib", "netCDF4", "snakemake"}
NUMPY_ONLY = {"estimators"}


#: names of the package root (granular/__init__.py) that every part may import
ROOT_NAMES = {"__version__"}


def part_of(module):
    """'granular.scenes.eos' -> 'scenes'; 'granular.closures' -> 'closures'; 'granular' and the
    root's own names ('granular.__version__') -> ''."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] not in ROOT_NAMES else ""


def imports_of(src, package_parts):
    """(absolute module name, line) of every import in source ``src`` of a module inside
    ``package_parts`` (e.g. ["granular", "scenes"]), relative ones resolved."""
    for node in ast.walk(ast.parse(src)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, node.lineno
        elif isinstance(node, ast.ImportFrom):
            if not node.level:
                yield node.module, node.lineno
                continue
            base = ".".join(package_parts[: len(package_parts) - node.level + 1])
            if node.module:
                yield f"{base}.{node.module}", node.lineno
            else:  # from . import a, b: each name may be a module
                for alias in node.names:
                    yield f"{base}.{alias.name}", node.lineno


def imports(path):
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    return imports_of(path.read_text(), list(rel.parts[:-1]))


def sources():
    return sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def test_every_part_has_a_layer():
    parts = {p.relative_to(PACKAGE).parts[0].removesuffix(".py") for p in sources()} - {"__init__"}
    assert parts <= set(ALLOWED), f"parts without a layer in ALLOWED: {sorted(parts - set(ALLOWED))}"


@pytest.mark.parametrize("path", sources(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_import_against_the_layers(path):
    me = path.relative_to(PACKAGE).parts[0].removesuffix(".py")
    if me == "__init__":
        return
    wrong = []
    for mod, line in imports(path):
        top = mod.split(".")[0]
        if top == "granular":
            other = part_of(mod)
            if other and other != me and other not in ALLOWED[me]:
                wrong.append(f"line {line}: {mod} ({me} may import {sorted(ALLOWED[me]) or 'nothing of granular'})")
        elif me in NUMPY_ONLY and top in HEAVY:
            wrong.append(f"line {line}: {mod} (numpy-only part)")
    assert not wrong, f"{path.relative_to(PACKAGE)}: " + "; ".join(wrong)


def test_the_layer_check_sees_a_wrong_import():
    """The check itself can fail: a scene importing the analysis lazily, by a relative import (the
    shortcut the layers forbid), resolves to granular.analysis, which scenes may not import."""
    src = "def f():\n    from ..analysis import tables\n    return tables\n"
    got = list(imports_of(src, ["granular", "scenes"]))
    assert got == [("granular.analysis", 2)]
    assert part_of(got[0][0]) not in ALLOWED["scenes"]
