# What a new user trips on (issue #12): each section is one finding of the issue, and its failures
# say which ("#1 ..."), so the file can be run alone against an older binary:
#   GPMGM=/path/to/old/gpmgm CLI_FILES=tests/cli/40-newuser.sh sh tests/cli.sh
N=$T/newuser
mkdir -p "$N"
case $G in /*) NG=$G ;; *) NG=$(pwd)/$G ;; esac # for commands run inside $N
NC=$MOCAP_DIR/cmu/16
case $NC in /*) ;; *) NC=$(pwd)/$NC ;; esac
# height_units FILE: the median figure height `gpmgm info` reports, in the file's own units
height_units() { "$G" info "$@" 2>/dev/null | awk -F'\t' '$1 == "height" { split($2, a, " "); print a[1] }'; }
# near A B TOL: |A - B| <= TOL
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }
# frame_rate FILE.bvh: 1 / Frame Time, 12 digits
frame_rate() { awk '/^Frame Time:/ { printf "%.12f", 1 / $3 }' "$1"; }

# A small CMU AMC build (walk + jump), used by several findings; skipped loudly without the data.
NCMU=
if [ -f "$NC/16_15.amc" ]; then
    "$G" build -q --action walk "$NC/16_15.amc" --action jump "$NC/16_01.amc" -S 10 --iters 30 \
        --constrain-iters 10 --max-per-pair 1 -o "$N/cmu.xml" -d "$N/cmu" >"$N/cmu.log" 2>&1 && NCMU=1
    [ -n "$NCMU" ] && ok || { bad "#1 the CMU build failed"; sed 's/^/    /' "$N/cmu.log" | head -3; }
else
    echo "SKIPPED newuser: $NC not found (MOCAP_DIR): the CMU checks of #1-#3 do not run"
fi

echo "newuser #1: units and frame rate"
# ---- #1 units and frame rate: ASF/AMC input is written in metres, BVH keeps its unit -----------
A=tests/data/asf
"$G" convert --asf "$A/tiny.asf" "$A/tiny.amc" "$N/tiny-m.bvh" >/dev/null 2>&1
h_m=$(height_units --asf "$A/tiny.asf" "$A/tiny.amc" | head -n1) # in ASF units
h_amc_m=$("$G" info --asf "$A/tiny.asf" "$A/tiny.amc" | sed -n 's/^height.*(\([0-9.]*\) m,.*/\1/p')
h_out=$(height_units "$N/tiny-m.bvh")
near "${h_out:-0}" "${h_amc_m:-1}" 1e-3 && ok || bad "#1 convert of an AMC: figure ${h_out:-?} units tall, want ${h_amc_m:-?} (metres; ASF units: $h_m)"
if "$G" convert --out-unit cm --asf "$A/tiny.asf" "$A/tiny.amc" "$N/tiny-cm.bvh" >/dev/null 2>&1; then
    h_cm=$(height_units "$N/tiny-cm.bvh")
    near "${h_cm:-0}" "$(awk -v h="${h_amc_m:-0}" 'BEGIN { print 100 * h }')" 0.1 && ok || bad "#1 --out-unit cm: height $h_cm, want 100 x $h_amc_m"
