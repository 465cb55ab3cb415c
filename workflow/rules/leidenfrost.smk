# Figs. 5-7: the granular Leidenfrost state. The runs (one per case, tc, seed) and their dataset:
# md.smk; each run's measured (R, F, f) is solved here by the hydrodynamic solver
# (scripts/solve_leidenfrost.py); the table and figures: tables.smk, figures.smk.


rule solve_leidenfrost:
    input:
        run=out(sweep.PATTERNS["leidenfrost"]),
    output:
        out(sweep.HYDRO_PATTERN),
    log:
        logfile("solve_leidenfrost", stem(sweep.HYDRO_PATTERN)),
    benchmark:
        benchfile("solve_leidenfrost", stem(sweep.HYDRO_PATTERN))
    params:
        python=PYTHON,
        solve=SOLVE,
    threads: 1
    resources:
        runtime=15,
        mem_mb=2000,
    shell:
        "NUMBA_NUM_THREADS={threads} {params.python} {params.solve} --from-run {input.run} --out {output} 2> {log}"


# Leidenfrost sweeps: F at fixed (R, f) and R at fixed (F, f) (leidenfrost.sweeps). Each value is a
# run of its own (wall temperature by feedback; rule run_leidenfrost_sweep); this rule solves the
# hydrodynamics on a grid spanning the values and finds where the cluster detaches from the lid and
# where the density inversion vanishes (scripts/leidenfrost_sweep.py).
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


# The cluster's oscillation: spectrum of the centre-of-mass height and the co-moving profiles of the
# main run of every case (first t_c, first seed) against their hydrodynamic solutions.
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
        cases=LEIDENFROST_CASES,
        segments=config["leidenfrost"]["oscillation_segments"],
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../../scripts/leidenfrost_oscillation.py"


# The cluster's oscillation against the linear theory: the centre-of-mass mode of the static hydrodynamics
# at the main run of every case (with the viscosities scaled each way) and along the sweep over F, when
# it has values (scripts/leidenfrost_modes.py; the figure: figures.smk).
rule table_modes:
    input:
        runs=oscillation_runs(),
        sweep=[out("sweeps/leidenfrost_F.nc")] if "F" in ACTIVE_SWEEPS else [],
    output:
        csv=out("tables/leidenfrost_modes.csv"),
        html=report(out("tables/leidenfrost_modes.html"), caption="../report/table_modes.rst",
                    category="Tables", labels={"scene": "leidenfrost modes"}),
        dataset=out("modes/leidenfrost_modes.nc"),
    log:
        logfile("table_modes", "leidenfrost"),
    benchmark:
        benchfile("table_modes", "leidenfrost")
    params:
        cases=LEIDENFROST_CASES,
        segments=config["leidenfrost"]["oscillation_segments"],
        sweep_r=float(config["leidenfrost"]["sweeps"]["F"]["r"]) if "F" in ACTIVE_SWEEPS else None,
        points=config["leidenfrost"]["modes"]["points"],
        viscosity_factor=config["leidenfrost"]["modes"]["viscosity_factor"],
    threads: 1
    resources:
        **MEDIUM_JOB,
    script:
        "../../scripts/leidenfrost_modes.py"
