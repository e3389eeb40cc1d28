#!/usr/bin/env bash
# A throwaway one-node Slurm cluster on this machine, for tests and for trying the scripts of
# packaging/slurm/ without a real cluster.
#
#   tests/cluster/slurm_local.sh run [OPTIONS] -- COMMAND [ARG...]
#
# As root: installs Debian's slurm-wlm and munge when they are missing, then starts a private
# munged, slurmctld and slurmd (node = this host, 127.0.0.1) whose key, sockets, state, spool and
# logs all live in one scratch folder, waits until the node is idle, runs COMMAND with SLURM_CONF
# pointing at the cluster, cancels the jobs still queued, stops exactly the daemons it started (by
# PID, on any exit: success, failure, timeout, INT or TERM) and removes the scratch folder.
#
# Nothing is shared with a system Slurm or MUNGE: the munged is its own (own key and socket,
# selected through AuthInfo=socket=...), the ports are picked free at start, so several instances
# can run at once and a munged or slurmd already running on the machine is neither used nor
# touched.
#
# Options:
#   --cpus N            CPUs of the node (default 2)
#   --pids-file FILE    write "munged PID", "slurmctld PID", "slurmd PID" (one per line) once the
#                       cluster is up, so a caller can check afterwards that they are gone
#   --log-dir DIR       copy the daemon logs there before the scratch folder is removed
#   --timeout S         stop COMMAND (TERM to its process group, then KILL) after S seconds
#                       (default 600); the harness then exits 124
#   --start-timeout S   how long the daemons may take to come up (default 60)
#
# COMMAND sees SLURM_CONF, GF_SLURM_NODE (the node name) and GF_SLURM_SCRATCH (the scratch
# folder, removed afterwards: write results elsewhere). Inherited SLURM_* variables are removed.
#
# Exit status: COMMAND's; 2 bad usage; 124 COMMAND timed out; 125 the cluster did not come up;
# 130/143 interrupted by INT/TERM. On any non-zero status the daemon logs are printed to stderr.
set -euo pipefail

prog=slurm_local
log() { echo "$prog: $*" >&2; }
die_usage() {
    log "$*"
    log "usage: $0 run [--cpus N] [--pids-file FILE] [--log-dir DIR] [--timeout S]" \
        "[--start-timeout S] -- COMMAND [ARG...]"
    exit 2
}

is_uint() { [[ "$1" =~ ^[0-9]+$ ]]; }

# ---- arguments ----------------------------------------------------------------------------
[ $# -ge 1 ] || die_usage "missing subcommand"
case "$1" in
run) shift ;;
-h | --help)
    sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'
    exit 0
    ;;
*) die_usage "unknown subcommand \"$1\"" ;;
esac

cpus=2
pids_file=""
log_dir=""
cmd_timeout=600
start_timeout=60
while [ $# -gt 0 ]; do
    case "$1" in
    --cpus | --pids-file | --log-dir | --timeout | --start-timeout)
        [ $# -ge 2 ] || die_usage "$1 expects a value"
        case "$1" in
        --cpus) cpus=$2 ;;
        --pids-file) pids_file=$2 ;;
        --log-dir) log_dir=$2 ;;
        --timeout) cmd_timeout=$2 ;;
        --start-timeout) start_timeout=$2 ;;
        esac
        shift 2
        ;;
    --)
        shift
        break
        ;;
    *) die_usage "unknown option \"$1\" (the command goes after --)" ;;
    esac
