# Fig. 2: inelastic heat losses from homogeneous cooling. One MD run per (nu, seed).


rule run_cooling:
    output:
        out(sweep.PATTERNS["cooling"]),
    log:
        logfile("run_cooling", "nu{nu}_N{N}_s{seed}"),
    benchmark:
        benchfile("run_cooling", "nu{nu}_N{N}_s{seed}")
    params:
        python=PYTHON,
        simulate=SIMULATE,
        opts=md_options("cooling"),
    threads: MD_THREADS
    resources:
        runtime=md_runtime("cooling"),
        mem_mb=md_mem,
    shell:
        "NUMBA_NUM_THREADS={threads} {params.python} {params.simulate} cooling {params.opts} --out {output} 2> {log}"


rule collect_cooling:
    input:
        runs_of("cooling"),
    output:
        out("datasets/cooling.nc"),
    log:
        logfile("collect_cooling", "cooling"),
    benchmark:
        benchfile("collect_cooling", "cooling")
    params:
        scene="cooling",
    threads: 1
    resources:
        runtime=10,
        mem_mb=2000,
    script:
        "../../scripts/collect_runs.py"


rule table_cooling:
    input:
        dataset=out("datasets/cooling.nc"),
    output:
        csv=out("tables/cooling.csv"),
        html=report(out("tables/cooling.html"), caption="../report/table_cooling.rst", category="Tables",
                    labels={"scene": "cooling"}),
    log:
        logfile("table_cooling", "cooling"),
    benchmark:
        benchfile("table_cooling", "cooling")
    params:
        scene="cooling",
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../../scripts/make_table.py"


rule plot_fig2:
    input:
        dataset=out("datasets/cooling.nc"),
    output:
        png=report(out("figures/fig2.png"), caption="../report/fig2.rst", category="Figures",
                   labels={"figure": "Fig. 2"}),
        pdf=out("figures/fig2.pdf"),
    log:
        logfile("plot_fig2", "fig2"),
    benchmark:
        benchfile("plot_fig2", "fig2")
    params:
        figure="fig2",
        options=plot_options("fig2"),
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../../scripts/plot_figure.py"
