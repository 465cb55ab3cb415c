#!/usr/bin/env bash
# Stop the single-node SLURM cluster started by tools/slurm/up.sh.
#
#   bash tools/slurm/down.sh           # cancel jobs, stop the recorded daemons, unlink /etc/slurm/slurm.conf
#   bash tools/slurm/down.sh --purge   # ... and delete the scratch folder (state, logs)
#
# Only processes whose ids up.sh recorded in $SLURM_SINGLE_DIR/pids are signalled,
# and only while /proc/PID/comm still names the daemon (a recycled pid is left alone).
# A munged that was already running before up.sh is not in that file and keeps running.
set -uo pipefail

STATE=${SLURM_SINGLE_DIR:-/tmp/slurm-single}
PIDS=$STATE/pids
ETC_CONF=/etc/slurm/slurm.conf
purge=0
[ "${1:-}" = --purge ] && purge=1

log() { echo "[slurm-down] $*" >&2; }

# shellcheck source=pids.sh
. "$(cd "$(dirname "$0")" && pwd)/pids.sh"

if [ ! -f "$PIDS" ]; then
    log "no pid file at $PIDS: nothing to stop"
else
    # Cancel what is still queued or running so slurmd's job steps end with it.
    if grep -q '^slurmctld ' "$PIDS" && squeue -h >/dev/null 2>&1; then
        jobs=$(squeue -h -o '%A' 2>/dev/null | tr '\n' ' ')
        if [ -n "${jobs// /}" ]; then
            log "cancelling jobs: $jobs"
            # shellcheck disable=SC2086
            scancel $jobs 2>/dev/null || true
            for _ in $(seq 30); do
                [ -z "$(squeue -h -t RUNNING,COMPLETING,PENDING -o '%A' 2>/dev/null)" ] && break
                sleep 0.5
            done
        fi
    fi

    # Reverse start order: slurmd, slurmctld, munged.
    tac "$PIDS" | while read -r name pid; do
        if pid_alive "$pid" "$name"; then
            kill -TERM "$pid" 2>/dev/null
            for _ in $(seq 50); do pid_alive "$pid" "$name" || break; sleep 0.2; done
            if pid_alive "$pid" "$name"; then
                log "$name ($pid) ignored SIGTERM for 10 s: SIGKILL"
                kill -KILL "$pid" 2>/dev/null
            fi
            log "stopped $name ($pid)"
        else
            log "$name ($pid) not running"
        fi
    done
    rm -f "$PIDS"
fi

if [ -f "$STATE/etc-link-ours" ] && [ -L "$ETC_CONF" ] && [ "$(readlink "$ETC_CONF")" = "$STATE/slurm.conf" ]; then
    rm -f "$ETC_CONF"
    rm -f "$STATE/etc-link-ours"
fi

if [ "$purge" = 1 ] && [ -d "$STATE" ]; then
    rm -rf "$STATE"
    log "removed $STATE"
fi
exit 0
