#!/usr/bin/env bash
# Streaming export at scale (docs/PERFORMANCE.md, "Streaming: 10 to 1000 objects"): peak RSS and
# time per object of `graspforge --headless --jobs 2` on the first 10, 100 and 1000 (or the
# given counts) of a synthetic input set (bench/stream_inputs.py: primitives and CGAL scans at
# three scales), small settings so that 1000 objects take minutes. Prints one row per count.
#
#   bench/stream_bench.sh [--graspforge build/app/graspforge] [--work /tmp/gf-stream]
#                         [--jobs 2] [--reps 1] [COUNT...]
#
# Peak RSS is the exporter process's own (report.json's peak_rss_mb, getrusage); the isolated
# mesh loader it starts per object is a separate, short-lived process. CPU time (user + system,
# /usr/bin/time) per object is the figure to compare on a loaded machine; wall time is also given.
# Warnings and errors of the runs (the scans are not closed) are discarded.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
gf=$here/../build/app/graspforge
work=/tmp/gf-stream
jobs=2
reps=1
counts=()
while [ $# -gt 0 ]; do
    case $1 in
    --graspforge) gf=$2; shift ;;
    --work) work=$2; shift ;;
    --jobs) jobs=$2; shift ;;
    --reps) reps=$2; shift ;;
    -h | --help) sed -n 2,12p "$0"; exit 0 ;;
    *) counts+=("$1") ;;
    esac
    shift
done
[ ${#counts[@]} -gt 0 ] || counts=(10 100 1000)
max=0
for c in "${counts[@]}"; do [ "$c" -gt "$max" ] && max=$c; done

mkdir -p "$work"
have=$(cat "$work/meshes.count" 2>/dev/null || echo 0)
if [ "$have" -lt "$max" ]; then
    rm -rf "$work/cgal" "$work/meshes"
    mkdir -p "$work/cgal"
    tar -xzf /usr/share/doc/libcgal-dev/data.tar.gz -C "$work/cgal" \
        data/meshes/ChineseDragon-10kv.off data/meshes/bull.off data/meshes/cow.off \
        data/meshes/elephant.off
    python3 "$here/stream_inputs.py" "$work/meshes" "$max" \
        $(printf -- '--scan %s ' "$work"/cgal/data/meshes/*.off)
    echo "$max" >"$work/meshes.count"
fi
# The settings: 200 samples, at most 100 candidates, 4 views of 160x120, PNG depth only.
cat >"$work/job.json" <<'JSON'
{"sampling": {"count": 200}, "selection": {"max_candidates": 100},
 "render": {"views": 4}, "camera": {"width": 160, "height": 120, "fx": 150, "fy": 150}}
JSON

printf '%8s %10s %12s %12s %14s %12s\n' objects wall_s s_per_object cpu_s_per_obj peak_rss_mb \
    dataset_mb
for c in "${counts[@]}"; do
    # (sed, not head: head would end the pipe early and fail it under pipefail)
    ls "$work/meshes" | sort | sed -n "1,${c}s|^|$work/meshes/|p" >"$work/list-$c.txt"
    for ((r = 0; r < reps; r++)); do
        out=$work/out-$c
        rm -rf "$out"
        # Exit status 1 (some objects failed) still measures the run.
        /usr/bin/time -f "%U %S" -o "$work/cpu-$c" "$gf" --headless --config "$work/job.json" \
            --input "$work/list-$c.txt" --output "$out" --jobs "$jobs" --quiet 2>/dev/null || true
        python3 - "$out" "$c" "$work/cpu-$c" <<'PY'
import json, os, sys
out, n = sys.argv[1], int(sys.argv[2])
r = json.load(open(os.path.join(out, "report.json")))
cpu = sum(float(x) for x in open(sys.argv[3]).read().split()[-2:])
size = sum(os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(out) for f in fs)
print("%8d %10.2f %12.4f %12.4f %14.1f %12.1f" % (n, r["wall_seconds"], r["wall_seconds"] / n,
                                                 cpu / n, r["peak_rss_mb"], size / 1e6))
PY
    done
done
