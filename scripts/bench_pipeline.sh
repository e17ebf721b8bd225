#!/bin/sh
# Pipeline timing for make bench: each stage's wall time and the whole `gpmgm build` with default
# settings on a two-action CMU set of about 600 frames after decimation to 30 Hz (16_15 walk and
# the 16_01..16_05 jumps). Target: the whole build under 60 s on a 2-core machine.
set -eu
G=${1:-build/gpmgm}
M=${MOCAP_DIR:-../shared/mocap}
if [ ! -d "$M/cmu/16" ]; then
    echo "bench_pipeline: SKIPPED: MOCAP_DIR=$M not found"
    exit 0
fi
T=$(mktemp -d "${TMPDIR:-/tmp}/gpmgm-bench.XXXXXX")
trap 'rm -rf "$T"' EXIT
C=$M/cmu/16
"$G" build -v --action walk "$C/16_15.amc" --action jump "$C/16_01.amc" "$C/16_02.amc" "$C/16_03.amc" \
    "$C/16_04.amc" "$C/16_05.amc" -o "$T/model.xml" -d "$T/clips" 2>"$T/log"
frames=$(grep -o '[0-9]* frames,' "$T/log" | head -n 1 | tr -d ' frames,')
echo "pipeline on CMU 16 walk + 5 jumps, $frames frames at 30 Hz, default settings:"
sed -n 's/^build: \([a-z]*\) *done in \([0-9.]*\) s.*/  \1\t\2 s/p' "$T/log"
total=$(sed -n 's/^build: .*real \([0-9.]*\) s, CPU \([0-9.]*\) s, peak RSS \(.*\)$/\1 \2 \3/p' "$T/log")
set -- $total
echo "  build\t$1 s wall, $2 s CPU, peak RSS $3 $4 (target: under 60 s wall) [$(awk -v t="$1" 'BEGIN { print (t < 60) ? "target met" : "TARGET MISSED" }')]"
awk -v t="$1" 'BEGIN { exit !(t < 60) }'
