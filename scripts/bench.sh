#!/bin/sh
# make bench: every speed and memory figure, each printed as a ratio against a baseline measured
# in the same run (never asserted in unit tests). Exit status 1 when a target is missed.
set -u
G=${1:-build/gpmgm}
B=${BUILD:-build}
MOCAP_DIR=${MOCAP_DIR:-../shared/mocap}
PEERS_DIR=${PEERS_DIR:-../shared/peers}
export MOCAP_DIR PEERS_DIR OPENBLAS_NUM_THREADS=1
missed=0
for b in "$B"/tests/bench_*; do
    [ -x "$b" ] || continue
    echo "== $(basename "$b")"
    "$b" || missed=$((missed + 1))
done
[ -f scripts/bench_pipeline.sh ] && { sh scripts/bench_pipeline.sh "$G" || missed=$((missed + 1)); }
echo "bench: $missed benchmark(s) missed a target"
[ "$missed" -eq 0 ]
