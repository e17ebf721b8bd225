#!/bin/sh
# The README's "Composed clips on real capture" table: builds three real sets with --loops, composes
# each script, judges the clip at its seams (gpmgm eval --clip) and, when Blender is installed,
# imports every clip with Blender's own BVH importer (scripts/check_blender.py). Not part of CI.
#   sh scripts/compose_real.sh [build/gpmgm [OUTDIR]]     (MOCAP_DIR as for the tests)
# One row per script: set, script, loops played, the largest start error (s), the worst seam's jump
# (over the sources' p99 step), foot ratio (in-contact p95 over the sources') and floor (mm), the
# seams failing a check other than lead (the lead check counts the action between two seams), and
# whether Blender imported the clip with gpmgm's frames and joint positions. The README's clip (c10,
# bandai3 wave / walk / run) also gets its pose strip, OUTDIR/strip-c10.svg (the README's
# docs/composed-wave-walk-run.svg).
set -eu
G=${1:-build/gpmgm}
O=${2:-compose-real}
M=${MOCAP_DIR:-../shared/mocap}
B2=$M/bvh/bandai/ds2_normal/dataset-2
[ -d "$M" ] || { echo "compose_real: MOCAP_DIR=$M not found" >&2; exit 1; }
mkdir -p "$O"
build() { # set actions...
    s=$1; shift
    [ -f "$O/$s.xml" ] || nice "$G" build -q "$@" --loops -S 15 -o "$O/$s.xml" -d "$O/$s-clips"
}
build cmu16 --action walk "$M/cmu/16/16_15.amc" --action jump "$M/cmu/16/16_01.amc" "$M/cmu/16/16_02.amc"
build bandai2 --action walk "${B2}_walk_normal_001.bvh" --action run "${B2}_run_normal_001.bvh"
build bandai3 --action wave "${B2}_wave-both-hands_normal_001.bvh" --action walk "${B2}_walk_normal_001.bvh" \
    --action run "${B2}_run_normal_001.bvh"
n=0
args=""
printf 'set\tscript\tloops\tstart_error_s\tseam_jump\tfoot_ratio\tfloor_mm\tslide_ratio\tseams_failing\tblender\n' >"$O/table.tsv"
while IFS='|' read -r set script; do
    [ -n "$set" ] || continue
    n=$((n + 1))
    c=$O/c$n.bvh
    "$G" compose -q "$O/$set.xml" --script "$script" -o "$c"
    "$G" eval -q "$O/$set.xml" --clip "$c" -o "$O/c$n-eval.txt" >/dev/null
    "$G" info --positions "$O/c$n-pos.tsv" "$c" >/dev/null
    args="$args $c $O/c$n-pos.tsv"
    loops=$(awk -F'\t' 'NR > 1 { s += $11 } END { print s + 0 }' "$O/c$n.tsv")
    err=$(awk -F'\t' 'NR > 2 { e = $4 - $3; if (e < 0) e = -e; if (e > m) m = e } END { printf "%.2f", m }' "$O/c$n.tsv")
    # eval's clip rows: columns foot_ratio (9), floor_mm (10), seam (11), verdict (16), slide_ratio (18)
    awk -F'\t' -v set="$set" -v script="$script" -v loops="$loops" -v err="$err" '
        $1 ~ / seam [0-9]+ \(/ { if ($11 > j) j = $11; if ($9 > f) f = $9; if ($10 > fl) fl = $10; if ($18 > sl) sl = $18
                                 v = $16; gsub(/FAIL:|lead,?/, "", v); sub(/,$/, "", v)
                                 if (v != "" && v != "ok") { split($1, a, " seam "); bad = bad (bad ? " " : "") "seam " a[2] ": " v } }
        END { printf "%s\t%s\t%s\t%s\t%.2f\t%.2f\t%.1f\t%.2f\t%s\t", set, script, loops, err, j, f, fl, sl, bad ? bad : "none" }' \
        "$O/c$n-eval.txt" >>"$O/table.tsv"
    echo "c$n.bvh" >>"$O/table.tsv"
done <<'EOF'
cmu16|walk 2s, jump
cmu16|walk 10s, jump
cmu16|walk 3s, jump, walk 3s
cmu16|walk 6s, jump, walk 5s
bandai2|walk 4s, run
bandai2|walk 15s, run
bandai2|walk 3s, run, walk 3s
bandai2|walk 6s, run, walk 8s
bandai3|wave 4s, walk 4.4s, run
bandai3|wave 9s, walk 9.9s, run
bandai3|walk 4.4s, run, walk 4s
bandai3|wave 5s, walk 4.4s, run, walk 3s
bandai3|wave 9s, walk 14s, run
EOF
"$G" plot -q "$O/bandai3.xml" --strip "$O/strip-c10.svg" --clip "$O/c10.bvh" --every 10 --per-row 12
if command -v blender >/dev/null 2>&1; then
    # shellcheck disable=SC2086
    blender -b --factory-startup --python scripts/check_blender.py -- "$O/blender.tsv" $args 2>&1 |
        grep -E "^(Traceback|Error)|Error:" || true
    awk -F'\t' 'NR == FNR { for (i = 1; i <= NF; i++) if ($i ~ /\.bvh$/) { n = split($i, p, "/"); r[p[n]] = $0 }; next }
                FNR == 1 { print; next }
                { k = $NF; v = r[k]; $NF = (v == "" ? "not checked" : (v ~ /FAIL/ ? "FAIL" : "ok")); print }' OFS='\t' \
        "$O/blender.tsv" "$O/table.tsv" >"$O/table2.tsv" && mv "$O/table2.tsv" "$O/table.tsv"
fi
cat "$O/table.tsv"
