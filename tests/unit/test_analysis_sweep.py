"""The config as the code sees it: the schema's defaults filled in once (granular.workflow.configs),
and the file names of runs and hydrodynamic solutions known to granular.workflow.sweep alone."""
import copy
import os

import pytest

from granular.workflow import configs, sweep


@pytest.mark.parametrize("name", ["tiny", "config", "paper"])
def test_loaded_config_has_the_same_defaults_as_snakemakes_validation(repo, shipped_config, name, tmp_path):
    """configs.with_defaults fills defaults by Snakemake's own rule (validate with set_default),
    given the schema with the code's defaults put in."""
    import yaml
    from snakemake.utils import validate

    raw = configs.load(str(repo / "config" / f"{name}.yaml"), defaults=False)
    by_snakemake = copy.deepcopy(raw)
    schema = tmp_path / "schema.yaml"
    schema.write_text(yaml.safe_dump(configs.load_schema()))
    validate(by_snakemake, str(schema))
    assert shipped_config(name) == by_snakemake


def test_defaults_fill_missing_keys_only_where_their_section_is(repo):
    c = configs.load(str(repo / "config" / "tiny.yaml"), defaults=False)
    del c["cooling"]["r"], c["md"]["checkpoint_every"], c["helfand"]
    c["conduction"].pop("g")
    configs.with_defaults(c)
    assert c["cooling"]["r"] == "0.99999" and c["md"]["checkpoint_every"] == 300
    assert c["conduction"]["g"] == {} and c["eos"]["boundary"] == "periodic"
    assert "helfand" not in c  # an optional section is not created by its defaults
    c2 = configs.with_defaults(copy.deepcopy(c))
    c2["conduction"]["g"]["0.800"] = "1"
    assert c["conduction"]["g"] == {}  # each config gets its own copy of a mutable default


def test_a_config_that_breaks_the_schema_is_refused(repo):
    import jsonschema

    c = configs.load(str(repo / "config" / "tiny.yaml"), defaults=False)
    c["eos"]["N"] = -3
    with pytest.raises(jsonschema.ValidationError):
        configs.with_defaults(c)


def test_run_records_name_their_hydrodynamic_solution(shipped_config):
    c = shipped_config("tiny")
    runs = sweep.run_records(c, "leidenfrost", case="fig7")
    assert [r.path for r in runs] == sweep.run_paths(c, "leidenfrost", case="fig7")
    assert [r.hydro for r in runs] == sweep.hydro_paths(c, case="fig7")
    for r in runs:
        assert r.hydro == "hydro/" + os.path.basename(r.path)  # the solution is named after its run
        assert r.kind == "leidenfrost" and r.wildcards["case"] == "fig7"
    with pytest.raises(ValueError, match="no hydrodynamic solution"):
        sweep.run_records(c, "eos")[0].hydro


def test_validation_inputs_cover_every_extra_run_once_per_check(shipped_config):
    c = shipped_config("tiny")
    inputs = sweep.validation_inputs(c)
    extra = sweep.validation_runs(c)
    named = {r.path for runs in inputs.values() for r in runs}
    assert {p for paths in extra.values() for p in paths} <= named
    assert [r.path for r in inputs["eos"]] == sweep.run_paths(c, "eos")
    # the restitution study splits by scene, and every run there has the study's r
    assert {r.kind for r in inputs["conduction_restitution"]} == {"conduction"}
    assert {r.kind for r in inputs["cooling_restitution"]} == {"cooling"}
    assert all(r.r in c["validation"]["restitution"]["r"] for r in inputs["cooling_restitution"])
    # the Leidenfrost input: the cases' runs, then the other N, then the other t_c
    lf = [r.path for r in inputs["leidenfrost"]]
    assert lf == sweep.run_paths(c, "leidenfrost") + extra["finite_size_leidenfrost"] + extra["tc"]


def test_a_sweep_without_its_own_equilibration_takes_the_leidenfrost_sections(shipped_config):
    c = shipped_config("tiny")
    del c["leidenfrost"]["sweeps"]["F"]["equilibrate"]
    wc = sweep.runs(c, "leidenfrost_sweep")[0]
    assert f"--equilibrate {c['leidenfrost']['equilibrate']}" in sweep.cli_options(c, "leidenfrost_sweep", wc)
