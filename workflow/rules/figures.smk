# The figures (scripts/plot_figure.py <kind>): one rule plot_<name> and one target rule per entry,
# with its inputs, extra params and, where they differ from the name, its kind of figure, file
# (figures/<file>.png, .pdf), caption (../report/<caption>.rst), report label, log name and target rule.
# Options: plot_options(<name>), i.e. plots.common merged with plots.<name> of the config.


def _case_profiles(case):
    """The profile figure of one Leidenfrost case (Figs. 5 and 7 are two of them): its runs and solutions."""
    paper = PAPER_CASE_FIGURES.get(case)
    return dict(input={"runs": runs_of("leidenfrost", case=case), "hydro": leidenfrost_hydro_of(case)},
                kind="leidenfrost", label=paper or f"Leidenfrost case {case}",
                caption=case if paper else "leidenfrost_case",
                params={"case": case, "targets": paper_targets(case), "label": paper or ""})


FIGURE_RULES = {
    "fig1": dict(input={"dataset": dataset("eos"), "ecmc": ECMC_TABLE}, label="Fig. 1"),
    "fig2": dict(input={"dataset": dataset("cooling")}, label="Fig. 2"),
    # only the drawn point's main run: `snakemake fig3` needs no other conduction run
    "fig3": dict(input={"runs": runs_of("conduction", nu=config["conduction"]["fig3_nu"])[0]}, label="Fig. 3",
                 params={"nu": config["conduction"]["fig3_nu"], "window": config["kappa_fit"]["window"],
                         "skip": config["kappa_fit"]["skip"]}),
    "fig4": dict(input={"walls": out("fits/kappa_walls.nc"), "fit": out("fits/kappa_fit.nc"), "helfand": HELFAND},
                 label="Fig. 4"),
    "fig6": dict(input={"runs": runs_of("leidenfrost", case=config["leidenfrost"]["snapshot_case"])[0]},
                 label="Fig. 6"),
    # one profile figure per Leidenfrost case: figures/fig5.png, fig7.png (the paper's) and leidenfrost_<case>.png
    **{case_figure(case): _case_profiles(case) for case in LEIDENFROST_CASES},
    "error_vs_time": dict(input={"md_csv": out("error_vs_time/md.csv"), "replicas": out("error_vs_time/replicas.csv"),
                                 "laws": out("error_vs_time/laws.csv"), "solver_csv": out("error_vs_time/solver.csv")},
                          label="Error vs run time", log="plot", target="fig_error_vs_time"),
    # the cluster's oscillation: the main run of every case against its hydrodynamic solution
    "oscillation": dict(input={"runs": oscillation_runs(), "hydro": oscillation_hydro()},
                        params={"cases": LEIDENFROST_CASES, "segments": config["leidenfrost"]["oscillation_segments"]},
                        file="leidenfrost_oscillation", label="Leidenfrost oscillation", log="leidenfrost",
                        target="fig_oscillation"),
    # the oscillation against the linear theory: the cases and the sweep over F (rule table_modes)
    "modes": dict(input={"dataset": out("modes/leidenfrost_modes.nc")}, file="leidenfrost_modes",
                  label="Leidenfrost modes", log="leidenfrost", target="fig_modes"),
    # one figure per Leidenfrost sweep that has values (the sweep's rule: leidenfrost.smk)
    "leidenfrost_sweep": dict(input={"dataset": out("sweeps/leidenfrost_{sweep}.nc")}, file="leidenfrost_sweep_{sweep}",
                              label="Leidenfrost sweep over {sweep}", log="{sweep}", target="fig_sweeps",
                              expand={"sweep": ACTIVE_SWEEPS}),
}

#: every figure file `all` makes (PNG and PDF)
FIGURES = [out(f"figures/{file}.{ext}") for spec_name, spec in FIGURE_RULES.items()
           for file in expand(spec.get("file", spec_name), **spec.get("expand", {})) for ext in ("png", "pdf")]

for _name, _spec in FIGURE_RULES.items():
    _file = _spec.get("file", _name)

    rule:
        name:
            f"plot_{_name}"
        input:
            **_spec["input"],
        output:
            png=report(out(f"figures/{_file}.png"), caption=f"../report/{_spec.get('caption', _name)}.rst",
                       category="Figures", labels={"figure": _spec["label"]}),
            pdf=out(f"figures/{_file}.pdf"),
        log:
            logfile(f"plot_{_name}", _spec.get("log", _name)),
        benchmark:
            benchfile(f"plot_{_name}", _spec.get("log", _name))
        params:
            figure=_spec.get("kind", _name),
            **_spec.get("params", {}),
            options=plot_options(_name),
        threads: 1
        resources:
            **SMALL_JOB,
        script:
            "../../scripts/plot_figure.py"

    # `snakemake fig4`: one figure and only what it needs
    rule:
        name:
            _spec.get("target", _name)
        input:
            expand(out(f"figures/{_file}.png"), **_spec.get("expand", {})) if "expand" in _spec
            else getattr(rules, f"plot_{_name}").output,
