# Sparse fits (--approx, --inducing): the model gains a <sparse> section with both inducing sets,
# every later stage runs on it through to the exported clips, auto keeps small fits exact, and
# bad values are usage errors.
SP=$T/sparse
mkdir -p "$SP"
expect 0 "--approx A .*dense up to [0-9]+ frames \[auto\]" "$G" help build
expect 0 "--inducing M .*\[256\]" "$G" help build
expect 2 "--approx expects dense, dtc, fitc, vfe or auto, found 'fict'" "$G" fit --action walk x.bvh --approx fict -o "$SP/x.xml"
expect 2 "--inducing expects an integer" "$G" fit --action walk x.bvh --inducing 0 -o "$SP/x.xml"
"$G" synth -a walk -d 3 -o "$SP/w.bvh" && "$G" synth -a jog -d 3 --seed 2 -o "$SP/j.bvh" || bad "synth for the sparse test"
expect 0 "fitc GPs" "$G" fit -v --action walk "$SP/w.bvh" --action jog "$SP/j.bvh" --iters 20 --approx fitc --inducing 24 -o "$SP/fit.xml"
expect 0 '<sparse approx="fitc">' cat "$SP/fit.xml"
expect 0 '<U rows="24" cols="3">' cat "$SP/fit.xml"
expect 0 '<Ud rows="24" cols="3">' cat "$SP/fit.xml"
expect 0 "" "$G" build -q --action walk "$SP/w.bvh" --action jog "$SP/j.bvh" --iters 20 --constrain-iters 10 -S 10 \
    --max-per-pair 1 --approx dtc --inducing 16 -o "$SP/build.xml" -d "$SP/clips"
expect 0 '<sparse approx="dtc">' cat "$SP/build.xml"
if [ "$(awk 'NR > 1' "$SP/clips/index.tsv" 2>/dev/null | wc -l)" -ge 1 ]; then ok; else bad "sparse build exported no transitions"; fi
expect 0 "" "$G" eval -q "$SP/build.xml" -o "$SP/eval.txt"
expect 0 "" "$G" fit -q --action walk "$SP/w.bvh" --iters 5 -o "$SP/auto.xml"
if grep -q "<sparse" "$SP/auto.xml"; then bad "--approx auto made a 90-frame fit sparse"; else ok; fi
expect 0 "" "$G" diff "$SP/fit.xml" "$SP/fit.xml"
awk '/<U rows/ { f = 1; print; next } f && /<r>/ { sub(/<r>[^ <]*/, "<r>12345"); f = 0 } { print }' "$SP/fit.xml" > "$SP/moved.xml"
expect 1 "sparse.U" "$G" diff "$SP/fit.xml" "$SP/moved.xml"

# Every later stage on a sparse model (DTC, auto's choice beyond its threshold; 24 inducing points
# for 180 frames), one command per stage, each result checked for sense, not only its exit status.
S2=$SP/stages
mkdir -p "$S2"
"$G" synth -a walk -d 2 --seed 3 -o "$SP/w2.bvh" || bad "synth for the sparse stages"
expect 0 "" "$G" fit -q --action walk "$SP/w.bvh" --action jog "$SP/j.bvh" --iters 60 --approx dtc --inducing 24 -o "$S2/fit.xml"
# the default fit's held-out stop scores a sparse fit through its own approximation
expect 0 "kept the point of iteration [0-9]+ \(held-out score -?[0-9.]+\)" "$G" fit -v --action walk "$SP/w.bvh" \
    --action jog "$SP/j.bvh" --approx dtc --inducing 24 -o "$S2/ho.xml"
expect 0 "" "$G" endpoints -q "$S2/fit.xml" -o "$S2/ep.xml"
[ "$(grep -c '<pair' "$S2/ep.xml")" -ge 2 ] && ok || bad "sparse endpoints: fewer than two end points"
# constrain's figures are the sparse model's own (held out: leave-one-out through its approximation)
expect 0 "" "$G" constrain -v "$S2/ep.xml" --constrain-iters 30 -o "$S2/con.xml"
awk '/\] (walk|jog): reconstruction/ { n++; gsub(/[(),]/, " "); for (i = 1; i <= NF; i++) if ($i == "reconstruction") { r = $(i + 1); rh = $(i + 4) }
         else if ($i == "one-step") { s = $(i + 1); sh = $(i + 4) }
     if (!(r > 0 && rh >= r && rh < 0.05 && s > 0 && sh >= s && sh < 0.05)) bad = 1 }
     END { exit !(n == 2 && !bad) }' "$T/err.txt" && ok || bad "sparse constrain: held-out figures missing or not sane: $(grep 'held out' "$T/err.txt")"
