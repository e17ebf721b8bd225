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