done
[ $# -ge 1 ] || die_usage "missing COMMAND after --"
is_uint "$cpus" && [ "$cpus" -ge 1 ] || die_usage "--cpus expects a positive integer, got \"$cpus\""
is_uint "$cmd_timeout" && [ "$cmd_timeout" -ge 1 ] ||
    die_usage "--timeout expects a positive number of seconds, got \"$cmd_timeout\""
is_uint "$start_timeout" && [ "$start_timeout" -ge 1 ] ||
    die_usage "--start-timeout expects a positive number of seconds, got \"$start_timeout\""

# ---- packages -----------------------------------------------------------------------------
if [ "$(id -u)" -ne 0 ]; then
    log "must run as root (slurmd runs jobs as their submitter and needs root for that)"
    exit 125
fi
# The daemons live in sbin, which a non-login root shell may not have on PATH.
export PATH="$PATH:/usr/sbin:/sbin"
missing=0
for c in munged mungekey slurmctld slurmd sbatch squeue scontrol scancel sinfo; do
    command -v "$c" >/dev/null 2>&1 || missing=1
done
if [ $missing -eq 1 ]; then
    log "installing Debian's slurm-wlm and munge"
    if ! { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q \
        --no-install-recommends slurm-wlm munge; } >&2; then
        log "apt-get could not install slurm-wlm and munge"
        exit 125
    fi
fi

# ---- state --------------------------------------------------------------------------------
scratch=""
munged_pid=""
ctld_pid=""
slurmd_pid=""
cmd_pid=""
status=0
cleaning=0

# True while PID exists and is not a zombie (a daemon that exited but was not reaped yet counts as
# gone).
alive() {
    local st
    [ -n "$1" ] && [ -r "/proc/$1/stat" ] || return 1
    st=$(cut -d' ' -f3 "/proc/$1/stat" 2>/dev/null) || return 1
    [ -n "$st" ] && [ "$st" != Z ]
}

# Stop one process we started (and reaped by us): TERM, up to 10 s, then KILL.
stop_pid() {
    local pid=$1 name=$2 i
    [ -n "$pid" ] || return 0
    if alive "$pid"; then
        kill -TERM "$pid" 2>/dev/null || true
        for ((i = 0; i < 100; i++)); do
            alive "$pid" || break
            sleep 0.1
        done
        if alive "$pid"; then
            log "$name (pid $pid) ignored TERM for 10 s; killing it"
            kill -KILL "$pid" 2>/dev/null || true
        fi
    fi
    wait "$pid" 2>/dev/null || true
}

print_logs() {
    local f
    [ -n "$scratch" ] && [ -d "$scratch/log" ] || return 0
    for f in slurmctld.log slurmd.log munged.log; do
        [ -s "$scratch/log/$f" ] || continue
        echo "----- $prog: $f (last 150 lines) -----" >&2
        tail -n 150 "$scratch/log/$f" >&2
    done
    echo "----- $prog: end of logs -----" >&2
}

# Cancel every job of this cluster and wait (bounded) for them to leave, so that no job step keeps
# running after slurmd is gone.
cancel_jobs() {
    local ids i
    alive "$ctld_pid" || return 0
    ids=$(squeue -h -o %A 2>/dev/null | sort -u | tr '\n' ' ') || return 0
    [ -n "${ids// /}" ] || return 0
    log "cancelling jobs still in the queue: $ids"
    # shellcheck disable=SC2086 # one argument per job id
    scancel $ids 2>/dev/null || true
    for ((i = 0; i < 150; i++)); do
        [ -z "$(squeue -h -o %A 2>/dev/null)" ] && return 0
        sleep 0.2
    done
    log "jobs still listed 30 s after scancel: $(squeue -h -o '%A %T' 2>/dev/null | tr '\n' ' ')"
}

cleanup() {
    [ "$cleaning" -eq 0 ] || return 0
    cleaning=1
    trap '' INT TERM
    if [ -n "$cmd_pid" ] && alive "$cmd_pid"; then
        kill -TERM -- "-$cmd_pid" 2>/dev/null || true
        local i
        for ((i = 0; i < 50; i++)); do
            alive "$cmd_pid" || break
            sleep 0.1
        done
        kill -KILL -- "-$cmd_pid" 2>/dev/null || true
        wait "$cmd_pid" 2>/dev/null || true
    fi
    cancel_jobs
    stop_pid "$slurmd_pid" slurmd
    stop_pid "$ctld_pid" slurmctld
    stop_pid "$munged_pid" munged
    if [ "$status" -ne 0 ]; then print_logs; fi
    if [ -n "$log_dir" ] && [ -n "$scratch" ] && [ -d "$scratch/log" ]; then
        mkdir -p "$log_dir" && cp -f "$scratch"/log/* "$log_dir"/ 2>/dev/null || true
    fi
    if [ -n "$scratch" ]; then rm -rf -- "$scratch"; fi
}
on_exit() {
    local rc=$?
    # An error in the harness itself (set -e) arrives here with its status.
    if [ "$status" -eq 0 ]; then status=$rc; fi
    cleanup
    exit "$status"
}
on_signal() {
    log "interrupted by SIG$1; stopping"
    if [ "$1" = INT ]; then status=130; else status=143; fi
    exit "$status"
}
trap on_exit EXIT
trap 'on_signal INT' INT
trap 'on_signal TERM' TERM

# Starts "$@" in the background, in its own session and process group, and stores its PID in the
# variable named $1. INT and TERM are held back meanwhile: a signal between the fork and the
# assignment would otherwise leave a process that nobody stops.
spawn() {
    local var=$1 held=""
    shift
    trap 'held=INT' INT
    trap 'held=TERM' TERM
    setsid "$@" &
    printf -v "$var" '%s' "$!"
    trap 'on_signal INT' INT
    trap 'on_signal TERM' TERM
    if [ -n "$held" ]; then on_signal "$held"; fi
}

fail_start() {
    log "$*"
    status=125
    exit 125
}

# Two TCP ports no socket on this machine uses (listening or connected, per /proc/net/tcp*),
# below Linux's ephemeral range so that outgoing connections do not take them in the meantime. A
# port taken between this check and the daemons' bind is handled by a retry.
free_ports() {
    local used=" " f local_addr p found=()
    for f in /proc/net/tcp /proc/net/tcp6; do
        [ -r "$f" ] || continue
        while read -r _ local_addr _; do
            [[ "$local_addr" == *:* ]] || continue
            used+="$((16#${local_addr##*:})) "
        done <"$f"
    done
    while [ ${#found[@]} -lt 2 ]; do
        p=$((20000 + RANDOM % 12000))
        [[ "$used" == *" $p "* ]] && continue
        used+="$p "
        found+=("$p")
    done
    echo "${found[0]} ${found[1]}"
}

# ---- scratch, munge ----------------------------------------------------------------------------
scratch=$(mktemp -d "${TMPDIR:-/tmp}/gf-slurm.XXXXXX")
# munged insists that every directory above its socket is searchable by everyone.
chmod 755 "$scratch"
mkdir -p "$scratch"/{munge,etc,state,spool,log,run}
chmod 755 "$scratch/munge"
sock="$scratch/munge/munge.socket"
if [ ${#sock} -gt 100 ]; then fail_start "scratch path too long for a Unix socket: $sock"; fi
unset "${!SLURM_@}"
node=$(hostname -s 2>/dev/null || true)
[ -n "$node" ] || node=localhost

mungekey --create --keyfile="$scratch/munge/munge.key" >/dev/null 2>&1 ||
    fail_start "mungekey could not create a key in $scratch/munge"
spawn munged_pid munged --foreground --socket="$sock" --key-file="$scratch/munge/munge.key" \
    --pid-file="$scratch/run/munged.pid" --seed-file="$scratch/munge/seed" \
    </dev/null >"$scratch/log/munged.log" 2>&1
t_start=$SECONDS
until [ -S "$sock" ] && munge -n -S "$sock" 2>/dev/null | unmunge -S "$sock" >/dev/null 2>&1; do
    alive "$munged_pid" || fail_start "munged exited during startup"
    [ $((SECONDS - t_start)) -lt "$start_timeout" ] ||
        fail_start "munged did not answer within $start_timeout s"
    sleep 0.1
done

# ---- slurm.conf ------------------------------------------------------------------------------
write_conf() {
    : >"$scratch/etc/plugstack.conf"
    cat >"$scratch/etc/slurm.conf" <<EOF
# One-node test cluster written by tests/cluster/slurm_local.sh
ClusterName=gftest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$1
SlurmdPort=$2
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
# cred_expire also delays the restart of a requeued job (default 120 s).
AuthInfo=socket=$sock,cred_expire=5
StateSaveLocation=$scratch/state
SlurmdSpoolDir=$scratch/spool
SlurmctldPidFile=$scratch/run/slurmctld.pid
SlurmdPidFile=$scratch/run/slurmd.pid
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$scratch/etc/plugstack.conf
MailProg=/bin/true
# Schedule a submitted batch job at once instead of batching submissions for up to 3 s, and look
# at every pending job (a requeued one waiting for its begin time) every 2 s instead of 60 s.
SchedulerParameters=batch_sched_delay=0,sched_interval=2
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
# CPUs only: with memory as a consumable, a job without --mem would take the whole node.
SelectTypeParameters=CR_CPU
# Trust the CPU count below even on a smaller machine (the node is not drained).
SlurmdParameters=config_overrides
ReturnToService=2
InactiveLimit=0
KillWait=5
MinJobAge=300
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
}

export SLURM_CONF="$scratch/etc/slurm.conf"

# Start slurmctld and slurmd and wait for the node to be idle. Returns 1 when a daemon could not
# bind its port (another program took it since it was picked), 0 when the node is idle.
start_slurm() {
    local state
    rm -rf "${scratch:?}"/state/* "${scratch:?}"/spool/*
    spawn ctld_pid slurmctld -D -f "$SLURM_CONF" </dev/null >"$scratch/log/slurmctld.log" 2>&1
    until scontrol ping 2>/dev/null | grep -q UP; do
        if ! alive "$ctld_pid"; then
            wait "$ctld_pid" 2>/dev/null || true
            ctld_pid=""
            grep -qiE "address already in use|unable to bind" "$scratch/log/slurmctld.log" && return 1
            fail_start "slurmctld exited during startup"
        fi
        [ $((SECONDS - t_start)) -lt "$start_timeout" ] ||
            fail_start "slurmctld did not answer within $start_timeout s"
        sleep 0.2
    done
    spawn slurmd_pid slurmd -D -f "$SLURM_CONF" -N "$node" </dev/null >"$scratch/log/slurmd.log" 2>&1
    while :; do
        state=$(sinfo -h -n "$node" -o %t 2>/dev/null || true)
        [ "$state" = idle ] && return 0
        if ! alive "$slurmd_pid"; then
            wait "$slurmd_pid" 2>/dev/null || true
            slurmd_pid=""
            if grep -qiE "address already in use|unable to bind" "$scratch/log/slurmd.log"; then
                stop_pid "$ctld_pid" slurmctld
                ctld_pid=""
                return 1
            fi
            fail_start "slurmd exited during startup"
        fi
        [ $((SECONDS - t_start)) -lt "$start_timeout" ] ||
            fail_start "node $node not idle within $start_timeout s (state: ${state:-unknown})"
        sleep 0.2
    done
}

for attempt in 1 2 3; do
    read -r ctld_port slurmd_port < <(free_ports)
    write_conf "$ctld_port" "$slurmd_port"
    if start_slurm; then break; fi
    log "a port was taken (attempt $attempt); retrying with other ports"
    [ "$attempt" -lt 3 ] || fail_start "slurmctld/slurmd could not bind free ports"
done
log "cluster up in $((SECONDS - t_start)) s: node $node, $cpus CPUs, slurmctld port $ctld_port," \
    "SLURM_CONF=$SLURM_CONF"
if [ -n "$pids_file" ]; then
    printf 'munged %s\nslurmctld %s\nslurmd %s\n' "$munged_pid" "$ctld_pid" "$slurmd_pid" \
        >"$pids_file"
fi

# ---- the command ------------------------------------------------------------------------------
export GF_SLURM_NODE="$node" GF_SLURM_SCRATCH="$scratch"
# In its own session and process group: a timeout or a signal stops the command and everything it
# started, and a terminal's Ctrl-C reaches the harness first (which then stops the command).
spawn cmd_pid "$@"
t_cmd=$SECONDS
while alive "$cmd_pid"; do
    if [ $((SECONDS - t_cmd)) -ge "$cmd_timeout" ]; then
        log "command still running after $cmd_timeout s; stopping it"
        status=124
        exit 124
    fi
    sleep 0.2
done
set +e
wait "$cmd_pid"
status=$?
set -e
cmd_pid=""
if [ "$status" -ne 0 ]; then log "command exited with status $status"; fi
exit "$status"
