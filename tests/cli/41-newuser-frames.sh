# What a new user trips on (issue #12), second round: one numbering (the source file's own frames
# in index.tsv, logs and simulate --from, exact at a non-integer rate), output folders refused up
# front by every writing command, one duration parser, every difference of a text diff. Runs alone:
#   GPMGM=/path/to/old/gpmgm CLI_FILES=tests/cli/41-newuser-frames.sh sh tests/cli.sh
F=$T/frames
mkdir -p "$F"
# a small walk + jog model at 30 fps (the file's own frames are the rows)
"$G" synth --action walk --seconds 2 --fps 30 --seed 1 -o "$F/walk.bvh" >/dev/null 2>&1
"$G" synth --action jog --seconds 2 --fps 30 --seed 2 --start 150,0 -o "$F/jog.bvh" >/dev/null 2>&1
FS="-S 10 --iters 20 --constrain-iters 20 --max-per-pair 1 --k-nearest 4 -q"
# shellcheck disable=SC2086
"$G" build --action walk "$F/walk.bvh:5-60" --action jog "$F/jog.bvh" $FS -o "$F/m.xml" -d "$F/clips" >/dev/null 2>&1
[ -f "$F/clips/index.tsv" ] && ok || bad "frames: the small build made no index"
# the stage files the stage commands below start from
# shellcheck disable=SC2086
"$G" fit --action walk "$F/walk.bvh:5-60" --action jog "$F/jog.bvh" $FS -o "$F/fit.xml" >/dev/null 2>&1
"$G" endpoints -q "$F/fit.xml" --max-per-pair 1 -o "$F/ep.xml" >/dev/null 2>&1
"$G" constrain -q "$F/ep.xml" --constrain-iters 5 -o "$F/c.xml" >/dev/null 2>&1
[ -f "$F/c.xml" ] && ok || bad "frames: the stage files were not made"

echo "newuser #2 (brief 4): one duration parser: every time flag as before"
# -S (frames, from 1) and seconds at the model's 30 fps
expect 0 "S = 15," "$G" interpolate "$F/c.xml" -S 0.5s -o "$F/d.xml" -v
expect 0 "S = 1," "$G" interpolate "$F/c.xml" -S 0s -o "$F/d.xml" -v
expect 0 "S = 12," "$G" interpolate "$F/c.xml" -S 12 -o "$F/d.xml" -v
expect 2 "--samples expects" "$G" interpolate "$F/c.xml" -S 0 -o "$F/d.xml"
# (the one change: -S and --min-separation take "12f" as the other time flags do)
expect 0 "S = 12," "$G" interpolate "$F/c.xml" -S 12f -o "$F/d.xml" -v
expect 2 "--samples expects" "$G" interpolate "$F/c.xml" -S 10001 -o "$F/d.xml"
expect 2 "--samples expects (frames or seconds|a duration)" "$G" interpolate "$F/c.xml" -S 1.5x -o "$F/d.xml"
expect 2 "--samples expects (frames or seconds|a duration)" "$G" interpolate "$F/c.xml" -S -3s -o "$F/d.xml"
expect 2 "--min-separation expects (frames or seconds|a duration)" "$G" endpoints "$F/fit.xml" --min-separation 1.5x -o "$F/d.xml"
expect 0 "" "$G" endpoints "$F/fit.xml" --min-separation 0.3s -o "$F/d.xml"
expect 0 "" "$G" endpoints "$F/fit.xml" --min-separation 0 -o "$F/d.xml"
# lead-in / lead-out: frames (bare or 30f) and seconds, 0 allowed
expect 0 "" "$G" export "$F/m.xml" -d "$F/dl" --lead-in 6f --lead-out 0.2s
awk -F'\t' 'NR > 1 && ($14 > 6 || $16 > 6) { exit 1 }' "$F/dl/index.tsv" && [ "$(awk -F'\t' 'NR > 1 && $14 == 6 && $16 == 6' "$F/dl/index.tsv" | wc -l)" -ge 1 ] && ok \
    || bad "#2 --lead-in 6f --lead-out 0.2s (6 frames at 30 fps): $(cut -f14-16 "$F/dl/index.tsv" | tr '\n' ' ')"
