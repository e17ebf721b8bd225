# Authoring (src/cli/cmd_report.c, cmd_compose.c): the report page and composed clips, on the small
# model 20-pipeline.sh built ($P/model.xml, clips in $P/clips).
A=$T/author
mkdir -p "$A"

# report: usage errors (exit 2, nothing written), a missing index (exit 1, nothing written)
expect 0 "^Usage: gpmgm report" "$G" help report
expect 2 "-o REPORT.html is required" "$G" report "$P/model.xml" -d "$P/clips"
expect 2 "nothing to show" "$G" report "$P/model.xml" -o "$A/r.html"
expect 2 "expected one model file" "$G" report -d "$P/clips" -o "$A/r.html"
expect 1 "gpmgm report: .*nowhere/index.tsv" "$G" report "$P/model.xml" -d "$A/nowhere" -o "$A/r.html"
expect 1 "expected refit" "$G" report "$P/fit.xml" -d "$P/clips" -o "$A/r.html"
absent "$A/r.html" "report errors"
# one preview per clip the index lists, deterministic, self-contained
expect 0 "" "$G" report "$P/model.xml" -d "$P/clips" -o "$A/r.html"
np=$(grep -c '<div class="preview"' "$A/r.html")
nclips=$(($(wc -l <"$P/clips/index.tsv") - 1))
[ "$np" = "$nclips" ] && ok || bad "report shows $np previews for $nclips clips"
grep -q '<svg' "$A/r.html" && ok || bad "report has no latent plot"
# each clip's eval figures, the floor slide among them
grep -q 'floor slide [0-9.]* m ([0-9.]* of the sources' "$A/r.html" && ok || bad "report shows no floor-slide figure"
if grep -Eq '(src|href)="?(https?:|//)|<link|@import' "$A/r.html"; then bad "report fetches something"; else ok; fi
expect 0 "" "$G" report "$P/model.xml" -d "$P/clips" -o "$A/r2.html"
cmp -s "$A/r.html" "$A/r2.html" && ok || bad "report is not byte-identical across runs"

# compose: usage errors; refused scripts name the step and leave no clip and no timing report
expect 0 "^Usage: gpmgm compose" "$G" help compose
expect 2 "give the script with --script TEXT or --script-file FILE" "$G" compose "$P/model.xml" -o "$A/c.bvh"
expect 2 "-o OUT.bvh is required" "$G" compose "$P/model.xml" --script "walk 1s"
expect 1 "step 2 \('jmup', script 1:10\): the model has no action 'jmup' \(it has walk, jog\)" \
    "$G" compose "$P/model.xml" --script "walk 1s, jmup" -o "$A/c.bvh"
printf 'walk 1s\n# then\njog 2x\n' >"$A/s1.txt"
expect 1 "s1.txt:3:5: expected a duration with a unit" "$G" compose "$P/model.xml" --script-file "$A/s1.txt" -o "$A/c.bvh"
expect 1 "step 2 \('walk', script 1:10\) repeats the action of step 1" "$G" compose "$P/model.xml" --script "walk 1s, walk 2s" -o "$A/c.bvh"
expect 1 "expected refit" "$G" compose "$P/fit.xml" --script "walk 1s, jog" -o "$A/c.bvh"
absent "$A/c.bvh" "refused scripts"
absent "$A/c.tsv" "refused scripts"
# a composed clip: BVH + timing report, one summary line, byte-identical for the same seed; it
# loads back, and the report shows it with its steps
expect 0 "compose: .*c.bvh: 2 steps, .* s \([0-9]+ frames at 30 fps\), 1 transitions" \
    "$G" compose "$P/model.xml" --script "walk 1s, jog" -o "$A/c.bvh"
head -1 "$A/c.tsv" | grep -q "^step	action	requested_start_s	start_s	requested_duration_s	duration_s	first_frame	frames	transition" && ok || bad "compose's timing report header"
[ "$(wc -l <"$A/c.tsv")" = 3 ] && ok || bad "compose's timing report has not one line per step"
expect 0 "^frames	[0-9]+" "$G" info "$A/c.bvh"
cp "$A/c.bvh" "$A/c1.bvh"
expect 0 "" "$G" compose -q "$P/model.xml" --script "walk 1s, jog" -o "$A/c.bvh"
cmp -s "$A/c.bvh" "$A/c1.bvh" && ok || bad "compose is not deterministic"
expect 0 "" "$G" report "$P/model.xml" --clip "$A/c.bvh" -o "$A/rc.html"
grep -q '"marks":\[\[0,' "$A/rc.html" && grep -q 'title="1: walk' "$A/rc.html" && ok || bad "report lacks the composed clip's steps"
# the composed clip's timing report lists every path it plays; eval judges it at each seam
awk -F'\t' 'NR > 1 && $13 != "-"' "$A/c.tsv" | grep -Eq ':[0-9]+:walk-jog-1' && ok || bad "compose's paths column lacks the switch"
# (per-clip verdicts go to -o; stdout has the one summary line)
"$G" eval "$P/model.xml" --clip "$A/c.bvh" -o "$A/c-eval.txt" >/dev/null 2>&1
expect 0 "c.bvh seam 1 \(walk-jog-1\)" cat "$A/c-eval.txt"
grep -q 'seam 1: ' "$A/rc.html" && ok || bad "report lacks the composed clip's seam figures"
# its pose strip (plot --strip --clip): every frame drawn, in rows, a dashed seam where each path
# starts and where it ends, its frames black, the steps' frames in their actions' colours
expect 0 "" "$G" plot "$P/model.xml" --strip "$A/cs.svg" --clip "$A/c.bvh" --every 1 --per-row 12
nfig=$(grep -c 'class="pose"' "$A/cs.svg")
nfr=$(awk -F'\t' 'NR > 1 { s += $8 } END { print s }' "$A/c.tsv")
[ "$nfig" = "$nfr" ] && ok || bad "the composed clip's strip draws $nfig figures for its $nfr frames"
npath=$(awk -F'\t' 'NR > 1 && $13 != "-" { print $13 }' "$A/c.tsv" | tr ',' '\n' | grep -c .)
[ "$(grep -c 'class="seam"' "$A/cs.svg")" = $((2 * npath)) ] && ok || bad "the composed clip's strip lacks a seam at each path's ends"
plen=$(awk -F'\t' 'NR == 3 { print $10 }' "$A/c.tsv")
[ "$(grep -c 'class="pose" [^>]*stroke="#000000"' "$A/cs.svg")" = "$plen" ] && ok || bad "the strip's black figures are not the path's $plen frames"
[ "$(grep -c '<line x1=.*stroke="#bbbbbb"' "$A/cs.svg")" = $(((nfr + 11) / 12)) ] && ok || bad "the strip is not in rows of 12"
expect 2 "--clip is for --strip" "$G" plot "$P/model.xml" --latent "$A/l.svg" --clip "$A/c.bvh"
expect 1 "expected a composed clip" "$G" plot "$P/model.xml" --strip "$A/cs2.svg" --clip "$A/c.tsv"
absent "$A/cs2.svg" "a refused strip"
