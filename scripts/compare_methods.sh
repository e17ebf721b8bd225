#!/bin/sh
# compare_methods.sh: the paper's three motion priors (gpdm, tgpdm-mg, gpmgm) on real sets from
# ../shared/mocap, each transition method with and without the foot cleanup, with the figures of
# `gpmgm eval MODEL -d CLIPS` (the clips as written), as the README's table (floor slide: the
# worst clip's slide along the floor over the sources' figure).
#   sh scripts/compare_methods.sh [build/gpmgm] [OUTDIR] [SET...]
#   (GRAPHS=0: without the paper's-graph table; ACCEL="0 1": gpmgm also at those --w-accel values)
# Sets: cmu16 (CMU 16_15 walk + 16_01, 16_02 jump cut to the jump and a little standing, by
# annotations.tsv), bandai2 (Bandai ds2 walk + run), bandai1 (Bandai ds1 walk 001 + kick; walk 002
# has another skeleton),
# bandai3 (Bandai ds2 walk 001 + run 001 + walk-turn-left 001: three actions; ds1 run has
# another skeleton than ds1 walk 001).
set -eu
G=${1:-build/gpmgm}
O=${2:-compare-out}
shift 2 2>/dev/null || shift $#
M=${MOCAP_DIR:-../shared/mocap}
[ -d "$M" ] || { echo "compare_methods: MOCAP_DIR=$M not found" >&2; exit 1; }
mkdir -p "$O"
B2=$M/bvh/bandai/ds2_normal/dataset-2
B1=$M/bvh/bandai/ds1_normal/dataset-1
sets=${*:-cmu16 bandai2 bandai1 bandai3}
# 16_01 takeoff..landing 52-227, 16_02 149-327 (120 Hz frames, annotations.tsv), 12 frames either side
args_cmu16="--action walk $M/cmu/16/16_15.amc --action jump $M/cmu/16/16_01.amc:40-240 $M/cmu/16/16_02.amc:136-340"
args_bandai2="--action walk ${B2}_walk_normal_001.bvh ${B2}_walk_normal_002.bvh ${B2}_walk_normal_003.bvh --action run ${B2}_run_normal_001.bvh ${B2}_run_normal_002.bvh ${B2}_run_normal_003.bvh"
args_bandai1="--action walk ${B1}_walk_normal_001.bvh --action kick ${B1}_kick_normal_001.bvh"
args_bandai3="--action walk ${B2}_walk_normal_001.bvh --action run ${B2}_run_normal_001.bvh --action turn ${B2}_walk-turn-left_normal_001.bvh"
printf '| set | method | clips ok | plausibility all / 3-dof / 1-dof | seam jump | seam / inner acc | inner vel | foot p95 ratio | floor mm | floor slide | least lead s | blend s | build s |\n'
printf '| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n'
row() { # SET LABEL MODEL CLIPS SECONDS
    for c in "$4"/*.bvh; do "$G" info "$c" >/dev/null; done  # every clip loads back
    line=$("$G" eval "$3" -d "$4" | grep '^eval')
    get() { printf '%s\n' "$line" | tr '\t' '\n' | sed -n "s/^$1=//p" | sed 's/na(.*)/na/'; }
    printf '| %s | %s | %s of %s | %s / %s / %s | %s | %s / %s | %s | %s | %s | %s | %s | %s-%s | %s |\n' "$1" "$2" \
        "$(get clips_ok)" "$(get clips)" "$(get plaus_all)" "$(get plaus_3dof)" "$(get plaus_1dof)" \
        "$(get seam_jump_ratio)" "$(get seam_acc_ratio)" "$(get inner_acc_ratio)" "$(get inner_vel_ratio)" \
        "$(get foot_p95_ratio)" "$(get floor_mm)" "$(get slide_ratio)" "$(get lead_min_s)" "$(get trans_min_s)" "$(get trans_max_s)" "$5"
}
# Each set is fitted once: fit .. project are shared by the methods (the same input gives the
# same model, so this is what `gpmgm build --method M` computes), then graph .. export per method.
# The build seconds are those of the shared stages plus the method's own.
stages() { # SET METHOD PROJECTED OUT [graph flags]: graph, prune, refit, export; prints seconds
    set_=$1 meth=$2 proj=$3 out=$4
    shift 4
    t0=$(date +%s.%N)
    "$G" graph -q --method "$meth" "$@" "$proj" -o "$out-graph.xml"
    "$G" prune -q "$out-graph.xml" -o "$out-pruned.xml"
    "$G" refit -q "$out-pruned.xml" -o "$out.xml"
    "$G" export -q "$out.xml" -d "$out-clips"
    t1=$(date +%s.%N)
    echo "$t1 $t0" | awk '{ printf "%.1f", $1 - $2 }'
}
for s in $sets; do
    eval "args=\$args_$s"
    base=$O/$s
    t0=$(date +%s.%N)
    # shellcheck disable=SC2086
    "$G" fit -q $args -o "$base-fit.xml"
    t1=$(date +%s.%N)
    fit_s=$(echo "$t1 $t0" | awk '{ printf "%.1f", $1 - $2 }')
    printf '| %s | %s | (no transitions) | | | | | | | | | | %s |\n' "$s" gpdm "$fit_s"
    "$G" endpoints -q "$base-fit.xml" -o "$base-endpoints.xml"
    "$G" constrain -q "$base-endpoints.xml" -o "$base-constrained.xml"
    "$G" interpolate -q "$base-constrained.xml" -o "$base-interpolated.xml"
    "$G" project -q "$base-interpolated.xml" -o "$base-projected.xml"
    t2=$(date +%s.%N)
    shared=$(echo "$t2 $t0" | awk '{ printf "%.1f", $1 - $2 }')
    for method in tgpdm-mg gpmgm; do
        out=$O/$s-$method
        own=$(stages "$s" "$method" "$base-projected.xml" "$out")
        row "$s" "$method" "$out.xml" "$out-clips" "$(echo "$shared $own" | awk '{ printf "%.1f", $1 + $2 }')"
        "$G" export -q "$out.xml" -d "$out-raw" --no-foot-fix
        row "$s" "$method --no-foot-fix" "$out.xml" "$out-raw" ""
    done
done
# Plausibility against the blend duration (ACCEL="W ..." runs them; off by default): gpmgm with
# the non-default --w-accel W on ACCEL_SETS (default: the sets above), same fit, so the method stays
# and only the chosen durations move; each row beside the default's.
if [ -n "${ACCEL:-}" ]; then
    printf '\n| set | gpmgm --w-accel | clips ok | plausibility all / 3-dof / 1-dof | seam jump | seam / inner acc | inner vel | foot p95 ratio | floor mm | floor slide | least lead s | blend s | graph .. export s |\n'
    printf '| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n'
    for s in ${ACCEL_SETS:-$sets}; do
        for w in $ACCEL; do
            acc=$O/$s-accel$w
            own=$(stages "$s" gpmgm "$O/$s-projected.xml" "$acc" --w-accel "$w")
            row "$s" "$w" "$acc.xml" "$acc-clips" "$own"
        done
    done
fi
# The paper's graph beside today's (GRAPHS=0 skips): gpmgm with --graph free|candidate and
# --decode poses|fo, each clip set with the foot cleanup, on the same sets.
[ "${GRAPHS:-1}" = 0 ] && exit 0
printf '\n| set | gpmgm graph, decode | clips ok | plausibility all / 3-dof / 1-dof | seam jump | seam / inner acc | inner vel | foot p95 ratio | floor mm | floor slide | least lead s | blend s | graph .. export s |\n'
printf '| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n'
for s in $sets; do
    cand=$O/$s-gpmgm
    row "$s" "candidate, poses" "$cand.xml" "$cand-clips" ""
    "$G" export -q "$cand.xml" -d "$cand-fo" --decode fo
    row "$s" "candidate, fo" "$cand.xml" "$cand-fo" ""
    free=$O/$s-free
    own=$(stages "$s" gpmgm "$O/$s-projected.xml" "$free" --graph free)
    row "$s" "free, poses" "$free.xml" "$free-clips" "$own"
    "$G" export -q "$free.xml" -d "$free-fo" --decode fo
    row "$s" "free, fo" "$free.xml" "$free-fo" ""
done
