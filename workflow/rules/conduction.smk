# Figs. 3-4: thermal conductivity. The runs and their dataset: md.smk; the wall fits and the
# Eq. (5) fit in fits/ here (the fit window is an analysis option: no MD rerun); the table and
# figures: tables.smk, figures.smk.


rule fit_kappa:
    input:
        dataset=dataset("conduction"),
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
        **SMALL_JOB,
    script:
        "../../scripts/fit_kappa.py"
