#!/usr/bin/env bash
# Wait until Slurm jobs (array jobs included, task by task) have ended, for a bounded time.
#
#   packaging/slurm/wait.sh [--timeout S] [--interval S] JOBID [JOBID...]
#
# Polls `squeue --states=all`, which works without Slurm accounting (it sees a finished job for
# MinJobAge seconds, 300 by default); a job the controller has already forgotten is looked up
# with `sacct` when accounting exists. A job pending on a dependency that can never be satisfied
# (an array task it depends on failed) counts as ended: it will never run.
#
# Prints one line per job or array task on stdout, "JOBID STATE REASON", when they have all ended
# (or at the timeout). Exit status: 0 every job COMPLETED; 1 some job ended otherwise (FAILED,
# CANCELLED, TIMEOUT, never runnable, unknown); 2 bad usage; 124 still running after the timeout.
set -euo pipefail

usage() {
    echo "wait: $*" >&2
    echo "usage: $0 [--timeout SECONDS] [--interval SECONDS] JOBID [JOBID...]" >&2
    exit 2
}

timeout=3600
interval=1
ids=()
while [ $# -gt 0 ]; do
    case "$1" in
    --timeout | --interval)
        [ $# -ge 2 ] || usage "$1 expects a value"
        [[ "$2" =~ ^[0-9]+([.][0-9]+)?$ ]] || usage "$1 expects a number of seconds, got \"$2\""
        if [ "$1" = --timeout ]; then timeout=$2; else interval=$2; fi
        shift 2
        ;;
    -*) usage "unknown option \"$1\"" ;;
    *)
        [[ "$1" =~ ^[0-9]+(_[0-9]+)?$ ]] || usage "not a job id: \"$1\""
        ids+=("$1")
        shift
        ;;
    esac
done
[ ${#ids[@]} -gt 0 ] || usage "no job id given"
command -v squeue >/dev/null 2>&1 || {
    echo "wait: squeue not found (run where the Slurm client commands are installed)" >&2
    exit 2
}

# States in which a job may still run (squeue's long names).
is_active() {
    case "$1" in
    PENDING | RUNNING | CONFIGURING | COMPLETING | SUSPENDED | REQUEUED | REQUEUE_FED | \
        REQUEUE_HOLD | RESIZING | SIGNALING | STAGE_OUT | STOPPED | RESV_DEL_HOLD) return 0 ;;
    *) return 1 ;;
    esac
}

# Fills `lines` with "JOBID STATE REASON" for every job and array task of the given ids and sets
# `active` to how many of them may still run.
snapshot() {
    local id out jid st reason
    lines=()
    active=0
    for id in "${ids[@]}"; do
        if out=$(squeue -h -r -j "$id" --states=all -o '%i %T %r' 2>/dev/null) && [ -n "$out" ]; then
            while read -r jid st reason; do
                [ -n "$jid" ] || continue
                if [ "$st" = PENDING ] && [ "$reason" = DependencyNeverSatisfied ]; then
                    st=NEVER_RUNNABLE
                elif is_active "$st"; then
                    active=$((active + 1))
                fi
                lines+=("$jid $st ${reason:-None}")
            done <<<"$out"
        elif command -v sacct >/dev/null 2>&1 &&
            out=$(sacct -n -X -P -j "$id" -o JobID,State 2>/dev/null) && [ -n "$out" ]; then
            while IFS='|' read -r jid st; do
                [ -n "$jid" ] || continue
                st=${st%% *} # "CANCELLED by 0" -> CANCELLED
                if is_active "$st"; then active=$((active + 1)); fi
                lines+=("$jid $st accounting")
            done <<<"$out"
        else
            lines+=("$id UNKNOWN not_in_squeue_and_no_accounting")
        fi
    done
}

start=$(date +%s)
while :; do
    snapshot
    [ "$active" -eq 0 ] && break
    if [ $(($(date +%s) - start)) -ge "${timeout%.*}" ]; then
        printf '%s\n' "${lines[@]}"
        echo "wait: $active job(s) still pending or running after ${timeout} s" >&2
        exit 124
    fi
    sleep "$interval"
done

printf '%s\n' "${lines[@]}"
bad=0
for l in "${lines[@]}"; do
    read -r _ st _ <<<"$l"
    [ "$st" = COMPLETED ] || bad=$((bad + 1))
done
if [ $bad -gt 0 ]; then
    echo "wait: $bad of ${#lines[@]} job(s) did not complete" >&2
    exit 1
fi
exit 0
