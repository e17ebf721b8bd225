# gpmgm track (pipeline/track.h): help and defaults, usage errors, annotation errors with
# file:line, refusal of training frames, seeded byte-identical output, the SVG.
K=$T/track
mkdir -p "$K"
expect 0 "--particles N +particles \[256\]" "$G" help track
expect 0 "--features K +3d or 2d \[3d\]" "$G" track --help
expect 0 "\(f_O's joints vs the observed ones.*\[direct\]" "$G" help track
expect 0 "--noise MM .*\[20\]" "$G" help track
expect 0 "--lik-sigma MM .*\[20\]" "$G" help track
expect 0 "--window S .*\[0.5\]" "$G" help track
expect 0 "NN spacings \(0: f_D.s predictive noise only, the paper.s\) \[4\]" "$G" help track
expect 2 "--diffusion expects a number" "$G" track "$K/m.xml" "$K/walk2.bvh" --diffusion -1
expect 0 "--diffusion-range LO,HI$" "$G" help track
expect 2 "--diffusion expects a number in \[0, 1e\+06\] or auto, found 'often'" "$G" track "$K/m.xml" "$K/walk2.bvh" --diffusion often
expect 2 "--diffusion-range expects 0 < LO <= HI <= 128 LO, found '4,1'" "$G" track "$K/m.xml" "$K/walk2.bvh" --diffusion-range 4,1

"$G" synth --action walk --seconds 3 --fps 30 --seed 1 -o "$K/walk.bvh" >/dev/null 2>&1
"$G" synth --action jog --seconds 3 --fps 30 --seed 2 -o "$K/jog.bvh" >/dev/null 2>&1
"$G" synth --action walk --seconds 2 --fps 30 --seed 3 -o "$K/walk2.bvh" >/dev/null 2>&1
"$G" fit -q --action walk "$K/walk.bvh" --action jog "$K/jog.bvh" --iters 15 -o "$K/m.xml" >/dev/null 2>&1
printf 'subject\ttrial\tphase\tfirst_frame\tlast_frame\ns\twalk2\twalk\t1\t30\ns\twalk2\tjog_start\t31\t60\n' >"$K/a.tsv"

expect 2 "expected a model file" "$G" track
expect 2 "expected at least one test clip" "$G" track "$K/m.xml"
expect 2 "--features expects 3d or 2d, found '4d'" "$G" track "$K/m.xml" "$K/walk2.bvh" --features 4d
expect 2 "--likelihood expects regress or direct" "$G" track "$K/m.xml" "$K/walk2.bvh" --likelihood best
expect 2 "--particles expects an integer" "$G" track "$K/m.xml" "$K/walk2.bvh" --particles 0
expect 2 "--missing expects a number in \[0, 0.99\]" "$G" track "$K/m.xml" "$K/walk2.bvh" --missing 1
absent "$K/e.csv" "track usage errors"
printf 'subject\ttrial\tphase\tfirst_frame\n' >"$K/bad.tsv"
expect 1 "bad.tsv:1: expected 5 columns" "$G" track "$K/m.xml" "$K/walk2.bvh" --annotations "$K/bad.tsv" -o "$K/e.csv"
printf 'subject\ttrial\tphase\tfirst_frame\tlast_frame\ns\twalk2\twalk\t1\tx\n' >"$K/bad2.tsv"
expect 1 "bad2.tsv:2: expected last_frame as a frame number >= 1, found 'x'" "$G" track "$K/m.xml" "$K/walk2.bvh" --annotations "$K/bad2.tsv" -o "$K/e.csv"
printf 'subject\ttrial\tphase\tfirst_frame\tlast_frame\ns\tother\twalk\t1\t9\n' >"$K/other.tsv"
expect 1 "trial walk2 is not in the annotations" "$G" track "$K/m.xml" "$K/walk2.bvh" --annotations "$K/other.tsv" -o "$K/e.csv"
expect 2 "test frames 11-20 of .*walk.bvh are training frames \(sequence 1" "$G" track "$K/m.xml" "$K/walk.bvh:11-20" -o "$K/e.csv"
absent "$K/e.csv" "track data errors"

# a clean run: the summary, the CSV, the SVG; the same seed gives the same bytes, another does not
expect 0 "^track	rms_all=[0-9.]+	rms_near=[0-9.]+	frames=60	frames_near=31	" "$G" track -q "$K/m.xml" --test "$K/walk2.bvh" \
    --annotations "$K/a.tsv" --particles 64 -o "$K/a.csv" --svg "$K/a.svg"
cp "$T/out.txt" "$K/summary.txt"
expect 0 "transition walk -> jog_start at frame 31 \(1.00 s\)" cat "$K/summary.txt"
expect 0 "^clip,frame,source_frame,time_s,phase,action,err_mm,near_transition,ess,diffusion,loglik,estimate_action,x1,x2,x3,share_walk,share_jog$" head -n 1 "$K/a.csv"
if [ "$(wc -l <"$K/a.csv")" -eq 61 ]; then ok; else bad "track CSV: $(wc -l <"$K/a.csv") lines, want 61"; fi
if xmllint --noout "$K/a.svg" 2>/dev/null && grep -q 'class="transition"' "$K/a.svg"; then ok; else bad "track SVG not well-formed or without its transition"; fi
"$G" track -q "$K/m.xml" "$K/walk2.bvh" --annotations "$K/a.tsv" --particles 64 -o "$K/b.csv" --svg "$K/b.svg" >/dev/null
"$G" track -q "$K/m.xml" "$K/walk2.bvh" --annotations "$K/a.tsv" --particles 64 --seed 2 -o "$K/c.csv" >/dev/null
if cmp -s "$K/a.csv" "$K/b.csv" && cmp -s "$K/a.svg" "$K/b.svg"; then ok; else bad "track: the same seed gave different files"; fi
if cmp -s "$K/a.csv" "$K/c.csv"; then bad "track: --seed 2 gave the same CSV as --seed 1"; else ok; fi
expect 0 "^track	.*frames=60" "$G" track -q "$K/m.xml" "$K/walk2.bvh" --features 2d --likelihood regress --particles 32
# the adaptive proposal: its diffusion column moves between the ladder's ends, the same seed the same bytes
"$G" track -q "$K/m.xml" "$K/walk2.bvh" --particles 64 --diffusion auto -o "$K/d.csv" >/dev/null
"$G" track -q "$K/m.xml" "$K/walk2.bvh" --particles 64 --diffusion auto -o "$K/d2.csv" >/dev/null
if cmp -s "$K/d.csv" "$K/d2.csv"; then ok; else bad "track --diffusion auto: the same seed gave different files"; fi
if awk -F, 'NR > 1 && ($10 < 1 || $10 > 4) { b = 1 } NR > 1 && $10 != 4 { moved = 1 } END { exit b || !moved }' "$K/d.csv"; then ok
else bad "track --diffusion auto: diffusion column outside 1..4 or never adapted"; fi
rm -f "$K/d2.csv"
