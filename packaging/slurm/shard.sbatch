#!/usr/bin/env bash
#SBATCH --job-name=graspforge-shard
#SBATCH --requeue
#SBATCH --open-mode=append
#
# One array task = one shard of a GraspForge export (docs/CLUSTER.md). Normally submitted by
# packaging/slurm/submit.sh; by hand:
#
#   sbatch --array=0-$((N - 1)) --cpus-per-task=C --output=OUT/logs/shard-%a.log \
#          packaging/slurm/shard.sbatch CONFIG OUT N INPUT [INPUT...]
#
# Task K exports the objects whose index in the sorted input list is K mod N into OUT/shards/K.
# --resume is always passed: a requeued task (preemption, node failure, `scontrol requeue`) or a
# resubmission skips the objects it already finished, and the log is appended to, not replaced.
# --jobs follows the CPUs Slurm gave the task. GRASPFORGE names the binary (default: graspforge
# on PATH); it must be reachable at that path on the compute nodes.
#
# Exit status: 0 when the shard is complete, including when some objects failed (graspforge's
# status 1: they are recorded in the shard and `graspforge merge` reports them, so the merge must
# still run); graspforge's status otherwise (2 bad config or output, 130 interrupted).
set -euo pipefail

if [ $# -lt 4 ]; then
    echo "usage: sbatch --array=0-<N-1> $0 CONFIG OUT N INPUT [INPUT...]" >&2
    exit 2
fi
CONFIG=$1
OUT=$2
N=$3
shift 3
INPUT=("$@")

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
    echo "graspforge shard: SLURM_ARRAY_TASK_ID is not set; submit with sbatch --array=0-$((N - 1))" >&2
    exit 2
fi
K=$SLURM_ARRAY_TASK_ID
if ! [[ "$N" =~ ^[0-9]+$ ]] || [ "$N" -lt 1 ] || [ "$K" -ge "$N" ]; then
    echo "graspforge shard: array task $K does not fit $N shards (use --array=0-$((N - 1)))" >&2
    exit 2
fi

GRASPFORGE=${GRASPFORGE:-graspforge}
JOBS=${SLURM_CPUS_PER_TASK:-${SLURM_CPUS_ON_NODE:-1}}

echo "=== graspforge shard $K/$N: job ${SLURM_ARRAY_JOB_ID:-?}_$K on $(hostname)," \
    "restart ${SLURM_RESTART_COUNT:-0}, $JOBS CPUs, $(date -u +%Y-%m-%dT%H:%M:%SZ)" >&2

set +e
"$GRASPFORGE" --headless --config "$CONFIG" --input "${INPUT[@]}" \
    --output "$OUT/shards/$K" --shard "$K/$N" --resume --jobs "$JOBS"
rc=$?
set -e

case $rc in
0) echo "=== graspforge shard $K/$N: done" >&2 ;;
1)
    echo "=== graspforge shard $K/$N: done; some objects failed (named above)." \
        "The merge lists them; fix the inputs and rerun the shard to redo only those." >&2
    rc=0
    ;;
*) echo "=== graspforge shard $K/$N: graspforge exited with status $rc" >&2 ;;
esac
exit $rc
