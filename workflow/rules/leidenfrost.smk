# Figs. 5-7: the granular Leidenfrost state. One MD run per (case, tc, seed); each run's
# measured (R, F, f) is solved by the hydrodynamic solver (scripts/solve_leidenfrost.py).


rule run_leidenfrost:
    output:
        out(sweep.PATTERNS["leidenfrost"]),
    log:
        logfile("run_leidenfrost", "{case}_N{N}_tc{tc}_s{seed}"),
    benchmark:
        benchfile("run_leidenfrost", "{case}_N{N}_tc{tc}_s{seed}")
    params:
        python=PYTHON,
        simulate=SIMULATE,
        opts=md_options("leidenfrost"),
    priority: 20  # the longest runs start first, so two cores stay busy to the end
    threads: MD_THREADS
    resources:
        runtime=md_runtime("leidenfrost"),
        mem_mb=md_mem,
    shell:
        "NUMBA_NUM_THREADS={threads} {params.python} {params.simulate} leidenfrost {params.opts} --out {output} 2> {log}"


rule solve_leidenfrost:
    input:
        run=out(sweep.PATTERNS["leidenfrost"]),
    output:
        out("hydro/{case}_N{N}_tc{tc}_s{seed}.nc"),
    log:
        logfile("solve_leidenfrost", "{case}_N{N}_tc{tc}_s{seed}"),
    benchmark:
        benchfile("solve_leidenfrost", "{case}_N{N}_tc{tc}_s{seed}")
    params:
        python=PYTHON,
        solve=SOLVE,
    threads: 1
    resources:
        runtime=15,
        mem_mb=2000,
    shell:
        "NUMBA_NUM_THREADS={threads} {params.python} {params.solve} --from-run {input.run} --out {output} 2> {log}"


rule collect_leidenfrost:
    input:
        runs_of("leidenfrost"),
    output:
        out("datasets/leidenfrost.nc"),
    log:
        logfile("collect_leidenfrost", "leidenfrost"),
    benchmark:
        benchfile("collect_leidenfrost", "leidenfrost")
    params:
        scene="leidenfrost",
        cases=leidenfrost_cases(),
    threads: 1
    resources:
        runtime=10,
        mem_mb=2000,
    script:
        "../../scripts/collect_runs.py"


rule table_leidenfrost:
    input:
        dataset=out("datasets/leidenfrost.nc"),
        hydro=leidenfrost_hydro_of(),
    output:
        csv=out("tables/leidenfrost.csv"),
        html=report(out("tables/leidenfrost.html"), caption="../report/table_leidenfrost.rst",
                    category="Tables", labels={"scene": "leidenfrost"}),
    log:
        logfile("table_leidenfrost", "leidenfrost"),
    benchmark:
        benchfile("table_leidenfrost", "leidenfrost")
    params:
        scene="leidenfrost",
        targets=paper_targets(),
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../../scripts/make_table.py"


rule plot_fig5:
    input:
        runs=runs_of("leidenfrost", case="fig5"),
        hydro=leidenfrost_hydro_of("fig5"),
    output:
        png=report(out("figures/fig5.png"), caption="../report/fig5.rst", category="Figures",
                   labels={"figure": "Fig. 5"}),
        pdf=out("figures/fig5.pdf"),
    log:
        logfile("plot_fig5", "fig5"),
    benchmark:
        benchfile("plot_fig5", "fig5")
    params:
        figure="fig5",
        case="fig5",
        targets=paper_targets("fig5"),
        options=plot_options("fig5"),
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../../scripts/plot_figure.py"


rule plot_fig6:
    input:
        runs=runs_of("leidenfrost", case=config["leidenfrost"]["snapshot_case"])[0],
    output:
        png=report(out("figures/fig6.png"), caption="../report/fig6.rst", category="Figures",
                   labels={"figure": "Fig. 6"}),
        pdf=out("figures/fig6.pdf"),
    log:
        logfile("plot_fig6", "fig6"),
    benchmark:
        benchfile("plot_fig6", "fig6")
    params:
        figure="fig6",
        options=plot_options("fig6"),
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../../scripts/plot_figure.py"


rule plot_fig7:
    input:
        runs=runs_of("leidenfrost", case="fig7"),
        hydro=leidenfrost_hydro_of("fig7"),
    output:
        png=report(out("figures/fig7.png"), caption="../report/fig7.rst", category="Figures",
                   labels={"figure": "Fig. 7"}),
        pdf=out("figures/fig7.pdf"),
    log:
        logfile("plot_fig7", "fig7"),
    benchmark:
        benchfile("plot_fig7", "fig7")
    params:
        figure="fig7",
        case="fig7",
        targets=paper_targets("fig7"),
        options=plot_options("fig7"),
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../../scripts/plot_figure.py"
