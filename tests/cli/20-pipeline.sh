# The pipeline subcommands (src/cli/cmd_stage.c): help and defaults, usage errors (exit 2), actions
# files (errors name file:line), load errors, stage order; then the make fragment (tests/mk/mk.sh).
P=$T/pipe
mkdir -p "$P/sub"

# help: every subcommand, defaults from gpm_pipeline_opts_init, each lists the options it uses
for c in build endpoints constrain interpolate project graph prune refit export; do
    expect 0 "^Usage: gpmgm $c" "$G" help "$c"
done
expect 0 "--iters N +optimiser iterations \[300\]" "$G" help build
expect 0 "-S, --samples N .*\[30\]" "$G" help build
expect 0 "--paths-per-pair N .*\[1\]" "$G" help build
expect 0 "--keep-candidates .*\[off\]" "$G" help prune
expect 0 "or gpmgm \(latent motion graph\) \[gpmgm\]" "$G" help build
expect 0 "--k-nearest N .*\[8\]" "$G" help graph
expect 0 "--min-separation N .*\[10\]" "$G" help endpoints
expect 0 "--lead-in T .*\[30f\]" "$G" help export
expect 0 "--constrain-iters N .*\[200\]" "$G" help constrain
expect 0 "--max-candidates N .*\[300\]" "$G" help interpolate
expect 2 "--max-candidates expects an integer" "$G" interpolate "$P/in.xml" --max-candidates 0 -o "$P/e.xml"
if "$G" help graph | grep -q -- "--iters\|--lead-in\|--paths-per-pair"; then bad "help graph lists options of other stages"; else ok; fi
if "$G" help endpoints | grep -q -- "--k-nearest\|--fps"; then bad "help endpoints lists options of other stages"; else ok; fi

# usage errors: exit 2, nothing written
expect 2 "an input model is required" "$G" endpoints -o "$P/e.xml"
expect 2 "-o MODEL.xml is required" "$G" endpoints "$P/in.xml"
expect 2 "one input model expected, found a second" "$G" graph "$P/a.xml" "$P/b.xml" -o "$P/e.xml"
expect 2 "--k-nearest expects an integer" "$G" graph "$P/in.xml" --k-nearest x -o "$P/e.xml"
expect 2 "--method expects gpdm, tgpdm-mg or gpmgm, found 'foo'" "$G" graph "$P/in.xml" --method foo -o "$P/e.xml"
expect 2 "--samples expects an integer in \[1, 10000\]" "$G" interpolate "$P/in.xml" -S 0 -o "$P/e.xml"
expect 2 "--interp expects slerp or expmap" "$G" interpolate "$P/in.xml" --interp cubic -o "$P/e.xml"
expect 2 "--constrain-start expects fit or isomap, found 'pca'" "$G" constrain "$P/in.xml" --constrain-start pca -o "$P/e.xml"
expect 0 "--constrain-start S .*\[fit\]" "$G" help constrain
expect 2 "--fps expects a frame rate" "$G" build --fps 5000 --action walk x.bvh -o "$P/e.xml"
expect 2 "radius" "$G" graph "$P/in.xml" --k-nearest 0 -o "$P/e.xml"
expect 2 "-d DIR is required" "$G" export "$P/in.xml" -o "$P/i.tsv"
expect 2 "--action belongs to fit and build" "$G" endpoints "$P/in.xml" --action walk a.bvh -o "$P/e.xml"
expect 2 "-d belongs to export and build" "$G" prune "$P/in.xml" -d "$P/d" -o "$P/e.xml"
expect 2 "clips are required" "$G" build -o "$P/e.xml"
expect 2 "clip '.*a.bvh' comes before any --action" "$G" build "$P/a.bvh" --action walk "$P/b.bvh" -o "$P/e.xml"
expect 2 "--action walk has no clips" "$G" build --action walk --action jog "$P/b.bvh" -o "$P/e.xml"
expect 2 "--action jog has no clips" "$G" build --action jog "$P/a.bvh" --action walk "$P/b.bvh" --action jog -o "$P/e.xml"
expect 2 "--action walk has no clips" "$G" build --action walk "$P/a.bvh" --action walk --action jog "$P/b.bvh" -o "$P/e.xml"
expect 2 "--action expects a label" "$G" build --action 'w#k' "$P/b.bvh" -o "$P/e.xml"
expect 2 "exclude each other" "$G" build --actions "$P/acts.txt" --action walk "$P/b.bvh" -o "$P/e.xml"
expect 2 "--method gpdm has no transitions" "$G" build --method gpdm --actions "$P/acts.txt" -d "$P/d" -o "$P/e.xml"
expect 1 "cannot open clip '.*nope.bvh'" "$G" build --action walk "$P/nope.bvh" -o "$P/e.xml"
absent "$P/e.xml" "pipeline usage errors"

