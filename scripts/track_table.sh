#!/bin/sh
# The tracking table (Ukita & Kanade, Tables 1 and 2): build the three motion priors (GPDM,
# T-GPDM with observation-space transitions, GPMGM) on two CMU sets, track their test trials with
# `gpmgm track` and print, per feature kind and likelihood, RMS joint-position error in mm over all
# frames / within the window of each annotated change between two trained actions.
#
#   sh scripts/track_table.sh [GPMGM] [OUTDIR]      (MOCAP_DIR as for the tests; SEEDS="1 2 3";
#                                                    TRACK_FLAGS: more `gpmgm track` options, e.g.
#                                                    "--diffusion 0" for the paper's filter;
#                                                    MODELS: the models' folder [OUTDIR], so runs
#                                                    with other TRACK_FLAGS reuse one build;
#                                                    BUILD_FLAGS: more `gpmgm build` options for
#                                                    the models built, e.g. "--support-ends";
#                                                    METHODS: the priors ["gpdm tgpdm-mg gpmgm"];
#                                                    SETS: ["cmu16 cmu09"])
#
# cmu16: train walk 16_15 and the idle and jump phases (take-off to landing) of 16_01, 16_02,
#        16_05, 16_07, 16_10; test the whole trials 16_06 and 16_09.
# cmu09: 09_12 split: train its forward walk 1-503 and backward walk 1317-1918, test 588-1316
#        (the same trial: the same session, the same day, the performer warmed up).
# The training clips are cut from annotations.tsv; no test frame is a training frame (gpmgm track
# refuses one). Each cell is the RMS over every frame of the set's test clips, pooled over SEEDS
# (each seed a new draw of the observation noise and of the filter). Models, per-frame CSVs and
# SVG error curves stay in OUTDIR (default track-out/); models (in MODELS, default OUTDIR) are
# built only when missing.
set -eu
G=${1:-build/gpmgm}
OUT=${2:-track-out}
M=${MOCAP_DIR:-../shared/mocap}
SEEDS=${SEEDS:-1 2 3}
TRACK_FLAGS=${TRACK_FLAGS:-}
MODELS=${MODELS:-$OUT}
FEATURES=${FEATURES:-3d 2d}
LIKELIHOODS=${LIKELIHOODS:-direct regress}
BUILD_FLAGS=${BUILD_FLAGS:-}
METHODS=${METHODS:-gpdm tgpdm-mg gpmgm}
SETS=${SETS:-cmu16 cmu09}
A=$M/annotations.tsv
if [ ! -f "$A" ] || [ ! -d "$M/cmu/16" ] || [ ! -d "$M/cmu/09" ]; then
    echo "track_table: SKIPPED: MOCAP_DIR=$M lacks annotations.tsv or cmu/16, cmu/09" >&2
    exit 0
fi
mkdir -p "$OUT" "$MODELS"
M=$(cd "$M" && pwd)

# training sets, cut from the annotations
awk -F'\t' -v M="$M" 'NR > 1 && $1 == "16" && ($2 == "16_01" || $2 == "16_02" || $2 == "16_05" || $2 == "16_07" || $2 == "16_10") {
        if ($3 == "idle") print "idle " M "/cmu/16/" $2 ".amc:" $4 "-" $5
        else if ($3 == "jump_takeoff") s[$2] = $4
        else if ($3 == "jump_landing") print "jump " M "/cmu/16/" $2 ".amc:" s[$2] "-" $5 }
    END { print "walk " M "/cmu/16/16_15.amc" }' "$A" >"$OUT/cmu16.actions"
awk -F'\t' -v M="$M" 'NR > 1 && $2 == "09_12" && $3 == "walk" && $4 == 1 { print "walk " M "/cmu/09/09_12.amc:" $4 "-" $5 }
    NR > 1 && $2 == "09_12" && $3 == "walk_backward" && $5 == 1918 { print "walk_backward " M "/cmu/09/09_12.amc:" $4 "-" $5 }' \
    "$A" >"$OUT/cmu09.actions"
[ "$(wc -l <"$OUT/cmu16.actions")" -eq 16 ] || { echo "track_table: unexpected CMU 16 phases in $A" >&2; exit 1; }
[ "$(wc -l <"$OUT/cmu09.actions")" -eq 2 ] || { echo "track_table: unexpected 09_12 phases in $A" >&2; exit 1; }
tests_of() {
    case $1 in
    cmu16) echo "$M/cmu/16/16_06.amc $M/cmu/16/16_09.amc" ;;
    cmu09) echo "$M/cmu/09/09_12.amc:588-1316" ;;
    esac
}

for set in $SETS; do
    for me in $METHODS; do
        [ -f "$MODELS/$set-$me.xml" ] && continue
        echo "track_table: building $set $me" >&2
        # shellcheck disable=SC2086
        "$G" build -q --actions "$OUT/$set.actions" --method "$me" $BUILD_FLAGS --no-provenance -o "$MODELS/$set-$me.xml"
    done
done

# one tracking run per cell and seed; the machine-readable last line carries the squared sums
for feat in $FEATURES; do
    for lik in $LIKELIHOODS; do
        for set in $SETS; do
            for me in $METHODS; do
                for seed in $SEEDS; do
                    tag=$set-$me-$feat-$lik-s$seed
                    # shellcheck disable=SC2046
                    "$G" track -q "$MODELS/$set-$me.xml" --test $(tests_of $set) --annotations "$A" --features "$feat" $TRACK_FLAGS \
                        --likelihood "$lik" --seed "$seed" -o "$OUT/$tag.csv" --svg "$OUT/$tag.svg" \
                        --title "$set, $me, $feat features, $lik likelihood, seed $seed" >"$OUT/$tag.txt"
                done
            done
        done
    done
done

# pool each cell over its seeds from the per-frame CSVs: RMS of the per-frame RMS errors
cell() { # set method feat lik
    for seed in $SEEDS; do tail -n +2 "$OUT/$1-$2-$3-$4-s$seed.csv"; done |
        awk -F, '{ s += $7 * $7; n++; if ($8 == 1) { sn += $7 * $7; nn++ } }
            END { printf "%.1f / %.1f", sqrt(s / n), nn ? sqrt(sn / nn) : 0 }'
}
for feat in $FEATURES; do
    for lik in $LIKELIHOODS; do
        echo
        echo "$feat features, $lik likelihood${TRACK_FLAGS:+, $TRACK_FLAGS}: RMS joint-position error, mm, all frames / around transitions (seeds $SEEDS)"
        echo
        printf '| set |'
        for me in $METHODS; do
            case $me in gpdm) printf ' GPDM |' ;; tgpdm-mg) printf ' T-GPDM (tgpdm-mg) |' ;; *) printf ' GPMGM |' ;; esac
        done
        printf '\n| --- |'
        for me in $METHODS; do printf ' --- |'; done
        echo
        for set in $SETS; do
            printf '| %s |' "$set"
            for me in $METHODS; do printf ' %s |' "$(cell $set $me $feat $lik)"; done
            echo
        done
    done
done