else bad "#1 convert --out-unit cm failed"; fi
expect 2 "--out-unit expects m, cm, mm, inch or metres per unit" "$G" convert --out-unit furlong "$N/tiny-m.bvh" "$N/x.bvh"
# a BVH keeps its unit (synth writes centimetres)
"$G" synth --action walk --seconds 2 --fps 30 --seed 1 -o "$N/walk.bvh" >/dev/null 2>&1
"$G" synth --action jog --seconds 2 --fps 30 --seed 2 --start 150,0 -o "$N/jog.bvh" >/dev/null 2>&1
"$G" convert "$N/walk.bvh" "$N/walk-same.bvh" >/dev/null 2>&1
near "$(height_units "$N/walk-same.bvh")" "$(height_units "$N/walk.bvh")" 1e-3 && ok || bad "#1 convert changed a BVH's unit"
# the frame time reads back as 30 fps exactly (0.03333333 reads as 30.0000003)
near "$(frame_rate "$N/walk-same.bvh")" 30 1e-9 && ok || bad "#1 Frame Time reads as $(frame_rate "$N/walk-same.bvh") fps, want 30 to 1e-9"
expect 0 "--out-unit U .*m, cm, mm, inch" "$G" help build
expect 0 "--out-unit U .*m, cm, mm, inch" "$G" help export
if [ -n "$NCMU" ]; then
    for c in "$N"/cmu/*.bvh; do
        h=$("$G" info "$c" | sed -n 's/^height	\([0-9.]*\) units.*/\1/p')
        awk -v h="${h:-0}" 'BEGIN { exit !(h >= 1.5 && h <= 2.0) }' && ok || bad "#1 CMU build clip $(basename "$c"): ${h:-?} units tall, want 1.5-2.0 (metres)"
        near "$(frame_rate "$c")" 30 1e-9 && ok || bad "#1 CMU build clip $(basename "$c"): $(frame_rate "$c") fps"
    done
    if "$G" export "$N/cmu.xml" --out-unit cm -d "$N/cmu-cm" >/dev/null 2>&1; then
        c=$(ls "$N/cmu-cm" | grep '\.bvh$' | head -n1)
        h=$("$G" info "$N/cmu-cm/$c" | sed -n 's/^height	\([0-9.]*\) units.*/\1/p')
        awk -v h="${h:-0}" 'BEGIN { exit !(h >= 150 && h <= 200) }' && ok || bad "#1 export --out-unit cm: ${h:-?} units tall"
    else bad "#1 export --out-unit cm failed"; fi
fi

echo "newuser #4: export removes the clips of its own earlier index, and only those"
NS="-S 10 --iters 20 --constrain-iters 20 --max-per-pair 1 --k-nearest 4 -q"
# shellcheck disable=SC2086
"$G" build --action walk "$N/walk.bvh" --action jog "$N/jog.bvh" $NS -o "$N/s1.xml" -d "$N/st" >/dev/null 2>&1
echo mine >"$N/st/mine.bvh"
# shellcheck disable=SC2086
"$G" build --action walk "$N/walk.bvh" --action jog "$N/jog.bvh" $NS --paths-per-pair 2 -o "$N/s2.xml" -d "$N/st" >/dev/null 2>&1
[ -f "$N/st/walk-jog-2.bvh" ] && ok || bad "#4 the --paths-per-pair 2 build wrote no walk-jog-2.bvh"
expect 0 "" "$G" export "$N/s1.xml" -d "$N/st"
listed=$(cut -f1 "$N/st/index.tsv" | sed 1d | sort | tr '\n' ' ')
present=$(cd "$N/st" && ls *.bvh | grep -v '^mine.bvh$' | sort | tr '\n' ' ')
[ "$listed" = "$present" ] && ok || bad "#4 after a default export the folder holds '$present', the index lists '$listed'"
[ -f "$N/st/mine.bvh" ] && ok || bad "#4 export removed a file it did not write"

echo "newuser #3: refusals up front, naming the clip (and the actions-file line)"
# a range past the end: AMC and BVH alike; exit 2 on the command line, 1 from an actions file
expect 2 "clip '.*walk.bvh:50-100'.*outside the file's 1..60" "$G" build --action walk "$N/walk.bvh:50-100" \
    --action jog "$N/jog.bvh" -o "$N/r.xml"
if [ -f "$NC/16_15.amc" ]; then
    expect 2 "clip '.*16_15.amc:1-99999'.*outside the file's 1\.\.[0-9]+" "$G" build --action walk "$NC/16_15.amc:1-99999" \
        --action jump "$NC/16_01.amc" -o "$N/r.xml"
    printf 'walk %s\njump %s:1-99999\n' "$NC/16_15.amc" "$NC/16_01.amc" >"$N/range.txt"
    expect 1 "range.txt:2: clip '.*16_01.amc:1-99999'.*outside" "$G" fit --actions "$N/range.txt" -o "$N/r.xml"
