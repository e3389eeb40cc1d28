#!/usr/bin/env bash
# End to end through the command line (docs/PERFORMANCE.md, "End to end"): the wall time of
# `graspforge --headless --input DIR --output OUT --jobs J` on the three demo shapes and on ten
# CGAL scans fitted to 0.1 m (mesh.fit_size, as bench does), paper settings otherwise, with the
# account of where the wall time went (report.json's "wall": start-up before the export, setup,
# objects, final manifest; teardown = what the process took after that, measured from outside)
# and the ray-casting floor beside it: the summed render + sample + select + evaluate seconds
# over the cores.
#
#   bench/e2e_bench.sh [--graspforge build/app/graspforge] [--work /tmp/gf-e2e] [--jobs 2]
#                      [--reps 5] [--scans DIR]
#
# Medians of the repetitions; the load average before the first run is printed with them (the
# development machine is shared, so compare rows measured minutes apart only).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
gf=$here/../build/app/graspforge
work=/tmp/gf-e2e
jobs=2
reps=5
scans=
while [ $# -gt 0 ]; do
    case $1 in
    --graspforge) gf=$2; shift ;;
    --work) work=$2; shift ;;
    --jobs) jobs=$2; shift ;;
    --reps) reps=$2; shift ;;
    --scans) scans=$2; shift ;;
    -h | --help) sed -n 2,13p "$0"; exit 0 ;;
    *) echo "e2e_bench.sh: unknown argument $1" >&2; exit 2 ;;
    esac
    shift
done
mkdir -p "$work"
if [ -z "$scans" ]; then
    # Ten scans of 5.5k-75k triangles (the YCB objects are ~16k).
    scans=$work/scans
    names="elephant cow homer bull fandisk blade camel ChineseDragon-10kv armadillo bunny00"
    if [ ! -f "$scans/bunny00.off" ]; then
        mkdir -p "$work/cgal" "$scans"
        tar -xzf /usr/share/doc/libcgal-dev/data.tar.gz -C "$work/cgal" \
            $(for n in $names; do echo "data/meshes/$n.off"; done)
        for n in $names; do cp "$work/cgal/data/meshes/$n.off" "$scans/"; done
    fi
fi
echo '{"mesh": {"fit_size": 0.1}}' >"$work/scan.json"
cores=$(nproc)
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg); $cores cores; --jobs $jobs;" \
    "median of $reps"
printf '%-6s %4s | %6s %7s %6s | %7s %6s %7s %6s %8s | %6s %6s %6s | %6s %6s\n' set objs \
    wall s/obj cpu startup setup objects finish teardown write prep load floor wall/fl

run_set() { # name, then the graspforge arguments after --output
    local name=$1
    shift
    local rows=$work/rows-$name.txt
    : >"$rows"
    for ((r = 0; r < reps; r++)); do
        local out=$work/out-$name
        rm -rf "$out"
        local t0 t1
        t0=$(date +%s.%N)
        /usr/bin/time -f "%U %S" -o "$work/cpu.txt" "$gf" --headless --output "$out" \
            --jobs "$jobs" --quiet "$@" 2>/dev/null || true
        t1=$(date +%s.%N)
        python3 - "$out/report.json" "$t0" "$t1" "$cores" "$work/cpu.txt" >>"$rows" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
t0, t1, cores = float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
cpu = sum(float(x) for x in open(sys.argv[5]).read().split()[-2:])
# (A report.json from before the wall account: the stage sums from the objects, no phases.)
w = r.get("wall") or {"export": r["wall_seconds"], "setup": 0.0, "objects": 0.0, "finish": 0.0,
                      "stage_sums": {k: sum(o["seconds"][k] for o in r["objects"])
                                     for k in r["objects"][0]["seconds"]}}
s = w["stage_sums"]
# The process's wall time from outside; start-up counts from the kernel's start of the process,
# which the shell's clock read precedes by the fork/exec only.
wall = t1 - t0
startup = w.get("startup", 0.0)
teardown = max(0.0, wall - startup - w["export"])
floor = (s["render"] + s["sample"] + s["select"] + s["evaluate"]) / cores
print(len(r["objects"]), wall, startup, w["setup"], w["objects"], w["finish"], teardown,
      s["write"], s["prepare"], s["load"], floor, cpu)
PY
    done
    python3 - "$name" "$rows" <<'PY'
import sys, statistics as st
rows = [list(map(float, l.split())) for l in open(sys.argv[2]) if l.strip()]
m = [st.median(c) for c in zip(*rows)]
n = int(m[0])
print("%-6s %4d | %6.3f %7.4f %6.3f | %7.3f %6.3f %7.3f %6.3f %8.3f | %6.3f %6.3f %6.3f | %6.3f"
      " %6.1f" % (sys.argv[1], n, m[1], m[1] / n, m[11], m[2], m[3], m[4], m[5], m[6], m[7], m[8],
                  m[9], m[10], m[1] / m[10] if m[10] > 0 else 0))
PY
}

run_set demo
run_set scans --config "$work/scan.json" --input "$scans"
echo "seconds; wall = process start to exit (from outside); cpu = user + system (/usr/bin/time);"
echo "startup/setup/objects/finish from"
echo "report.json's \"wall\"; write/prep/load = stage sums over the objects; floor = (render +"
echo "sample + select + evaluate) summed over the objects / $cores cores"
