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
        out(sweep.HYDRO_PATTERN),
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


# Leidenfrost sweeps: F at fixed (R, f) and R at fixed (F, f) (leidenfrost.sweeps). Each value is a
# run of its own (wall temperature by feedback); the sweep's rule solves the hydrodynamics on a grid
# spanning the values and finds where the cluster detaches from the lid and where the density
# inversion vanishes (scripts/leidenfrost_sweep.py).
rule run_leidenfrost_sweep:
    output:
        out(sweep.PATTERNS["leidenfrost_sweep"]),
    log:
        logfile("run_leidenfrost_sweep", "{sweep}{value}_N{N}_s{seed}"),
    benchmark:
        benchfile("run_leidenfrost_sweep", "{sweep}{value}_N{N}_s{seed}")
    params:
        python=PYTHON,
        simulate=SIMULATE,
        opts=md_options("leidenfrost_sweep"),
    priority: 10
    threads: MD_THREADS
    resources:
        runtime=md_runtime("leidenfrost_sweep"),
        mem_mb=md_mem,
    shell:
        "NUMBA_NUM_THREADS={threads} {params.python} {params.simulate} leidenfrost {params.opts} --out {output} 2> {log}"


rule leidenfrost_sweep:
    input:
        runs=lambda wc: runs_of("leidenfrost_sweep", sweep=wc.sweep),
    output:
        out("sweeps/leidenfrost_{sweep}.nc"),
    log:
        logfile("leidenfrost_sweep", "{sweep}"),
    benchmark:
        benchfile("leidenfrost_sweep", "{sweep}")
    params:
        sweep="{sweep}",
        fixed=lambda wc: sweep_params(wc.sweep, "fixed"),
        values=lambda wc: sweep_params(wc.sweep, "values"),
        hydro_points=lambda wc: sweep_params(wc.sweep, "hydro_points"),
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    script:
        "../../scripts/leidenfrost_sweep.py"


rule plot_leidenfrost_sweep:
    input:
        dataset=out("sweeps/leidenfrost_{sweep}.nc"),
    output:
        png=report(out("figures/leidenfrost_sweep_{sweep}.png"), caption="../report/leidenfrost_sweep.rst",
                   category="Figures", labels={"figure": "Leidenfrost sweep over {sweep}"}),
        pdf=out("figures/leidenfrost_sweep_{sweep}.pdf"),
    log:
        logfile("plot_leidenfrost_sweep", "{sweep}"),
    benchmark:
        benchfile("plot_leidenfrost_sweep", "{sweep}")
    params:
        figure="leidenfrost_sweep",
        options=plot_options("leidenfrost_sweep"),
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../../scripts/plot_figure.py"


# The cluster's oscillation: spectrum of the centre-of-mass height and the co-moving profiles of the
# main run of Fig. 5 and Fig. 7 (first t_c, first seed) against their hydrodynamic solutions.
rule table_oscillation:
    input:
        runs=oscillation_runs(),
        hydro=oscillation_hydro(),
    output:
        csv=out("tables/leidenfrost_oscillation.csv"),
        html=report(out("tables/leidenfrost_oscillation.html"), caption="../report/table_oscillation.rst",
                    category="Tables", labels={"scene": "leidenfrost oscillation"}),
    log:
        logfile("table_oscillation", "leidenfrost"),
    benchmark:
        benchfile("table_oscillation", "leidenfrost")
    params:
        cases=["fig5", "fig7"],
        segments=config["leidenfrost"]["oscillation_segments"],
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../../scripts/leidenfrost_oscillation.py"


rule plot_oscillation:
    input:
        runs=oscillation_runs(),
        hydro=oscillation_hydro(),
    output:
        png=report(out("figures/leidenfrost_oscillation.png"), caption="../report/oscillation.rst",
                   category="Figures", labels={"figure": "Leidenfrost oscillation"}),
        pdf=out("figures/leidenfrost_oscillation.pdf"),
    log:
        logfile("plot_oscillation", "leidenfrost"),
    benchmark:
        benchfile("plot_oscillation", "leidenfrost")
    params:
        figure="oscillation",
        cases=["fig5", "fig7"],
        options=plot_options("oscillation"),
        segments=config["leidenfrost"]["oscillation_segments"],
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../../scripts/plot_figure.py"