prev=$S2/con.xml
for st in interpolate project graph prune refit; do
    expect 0 "" "$G" $st -q "$prev" -o "$S2/$st.xml"
    prev=$S2/$st.xml
done
for f in fit ep con interpolate project graph prune refit; do
    grep -q '<sparse approx="dtc">' "$S2/$f.xml" && grep -q '<U rows="24" cols="3">' "$S2/$f.xml" || bad "sparse stages: $f.xml lost its inducing inputs"
done
ok
# the refit's paths add their latent points; export writes them as clips eval accepts
rows() { sed -n 's/.*<X rows="\([0-9]*\)".*/\1/p' "$1" | tail -1; }
[ "$(rows "$S2/refit.xml")" -gt "$(rows "$S2/fit.xml")" ] && ok || bad "sparse refit added no path points"
expect 0 "" "$G" export -q "$S2/refit.xml" -d "$S2/clips"
[ "$(awk 'NR > 1' "$S2/clips/index.tsv" | wc -l)" -ge 2 ] && ok || bad "sparse export: fewer than two clips"
expect 0 "^eval	clips=([0-9]+)	clips_ok=" "$G" eval "$S2/refit.xml" -d "$S2/clips"
# (at least one passes every check: eval's verdicts move with the transition code, not with the GPs)
awk -F'\t' '$1 == "eval" { split($3, kv, "="); n = kv[2] } END { exit !(n >= 1) }' "$T/out.txt" && ok ||
    bad "sparse export: no clip passes eval: $(cat "$T/out.txt")"
for c in "$S2"/clips/*.bvh; do "$G" info "$c" >/dev/null 2>&1 || bad "sparse export: $c does not load"; done
# particles: its rollout figures (through the sparse maps) are finite and small, every pair reported
expect 0 "" "$G" particles "$S2/refit.xml" --n 16 --steps 40
awk -F'\t' '$1 == "rollout" { n++; for (i = 2; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
                if (!(v["moving"] > 0.3 && v["recon_heldout"] > 0 && v["recon_heldout"] < 0.05 && v["onestep_heldout"] < 0.05)) bad = 1 }
            $1 == "reach" { r++; split($4, kv, "="); if (!(kv[2] >= 0 && kv[2] <= 1)) bad = 1 }
            END { exit !(n == 2 && r == 4 && !bad) }' "$T/out.txt" && ok || bad "sparse particles: $(grep -E '^(rollout|reach)' "$T/out.txt")"
# track: an unseen walk, tracked within a few noise levels (20 mm per coordinate)
expect 0 "^track	rms_all=[0-9.]+	" "$G" track -q "$S2/refit.xml" --test "$SP/w2.bvh" --particles 64
awk -F'\t' '$1 == "track" { split($2, kv, "="); e = kv[2] } END { exit !(e > 0 && e < 40) }' "$T/out.txt" && ok ||
    bad "sparse track: RMS error not under 40 mm: $(cat "$T/out.txt")"
# compose: the script's length in frames, through the sparse model's transition; the clip loads
expect 0 "2 steps, 3.00 s \(90 frames at 30 fps\), 1 transitions" "$G" compose "$S2/refit.xml" --script "walk 1s, jog 2s" -o "$S2/c.bvh"
expect 0 "^frames	90$" "$G" info "$S2/c.bvh"
# the matrix form takes --approx too
awk 'BEGIN { for (i = 0; i < 120; i++) { for (d = 0; d < 6; d++) printf "%s%.6f", d ? " " : "", sin(0.1 * i * (1 + d % 3) + 0.5 * d); print "" } }' >"$S2/y.txt"
expect 0 "" "$G" fit -q --matrix "$S2/y.txt" --iters 20 --approx vfe --inducing 16 -o "$S2/m.xml"
grep -q '<sparse approx="vfe">' "$S2/m.xml" && grep -q '<U rows="16" cols="3">' "$S2/m.xml" && ok || bad "matrix fit --approx vfe: no sparse section"
expect 2 "--approx expects dense, dtc, fitc, vfe or auto, found 'x'" "$G" fit --matrix "$S2/y.txt" --approx x -o "$S2/m2.xml"
absent "$S2/m2.xml" "matrix fit with a bad --approx"
