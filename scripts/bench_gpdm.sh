#!/bin/sh
# GPDM speed figures (tests/bench_gpdm.c): evaluation vs bare LAPACK for N = 250..2000 and the
# reference fit vs the reference implementation's 30.6 s, with one BLAS thread.
# Usage: sh scripts/bench_gpdm.sh   (BUILD and PEERS_DIR as for make). Exit 1 when a target is missed.
set -eu
B=${BUILD:-build}
make -s BUILD="$B" "$B/tests/bench_gpdm"
OPENBLAS_NUM_THREADS=1 PEERS_DIR=${PEERS_DIR:-../shared/peers} "$B/tests/bench_gpdm"
