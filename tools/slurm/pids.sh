# Sourced by up.sh and down.sh: what counts as "our daemon is still running".

pid_alive() {  # pid_alive PID NAME: true when PID runs a program called NAME and is no zombie
    local pid=$1 name=$2 state
    [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null || return 1
    [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$name" ] || return 1
    # A killed daemon stays a zombie until init reaps it: kill -0 still succeeds then.
    state=$(sed -e 's/^.*) //' "/proc/$pid/stat" 2>/dev/null | cut -d' ' -f1)
    [ -n "$state" ] && [ "$state" != Z ] && [ "$state" != X ]
}