expect 0 "" "$G" export "$F/m.xml" -d "$F/dl" --lead-in 0 --lead-out 0s
awk -F'\t' 'NR > 1 && ($14 != 0 || $16 != 0) { exit 1 }' "$F/dl/index.tsv" && ok || bad "#2 --lead-in 0 --lead-out 0s"
expect 2 "--lead-in expects (frames or seconds|a duration)" "$G" export "$F/m.xml" -d "$F/dl" --lead-in 1.5x
expect 2 "--lead-out expects (frames or seconds|a duration|an integer in .0, 1000000.)" "$G" export "$F/m.xml" -d "$F/dl" --lead-out -1
expect 2 "--min-action expects (frames or seconds|a duration)" "$G" endpoints "$F/fit.xml" --min-action 0.5x -o "$F/d.xml"
expect 0 "" "$G" endpoints "$F/fit.xml" --min-action 0.2s -o "$F/d.xml"
expect 2 "--min-action takes seconds" "$G" eval "$F/m.xml" -d "$F/clips" --min-action 15
expect 0 "" "$G" eval "$F/m.xml" -d "$F/clips" --min-action 0.2s

echo "newuser #2: the source file's own frames, exact at 120.005 and 50 fps (index.tsv, export's warnings, simulate --from)"
# Two clips at 120.005 fps whose Head Yrotation is 0.05 degrees x (the file's 1-based frame - 1),
# so any pose names its source frame by itself, whatever the fit resampled (30 fps, not a divisor).
# head_ramp IN OUT: that rewrite of a synth BVH
head_ramp() {
    awk '/^MOTION/ { motion = 1; print; next }
        !motion { print; if ($1 == "JOINT" || $1 == "ROOT") j = $2
                  if ($1 == "CHANNELS") { for (k = 3; k <= NF; k++) { n++; if (j == "Head" && $k == "Yrotation") col = n } } next }
        motion && /^Frame/ { print; next }
        motion { $col = sprintf("%.6f", 0.05 * f++); print }' "$1" >"$2"
}
# head_frame CLIP.bvh FRAME: the source frame the clip's 1-based frame FRAME shows (the ramp read back)
head_frame() {
    awk -v want="$2" '/^MOTION/ { motion = 1; next }
        !motion { if ($1 == "JOINT" || $1 == "ROOT") j = $2
                  if ($1 == "CHANNELS") { for (k = 3; k <= NF; k++) { n++; if (j == "Head" && $k == "Yrotation") col = n } } next }
        /^Frame/ { next }
        { if (++f == want) { v = $col / 0.05 + 1; printf "%d\n", v < 0 ? v - 0.5 : v + 0.5; exit } }' "$1"
}
# 120.005 fps is decimated by 4 (within 1e-4 of 120), 50 fps is interpolated (30/50 is no divisor)
for rate in 120.005 50; do
    r=${rate%.*}
    "$G" synth --action walk --seconds 3 --fps $rate --seed 1 -o "$F/w0-$r.bvh" >/dev/null 2>&1
    "$G" synth --action jog --seconds 3 --fps $rate --seed 2 --start 150,0 -o "$F/j0-$r.bvh" >/dev/null 2>&1
    head_ramp "$F/w0-$r.bvh" "$F/w$r.bvh"
    head_ramp "$F/j0-$r.bvh" "$F/j$r.bvh"
    [ "$(head_frame "$F/w$r.bvh" 100)" = 100 ] && ok || bad "#2 the head ramp does not read back: $(head_frame "$F/w$r.bvh" 301)"
    # shellcheck disable=SC2086
    "$G" build --action walk "$F/w$r.bvh:3-" --action jog "$F/j$r.bvh" ${FS% -q} --lead-in 10s -o "$F/m$r.xml" -d "$F/c$r" >"$F/b$r.log" 2>&1
    if [ -f "$F/c$r/index.tsv" ]; then
        ok
        rows=0
        while IFS='	' read -r clip _ _ _ sfile sseq sframe ss tfile tseq tframe ts _ lin pf _; do
            [ "$clip" = clip ] && continue
            rows=$((rows + 1))
            want_s=$(head_frame "$F/c$r/$clip" $((lin + 1)))
            want_t=$(head_frame "$F/c$r/$clip" $((lin + pf)))
            [ "$sframe" = "$want_s" ] && ok || bad "#2 $clip: index.tsv says source frame $sframe of $sfile, the clip's pose there is frame $want_s"
            [ "$tframe" = "$want_t" ] && ok || bad "#2 $clip: index.tsv says target frame $tframe of $tfile, the clip's pose there is frame $want_t"
            awk -v f="$sframe" -v s="$ss" -v rate="$rate" 'BEGIN { d = (f - 1) / rate - s; exit !(d * d < 0.0005^2) }' && ok || bad "#2 $clip: source_s $ss is not (frame $sframe - 1) / $rate"
            awk -v f="$tframe" -v s="$ts" -v rate="$rate" 'BEGIN { d = (f - 1) / rate - s; exit !(d * d < 0.0005^2) }' && ok || bad "#2 $clip: target_s $ts is not (frame $tframe - 1) / $rate"
            # export's warning names the same frame (the 10 s lead-in cannot be had)
            grep -q "$(basename "$sfile") (.*frames [0-9]*-[0-9]*): a transition leaves it at frame $sframe (" "$F/b$r.log" && ok \
                || bad "#2 $clip: export's warning does not say frame $sframe: $(grep 'leaves it' "$F/b$r.log" | head -n1)"
            # simulate --from SEQ:FRAME (the index's numbering) starts at the path's first pose
            "$G" simulate "$F/m$r.xml" --from "$sseq:$sframe" --steps 1 --latent "$F/x0.txt" -o "$F/sim.bvh" >/dev/null 2>&1
            n0=$(awk -v p="$rows" '/<nodes n=/ && ++k == p { sub(/.*">/, ""); print $1 + 1; exit }' "$F/m$r.xml")
            awk -v r="$n0" 'FNR == NR { if ($0 !~ /^#/ && NF) { for (k = 1; k <= NF; k++) a[k] = $k; n = NF }; next }
                /<X rows=/ { x = 1; next } x && ++i == r { sub(/ *<r>/, ""); sub(/<\/r>/, ""); for (k = 1; k <= n; k++) { d = $k - a[k]; if (d * d > 1e-20) exit 1 } found = 1; exit }
                END { exit !found }' "$F/x0.txt" "$F/m$r.xml" && ok || bad "#2 simulate --from $sseq:$sframe does not start at the path's first pose (row $n0)"
        done <"$F/c$r/index.tsv"
        [ "$rows" -ge 2 ] && ok || bad "#2 the $rate fps build kept $rows paths"
    else
        bad "#2 the $rate fps build failed: $(tail -3 "$F/b$r.log")"
    fi
