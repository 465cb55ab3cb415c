# Error against run time: each scene's headline quantities at its representative point, from the tables'
# own estimators on growing prefixes of the runs (scripts/error_vs_time.py), with replica checks along
# the curves and the cost law per quantity; and the hydrodynamic solver's error against solve time.
# Their table and figure: tables.smk, figures.smk.


rule error_vs_time_md:
    input:
        eos=representative_runs("eos"),
        cooling=representative_runs("cooling"),
        conduction=representative_runs("conduction"),
        helfand=representative_runs("helfand"),
        leidenfrost=representative_runs("leidenfrost"),
        ecmc=representative_runs("ecmc"),
    output:
        md=out("error_vs_time/md.csv"),
        replicas=out("error_vs_time/replicas.csv"),
        laws=out("error_vs_time/laws.csv"),
    log:
        logfile("error_vs_time_md", "md"),
    benchmark:
        benchfile("error_vs_time_md", "md")
    params:
        fractions=config["error_vs_time"]["fractions"],
        targets=precision_targets(),
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../../scripts/error_vs_time.py"


rule solver_convergence:
    input:
        run=runs_of("leidenfrost", case=config["leidenfrost"]["snapshot_case"])[0],
    output:
        out("error_vs_time/solver.csv"),
    log:
        logfile("solver_convergence", "solver"),
    benchmark:
        benchfile("solver_convergence", "solver")
    params:
        levels=config["error_vs_time"]["solver_levels"],
        case=config["leidenfrost"]["snapshot_case"],
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    script:
        "../../scripts/solver_convergence.py"
