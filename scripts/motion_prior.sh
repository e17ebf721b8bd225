#!/bin/sh
# motion_prior.sh: the figures of README "The GPDM" and "The model as a motion prior": the mean rollouts
# and held-out errors at 100/300/1000/3000 iterations for both objectives, with and without the
# fit's stop on held-out frames (the default since issue 10), and Sec. 3.2
# reachability of the priors GPDM, T-GPDM, T-GPDM + observation-space graph and GPMGM.
#   sh scripts/motion_prior.sh [build/gpmgm] [OUTDIR] [rollout|reach|all]
# Sets: demo = `gpmgm synth` walk + jog (as make demo); cmu16 = CMU 16_15 walk + the jump phases
# (take-off to landing, annotations.tsv) of 16_01 and 16_02; cmu09 = CMU 09_06 run + 09_12:1-400
# walk; bandai2 = Bandai ds2 walk 001-003 + run 001-003, bandai1 = Bandai ds1 walk 001 + kick 001
# (as scripts/compare_methods.sh; reach only). All at 30 Hz, default settings but the ones named, seed 1.
# REACH_SETS (default "cmu16 cmu09 bandai2 bandai1") picks the reach sets.
set -eu
G=${1:-build/gpmgm}
O=${2:-motion-prior-out}
what=${3:-all}
M=${MOCAP_DIR:-../shared/mocap}
[ -d "$M" ] || { echo "motion_prior: MOCAP_DIR=$M not found" >&2; exit 1; }
mkdir -p "$O"
"$G" synth --action walk --seconds 4 --fps 30 --seed 1 -q -o "$O/walk.bvh"
"$G" synth --action jog --seconds 4 --fps 30 --seed 2 --start 150,0 -q -o "$O/jog.bvh"
args_demo="--action walk $O/walk.bvh --action jog $O/jog.bvh"
args_cmu16="--action walk $M/cmu/16/16_15.amc --action jump $M/cmu/16/16_01.amc:52-227 $M/cmu/16/16_02.amc:149-327"
args_cmu09="--action run $M/cmu/09/09_06.amc --action walk $M/cmu/09/09_12.amc:1-400"
B2=$M/bvh/bandai/ds2_normal/dataset-2
B1=$M/bvh/bandai/ds1_normal/dataset-1
args_bandai2="--action walk ${B2}_walk_normal_001.bvh ${B2}_walk_normal_002.bvh ${B2}_walk_normal_003.bvh --action run ${B2}_run_normal_001.bvh ${B2}_run_normal_002.bvh ${B2}_run_normal_003.bvh"
args_bandai1="--action walk ${B1}_walk_normal_001.bvh --action kick ${B1}_kick_normal_001.bvh"

# one table row per action: moving, near, one-step ratio, held-out reconstruction and one-step
row() { # set objective iters model
    "$G" particles --rollout-only "$4" | awk -F'\t' -v s="$1" -v o="$2" -v i="$3" '/^rollout/ {
        for (k = 2; k <= NF; k++) { split($k, kv, "="); v[kv[1]] = kv[2] }
        printf "| %s | %s | %s | %s | %.1f%% (%.1f%%) | %.1f%% | %.3f | %.4g | %.4g |\n", s, o, i, v["action"],
            100 * v["moving"], 100 * v["moving_data"], 100 * v["near"], v["onestep_ratio"], v["recon_heldout"], v["onestep_heldout"] }'
}
compact='
# rows "| set | objective | iterations | action | moving (data) | near | one-step / step | held-out recon | held-out one-step |"
# -> one row per set, action, objective: the rollout figures at 300 iterations and the held-out
# errors at 100 / 300 / 1000 / 3000 with the largest over the smallest
BEGIN { FS = " *\\| *" }
$2 != "" && $2 != "set" && $2 !~ /^-/ {
    k = $2 SUBSEP $5 SUBSEP $3
    if (!(k in seen)) { seen[k] = 1; order[++n] = k }
    r[k, $4] = $9; s[k, $4] = $10
    if ($4 == 300) { mv[k] = $6; nr[k] = $7; os[k] = $8 }
}
function spread(a, k,   i, lo, hi, v) {
    lo = 1e300; hi = 0
    split("100 300 1000 3000", it, " ")
    for (i = 1; i <= 4; i++) { v = a[k, it[i]] + 0; if (v < lo) lo = v; if (v > hi) hi = v }
    return sprintf("%s / %s / %s / %s (x%.2f)", a[k, 100], a[k, 300], a[k, 1000], a[k, 3000], lo > 0 ? hi / lo : 0)
}
END {
    print "| set | action | objective | moving (data), 300 it. | near, 300 it. | one-step / step, 300 it. | held-out reconstruction, 100 / 300 / 1000 / 3000 it. (max / min) | held-out one-step, the same |"
    print "| --- | --- | --- | --- | --- | --- | --- | --- |"
    for (i = 1; i <= n; i++) { split(order[i], p, SUBSEP); k = order[i]
        printf "| %s | %s | %s | %s | %s | %s | %s | %s |\n", p[1], p[2], p[3], mv[k], nr[k], os[k], spread(r, k), spread(s, k) }
}
'
if [ "$what" != reach ]; then
    {
        printf '| set | objective | iterations | action | moving (data) | near | one-step / step | held-out reconstruction | held-out one-step |\n'
        printf '| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n'
        for s in demo cmu16 cmu09; do
            eval "args=\$args_$s"
            # the default fit stops on held-out frames; ":0" is the same objective without that stop
            for v in reference fixed reference:0 fixed:0; do
                obj=${v%:*} ho=10 name=$obj tag=$obj
                case $v in *:0) ho=0 name="$obj, no held-out stop" tag=$obj-nostop ;; esac
                for it in 100 300 1000 3000; do
                    # shellcheck disable=SC2086
                    "$G" fit -q $args --objective $obj --holdout-every $ho --iters $it -o "$O/$s-$tag-$it.xml"
                    row "$s" "$name" "$it" "$O/$s-$tag-$it.xml"
                done
            done
        done
    } >"$O/rollout-rows.md"
    # the README's table: one row per set, action and objective
    awk "$compact" "$O/rollout-rows.md"
