# Error against run time: the block-average standard error of each scene's
# representative point at growing CPU time (and over replicas), and the
# hydrodynamic solver's error against solve time.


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
        runtime=5,
        mem_mb=1000,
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


rule table_error_vs_time:
    input:
        md_csv=out("error_vs_time/md.csv"),
        solver_csv=out("error_vs_time/solver.csv"),
    output:
        csv=out("tables/error_vs_time.csv"),
        html=report(out("tables/error_vs_time.html"), caption="../report/table_error_vs_time.rst",
                    category="Tables", labels={"scene": "error vs time"}),
    log:
        logfile("table_error_vs_time", "table"),
    benchmark:
        benchfile("table_error_vs_time", "table")
    params:
        scene="error_vs_time",
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../../scripts/make_table.py"


rule plot_error_vs_time:
    input:
        md_csv=out("error_vs_time/md.csv"),
        solver_csv=out("error_vs_time/solver.csv"),
    output:
        png=report(out("figures/error_vs_time.png"), caption="../report/error_vs_time.rst", category="Figures",
                   labels={"figure": "Error vs run time"}),
        pdf=out("figures/error_vs_time.pdf"),
    log:
        logfile("plot_error_vs_time", "plot"),
    benchmark:
        benchfile("plot_error_vs_time", "plot")
    params:
        figure="error_vs_time",
        options=plot_options("error_vs_time"),
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../../scripts/plot_figure.py"
