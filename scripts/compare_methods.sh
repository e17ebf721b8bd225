#!/bin/sh
# compare_methods.sh: the paper's three motion priors (gpdm, tgpdm-mg, gpmgm) on two real
# two-action sets from ../shared/mocap, with the figures of `gpmgm eval`, as the README's table.
#   sh scripts/compare_methods.sh [build/gpmgm] [OUTDIR]
set -eu
G=${1:-build/gpmgm}
O=${2:-compare-out}
M=${MOCAP_DIR:-../shared/mocap}
[ -d "$M" ] || { echo "compare_methods: MOCAP_DIR=$M not found" >&2; exit 1; }
mkdir -p "$O"
B=$M/bvh/bandai/ds2_normal/dataset-2
sets="cmu16 bandai2"
args_cmu16="--action walk $M/cmu/16/16_15.amc --action jump $M/cmu/16/16_01.amc $M/cmu/16/16_02.amc"
args_bandai2="--action walk ${B}_walk_normal_001.bvh ${B}_walk_normal_002.bvh ${B}_walk_normal_003.bvh --action run ${B}_run_normal_001.bvh ${B}_run_normal_002.bvh ${B}_run_normal_003.bvh"
printf '| set | method | paths | plausibility all / 3-dof / 1-dof | seam vel / acc ratio | inner vel / acc ratio | smooth fails | foot slide ratio | build s |\n'
printf '| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n'
for s in $sets; do
    eval "args=\$args_$s"
    for method in gpdm tgpdm-mg gpmgm; do
        out=$O/$s-$method
        t0=$(date +%s.%N)
        # shellcheck disable=SC2086
        "$G" build -q $args --method "$method" -o "$out.xml" $( [ "$method" = gpdm ] || echo "-d $out-clips" )
        t1=$(date +%s.%N)
        secs=$(echo "$t1 $t0" | awk '{ printf "%.1f", $1 - $2 }')
        if [ "$method" = gpdm ]; then
            printf '| %s | %s | 0 | (no transitions) | | | | | %s |\n' "$s" "$method" "$secs"
            continue
        fi
        for c in "$out-clips"/*.bvh; do "$G" info "$c" >/dev/null; done  # every clip loads back
        line=$("$G" eval "$out.xml" | grep '^eval')
        get() { printf '%s\n' "$line" | tr '\t' '\n' | sed -n "s/^$1=//p"; }
        printf '| %s | %s | %s | %s / %s / %s | %s / %s | %s / %s | %s | %s | %s |\n' "$s" "$method" "$(get paths)" \
            "$(get plaus_all)" "$(get plaus_3dof)" "$(get plaus_1dof)" "$(get seam_vel_ratio)" "$(get seam_acc_ratio)" \
            "$(get inner_vel_ratio)" "$(get inner_acc_ratio)" "$(get smooth_fail)" "$(get foot_slide_ratio)" "$secs"
    done
done
