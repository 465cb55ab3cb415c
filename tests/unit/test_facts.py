"""Every default is written once: in the code (the schema names it with ``default_from``) or in the
schema alone (``default``), and no other file of the code writes it again."""
import pathlib
import re

import pytest
import yaml

from granular.workflow import configs
from test_layers import ALLOWED, part_of

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _nodes(node, path=""):
    """(path, mapping) of every mapping in a loaded schema."""
    if isinstance(node, dict):
        yield path, node
        for key, value in node.items():
            yield from _nodes(value, f"{path}/{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _nodes(value, f"{path}[{i}]")


def _raw_schema():
    with open(configs.SCHEMA) as fh:
        return yaml.safe_load(fh)


def test_each_code_default_of_the_schema_is_a_value_the_workflow_may_import():
    named = [(p, n[configs.DEFAULT_FROM]) for p, n in _nodes(_raw_schema()) if configs.DEFAULT_FROM in n]
    assert len(named) >= 20
    for path, name in named:
        configs.code_value(name)  # resolves
        assert part_of(name) in ALLOWED["workflow"], f"{path}: {name} is not below the workflow's layer"
    resolved = dict(_nodes(configs.load_schema()))
    for path, name in named:
        assert "default" in resolved[path] and configs.DEFAULT_FROM not in resolved[path]


def test_the_loaded_config_takes_the_codes_defaults():
    from granular import ecmc
    from granular.estimators import precision, wallfit
    from granular.scenes.conduction import HeatConduction

    c = configs.load(str(ROOT / "config" / "tiny.yaml"), defaults=False)
    c["kappa_fit"] = {}
    for key in ("sweeps", "equilibrate", "blocks", "seeds"):
        c["eos"]["ecmc"].pop(key)
    for key in ("r", "T_hot"):
        c["conduction"].pop(key, None)
    c["error_vs_time"].pop("fractions", None)
    configs.with_defaults(c)
    assert c["kappa_fit"] == {"window": wallfit.FIT_WINDOW, "skip": wallfit.FIT_SKIP}
    assert {k: c["eos"]["ecmc"][k] for k in ("sweeps", "equilibrate", "blocks")} == {
        "sweeps": ecmc.SWEEPS, "equilibrate": ecmc.EQUILIBRATE, "blocks": ecmc.BLOCKS}
    # a decimal string of the schema (it names files and command lines): the float's shortest form
    assert c["conduction"]["r"] == "0.99999" and float(c["conduction"]["r"]) == HeatConduction.defaults["r"]
    assert c["conduction"]["T_hot"] == "3" and float(c["conduction"]["T_hot"]) == HeatConduction.defaults["T_hot"]
    assert c["error_vs_time"]["fractions"] == list(precision.PREFIX_FRACTIONS)


def test_a_default_given_twice_or_a_name_that_is_not_there_is_refused(tmp_path):
    both = tmp_path / "both.yaml"
    both.write_text("properties:\n  w: {type: number, default: 0.3, default_from: granular.estimators.wallfit.FIT_WINDOW}\n")
    with pytest.raises(ValueError, match="one home"):
        configs.load_schema(str(both))
    for name, words in (("granular.estimators.wallfit.NO_SUCH", "has no NO_SUCH"),
                        ("granular.no_such_module.X", "granular has no no_such_module"), ("numpy.pi", "not a name in granular")):
        with pytest.raises(ValueError, match=words):
            configs.code_value(name)
    assert configs.code_value("granular.scenes.base.COMMON_DEFAULTS.blocks") == 20  # mapping keys too


#: (fact, its one home, where else it may appear as another fact with the same number, patterns
#: that write it as a default: next to its name, or as an argparse default)
WRITTEN_ONCE = [
    ("the wall fit's window", "scripts/granular/estimators/wallfit.py", (),
     [r"window\w*['\"]?\s*[=:,]\s*0?\.25\b", r"default=0?\.25\b"]),
    ("the wall fit's skip", "scripts/granular/estimators/wallfit.py", (),
     [r"skip\w*['\"]?\s*[=:,]\s*2\.0\b", r"default=2\.0\b"]),
    ("the ECMC run's sweeps", "scripts/granular/ecmc.py", (), [r"sweeps['\"]?\s*[=:,]\s*100\b", r"default=100(\.0)?\b"]),
    ("the ECMC run's discarded sweeps", "scripts/granular/ecmc.py", (),
     [r"equilibrate['\"]?\s*[=:,]\s*50\b(?!\.)", r"default=50\b"]),
    ("the ECMC run's blocks", "scripts/granular/ecmc.py",
     ("scripts/granular/scenes/base.py", "scripts/granular/analysis/error_time.py"),  # the MD's blocks
     [r"blocks['\"]?\s*[=:,]\s*20\b", r"default=20\b"]),
    ("the job start-up seconds", "workflow/schemas/config.schema.yaml", (), [r"job_startup_seconds['\"]?\s*[=:,]\s*5"]),
    ("the post-processing seconds", "workflow/schemas/config.schema.yaml", (),
     [r"postprocessing_cpu_seconds['\"]?\s*[=:,]\s*240"]),
    ("the ECMC lifts per CPU second", "workflow/schemas/config.schema.yaml", (),
     [r"lifts_per_cpu_second['\"]?\s*[=:,]\s*3\.5e\+?0?6"]),
    ("the replica band", "scripts/validation_report.py", (), [r"\(0\.7, *1\.4\)", r"0\.7-1\.4"]),
    ("the error-against-time prefixes", "scripts/granular/estimators/precision.py", (), [r"0\.05, *0\.08, *0\.12"]),
    ("the oscillation's segments", "scripts/granular/analysis/oscillation.py", (),
     [r"segments['\"]?\s*[=:,]\s*6\b", r"--segments.*default=6\b"]),
    ("a figure's resolution", "scripts/granular/plotting/style.py", (), [r"dpi['\"]?\s*[=:,]\s*150\b"]),
]


def _code_files():
    """The code and the schema (the shipped configs are choices: a value there is set, not defaulted)."""
    for pattern in ("scripts/**/*.py", "workflow/**/*.smk", "workflow/**/*.yaml", "Snakefile"):
        yield from sorted(ROOT.glob(pattern))


@pytest.mark.parametrize("fact, home, others, patterns", WRITTEN_ONCE, ids=[f[0] for f in WRITTEN_ONCE])
def test_a_default_is_written_in_its_home_alone(fact, home, others, patterns):
    found = []
    for path in _code_files():
        rel = str(path.relative_to(ROOT))
        if rel == home or rel in others:
            continue
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if any(re.search(p, line) for p in patterns):
                found.append(f"{rel}:{n}: {line.strip()}")
    assert not found, f"{fact} is written outside {home}: " + "; ".join(found)


def test_the_written_once_check_sees_a_second_copy():
    _, _, _, patterns = WRITTEN_ONCE[0]
    assert any(re.search(p, '    p.add_argument("--window", type=float, default=0.25)') for p in patterns)
    assert any(re.search(p, "def kappa_point(y, T15, window=0.25, skip=FIT_SKIP):") for p in patterns)
