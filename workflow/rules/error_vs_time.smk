# Error against run time: the block-average standard error of each scene's
# representative point at growing CPU time (and over replicas), and the
# hydrodynamic solver's error against solve time. Its table and figure: tables.smk, figures.smk.


rule error_vs_time_md:
    input:
        eos=representative_runs("eos"),
        cooling=representative_runs("cooling"),
        conduction=representative_runs("conduction"),
        leidenfrost=representative_runs("leidenfrost"),
    output:
        out("error_vs_time/md.csv"),
    log:
        logfile("error_vs_time_md", "md"),
    benchmark:
        benchfile("error_vs_time_md", "md")
    params:
        blocks=config["error_vs_time"]["blocks"],
        fractions=config["error_vs_time"]["fractions"],
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../../scripts/error_vs_time.py"


rule solver_convergence:
    input:
        run=representative_runs("leidenfrost")[0],
    output:
        out("error_vs_time/solver.csv"),
    log:
        logfile("solver_convergence", "solver"),
    benchmark:
        benchfile("solver_convergence", "solver")
    params:
        levels=config["error_vs_time"]["solver_levels"],
        case=config["error_vs_time"]["points"]["leidenfrost"],
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    script:
        "../../scripts/solver_convergence.py"
