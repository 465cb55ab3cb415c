# The scenes' tables (scripts/make_table.py --scene <name>): one rule table_<name> per entry, with
# its inputs, extra params and, where they differ from the name, its report label and log name.

TABLE_RULES = {
    "eos": dict(input={"dataset": dataset("eos")}),
    # the same box by event-chain Monte Carlo beside the EDMD virial (ecmc.smk)
    **({"eos_ecmc": dict(input={"dataset": dataset("eos"), "runs": ecmc_runs()}, label="eos by ECMC")}
       if ECMC_TABLE else {}),
    "cooling": dict(input={"dataset": dataset("cooling")}),
    "conduction": dict(input={"dataset": out("fits/kappa_walls.nc")}),
    "leidenfrost": dict(input={"dataset": dataset("leidenfrost"), "hydro": leidenfrost_hydro_of()},
                        params={"targets": paper_targets()}),
    "error_vs_time": dict(input={"laws": out("error_vs_time/laws.csv"), "replicas": out("error_vs_time/replicas.csv"),
                                 "solver_csv": out("error_vs_time/solver.csv")},
                          label="error vs time", log="table"),
}

for _name, _spec in TABLE_RULES.items():

    rule:
        name:
            f"table_{_name}"
        input:
            **_spec["input"],
        output:
            csv=out(f"tables/{_name}.csv"),
            html=report(out(f"tables/{_name}.html"), caption=f"../report/table_{_name}.rst", category="Tables",
                        labels={"scene": _spec.get("label", _name)}),
        log:
            logfile(f"table_{_name}", _spec.get("log", _name)),
        benchmark:
            benchfile(f"table_{_name}", _spec.get("log", _name))
        params:
            scene=_name,
            **_spec.get("params", {}),
        threads: 1
        resources:
            **SMALL_JOB,
        script:
            "../../scripts/make_table.py"