fi
printf 'walk walk.bvh\njog jog.bvh:1-1000\n' >"$N/range2.txt"
expect 1 "range2.txt:2: clip '.*jog.bvh:1-1000'.*outside" "$G" build --actions "$N/range2.txt" -o "$N/r.xml"
# one action only: nothing to transition between (unless --method gpdm)
expect 2 "only one action \(walk\)" "$G" build --action walk "$N/walk.bvh" "$N/walk-same.bvh" -o "$N/r.xml" -d "$N/rd"
expect 0 "" "$G" build --method gpdm --iters 2 -q --action walk "$N/walk.bvh" -o "$N/r1.xml"
# an output folder that cannot be written: refused before any work
expect 2 "-o .*nofolder/m.xml: cannot write into the folder" "$G" build --action walk "$N/walk.bvh" --action jog "$N/jog.bvh" \
    -o "$N/nofolder/m.xml"
echo x >"$N/afile"
expect 2 "-d .*afile/sub: cannot create" "$G" build --action walk "$N/walk.bvh" --action jog "$N/jog.bvh" -o "$N/r.xml" \
    -d "$N/afile/sub"
absent "$N/r.xml" "refused builds"
# not a model file: one message naming the path, exit 1, from every command that loads one
for f in "$N/walk.bvh" "$N/st/index.tsv"; do
    for c in "endpoints $f -o $N/r.xml" "export $f -d $N/rx" "eval $f" "simulate $f -o $N/r.bvh" "plot $f --latent $N/r.svg"; do
        # shellcheck disable=SC2086
        expect 1 "^gpmgm [a-z]+: .*$(basename "$f")(:[0-9]+)?: not a gpmgm model file" "$G" $c
    done
done

echo "newuser #7: messages: one prefix, the command to run first, exit 1 for bad data, help once"
"$G" build -q --method gpdm --iters 2 --action walk "$N/walk.bvh" --action jog "$N/jog.bvh" -o "$N/f.xml" >/dev/null 2>&1
expect 1 "^gpmgm graph: [^:]*f.xml: the model is at stage fit; run .gpmgm endpoints. on it first" "$G" graph "$N/f.xml" -o "$N/r.xml"
grep -q "gpmgm graph: graph:" "$T/err.txt" && bad "#7 the prefix is doubled: $(cat "$T/err.txt")" || ok
expect 1 "run .gpmgm endpoints. on it first" "$G" eval "$N/f.xml"
expect 1 "run .gpmgm endpoints. on it first" "$G" plot "$N/f.xml" --strip "$N/r.svg"
expect 1 "past what refit takes" "$G" refit "$N/s1.xml" -o "$N/r.xml"
# one message for an unknown option, naming it
expect 2 "option '--init-noise' is unknown" "$G" fit --action walk "$N/walk.bvh" --init-noise 1 -o "$N/r.xml"
[ "$(grep -c . "$T/err.txt")" -eq 2 ] && ok || bad "#7 an unknown option printed $(grep -c . "$T/err.txt") lines: $(cat "$T/err.txt")"
# help: each option once (per form: fit's matrix and clip forms have their own defaults)
for c in build fit export graph; do
    dups=$("$G" help $c | awk '/^(Matrix|Clip) form/ { delete seen } match($0, /^ +(-[a-zA-Z], )?--[a-z-]+/) {
        o = substr($0, RSTART, RLENGTH); sub(/^ */, "", o); if (seen[o]++) printf "%s ", o }')
    [ -z "$dups" ] && ok || bad "#7 help $c lists $dups more than once"
done
"$G" help build | grep -q "see 'gpmgm help build'" && bad "#7 help build refers to itself" || ok
"$G" help fit | sed -n '/^Clip form options/,/^$/p' | grep -q -- "--iters N .*\[300\]" && ok || bad "#7 help fit: the clip form's --iters default (300) is not shown"
"$G" help fit | sed -n '/^Clip form options/,/^$/p' | grep -q -- "--init-noise" && bad "#7 help fit offers --init-noise to the clip form" || ok
grep -o 'README "[^"]*"' examples/demo.sh | while read -r _ sec; do
    s=$(echo "$sec" | tr -d '"')
    grep -q "^#* $s\$" README.md || echo "missing $s"
done >"$N/sections"
[ -s "$N/sections" ] && bad "#7 examples/demo.sh names README sections that do not exist: $(cat "$N/sections")" || ok

