#!/bin/sh
# Run the libFuzzer targets built by `make fuzz-build` (build-fuzz/fuzz/fuzz_NAME).
#
#   scripts/fuzz.sh [--smoke] [NAME...]     NAME in: bvh asf amc model matrix (default: all built)
#
# For each target: first every saved input in tests/fuzz/regress/NAME/ is replayed (a regression
# must not crash); then it fuzzes for FUZZ_SECONDS (default 60; --smoke: FUZZ_SMOKE_SECONDS,
# default 10) with tests/fuzz/NAME.dict, seeded from the project's tests/data files of that format,
# tests/fuzz/seeds/NAME/ and, when MOCAP_DIR / PEERS_DIR exist, a few real files (linked, never
# copied; the fuzzer reads at most -max_len bytes of each). fuzz_amc also reads every input against
# tests/data/asf/tiny.asf (GPM_FUZZ_ASF), the skeleton of the tests/data AMC seeds. Prints one line per target: executions, corpus size,
# peak RSS and the outcome: ok, CRASH, LEAK, HANG (an input ran > 10 s) or OOM, with the artifact.
# Exit status 1 when any target did not end ok or a regression input still fails.
#
# Environment: FUZZ_BUILD (build-fuzz), FUZZ_SECONDS, FUZZ_SMOKE_SECONDS, FUZZ_MAX_LEN (65536),
# FUZZ_JOBS_ARGS (extra libFuzzer flags), MOCAP_DIR (../shared/mocap), PEERS_DIR (../shared/peers),
# GPM_FUZZ_ASF (tests/data/asf/tiny.asf), GPM_FUZZ_LAX (see
# tests/fuzz/fuzz_common.h).
set -u

ROOT=$(pwd)
BUILD=${FUZZ_BUILD:-build-fuzz}
SECS=${FUZZ_SECONDS:-60}
MAXLEN=${FUZZ_MAX_LEN:-65536}
MOCAP=${MOCAP_DIR:-../shared/mocap}
PEERS=${PEERS_DIR:-../shared/peers}
EXTRA=${FUZZ_JOBS_ARGS:-}
ALL="bvh asf amc model matrix"

if [ "${1:-}" = --smoke ]; then
    SECS=${FUZZ_SMOKE_SECONDS:-10}
    shift
fi
case "$SECS" in ''|*[!0-9]*) echo "fuzz.sh: FUZZ_SECONDS must be a whole number, got '$SECS'" >&2; exit 2;; esac
names=${*:-$ALL}


# ASan: leaks are reported by libFuzzer at exit; UBSan: stop with a stack at the first report.
ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1:detect_stack_use_after_return=1}
UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
export ASAN_OPTIONS UBSAN_OPTIONS
if [ -z "${GPM_FUZZ_ASF:-}" ] && [ -f tests/data/asf/tiny.asf ]; then GPM_FUZZ_ASF=$ROOT/tests/data/asf/tiny.asf; fi
export GPM_FUZZ_ASF

# Link the seed files of one target into a fresh folder: absolute symlinks, numbered so that two
# files of the same name never collide.
make_seeds() { # name dir patterns...
    _dir=$2
    shift 2
    rm -rf "$_dir"
    mkdir -p "$_dir"
    _i=0
    for _pat in "$@"; do
        for _f in $_pat; do
            [ -f "$_f" ] || continue
            _i=$((_i + 1))
            case "$_f" in /*) _abs=$_f;; *) _abs=$ROOT/$_f;; esac
            ln -s "$_abs" "$_dir/$(printf '%03d' $_i)-$(basename "$_f")"
        done
    done
    echo $_i
}

seed_patterns() { # name -> glob patterns, one per word
    case "$1" in
    bvh) echo "tests/data/*.bvh tests/data/*/*.bvh \
$MOCAP/bvh/misc/*.bvh $MOCAP/bvh/cmu_daz/*.bvh $MOCAP/cmu/01/*.bvh $MOCAP/bvh/bandai/ds1_normal/*walk_normal_001.bvh";;
    asf) echo "tests/data/*.asf tests/data/*/*.asf $MOCAP/cmu/*/*.asf";;
    amc) echo "tests/data/*.amc tests/data/*/*.amc $MOCAP/cmu/07/07_01.amc $MOCAP/cmu/16/16_15.amc";;
    model) echo "tests/data/*.xml tests/data/*/*.xml tests/data/*.gpm tests/data/*/*.gpm examples/*.xml";;
    matrix) echo "tests/data/*.txt tests/data/*/*.txt tests/data/*.mat tests/data/*/*.mat tests/data/*.tsv \
tests/data/*/*.tsv tests/data/*.csv tests/data/*/*.csv $PEERS/gpdm/*.txt";;
    esac
}