# the example clips
"$G" synth --action walk --seconds 3 --fps 30 --seed 1 -o "$P/sub/walk.bvh" >/dev/null 2>&1
"$G" synth --action jog --seconds 3 --fps 30 --seed 2 --start 150,0 -o "$P/sub/jog.bvh" >/dev/null 2>&1

# actions files: errors name file:line; paths are relative to the file's folder
printf '# c\n\nwalk walk.bvh\njog\n' >"$P/sub/a1.txt"
expect 1 "a1.txt:4: expected 'LABEL PATH\[:FIRST-LAST\]', found only the label 'jog'" "$G" build --actions "$P/sub/a1.txt" -o "$P/e.xml"
printf 'walk walk.bvh extra\n' >"$P/sub/a2.txt"
expect 1 "a2.txt:1: .*extra field 'extra'" "$G" build --actions "$P/sub/a2.txt" -o "$P/e.xml"
printf 'walk walk.bvh\njog nope.bvh # missing\n' >"$P/sub/a3.txt"
expect 1 "a3.txt:2: cannot open clip '.*sub/nope.bvh'" "$G" build --actions "$P/sub/a3.txt" -o "$P/e.xml"
printf 'walk walk.bvh:5-2\n' >"$P/sub/a4.txt"
expect 1 "a4.txt:1: expected PATH\[:FIRST-LAST\]" "$G" build --actions "$P/sub/a4.txt" -o "$P/e.xml"
printf '# only comments\n\n   \n' >"$P/sub/a5.txt"
expect 1 "a5.txt: expected at least one" "$G" build --actions "$P/sub/a5.txt" -o "$P/e.xml"
printf 'w@lk walk.bvh\n' >"$P/sub/a6.txt"
expect 1 "a6.txt:1: expected an action label" "$G" build --actions "$P/sub/a6.txt" -o "$P/e.xml"
expect 1 "missing.txt" "$G" build --actions "$P/missing.txt" -o "$P/e.xml"
absent "$P/e.xml" "actions file errors"

# load errors: gpmgm CMD: path:line: ..., exit 1, no output
expect 1 "^gpmgm endpoints: .*missing.xml" "$G" endpoints "$P/missing.xml" -o "$P/e.xml"
printf '<gpmgm-model version="1" stage="fit">\n<fit objective-start="x"/>\n' >"$P/bad.xml"
expect 1 "^gpmgm graph: .*bad.xml:[0-9]+: " "$G" graph "$P/bad.xml" -o "$P/e.xml"
expect 1 "^gpmgm export: .*bad.xml:[0-9]+: " "$G" export "$P/bad.xml" -d "$P/d"
absent "$P/e.xml" "load errors"
absent "$P/d" "export of a bad model"

# fit through build (--method gpdm stops there); a clip range; stage order enforced by the stages
printf '# test\nwalk walk.bvh:1-60\njog  jog.bvh   # whole clip\n' >"$P/sub/acts.txt"
expect 0 "build: fit +done in [0-9.]+ s" "$G" build --method gpdm --actions "$P/sub/acts.txt" --iters 5 -o "$P/fit.xml"
expect 0 'stage="fit"' cat "$P/fit.xml"
expect 0 "real [0-9.]+ s, CPU [0-9.]+ s, peak RSS [0-9.]+ MB" "$G" build -v --method gpdm --action walk "$P/sub/walk.bvh" \
    --action jog "$P/sub/jog.bvh:10-" --iters 2 --no-provenance -o "$P/fit2.xml"