echo "newuser #8: a model is validated on load: every command refuses the same bad file the same way"
# mutate the final model of #4 (stage refit); each mutant must be refused by every command that
# reads a model, with exit 1, one and the same message, naming the file
awk '/<theta>/ && !d { sub(/<theta>[^ ]*/, "<theta>-1"); d = 1 } { print }' "$N/s1.xml" >"$N/bad-theta.xml"
awk '/<Y rows=/ { y = 1; print; next } y == 1 { sub(/<r>[^ ]+/, "<r>1e308"); y = 2 } { print }' "$N/s1.xml" >"$N/bad-pose.xml"
awk '/<nodes n=/ && !d { sub(/">[0-9]+ /, "\">99999 "); d = 1 } { print }' "$N/s1.xml" >"$N/bad-node.xml"
for f in bad-theta bad-pose bad-node; do
    cmp -s "$N/$f.xml" "$N/s1.xml" && { bad "#8 the $f mutation changed nothing"; continue; }
    msgs=
    for c in "eval $N/$f.xml" "export $N/$f.xml -d $N/bx-$f" "plot $N/$f.xml --latent $N/bx-$f.svg" \
        "simulate $N/$f.xml -o $N/bx-$f.bvh" "refit $N/$f.xml -o $N/bx-$f.out.xml"; do
        # shellcheck disable=SC2086
        case $f in bad-theta) want="theta 1 .* expected a positive" ;; bad-pose) want="Y row 1 column 1 is 1e\+308" ;; *) want="node 1 is 99999" ;; esac
        expect 1 "$f.xml: .*$want" "$G" $c && msgs="$msgs$(sed 's/^gpmgm [a-z]*: //' "$T/err.txt")
"
    done
    [ "$(printf '%s' "$msgs" | sort -u | grep -c .)" -eq 1 ] && ok || bad "#8 $f: the commands refuse it differently: $(printf '%s' "$msgs" | sort -u | tr '\n' '|')"
    absent "$N/bx-$f" "#8 export of $f"
    absent "$N/bx-$f.bvh" "#8 simulate of $f"
done

echo "newuser #2: one numbering: index.tsv names file and action per side, sequences and paths from 1, seconds beside frames"
hdr=$(head -n1 "$N/st/index.tsv")
[ "$hdr" = "$(printf 'clip\tfrom\tto\trank\tsource_file\tsource_seq\tsource_frame\tsource_s\ttarget_file\ttarget_seq\ttarget_frame\ttarget_s\tcost\tlead_in\tpath_frames\tlead_out\tleave_s\tleave_s_to_end\tenter_s\tenter_s_to_end')" ] && ok \
    || bad "#2 index.tsv columns: $hdr"
awk -F'\t' 'NR > 1 && ($6 < 1 || $10 < 1 || $4 < 1) { exit 1 }' "$N/st/index.tsv" && ok || bad "#2 index.tsv counts a sequence or rank from 0"
awk -F'\t' 'NR > 1 && ($5 !~ /walk.bvh$|jog.bvh$/ || $9 !~ /walk.bvh$|jog.bvh$/) { exit 1 }' "$N/st/index.tsv" && ok || bad "#2 index.tsv does not name the source files"
# frames are the source file's 1-based frames, seconds beside them: (frame - 1) / 30 at 30 fps
awk -F'\t' 'NR > 1 { d = ($7 - 1) / 30 - $8; if (d < 0) d = -d; if (d > 0.001) exit 1 }' "$N/st/index.tsv" && ok || bad "#2 source_s is not (source_frame - 1) / fps"
expect 0 "" "$G" plot "$N/s1.xml" --strip "$N/p1.svg" --path 1
expect 2 "--path expects a path number from 1" "$G" plot "$N/s1.xml" --strip "$N/p0.svg" --path 0

echo "newuser #6: diff for regression tests: every difference, atol + rtol |b|, --ignore provenance, resolved paths"
# seeds 1 and 3 give the same fit from the same start (the seed is unused without --init-noise)
(cd "$N" && "$NG" fit -q --action walk walk.bvh --action jog jog.bvh --iters 5 --seed 1 -o d1.xml && \
    "$NG" fit -q --action walk ./walk.bvh --action jog ../newuser/jog.bvh --iters 5 --seed 3 -o d3.xml) >/dev/null 2>&1
