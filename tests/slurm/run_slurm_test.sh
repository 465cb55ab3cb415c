#!/usr/bin/env bash
# Real SLURM test of the workflow: bring up a single-node SLURM cluster on this
# machine, run the tiny config through `snakemake --profile profiles/slurm`,
# run the same config locally, check that every output of the SLURM run exists
# and is non-empty and that it matches the local run bit for bit where the
# workflow is deterministic (same seeds), then stop the daemons by their pids.
#
#   bash tests/slurm/run_slurm_test.sh            # as root, on Debian (installs slurm-wlm, munge)
#
# Environment:
#   SLURM_TEST_CONFIG   config file to run (default config/tiny.yaml)
#   SLURM_TEST_LOCAL=0  skip the local reference run and the comparison
#   SLURM_TEST_KEEP=1   keep the scratch folder (printed at the end) even on success
#   SLURM_TEST_WORK     scratch folder (default: a new mktemp -d under /tmp)
#   SLURM_TEST_TARGETS  space-separated targets (default: the workflow's default target, all)
#
# Checks: (1) every output of `snakemake --summary` exists, is non-empty and up to
# date; (2) jobs went through SLURM, small MD points as group jobs, no cheap rule
# (collect/fit/table/plot) was submitted; (3) the jobs used NUMBA_CACHE_DIR and
# numba's thread count follows the job's CPUs; (4) results equal the local run's
# bit for bit where deterministic (benchmarks/compare_results.py).
# Exit status 0 only when the SLURM run succeeded, every output is there and
# non-empty, and (unless SLURM_TEST_LOCAL=0) the comparison found no difference.
set -euo pipefail

REPO=$(cd "$(dirname "$0")/../.." && pwd)
CONFIG=${SLURM_TEST_CONFIG:-config/tiny.yaml}
WORK=${SLURM_TEST_WORK:-$(mktemp -d /tmp/slurm-test.XXXXXX)}
STATE=${SLURM_SINGLE_DIR:-/tmp/slurm-single}
export SLURM_SINGLE_DIR=$STATE
mkdir -p "$WORK"

say() { echo "[slurm-test] $*" >&2; }
now() { date +%s.%N; }
dt() { python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f}')" "$1" "$2"; }

[ "$(id -u)" = 0 ] || { say "must run as root (starts slurmctld/slurmd)"; exit 2; }
[ -f "$REPO/Snakefile" ] || { say "no Snakefile in $REPO"; exit 2; }
[ -f "$REPO/$CONFIG" ] || { say "no config $REPO/$CONFIG"; exit 2; }

started_cluster=0
status=1
cleanup() {
    if [ "$started_cluster" = 1 ]; then
        bash "$REPO/tools/slurm/down.sh" || true
    fi
    if [ "$status" = 0 ] && [ "${SLURM_TEST_KEEP:-0}" != 1 ]; then
        rm -rf "$WORK"
    else
        say "scratch kept: $WORK (cluster logs: $STATE/log)"
    fi
}
trap 'cleanup' EXIT
trap 'exit 130' INT TERM

t0=$(now)
# --- software ---------------------------------------------------------------
python3 -c "import snakemake_executor_plugin_slurm" 2>/dev/null || {
    say "installing $REPO/environment-slurm.txt"
    pip install -q -r "$REPO/environment-slurm.txt"
}

# --- cluster ----------------------------------------------------------------
if [ -f "$STATE/pids" ] && sinfo -h >/dev/null 2>&1; then
    say "using the single-node cluster already up ($STATE); it stays up afterwards"
else
    started_cluster=1
fi
t_up0=$(now)
bash "$REPO/tools/slurm/up.sh"
t_up1=$(now)

# Each run its own numba cache in the scratch folder (the shared filesystem, as on
# a cluster), so the SLURM run's jobs demonstrably compile into and read from it.
# The workflow's own source, not an installed copy elsewhere.
export PYTHONPATH=$REPO/scripts${PYTHONPATH:+:$PYTHONPATH}

common=(--snakefile "$REPO/Snakefile" --configfile "$REPO/$CONFIG")
read -r -a targets <<< "${SLURM_TEST_TARGETS:-}"

# --- local reference run ----------------------------------------------------
t_loc0=$(now); t_loc1=$t_loc0
if [ "${SLURM_TEST_LOCAL:-1}" != 0 ]; then
    say "local reference run: snakemake --cores 2 ($CONFIG) in $WORK/local"
    mkdir -p "$WORK/local"
    if ! NUMBA_CACHE_DIR=$WORK/numba_cache_local snakemake "${common[@]}" --directory "$WORK/local" --cores 2 --nocolor "${targets[@]}" \
            > "$WORK/local.log" 2>&1; then
        tail -n 40 "$WORK/local.log" >&2
        say "FAIL: local run failed (log $WORK/local.log)"
        exit 1
    fi
    t_loc1=$(now)
fi