done
# simulate --from: the file's frames, seconds, and a frame the sequence does not hold named as such
expect 0 "" "$G" simulate "$F/m120.xml" --from 1:2.5s --steps 2 -o "$F/sim.bvh"
expect 2 "frame 1 is outside sequence 1 \(walk, .*w120.bvh\): it holds its frames 3-360" "$G" simulate "$F/m120.xml" --from 1:1 -o "$F/sim.bvh"
absent "$F/sim1.bvh" "simulate refused"
# a model written before the source rate was recorded still loads and exports: its frames are
# estimated (spread over the range, as before) and export says so
sed 's/ source-frame-time="[^"]*"//' "$F/m120.xml" >"$F/old120.xml"
expect 0 "does not record its clips' own frame rates.*estimates" "$G" export "$F/old120.xml" -d "$F/old-clips"
[ "$(cut -f1-4 "$F/old-clips/index.tsv")" = "$(cut -f1-4 "$F/c120/index.tsv")" ] && ok || bad "#2 the old model exports other clips"
expect 0 "" "$G" export "$F/m120.xml" -d "$F/new-clips"
grep -q "own frame rates" "$T/err.txt" && bad "#2 a model with the source rate warns of estimates" || ok


echo "newuser #6: a text diff (clips, index.tsv, eval lines) lists every difference up to --max"
cp "$F/clips/index.tsv" "$F/i1.tsv"
awk -F'\t' 'BEGIN { OFS = "\t" } NR == 2 { $7 = $7 + 5; $13 = $13 * 2 } NR == 3 { $2 = "run" } { print }' "$F/clips/index.tsv" >"$F/i2.tsv"
printf 'extra\n' >>"$F/i2.tsv"
"$G" diff --tol 1e-6 "$F/i1.tsv" "$F/i2.tsv" >"$T/out.txt" 2>&1
[ $? -eq 1 ] && [ "$(grep -c '^line ' "$T/out.txt")" -eq 4 ] && ok || bad "#6 text diff showed $(grep -c '^line ' "$T/out.txt") of 4 differences: $(head -5 "$T/out.txt")"
[ "$(grep -c '^line 2, number [0-9]*: ' "$T/out.txt")" -eq 2 ] && grep -q "^line 3: 'jog" "$T/out.txt" && grep -q "^line 4: only in the second file" "$T/out.txt" && ok \
    || bad "#6 text diff: $(cat "$T/out.txt")"
