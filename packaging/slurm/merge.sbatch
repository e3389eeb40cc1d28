#!/usr/bin/env bash
#SBATCH --job-name=graspforge-merge
#SBATCH --no-requeue
#
# Combines the shards of a sharded GraspForge export into OUT/dataset (docs/CLUSTER.md).
# Submitted by packaging/slurm/submit.sh with --dependency=afterok:<shard array>; by hand:
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID --output=OUT/logs/merge.log \
#          packaging/slurm/merge.sbatch OUT N
#
# The shard folders are listed explicitly, OUT/shards/0 ... OUT/shards/N-1 in numeric order, so a
# missing shard is named by `graspforge merge` instead of silently left out, and leftovers of an
# earlier run with more shards are not picked up. GRASPFORGE names the binary (default:
# graspforge on PATH).
set -euo pipefail

if [ $# -ne 2 ] || ! [[ "$2" =~ ^[0-9]+$ ]] || [ "$2" -lt 1 ]; then
    echo "usage: sbatch $0 OUT N   (N = number of shards)" >&2
    exit 2
fi
OUT=$1
N=$2
GRASPFORGE=${GRASPFORGE:-graspforge}

shards=()
for ((k = 0; k < N; k++)); do shards+=("$OUT/shards/$k"); done

echo "=== graspforge merge of $N shards: job ${SLURM_JOB_ID:-?} on $(hostname)," \
    "$(date -u +%Y-%m-%dT%H:%M:%SZ)" >&2
set +e
"$GRASPFORGE" merge "$OUT/dataset" "${shards[@]}"
rc=$?
set -e
if [ $rc -eq 0 ]; then
    echo "=== graspforge merge: done -> $OUT/dataset" >&2
else
    echo "=== graspforge merge: exited with status $rc (see above)" >&2
fi
exit $rc
