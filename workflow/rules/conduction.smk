# Figs. 3-4: thermal conductivity. One MD run per (nu, g, seed); wall fits and the
# Eq. (5) fit in fits/; the fit window is an analysis option (no MD rerun).


rule run_conduction:
    output:
        out(sweep.PATTERNS["conduction"]),
    log:
        logfile("run_conduction", "nu{nu}_g{g}_N{N}_s{seed}"),
    benchmark:
        benchfile("run_conduction", "nu{nu}_g{g}_N{N}_s{seed}")
    params:
        python=PYTHON,
        simulate=SIMULATE,
        opts=md_options("conduction"),
    priority: 10  # long runs first (after the Leidenfrost ones)
    threads: MD_THREADS
    resources:
        runtime=md_runtime("conduction"),
        mem_mb=md_mem,
    shell:
        "NUMBA_NUM_THREADS={threads} {params.python} {params.simulate} conduction {params.opts} --out {output} 2> {log}"


rule collect_conduction:
    input:
        runs_of("conduction"),
    output:
        out("datasets/conduction.nc"),
    log:
        logfile("collect_conduction", "conduction"),
    benchmark:
        benchfile("collect_conduction", "conduction")
    params:
        scene="conduction",
    threads: 1
    resources:
        runtime=10,
        mem_mb=2000,
    script:
        "../../scripts/collect_runs.py"


rule fit_kappa:
    input:
        dataset=out("datasets/conduction.nc"),
    output:
        walls=out("fits/kappa_walls.nc"),
        fit=out("fits/kappa_fit.nc"),
        table=out("tables/kappa_fit.csv"),
        coefficients=out("tables/kappa_fit_coefficients.csv"),
        html=report(out("tables/kappa_fit.html"), caption="../report/table_kappa_fit.rst", category="Tables",
                    labels={"scene": "kappa fit"}),
    log:
        logfile("fit_kappa", "kappa"),
    benchmark:
        benchfile("fit_kappa", "kappa")
    params:
        window=config["kappa_fit"]["window"],
        skip=config["kappa_fit"]["skip"],
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../../scripts/fit_kappa.py"


rule table_conduction:
    input:
        dataset=out("fits/kappa_walls.nc"),
    output:
        csv=out("tables/conduction.csv"),
        html=report(out("tables/conduction.html"), caption="../report/table_conduction.rst", category="Tables",
                    labels={"scene": "conduction"}),
    log:
        logfile("table_conduction", "conduction"),
    benchmark:
        benchfile("table_conduction", "conduction")
    params:
        scene="conduction",
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../../scripts/make_table.py"


rule plot_fig3:
    input:
        # only the drawn point's main run: `snakemake fig3` needs no other conduction run
        runs=runs_of("conduction", nu=config["conduction"]["fig3_nu"])[0],
    output:
        png=report(out("figures/fig3.png"), caption="../report/fig3.rst", category="Figures",
                   labels={"figure": "Fig. 3"}),
        pdf=out("figures/fig3.pdf"),
    log:
        logfile("plot_fig3", "fig3"),
    benchmark:
        benchfile("plot_fig3", "fig3")
    params:
        figure="fig3",
        nu=config["conduction"]["fig3_nu"],
        window=config["kappa_fit"]["window"],
        skip=config["kappa_fit"]["skip"],
        options=plot_options("fig3"),
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../../scripts/plot_figure.py"


rule plot_fig4:
    input:
        walls=out("fits/kappa_walls.nc"),
        fit=out("fits/kappa_fit.nc"),
        helfand=HELFAND,
    output:
        png=report(out("figures/fig4.png"), caption="../report/fig4.rst", category="Figures",
                   labels={"figure": "Fig. 4"}),
        pdf=out("figures/fig4.pdf"),
    log:
        logfile("plot_fig4", "fig4"),
    benchmark:
        benchfile("plot_fig4", "fig4")
    params:
        figure="fig4",
        options=plot_options("fig4"),
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../../scripts/plot_figure.py"
