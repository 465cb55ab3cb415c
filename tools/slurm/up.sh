#!/usr/bin/env bash
# Bring up a single-node SLURM cluster on this Debian machine, without systemd:
# munged, slurmctld and slurmd started by hand, state and logs in one scratch folder.
#
#   bash tools/slurm/up.sh          # idempotent: a cluster already up is left as it is
#   bash tools/slurm/down.sh        # stops exactly the daemons this script started
#
# Environment:
#   SLURM_SINGLE_DIR   scratch folder for state, spool, logs, pids (default /tmp/slurm-single)
#   SLURM_SINGLE_WAIT  seconds to wait for the node to become idle (default 90)
#   SLURM_SINGLE_NO_INSTALL=1  fail instead of apt-get installing missing packages
#
# It installs Debian's slurm-wlm and munge when missing, renders slurm.conf.in
# beside this script with the node line from `slurmd -C`, links it to
# /etc/slurm/slurm.conf (jobs' srun finds its configuration only there), starts
# the daemons, waits until `sinfo` shows the node idle, and records the pids of
# the daemons it started in $SLURM_SINGLE_DIR/pids ("name pid" per line).
set -euo pipefail

HERE=$(cd "$(dirname "$0")" && pwd)
STATE=${SLURM_SINGLE_DIR:-/tmp/slurm-single}
WAIT=${SLURM_SINGLE_WAIT:-90}
PIDS=$STATE/pids
ETC_CONF=/etc/slurm/slurm.conf
t_start=$(date +%s.%N)

log() { echo "[slurm-up] $*" >&2; }
die() { log "ERROR: $*"; exit 1; }
elapsed() { python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f}')" "$t_start" "$(date +%s.%N)"; }

[ "$(id -u)" = 0 ] || die "must run as root (it starts slurmctld/slurmd as SlurmUser=root)"

# shellcheck source=pids.sh
. "$(cd "$(dirname "$0")" && pwd)/pids.sh"

node_state() { sinfo -h -N -o '%T' 2>/dev/null | head -n1 | tr -d '*~#' || true; }

# --- already up? ------------------------------------------------------------
if [ -f "$PIDS" ]; then
    all_alive=1
    while read -r name pid; do
        pid_alive "$pid" "$name" || all_alive=0
    done < "$PIDS"
    if [ "$all_alive" = 1 ] && [[ "$(node_state)" =~ ^(idle|mixed|allocated|completing)$ ]]; then
        log "already up (node $(node_state)); pids in $PIDS"
        exit 0
    fi
    log "a previous bring-up is half alive: tearing it down first"
    bash "$HERE/down.sh"
fi

# --- packages ---------------------------------------------------------------
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null \
   || ! command -v sbatch >/dev/null; then
    [ "${SLURM_SINGLE_NO_INSTALL:-0}" = 1 ] && die "slurm-wlm/munge not installed and SLURM_SINGLE_NO_INSTALL=1"
    log "installing Debian packages slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q >/dev/null
    apt-get install -y -q --no-install-recommends slurm-wlm munge >/dev/null
fi

mkdir -p "$STATE"/{ctld,spool,log}
: > "$PIDS"

# --- munge ------------------------------------------------------------------
if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    log "munged already running (not started here, will not be stopped by down.sh)"
else
    [ -s /etc/munge/munge.key ] || { log "creating /etc/munge/munge.key"; mungekey --create --keyfile=/etc/munge/munge.key; }
    chown munge:munge /etc/munge/munge.key && chmod 0400 /etc/munge/munge.key
    install -d -o munge -g munge -m 0755 /run/munge
    install -d -o munge -g munge -m 0700 /var/log/munge /var/lib/munge
    rm -f /run/munge/munged.pid
    runuser -u munge -- /usr/sbin/munged --pid-file=/run/munge/munged.pid
    for _ in $(seq 50); do
        munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break
        sleep 0.2
    done
    munge -n | unmunge >/dev/null || die "munged did not come up (see /var/log/munge/munged.log)"
    echo "munged $(cat /run/munge/munged.pid)" >> "$PIDS"
fi

# --- slurm.conf -------------------------------------------------------------
node_line=$(slurmd -C | head -n1)                # NodeName=... CPUs=... RealMemory=...
[[ "$node_line" == NodeName=* ]] || die "unexpected 'slurmd -C' output: $node_line"
node_name=${node_line%% *}; node_name=${node_name#NodeName=}
sed -e "s|@HOST@|$(hostname -s)|" -e "s|@STATE@|$STATE|g" \
    -e "s|@NODE@|$node_line|" -e "s|@NODENAME@|$node_name|" \
    -e "s|@CTLD_PORT@|${SLURM_SINGLE_CTLD_PORT:-6817}|" -e "s|@SLURMD_PORT@|${SLURM_SINGLE_SLURMD_PORT:-6818}|" \
    "$HERE/slurm.conf.in" > "$STATE/slurm.conf"

mkdir -p /etc/slurm
if [ -L "$ETC_CONF" ] && [ "$(readlink "$ETC_CONF")" = "$STATE/slurm.conf" ]; then
    :   # left by an earlier bring-up of this script
elif [ -e "$ETC_CONF" ] || [ -L "$ETC_CONF" ]; then
    die "$ETC_CONF exists and is not ours: move it away to use this test cluster"
else
    ln -s "$STATE/slurm.conf" "$ETC_CONF"
fi
touch "$STATE/etc-link-ours"

# --- daemons ----------------------------------------------------------------
# Fresh controller state on every bring-up: a test cluster has no jobs to recover.
rm -rf "${STATE:?}/ctld/"* "${STATE:?}/spool/"*
rm -f "$STATE/slurmctld.pid" "$STATE/slurmd.pid"

wait_pidfile() {  # wait_pidfile FILE NAME
    local f=$1 name=$2
    for _ in $(seq 100); do
        if [ -s "$f" ] && pid_alive "$(cat "$f")" "$name"; then return 0; fi
        sleep 0.1
    done
    return 1
}

slurmctld -c -i
wait_pidfile "$STATE/slurmctld.pid" slurmctld || { tail -n 30 "$STATE/log/slurmctld.log" >&2 || true; die "slurmctld did not start"; }
echo "slurmctld $(cat "$STATE/slurmctld.pid")" >> "$PIDS"

slurmd
wait_pidfile "$STATE/slurmd.pid" slurmd || { tail -n 30 "$STATE/log/slurmd.log" >&2 || true; die "slurmd did not start"; }
echo "slurmd $(cat "$STATE/slurmd.pid")" >> "$PIDS"

deadline=$(( $(date +%s) + WAIT ))
state=""
while [ "$(date +%s)" -lt "$deadline" ]; do
    state=$(node_state)
    [ "$state" = idle ] && break
    # ReturnToService=2 should make this unnecessary; kept for a node left DOWN by a crash.
    if [[ "$state" =~ ^(down|drained|draining)$ ]]; then
        scontrol update NodeName="$node_name" State=RESUME 2>/dev/null || true
    fi
    sleep 0.5
done
if [ "$state" != idle ]; then
    tail -n 20 "$STATE/log/slurmctld.log" "$STATE/log/slurmd.log" >&2 || true
    die "node $node_name is '$state', not idle, after ${WAIT}s"
fi

log "up in $(elapsed) s: node $node_name idle ($(sinfo -h -N -o '%c CPUs, %m MB')); pids in $PIDS"
