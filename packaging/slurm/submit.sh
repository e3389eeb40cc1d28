#!/usr/bin/env bash
# Submit a sharded GraspForge export to Slurm: one job array (a task per shard) and a merge job
# that runs once every shard succeeded (docs/CLUSTER.md).
#
#   packaging/slurm/submit.sh --config job.json --input meshes/ --output out/ --shards N
#       [--partition P] [--cpus C] [--time T] [--merge-time T] [--only K,K-K...]
#       [--sbatch-arg ARG]... [--wait [--timeout S]] [--dry-run]
#
#   --input         a mesh file, folder or list file; repeat for several (the same for every shard)
#   --cpus          CPUs per shard task, passed on as graspforge --jobs (default 2)
#   --time          time limit of each shard task and, unless --merge-time, of the merge
#   --only          submit only these shard tasks (Slurm array syntax, e.g. 1,4-6) to redo failed
#                   shards; the merge still combines all N
#   --sbatch-arg    one extra sbatch option for both jobs (e.g. --sbatch-arg=--account=proj)
#   --wait          wait for the merge, print every task's final state, exit non-zero if any
#                   failed; --timeout bounds the wait (default 86400 s)
#   --dry-run       print the two sbatch commands instead of submitting
#
# Layout: OUT/shards/K (shard K), OUT/logs/shard-K.log and OUT/logs/merge.log (Slurm output),
# OUT/dataset (the merged dataset). GRASPFORGE names the binary (default: graspforge on PATH); it
# is resolved here and must be reachable at the same path on the compute nodes.
#
# Prints ARRAY_JOB_ID=<id> and MERGE_JOB_ID=<id> on stdout. Exit status: 0 submitted (with
# --wait: and merged); 1 with --wait, some job did not complete; 2 bad arguments; 3 sbatch
# refused a job (nothing is left queued); 124 with --wait, still running at the timeout.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
prog=submit
err() { echo "$prog: $*" >&2; }
bad() {
    err "$*"
    echo "usage: $0 --config FILE --input PATH [--input PATH...] --output DIR --shards N" \
        "[--partition P] [--cpus C] [--time T] [--merge-time T] [--only SPEC]" \
        "[--sbatch-arg ARG]... [--wait [--timeout S]] [--dry-run]" >&2
    exit 2
}

config=""
inputs=()
output=""
shards=""
partition=""
cpus=2
time_limit=""
merge_time=""
only=""
extra=()
wait_for=0
timeout=86400
dry_run=0
while [ $# -gt 0 ]; do
    opt=$1
    val=""
    has_val=0
    case "$opt" in
    --*=*)
        val=${opt#*=}
        opt=${opt%%=*}
        has_val=1
        ;;
    esac
    case "$opt" in
    --config | --input | --output | --shards | --partition | --cpus | --time | --merge-time | \
        --only | --sbatch-arg | --timeout)
        if [ $has_val -eq 0 ]; then
            [ $# -ge 2 ] || bad "$opt expects a value"
            val=$2
            shift
        fi
        [ -n "$val" ] || bad "$opt expects a non-empty value"
        case "$opt" in
        --config) config=$val ;;
        --input) inputs+=("$val") ;;
        --output) output=$val ;;
        --shards) shards=$val ;;
        --partition) partition=$val ;;
        --cpus) cpus=$val ;;
        --time) time_limit=$val ;;
        --merge-time) merge_time=$val ;;
        --only) only=$val ;;
        --sbatch-arg) extra+=("$val") ;;
        --timeout) timeout=$val ;;
        esac
        ;;
    --wait) wait_for=1 ;;
    --dry-run) dry_run=1 ;;
    -h | --help)
        sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'
        exit 0
        ;;
    *) bad "unknown argument \"$1\"" ;;
    esac
    shift
done