expect 1 "fit.seed" "$G" diff "$N/d1.xml" "$N/d3.xml"
(cd "$N" && "$NG" diff --ignore provenance d1.xml d3.xml) >"$T/out.txt" 2>&1 && ok || bad "#6 --ignore provenance (paths named two ways resolve alike): $(cat "$T/out.txt")"
# every difference, up to --max
awk '/<X rows=/ { x = 1; print; next } x >= 1 && x <= 3 { sub(/<r>[^ ]+/, "<r>7"); x++ } { print }' "$N/d1.xml" >"$N/d1x.xml"
"$G" diff "$N/d1.xml" "$N/d1x.xml" --ignore provenance >"$T/out.txt" 2>&1
[ "$(grep -c '^X\[' "$T/out.txt")" -eq 3 ] && ok || bad "#6 diff showed $(grep -c '^X\[' "$T/out.txt") of 3 differences: $(head -3 "$T/out.txt")"
"$G" diff "$N/d1.xml" "$N/d1x.xml" --ignore provenance --max 2 >"$T/out.txt" 2>&1
[ "$(grep -c '^X\[' "$T/out.txt")" -eq 2 ] && ok || bad "#6 --max 2 showed $(grep -c '^X\[' "$T/out.txt")"
# the combined tolerance: near zero the absolute part decides
awk '/<X rows=/ { x = 1; print; next } x == 1 { sub(/<r>[^ ]+/, "<r>0.0017"); x = 2 } { print }' "$N/d1.xml" >"$N/z1.xml"
awk '/<X rows=/ { x = 1; print; next } x == 1 { sub(/<r>[^ ]+/, "<r>-0.0003"); x = 2 } { print }' "$N/d1.xml" >"$N/z2.xml"
expect 0 "" "$G" diff --tol 0.01 --rtol 1e-3 "$N/z1.xml" "$N/z2.xml"
expect 1 "X\[0\]\[0\]: 0.0017 vs -0.0003" "$G" diff --tol 1e-3 --rtol 1 "$N/z1.xml" "$N/z2.xml"

echo "newuser #5: make reruns only what changed: flags by the stages that read them, the actions file by what it says"
expect 0 "^flags: -S 20 --threads 2$" "$G" stage-flags graph -S 20 --iters 5 -q --threads 2
expect 0 "^flags: --iters 5 --threads 2$" "$G" stage-flags fit -S 20 --iters 5 -q --threads 2
expect 0 "^flags: --lead-in 4 --out-unit cm$" "$G" stage-flags export -S 20 --lead-in 4 --out-unit cm --k-nearest 2
# (the reruns themselves are checked in tests/mk/mk.sh; the demo twice: the second run does nothing)
# (small settings through the environment, which examples/Makefile's ?= defaults give way to; a
# two-step script, since a return needs the loops the full settings keep)
for k in 1 2; do
    DEMO_OUT=$N/demo COMPOSE_SCRIPT="walk 2s, jog" GPMGM_FLAGS="-S 10 --max-per-pair 1 --k-nearest 4 --constrain-iters 10 --loops" GPMGM_FIT_FLAGS="--iters 10" \
        sh examples/demo.sh "$G" >"$N/demo$k.log" 2>&1
done
[ -f "$N/demo/pipeline/clips/index.tsv" ] && ok || bad "#5 the demo made no index: $(tail -3 "$N/demo1.log")"
grep -q "Nothing to be done" "$N/demo2.log" && ! grep -q "^gpmgm [a-z]*: " "$N/demo2.log" && ok || bad "#5 a second demo reran stages: $(head -3 "$N/demo2.log")"
# the first: one line per pipeline stage, eval's summary, the closing line, compose's summary and the
# authoring line (#11); nothing else
# (export may add one warning per clip too short for the lead-in/out asked: #13 wants it seen)
for s in fit endpoints constrain interpolate project graph prune refit export; do
    [ "$(grep "^gpmgm $s: " "$N/demo1.log" | grep -vc "instead of the")" -eq 1 ] && ok || bad "#5 the demo printed $(grep -c "^gpmgm $s: " "$N/demo1.log") lines for $s, want 1"