if grep -q "<command>" "$P/fit2.xml"; then bad "--no-provenance kept the command line"; else ok; fi
expect 0 "sub/walk.bvh" cat "$P/fit.xml"
for c in constrain interpolate project graph prune refit; do
    expect 1 "^gpmgm $c: " "$G" "$c" "$P/fit.xml" -o "$P/e.xml"
done
expect 1 "^gpmgm export: " "$G" export "$P/fit.xml" -d "$P/d" -o "$P/d/index.tsv"
absent "$P/e.xml" "stage on a model at the wrong stage"
absent "$P/d/index.tsv" "export of a fit model"
expect 0 "<command>.*build --method gpdm" cat "$P/fit.xml"
expect 0 'stage="endpoints"' sh -c '"$1" endpoints - -o - <"$2"' sh "$G" "$P/fit.xml"
# constrain from the Isomap start: the stage prints the criterion's figures at -v
"$G" endpoints -q "$P/fit.xml" -o "$P/ep.xml"
expect 0 "constrain\] walk: reconstruction [0-9.e-]+ \(held out" "$G" constrain -v "$P/ep.xml" --constrain-start isomap \
    --constrain-iters 5 -o "$P/c.xml"
expect 0 'stage="constrained"' cat "$P/c.xml"

# the whole pipeline in memory, small settings: model, clips and index
expect 0 "build: export +done" "$G" build --actions "$P/sub/acts.txt" -S 10 --max-per-pair 1 --k-nearest 4 --iters 20 \
    --constrain-iters 20 -o "$P/model.xml" -d "$P/clips"
expect 0 'stage="refit"' cat "$P/model.xml"
# info on a model file: a summary of what it holds, not "unknown clip format"; path lines agree
# with the file's path count
expect 0 "^stage	refit$" "$G" info "$P/model.xml"
expect 0 "^action	2	jog	1 sequence, [0-9]+ frames, [0-9.]+ s$" "$G" info "$P/model.xml"
np=$(sed -n 's/.*<paths count="\([0-9]*\)".*/\1/p' "$P/model.xml")
ni=$("$G" info "$P/model.xml" | grep -c '^path	')
[ -n "$np" ] && [ "$ni" = "$np" ] && ok || bad "info lists $ni paths, the model holds ${np:-no count}"
expect 2 "--positions takes a clip, not a model file" "$G" info --positions "$P/pos.tsv" "$P/model.xml"
cp "$P/sub/acts.txt" "$P/sub/acts.xml"
expect 1 "acts.xml:1: not a gpmgm model file" "$G" info "$P/sub/acts.xml"
expect 0 "^clip" head -n 1 "$P/clips/index.tsv"
pn=$(ls "$P/clips" | grep -c '\.bvh$')
[ "$pn" -ge 2 ] && ok || bad "build -d wrote $pn clips, want >= 2"
# prune keeps only the candidates the kept paths run through (at most one per path here), unless
# --keep-candidates; the paths and clips are the same either way
nc=$(sed -n 's/.*<candidates count="\([0-9]*\)".*/\1/p' "$P/model.xml")
[ -n "$nc" ] && [ "$nc" -le "$pn" ] && ok || bad "build kept ${nc:-no} candidates for $pn paths"
expect 0 "build: export +done" "$G" build --actions "$P/sub/acts.txt" -S 10 --max-per-pair 1 --k-nearest 4 --iters 20 \
    --constrain-iters 20 --keep-candidates -o "$P/model-all.xml" -d "$P/clips-all"
na=$(sed -n 's/.*<candidates count="\([0-9]*\)".*/\1/p' "$P/model-all.xml")
[ -n "$na" ] && [ "$na" -gt "$nc" ] && ok || bad "--keep-candidates kept ${na:-no} candidates, without it $nc"
if diff -r "$P/clips" "$P/clips-all" >/dev/null; then ok; else bad "--keep-candidates changed the exported clips"; fi
echo x >"$P/afile"
expect 2 "afile" "$G" export "$P/model.xml" -d "$P/afile/sub"

. tests/mk/mk.sh