"$G" diff --tol 1e-6 --max 2 "$F/i1.tsv" "$F/i2.tsv" >"$T/out.txt" 2>&1
[ "$(grep -c '^line ' "$T/out.txt")" -eq 2 ] && grep -q "the first 2 differences (--max 2)" "$T/out.txt" && ok || bad "#6 text diff --max 2: $(cat "$T/out.txt")"
expect 0 "" "$G" diff "$F/i1.tsv" "$F/clips/index.tsv"

echo "newuser #3: an output folder that cannot be written is refused up front (exit 2, naming the path)"
# each before any work: the input does not even exist (or is not read), so a late check would
# report the input instead
echo x >"$F/afile"
expect 2 "OUT .*nofolder/x.bvh: cannot write into the folder" "$G" convert "$F/missing.bvh" "$F/nofolder/x.bvh"
expect 2 "-o .*afile/x.bvh: cannot write into the folder" "$G" synth --action walk --seconds 600 -o "$F/afile/x.bvh"
expect 2 "-o .*nofolder/x.bvh: cannot write into the folder" "$G" simulate "$F/missing.xml" -o "$F/nofolder/x.bvh"
expect 2 "--latent .*nofolder/x.txt: cannot write into the folder" "$G" simulate "$F/missing.xml" -o "$F/x.bvh" --latent "$F/nofolder/x.txt"
expect 2 "--latent .*nofolder/l.svg: cannot write into the folder" "$G" plot "$F/missing.xml" --latent "$F/nofolder/l.svg"
expect 2 "--strip .*nofolder/s.svg: cannot write into the folder" "$G" plot "$F/missing.xml" --latent "$F/l.svg" --strip "$F/nofolder/s.svg"
# ... and every other command that writes a file (before reading its input: the model is missing)
expect 2 "-o .*nofolder/e.tsv: cannot write into the folder" "$G" eval "$F/missing.xml" -o "$F/nofolder/e.tsv"
expect 2 "-o .*nofolder/f.txt: cannot write into the folder" "$G" features "$F/missing.bvh" -o "$F/nofolder/f.txt"
expect 2 "--positions .*nofolder/p.tsv: cannot write into the folder" "$G" info "$F/missing.bvh" --positions "$F/nofolder/p.tsv"
expect 2 "-o .*nofolder/m.xml: cannot write into the folder" "$G" fit --matrix "$F/missing.txt" -o "$F/nofolder/m.xml"
expect 2 "-o .*nofolder/r.html: cannot write into the folder" "$G" report "$F/missing.xml" -d "$F" -o "$F/nofolder/r.html"
expect 2 "-o .*afile/c.bvh: cannot write into the folder" "$G" compose "$F/missing.xml" --script "walk" -o "$F/afile/c.bvh"
expect 2 "-o .*nofolder/t.csv: cannot write into the folder" "$G" track "$F/missing.xml" "$F/missing.bvh" -o "$F/nofolder/t.csv"
expect 2 "--svg .*nofolder/t.svg: cannot write into the folder" "$G" track "$F/missing.xml" "$F/missing.bvh" --svg "$F/nofolder/t.svg"
expect 2 "-o .*nofolder/p.txt: cannot write into the folder" "$G" particles "$F/missing.xml" -o "$F/nofolder/p.txt"
absent "$F/l.svg" "plot refused"
absent "$F/x.bvh" "simulate refused"
# and a writable folder still works
expect 0 "" "$G" convert "$F/walk.bvh" "$F/conv.bvh"

echo "newuser #2: every time flag accepts seconds: simulate --steps, plot --lead (at the model's 30 fps)"
expect 0 "" "$G" simulate "$F/m.xml" --steps 2s -o "$F/s2.bvh"
grep -q '^Frames: 60$' "$F/s2.bvh" && ok || bad "#2 simulate --steps 2s at 30 fps: $(grep '^Frames' "$F/s2.bvh")"
expect 0 "" "$G" simulate "$F/m.xml" --steps 45 -o "$F/s3.bvh"
grep -q '^Frames: 45$' "$F/s3.bvh" && ok || bad "#2 simulate --steps 45: $(grep '^Frames' "$F/s3.bvh")"
expect 2 "--steps expects" "$G" simulate "$F/m.xml" --steps 0 -o "$F/s4.bvh"
expect 0 "" "$G" plot "$F/m.xml" --strip "$F/lead.svg" --lead 0.2s
grep -q " 6 source and 6 target frames around them" "$F/lead.svg" && ok || bad "#2 plot --lead 0.2s: $(grep -o '[0-9]* source and [0-9]* target frames' "$F/lead.svg")"
expect 2 "--lead expects" "$G" plot "$F/m.xml" --strip "$F/lead2.svg" --lead 1.5x
