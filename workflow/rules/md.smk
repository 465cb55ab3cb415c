# The MD runs and the datasets that collect them: one rule per entry of the tables below, so
# a new run kind (a file pattern in granular.workflow.sweep.PATTERNS) or a new scene's dataset
# is one entry. Rule names: run_<kind>, collect_<scene>.

#: run kind -> Snakemake priority (the longest runs start first, so two cores stay busy to the end:
#: the Leidenfrost runs, then conduction and the Leidenfrost sweeps)
MD_RUNS = {
    "eos": 0,
    "eos_walls": 0,  # the wall measurement, a cross-check of the virial in the validation report
    "cooling": 0,
    "conduction": 10,
    "helfand": 0,
    "leidenfrost": 20,
    "leidenfrost_sweep": 10,
}

#: scene -> extra params of its dataset's rule (scripts/collect_runs.py)
DATASET_RULES = {
    "eos": {},
    "cooling": {},
    "conduction": {},
    "helfand": {},
    "leidenfrost": {"cases": leidenfrost_cases()},
}

COMPUTE_RULES.update(f"run_{kind}" for kind in MD_RUNS)

for _kind, _priority in MD_RUNS.items():

    rule:
        name:
            f"run_{_kind}"
        output:
            out(sweep.PATTERNS[_kind]),
        log:
            logfile(f"run_{_kind}", stem(sweep.PATTERNS[_kind])),
        benchmark:
            benchfile(f"run_{_kind}", stem(sweep.PATTERNS[_kind]))
        params:
            python=PYTHON,
            simulate=SIMULATE,
            opts=md_options(_kind),
        priority: _priority
        threads: MD_THREADS
        resources:
            runtime=md_runtime(_kind),
            mem_mb=md_mem,
        shell:
            md_command(_kind, locals())


for _scene, _extra in DATASET_RULES.items():

    rule:
        name:
            f"collect_{_scene}"
        input:
            runs_of(_scene),
        output:
            dataset(_scene),
        log:
            logfile(f"collect_{_scene}", _scene),
        benchmark:
            benchfile(f"collect_{_scene}", _scene)
        params:
            scene=_scene,
            **_extra,
        threads: 1
        resources:
            **MEDIUM_JOB,
        script:
            "../../scripts/collect_runs.py"