status=0
summary=""
for n in $names; do
    bin=$BUILD/fuzz/fuzz_$n
    if [ ! -x "$bin" ]; then
        summary="$summary
fuzz_$n: SKIPPED (not built: its reader is not written yet)"
        continue
    fi
    art=$BUILD/fuzz-artifacts/$n
    corpus=$BUILD/fuzz-corpus/$n
    seeds=$BUILD/fuzz-seeds/$n
    log=$BUILD/fuzz-logs/$n.log
    mkdir -p "$art" "$corpus" "$BUILD/fuzz-logs"

    # 1. regression inputs: each one alone, with the hang limit
    nreg=0 regfail=""
    : >"$log.regress"
    for f in "tests/fuzz/regress/$n"/*; do
        [ -f "$f" ] || continue
        nreg=$((nreg + 1))
        if ! "$bin" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 "$f" >>"$log.regress" 2>&1; then
            regfail="$regfail $f"
        fi
    done
    if [ -n "$regfail" ]; then
        status=1
        summary="$summary
fuzz_$n: REGRESSION still failing ($nreg saved inputs, log $log.regress):$regfail"
    fi

    # 2. fuzz
    # shellcheck disable=SC2046
    nseed=$(make_seeds "$n" "$seeds" $(seed_patterns "$n") "tests/fuzz/seeds/$n/*")
    dict=""
    [ -f "tests/fuzz/$n.dict" ] && dict="-dict=tests/fuzz/$n.dict"
    echo "fuzz_$n: ${SECS}s, $nseed seed files, max_len $MAXLEN" >&2
    fork=""
    # FUZZ_FORK=1: keep fuzzing past a finding (each one saved as an artifact)
    [ "${FUZZ_FORK:-0}" = 1 ] && fork="-fork=1 -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1"
    : >"$art/.start"
    # shellcheck disable=SC2086
    "$bin" $fork -max_total_time="$SECS" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
        -max_len="$MAXLEN" -print_final_stats=1 -artifact_prefix="$art/" $dict $EXTRA \
        "$corpus" "$seeds" >"$log" 2>&1
    rc=$?
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
    # fork mode prints no final stats: take the last status line "#N: cov: ..."
    [ -n "$execs" ] || execs=$(sed -n 's/^#\([0-9]*\): cov:.*/\1/p' "$log" | tail -n 1)
    [ -n "$execs" ] || execs=$(sed -n 's/^#\([0-9]*\)[[:space:]].*/\1/p' "$log" | tail -n 1)
    nart=$(find "$art" -type f -newer "$art/.start" ! -name .start | wc -l | tr -d ' ')
    rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log" | tail -n 1)
    ncorp=$(find "$corpus" -type f | wc -l | tr -d ' ')
    secs=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$log" | tail -n 1)
    [ -n "$secs" ] || secs=$(sed -n 's/^INFO: fuzzed for \([0-9]*\) seconds.*/\1/p' "$log" | tail -n 1)
    artifact=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -n 1)
    if grep -q 'ERROR: LeakSanitizer' "$log"; then what=LEAK
    elif grep -q 'ALARM: working on the last Unit' "$log"; then what=HANG
    elif grep -q -e 'out-of-memory' -e 'ERROR: libFuzzer: out-of-memory' "$log"; then what=OOM
    elif grep -q -e 'ERROR: AddressSanitizer' -e 'runtime error:' -e 'deadly signal' \
        -e 'fuzz contract broken' "$log"; then what=CRASH
    elif [ $rc -ne 0 ]; then what="FAILED (exit $rc)"
    elif [ "$nart" -gt 0 ]; then what="CRASH"
    else what=ok
    fi
    [ "$nart" -gt 1 ] && what="$what ($nart artifacts in $art)"
    [ "$what" = ok ] || status=1
    line="fuzz_$n: ${execs:-?} execs in ${secs:-?} s"
    if [ -n "$execs" ] && [ -n "$secs" ] && [ "$secs" -gt 0 ]; then line="$line ($((execs / secs))/s)"; fi
    line="$line, corpus $ncorp, peak rss ${rss:-?} MB: $what"
    if [ "$what" != ok ]; then
        line="$line${artifact:+ -> $artifact} (log $log)"
        # the first line of the report names the bug class; the first frames in our code say where
        first=$(grep -m1 -e 'ERROR: ' -e 'runtime error:' -e 'fuzz contract broken' "$log")
        [ -n "$first" ] && line="$line
    $first"
    fi
    summary="$summary
$line"
done
printf '%s\n' "$summary" | sed '/^$/d'
exit $status