[ -n "$config" ] || bad "missing --config FILE"
[ ${#inputs[@]} -gt 0 ] || bad "missing --input PATH"
[ -n "$output" ] || bad "missing --output DIR"
[ -n "$shards" ] || bad "missing --shards N"
[[ "$shards" =~ ^[0-9]+$ ]] && [ "$shards" -ge 1 ] ||
    bad "--shards expects a positive integer, got \"$shards\""
[[ "$cpus" =~ ^[0-9]+$ ]] && [ "$cpus" -ge 1 ] ||
    bad "--cpus expects a positive integer, got \"$cpus\""
[[ "$timeout" =~ ^[0-9]+$ ]] && [ "$timeout" -ge 1 ] ||
    bad "--timeout expects a positive number of seconds, got \"$timeout\""
[ -f "$config" ] && [ -r "$config" ] || bad "--config $config: no such readable file"
for i in "${inputs[@]}"; do
    [ -e "$i" ] || bad "--input $i: no such file or folder"
done

# Array spec of the tasks to submit: all shards, or the ones named by --only (each < N).
array="0-$((shards - 1))"
if [ -n "$only" ]; then
    [[ "$only" =~ ^[0-9]+(-[0-9]+)?(,[0-9]+(-[0-9]+)?)*$ ]] ||
        bad "--only expects shard numbers and ranges like 1,4-6, got \"$only\""
    IFS=, read -r -a parts <<<"$only"
    for p in "${parts[@]}"; do
        lo=${p%-*}
        hi=${p#*-}
        [ "$((10#$lo))" -le "$((10#$hi))" ] || bad "--only: range $p runs backwards"
        [ "$((10#$hi))" -lt "$shards" ] || bad "--only: shard $hi does not exist with --shards $shards (0..$((shards - 1)))"
    done
    array=$only
fi

# The binary, resolved now so that every task runs the same one.
gf=${GRASPFORGE:-graspforge}
if [[ "$gf" == */* ]]; then
    [ -x "$gf" ] && [ -f "$gf" ] || bad "GRASPFORGE=$gf is not an executable file"
    gf=$(cd "$(dirname "$gf")" && pwd)/$(basename "$gf")
else
    resolved=$(command -v "$gf" 2>/dev/null) ||
        bad "$gf not found on PATH; set GRASPFORGE=/path/to/graspforge (the same path must work on the compute nodes)"
    gf=$resolved
fi

# Absolute paths: the jobs may start in another directory.
abspath() { realpath -m -- "$1"; }
config=$(abspath "$config")
for k in "${!inputs[@]}"; do inputs[k]=$(abspath "${inputs[k]}"); done
output=$(abspath "$output")

if [ -d "$output/shards" ]; then
    for d in "$output"/shards/*; do
        b=$(basename "$d")
        if [[ "$b" =~ ^[0-9]+$ ]] && [ "$((10#$b))" -ge "$shards" ]; then
            bad "$output/shards/$b exists but --shards is $shards: this output holds a run with" \
                "more shards (shard membership depends on N); use a new --output or remove it"
        fi
    done
fi

common=()
[ -n "$partition" ] && common+=("--partition=$partition")
common+=("${extra[@]}")
shard_cmd=(sbatch --parsable --export=ALL --job-name=graspforge-shard "--array=$array"
    "--cpus-per-task=$cpus" "--output=$output/logs/shard-%a.log")
[ -n "$time_limit" ] && shard_cmd+=("--time=$time_limit")
shard_cmd+=("${common[@]}" "$here/shard.sbatch" "$config" "$output" "$shards" "${inputs[@]}")
merge_cmd=(sbatch --parsable --export=ALL --job-name=graspforge-merge --cpus-per-task=1
    --kill-on-invalid-dep=yes "--output=$output/logs/merge.log")
[ -n "${merge_time:-$time_limit}" ] && merge_cmd+=("--time=${merge_time:-$time_limit}")
merge_cmd+=("${common[@]}")
merge_tail=("$here/merge.sbatch" "$output" "$shards")

if [ $dry_run -eq 1 ]; then
    echo "GRASPFORGE=$(printf %q "$gf")"
    printf '%q ' "${shard_cmd[@]}"
    echo
    printf '%q ' "${merge_cmd[@]}" "--dependency=afterok:<ARRAY_JOB_ID>" "${merge_tail[@]}"
    echo
    exit 0
fi

command -v sbatch >/dev/null 2>&1 ||
    { err "sbatch not found: run this on a Slurm submit host (or put Slurm's bin on PATH)"; exit 3; }
mkdir -p "$output/shards" "$output/logs" || { err "cannot create $output"; exit 2; }

errf=$(mktemp)
trap 'rm -f "$errf"' EXIT
# sbatch --parsable prints "jobid" or "jobid;cluster".
submit() {
    local out
    if ! out=$(GRASPFORGE=$gf "$@" 2>"$errf"); then
        err "sbatch refused the ${job_kind} job:"
        sed 's/^/  /' "$errf" >&2
        return 1
    fi
    out=${out%%;*}
    if ! [[ "$out" =~ ^[0-9]+$ ]]; then
        err "unexpected answer from sbatch for the ${job_kind} job: \"$out\""
        return 1
    fi
    echo "$out"
}
job_kind=shard
array_id=$(submit "${shard_cmd[@]}") || exit 3
job_kind=merge
if ! merge_id=$(submit "${merge_cmd[@]}" "--dependency=afterok:$array_id" "${merge_tail[@]}"); then
    scancel "$array_id" 2>/dev/null || true
    err "cancelled the shard array $array_id: nothing is left queued"
    exit 3
fi

echo "ARRAY_JOB_ID=$array_id"
echo "MERGE_JOB_ID=$merge_id"
err "shards: array job $array_id (tasks $array of 0-$((shards - 1)), $cpus CPUs each)," \
    "logs $output/logs/shard-K.log"
err "merge:  job $merge_id after every shard succeeded -> $output/dataset" \
    "(log $output/logs/merge.log)"
err "follow: squeue -j $array_id,$merge_id   or   $here/wait.sh $array_id $merge_id"

[ $wait_for -eq 1 ] || exit 0

set +e
states=$("$here/wait.sh" --timeout "$timeout" "$array_id" "$merge_id")
rc=$?
set -e
printf '%s\n' "$states" | sed 's/^/  /' >&2
if [ $rc -eq 0 ]; then
    err "done: merged dataset in $output/dataset"
    exit 0
fi
if [ $rc -eq 124 ]; then
    err "still running after $timeout s; the jobs stay queued (follow them with wait.sh)"
    exit 124
fi
while read -r jid st _; do
    [ -n "$jid" ] && [ "$st" != COMPLETED ] || continue
    if [[ "$jid" == "${array_id}_"* ]]; then
        k=${jid#"${array_id}_"}
        err "shard $k: $st, see $output/logs/shard-$k.log"
    elif [ "$jid" = "$merge_id" ]; then
        case "$st" in
        CANCELLED | NEVER_RUNNABLE)
            scancel "$merge_id" 2>/dev/null || true
            err "merge: not run because a shard failed"
            ;;
        *) err "merge: $st, see $output/logs/merge.log" ;;
        esac
    else
        err "job $jid: $st"
    fi
done <<<"$states"
err "rerun the failed shards with the same command plus --only K,...; finished objects are" \
    "reused (--resume), then the merge runs again"
exit 1