# --- SLURM run ----------------------------------------------------------------
# The test cluster has no accounting daemon: status from squeue, no account.
# Successful jobs' SLURM logs are kept so the test can see which rules ran where.
say "SLURM run: snakemake --profile profiles/slurm ($CONFIG) in $WORK/slurm"
mkdir -p "$WORK/slurm"
t_sl0=$(now)
if ! NUMBA_CACHE_DIR=$WORK/numba_cache_slurm snakemake "${common[@]}" --directory "$WORK/slurm" --profile "$REPO/profiles/slurm" \
        --slurm-status-command squeue --slurm-no-account \
        --slurm-init-seconds-before-status-checks 5 --slurm-keep-successful-logs \
        --nocolor "${targets[@]}" > "$WORK/slurm.log" 2>&1; then
    tail -n 60 "$WORK/slurm.log" >&2
    for f in $(find "$WORK/slurm/.snakemake/slurm_logs" -name '*.log' 2>/dev/null | head -n 3); do
        echo "== $f" >&2; tail -n 30 "$f" >&2
    done
    say "FAIL: SLURM run failed (log $WORK/slurm.log)"
    exit 1
fi
t_sl1=$(now)

# --- checks -------------------------------------------------------------------
fail=0
# 1. Every output the workflow knows of is present and non-empty, and nothing is left to do.
snakemake "${common[@]}" --directory "$WORK/slurm" --summary --nocolor "${targets[@]}" 2>/dev/null > "$WORK/summary.tsv"
python3 - "$WORK/slurm" "$WORK/summary.tsv" <<'EOF' || fail=1
import csv, os, sys
root, summary = sys.argv[1], sys.argv[2]
rows = list(csv.DictReader(open(summary), delimiter="\t"))
bad = []
for r in rows:
    path = os.path.join(root, r["output_file"])
    if not os.path.isfile(path):
        bad.append(f"missing: {r['output_file']}")
    elif os.path.getsize(path) == 0:
        bad.append(f"empty: {r['output_file']}")
    elif r.get("status", "ok") != "ok" or r.get("plan", "no update") != "no update":
        bad.append(f"not up to date: {r['output_file']} (status {r.get('status')}, plan {r.get('plan')})")
for b in bad:
    print("[slurm-test]   " + b, file=sys.stderr)
print(f"[slurm-test] outputs: {len(rows)} listed by --summary, {len(rows) - len(bad)} present, non-empty, up to date", file=sys.stderr)
sys.exit(1 if bad or not rows else 0)
EOF

# 2. The work really went through SLURM, and the cheap rules did not.
python3 - "$WORK/slurm" "$WORK/slurm.log" <<'EOF' || fail=1
import os, re, sys
root, log = sys.argv[1], sys.argv[2]
logdir = os.path.join(root, ".snakemake", "slurm_logs")
submitted = set(os.listdir(logdir)) if os.path.isdir(logdir) else set()
text = open(log).read()
n_jobs = len(re.findall(r"has been submitted with SLURM jobid", text))
print(f"[slurm-test] SLURM jobs submitted: {n_jobs}; log folders: {sorted(submitted)}", file=sys.stderr)
ok = n_jobs > 0
# Only MD runs and the hydrodynamic solver (one case, or a Leidenfrost sweep's solutions) belong on compute nodes; collect,
# fit, table and plot rules are localrules and run on the submit host.
remote = re.compile(r"^(rule_(run_[a-z_]+|solve_leidenfrost|solver_convergence|leidenfrost_sweep)|group_.*)$")
for name in sorted(submitted):
    if not remote.match(name):
        print(f"[slurm-test]   a cheap rule went to SLURM instead of running locally: {name}", file=sys.stderr)
        ok = False
if not any(name.startswith("group_") for name in submitted):
    print("[slurm-test]   no group job was submitted (small MD points should be grouped)", file=sys.stderr)
    ok = False
sys.exit(0 if ok else 1)
EOF

# 3. Numba on the compute node: the jobs wrote their kernels into NUMBA_CACHE_DIR,
#    and numba's thread count follows the job's CPUs (the rules also export
#    NUMBA_NUM_THREADS={threads}; here the default itself is checked under srun).
n_cache=$(find "$WORK/numba_cache_slurm" -name '*.nbi' 2>/dev/null | wc -l)
say "numba cache of the SLURM run: $n_cache index files in $WORK/numba_cache_slurm"
[ "$n_cache" -gt 0 ] || { say "  the SLURM jobs did not use NUMBA_CACHE_DIR"; fail=1; }
for c in 1 2; do
    got=$(env -u NUMBA_NUM_THREADS srun -n1 --cpus-per-task=$c --cpu-bind=q --mem=500 \
          python3 -c "import numba; print(numba.config.NUMBA_NUM_THREADS)" 2>&1 | tail -n1)
    say "numba threads in a job step with --cpus-per-task=$c: $got"
    [ "$got" = "$c" ] || fail=1
done

# 4. Same seeds, same outputs as the local run.
if [ "${SLURM_TEST_LOCAL:-1}" != 0 ]; then
    results_dir=$(python3 -c "import yaml,sys; print(yaml.safe_load(open(sys.argv[1])).get('results', 'results'))" "$REPO/$CONFIG")
    python3 "$REPO/benchmarks/compare_results.py" --quiet "$WORK/local/$results_dir" "$WORK/slurm/$results_dir" >&2 || fail=1
fi

t_end=$(now)
say "times: bring-up $(dt "$t_up0" "$t_up1") s, local run $(dt "$t_loc0" "$t_loc1") s, SLURM run $(dt "$t_sl0" "$t_sl1") s, total $(dt "$t0" "$t_end") s"
if [ "$fail" = 0 ]; then
    say "PASS"
    status=0
else
    say "FAIL (logs in $WORK)"
    status=1
fi
exit "$status"
