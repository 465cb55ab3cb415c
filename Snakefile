# Regenerates the paper "Thermal conductivity at the high-density limit and the
# levitating granular cluster": MD sweeps -> datasets -> kappa fits -> hydrodynamic
# solutions -> Figs. 1-7, the error-against-run-time study, tables and report.
#
#   snakemake --cores 2                              # everything, default (reduced) sizes
#   snakemake --cores 2 fig4                         # one figure and only what it needs
#   snakemake --cores 2 --configfile config/paper.yaml   # the paper's sizes
#   snakemake --cores 2 validation                   # the validation report (docs/validation.md)
#   snakemake --cores 2 engine_speed                 # the engine's rates on this machine
#   snakemake --report results/report.html           # figures, captions, tables
#
# See docs/workflow.md.
import os

# A --configfile given on the command line replaces the default instead of being
# merged into it (merging would keep default sweep entries a smaller config omits).
if not workflow.config_settings.configfiles:
    configfile: os.path.join(workflow.basedir, "config", "config.yaml")


include: "workflow/rules/common.smk"
# the MD runs and datasets, the tables and the figures: one generated rule per table entry
include: "workflow/rules/md.smk"
include: "workflow/rules/ecmc.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/figures.smk"
# the steps of their own: kappa fits, hydrodynamic solutions, error against time, validation
include: "workflow/rules/conduction.smk"
include: "workflow/rules/leidenfrost.smk"
include: "workflow/rules/error_vs_time.smk"
include: "workflow/rules/validation.smk"
# what the run cost, the paper config's estimate and the engine's rates (results/report/)
include: "workflow/rules/report.smk"


report: "workflow/report/workflow.rst"


rule all:
    default_target: True
    input:
        FIGURES,
        DATASETS,
        TABLES,
        FITS,
        REPORTS,


# not part of `all`: its extra runs (the paper's N = 40000 among them) are outside the default budget
rule validation:
    input:
        rules.validation_report.output,


# Cheap steps run where Snakemake runs, never as cluster jobs (docs/slurm.md): every rule but the
# compute jobs (COMPUTE_RULES, common.smk), so a new table or figure is local without a list to edit.
_unknown = COMPUTE_RULES - {r.name for r in workflow.rules}
if _unknown:
    raise WorkflowError(f"COMPUTE_RULES names rules that do not exist: {sorted(_unknown)}")
workflow.localrules(*(r.name for r in workflow.rules if r.name not in COMPUTE_RULES))