fi
# reach FROM TO file: "reached% (median step)" of one ordered pair
pair() {
    awk -F'\t' -v a="$1" -v b="$2" '/^reach/ && $2 == "from=" a && $3 == "to=" b {
        split($4, r, "="); split($5, m, "="); printf "%.1f%% (%s)", 100 * r[2], m[2] }' "$3"
}
# criterion FILE SET: the README's criterion row from `constrain --constrain-weight auto`'s summary:
# the kept weight's figures (the default's when none meets the criterion)
criterion() {
    awk -v s="$2" '
        /auto chose/ { w = $0; sub(/.*auto chose /, "", w); sub(/,.*/, "", w); chosen = w }
        /criterion not met by any weight/ { chosen = "" }
        /the unconstrained refit: \(a\)/ { a0 = $NF }
        /^  weight / { k = $2; sub(/:$/, "", k); row[k] = $0 }
        END {
            k = chosen != "" ? chosen : 1000; r = row[k]
            split(r, f, " ")   # weight W: (a) R, (b) xR / xS (held out xR2 / xS2): ...
            a = f[4]; sub(/,/, "", a); h = f[13]; sub(/\):/, "", h)
            g[1] = f[6]; g[3] = f[8]; g[6] = f[11]; g[8] = h
            c = r; if (c ~ /\(c\)/) { sub(/.*; \(c\) /, "", c); sub(/: \(c\).*/, "", c) } else c = "not measured ((a) or (b) missed)"
            printf "| %s | %s | %s | %s | %s / %s | %s / %s | %s | %s |\n", s, a0, chosen != "" ? chosen : "not met, 1000", a,
                g[1], g[6], g[3], g[8], c, chosen != "" ? "met" : "**not met**"
        }' "$1"
}
if [ "$what" != rollout ]; then
    crit=$O/criterion-rows.md
    printf '| set | pair ratio (a), unconstrained | chosen γ_p | pair ratio (a) | reconstruction, in sample / held out | one-step, in sample / held out | reachability (c), the kept weight (the fit) | (a), (b), (c) |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n' >"$crit"
    printf '\n| set | prior | model | A -> B (median step) | B -> A | A stays | B stays |\n| --- | --- | --- | --- | --- | --- | --- |\n'
    for s in ${REACH_SETS:-cmu16 cmu09 bandai2 bandai1}; do
        eval "args=\$args_$s"
        case $s in cmu16) A=walk B=jump ;; cmu09) A=run B=walk ;; bandai2) A=walk B=run ;; bandai1) A=walk B=kick ;; esac
        # shellcheck disable=SC2086
        "$G" fit -q $args -o "$O/$s-gpdm.xml"
        "$G" endpoints -q "$O/$s-gpdm.xml" -o "$O/$s-ep.xml"
        "$G" constrain -q "$O/$s-ep.xml" -o "$O/$s-tgpdm.xml"
        "$G" constrain "$O/$s-ep.xml" --constrain-weight auto -o "$O/$s-tgpdm-auto.xml" 2>"$O/$s-tgpdm-auto.log"
        criterion "$O/$s-tgpdm-auto.log" "$s" >>"$crit"
        # the stages `build --method M` runs, from the shared constrained model (the same model
        # files but for their <command>: checked on cmu16)
        "$G" interpolate -q "$O/$s-tgpdm.xml" -o "$O/$s-interpolated.xml"
        "$G" project -q "$O/$s-interpolated.xml" -o "$O/$s-projected.xml"
        for meth in tgpdm-mg gpmgm; do
            "$G" graph -q --method $meth "$O/$s-projected.xml" -o "$O/$s-$meth-graph.xml"
            "$G" prune -q "$O/$s-$meth-graph.xml" -o "$O/$s-$meth-pruned.xml"
            "$G" refit -q "$O/$s-$meth-pruned.xml" -o "$O/$s-$meth.xml"
        done
        w=$(sed -n 's/.*auto chose \([0-9e+.]*\).*/\1/p; s/.*auto: criterion not met.*/not met, 1000/p' "$O/$s-tgpdm-auto.log")
        for k in "gpdm:GPDM (--method gpdm):fit" "tgpdm:T-GPDM, weight 1000:constrained" "tgpdm-auto:T-GPDM, weight auto ($w):constrained" \
                 "tgpdm-mg:T-GPDM + observation-space graph (--method tgpdm-mg):refit" "gpmgm:GPMGM (--method gpmgm):refit"; do
            f=${k%%:*} rest=${k#*:} name=${rest%:*} stage=${rest##*:}
            "$G" particles "$O/$s-$f.xml" -o "$O/$s-$f.particles.txt"
            P=$O/$s-$f.particles.txt
            printf '| %s | %s | %s | %s | %s | %s | %s |\n' "$s" "$name" "$stage" "$(pair $A $B "$P")" "$(pair $B $A "$P")" \
                "$(pair $A $A "$P" | sed 's/ (-)//')" "$(pair $B $B "$P" | sed 's/ (-)//')"
        done
    done
    printf '\n'
    cat "$crit"
fi
