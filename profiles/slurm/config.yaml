# Snakemake profile: run the workflow on a SLURM cluster through
# snakemake-executor-plugin-slurm (pinned in environment-slurm.txt).
#
#   pip install -r environment.txt -r environment-slurm.txt && pip install -e .
#   snakemake --profile profiles/slurm --configfile config/paper.yaml
#
# Run it on the login node, inside the checkout (which must be on the
# filesystem the compute nodes share). Every key is a snakemake command-line
# option; one given on the command line wins over this file. See docs/slurm.md.

executor: slurm
# SLURM jobs queued or running at once.
jobs: 100
# Not a core count here: with a cluster executor `cores` caps every job's
# threads (the MD engine is sequential: 1) and is the width Snakemake assumes
# when it packs grouped jobs. The plugin's job step runs a group's members one
# after another (snakemake-executor-plugin-slurm issue #469), so this must stay
# equal to the threads of the grouped rules: then a group asks for 1 CPU and
# the SUM of its members' runtimes, which is what it uses.
cores: 1
# Shared filesystems show new files late.
latency-wait: 60
rerun-incomplete: true
keep-going: true
printshellcmds: true
show-failed-logs: true
# A job killed by SLURM (TIMEOUT, OUT_OF_MEMORY, NODE_FAIL) is resubmitted once;
# an MD run resumes from its checkpoint (scripts/simulate.py --checkpoint).
retries: 1

# --- cluster-specific: uncomment and fill in for your site -------------------
# slurm-partition-config: profiles/slurm/partitions.yaml
# slurm-jobname-prefix: leidenfrost
# Clusters without an accounting daemon (sacct fails; MinJobAge >= 120 s):
# slurm-status-command: squeue
# slurm-no-account: true

# Every job that names nothing else (minutes, MB). Put the site's partition
# and account here, e.g. slurm_partition: "standard", slurm_account: "myproj".
default-resources:
  runtime: 30
  mem_mb: 2000

# MD rules: one thread each (EDMD is sequential). The rules export
# NUMBA_NUM_THREADS={threads} themselves; the runtime request of an MD run is
# the workflow's own estimate from the config (collisions of the run /
# budget.collisions_per_cpu_second x budget.runtime_safety_factor + 5 min).
set-threads:
  run_eos: 1
  run_cooling: 1
  run_conduction: 1
  run_leidenfrost: 1
  solve_leidenfrost: 1
  solver_convergence: 1

# Groups (in the sized block below): each Leidenfrost run and its hydrodynamic
# solution in one SLURM job (group "leidenfrost", one connected component per
# job); MD scenes whose runs are short at the target config in md_<scene>
# groups of several runs per job, so the cluster gets no seconds-long jobs.

# >>> sized from benchmarks
# Written by hand before the first benchmarked run; regenerate with
#   python tools/slurm/size_from_benchmarks.py --results results \
#       --configfile config/paper.yaml --write profiles/slurm/config.yaml
set-resources:
  solve_leidenfrost:
    runtime: 15
    mem_mb: 2000
  solver_convergence:
    runtime: 30
    mem_mb: 2000
groups:
  run_cooling: md_cooling
  run_eos: md_eos
  run_leidenfrost: leidenfrost
  solve_leidenfrost: leidenfrost
group-components:
  md_cooling: 14
  md_eos: 24
# <<< sized from benchmarks
