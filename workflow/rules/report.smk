# The numbers a user asks of a run, written into results/report/ (docs/workflow.md, "What the run
# reports"): what the run cost per rule and what the paper config would cost (both part of `all`),
# the engine's rates on this machine (`snakemake --cores 2 engine_speed`, not part of `all`: it times
# every run kind at two sizes, which takes long, and wants the machine to itself). The validation
# verdicts: validation.smk.

#: the configs whose cost the report prices (the paper config extends the default)
PAPER_CONFIG = os.path.join(workflow.basedir, "config", "paper.yaml")
PAPER_CONFIG_BASE = os.path.join(workflow.basedir, "config", "config.yaml")


# after everything else of `all`, so that every job's benchmark file is there to read
rule report_cost:
    input:
        FIGURES,
        DATASETS,
        TABLES,
        FITS,
    output:
        report=report(out("report/run_cost.md"), caption="../report/run_cost.rst", category="Cost"),
    log:
        logfile("report_cost", "run_cost"),
    benchmark:
        benchfile("report_cost", "run_cost")
    params:
        # the results root, from the output path (<root>/report/run_cost.md)
        results=lambda wildcards, output: os.path.dirname(os.path.dirname(output.report)),
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../../scripts/run_cost.py"


rule paper_estimate:
    input:
        config=PAPER_CONFIG,
        base=PAPER_CONFIG_BASE,
    output:
        out("report/paper_estimate.md"),
    log:
        logfile("paper_estimate", "paper_estimate"),
    benchmark:
        benchfile("paper_estimate", "paper_estimate")
    params:
        python=PYTHON,
        script=os.path.join(workflow.basedir, "scripts", "estimate_budget.py"),
    threads: 1
    resources:
        **SMALL_JOB,
    shell:
        "{params.python} {params.script} {input.config} --out {output} > {log} 2>&1"


rule engine_speed:
    output:
        markdown=out("report/engine_speed.md"),
        json=out("report/engine_speed.json"),
    log:
        logfile("engine_speed", "engine_speed"),
    benchmark:
        benchfile("engine_speed", "engine_speed")
    params:
        python=PYTHON,
        script=os.path.join(workflow.basedir, "benchmarks", "engine_speed.py"),
    # two cores: it times two processes side by side, and no other job of the workflow beside it
    threads: 2
    resources:
        runtime=120,
        mem_mb=4000,
    shell:
        "{params.python} {params.script} --out {output.markdown} > {log} 2>&1"


# this run's figures against the paper's statements: every point against Eqs. 1-2, 4, 5, the Leidenfrost
# runs against the paper's (R, F, f) and the hydrodynamic solution
rule paper_comparison:
    input:
        tables=[out(f"tables/{name}.csv") for name in ("eos", "cooling", "conduction", "leidenfrost")],
        cost=out("report/run_cost.md"),
    output:
        out("report/paper_comparison.md"),
    log:
        logfile("paper_comparison", "paper_comparison"),
    benchmark:
        benchfile("paper_comparison", "paper_comparison")
    params:
        results=OUT,
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../../scripts/paper_comparison.py"


# measured where the MD jobs run (a cluster node under an executor plugin)
COMPUTE_RULES.add("engine_speed")

#: the report pages `all` writes (engine_speed and validation have their own targets)
REPORTS = [out("report/run_cost.md"), out("report/paper_estimate.md"), out("report/paper_comparison.md")]