done
[ "$(grep -c '^eval	' "$N/demo1.log")" -eq 1 ] && ok || bad "#5 the demo printed no eval summary"
[ "$(grep -v "instead of the" "$N/demo1.log" | wc -l)" -le 14 ] && ok || bad "#5 the demo printed $(wc -l <"$N/demo1.log") lines: $(sed -n 1,15p "$N/demo1.log" | cut -c1-80)"

echo "newuser #9: plots: each path its own colour and legend entry, round ticks, captions that fit"
"$G" plot "$N/s2.xml" --latent "$N/l.svg" --strip "$N/s.svg" --path 2 >/dev/null 2>&1
np=$(grep -c 'class="kept"' "$N/l.svg")
nc=$(grep -o 'class="kept" data-path="[0-9]*" fill="none" stroke="#[0-9a-f]*"' "$N/l.svg" | sed 's/.*stroke=//' | sort -u | wc -l)
[ "$np" -ge 2 ] && [ "$nc" -eq "$np" ] && ok || bad "#9 $np kept paths drawn in $nc colours"
nl=$(grep -c '>path [0-9]*: ' "$N/l.svg")
[ "$nl" -eq "$np" ] && ok || bad "#9 the legend has $nl path entries for $np paths"
grep -q '>path 1: ' "$N/l.svg" && ! grep -q '>path 0: ' "$N/l.svg" && ok || bad "#9 the legend counts paths from 0"
# tick labels: evenly spaced round values (1, 2 or 5 x 10^k apart) on each axis
for anchor in middle end; do
    grep -o "font-size=\"11\" text-anchor=\"$anchor\">[-0-9.]*<" "$N/l.svg" | sed 's/.*>\(.*\)</\1/' >"$N/ticks"
    awk 'NR > 1 { d = $1 - p; if (d < 0) d = -d; if (s == "") s = d; else if ((d - s)^2 > 1e-12 * s * s) bad = 1 } { p = $1 }
        END { if (NR < 3 || s == "" || bad) exit 1; m = s / 10^int(log(s) / log(10) + 100 - 100); while (m >= 10) m /= 10; while (m < 1) m *= 10;
              if (!((m - 1)^2 < 1e-9 || (m - 2)^2 < 1e-9 || (m - 5)^2 < 1e-9)) exit 1 }' "$N/ticks" && ok \
        || bad "#9 $anchor-axis ticks are not round: $(tr '\n' ' ' <"$N/ticks")"
done
# the strip's captions fit its width (about 6.2 px per character at 11 px sans-serif)
w=$(sed -n 's/.*<svg [^>]*width="\([0-9.]*\)".*/\1/p' "$N/s.svg" | head -n1)
grep -o 'font-size="11">[^<]*<' "$N/s.svg" | sed 's/.*">//; s/<$//' | while read -r line; do
    awk -v n="${#line}" -v w="${w:-0}" 'BEGIN { exit !(20 + 6.2 * n <= w) }' || echo "$line"
done >"$N/toolong"
[ -s "$N/toolong" ] && bad "#9 strip caption wider than the ${w:-?} px plot: $(head -n1 "$N/toolong")" || ok
grep -q '>path 2: ' "$N/s.svg" && ok || bad "#9 the strip of --path 2 is not titled path 2"

echo "newuser #2 (continued): frame counts accept seconds"
expect 0 "" "$G" export "$N/s1.xml" -d "$N/secs" --lead-in 0.5s --lead-out 0s
awk -F'\t' 'NR > 1 && ($14 > 15 || $16 != 0) { exit 1 }' "$N/secs/index.tsv" && [ "$(awk -F'\t' 'NR > 1 && $14 == 15' "$N/secs/index.tsv" | wc -l)" -ge 1 ] && ok \
    || bad "#2 --lead-in 0.5s at 30 fps is not 15 frames: $(cut -f14-16 "$N/secs/index.tsv" | tr '\n' ' ')"
expect 2 "--lead-in expects (frames or seconds|a duration)" "$G" export "$N/s1.xml" -d "$N/secs2" --lead-in 1.5x
expect 2 "--samples expects frames or seconds" "$G" interpolate "$N/s1.xml" -S 1.5x -o "$N/secs2.xml"
