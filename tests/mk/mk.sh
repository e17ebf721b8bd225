# tests/mk/mk.sh: tests of the make fragment pipeline/gpmgm.mk, sourced by tests/cli/20-pipeline.sh
# (inside tests/cli.sh: uses its T, G, ok, bad, expect). Part 1 runs `make -j2` over the fragment
# with a stand-in gpmgm (tests/mk/gpmgm-stub.sh) behind a stand-in launcher (tests/mk/launcher.sh)
# and checks what reran after each change; part 2 runs the real pipeline through the fragment on
# synth clips when every stage is in the binary (else a loud SKIP).
MK_ROOT=$(pwd)
MK_D=$T/mk
MK_ALL="fit endpoints constrain interpolate project graph prune refit export"
mkdir -p "$MK_D/data/clips"
for c in walk1 walk2 jog unused; do echo "$c" >"$MK_D/data/clips/$c.bvh"; done
cat >"$MK_D/data/actions.txt" <<'ACT'
# actions for the make-fragment test; paths are relative to this file's folder
walk clips/walk1.bvh
walk clips/walk2.bvh:1-20   # a frame range

jog  clips/jog.bvh:5-
ACT
cat >"$MK_D/Makefile" <<MK
ACTIONS = data/actions.txt
OUT = out
include $MK_ROOT/pipeline/gpmgm.mk
MK

# mk_make ARGS...: make in $MK_D (the outer make's flags and jobserver kept out), logs reset first.
mk_make() {
    : >"$MK_D/log"; : >"$MK_D/log.args"; : >"$MK_D/launch.log"
    (cd "$MK_D" && MK_LOG="$MK_D/log" MK_LAUNCH_LOG="$MK_D/launch.log" \
        env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL -u GPMGM make --no-print-directory -j2 \
        GPMGM="sh $MK_ROOT/tests/mk/gpmgm-stub.sh" RUN="sh $MK_ROOT/tests/mk/launcher.sh" "$@") \
        >"$MK_D/make.out" 2>&1
}
mk_ran() { tr '\n' ' ' <"$MK_D/log" | sed 's/ $//'; }
# mk_check WHAT WANT: the commands the last make ran, in order, must be WANT.
mk_check() {
    if [ "$(mk_ran)" = "$2" ]; then ok; else bad "mk $1: ran '$(mk_ran)', want '$2'"; sed 's/^/    /' "$MK_D/make.out" | head -5; fi
}
# mk_touch FILE: a strictly newer mtime than anything written so far.
mk_touch() { sleep 0.01; touch "$MK_D/$1"; }

if ! command -v make >/dev/null 2>&1; then
    echo "SKIP mk: make not found"
else
    mk_make gpmgm-all
    if [ $? = 0 ]; then ok; else bad "mk: first make -j2 failed"; sed 's/^/    /' "$MK_D/make.out" | head -5; fi
    mk_check "first run" "$MK_ALL"
    # the launcher saw every stage call, each a full gpmgm command line
    if [ "$(wc -l <"$MK_D/launch.log")" -eq 9 ] && [ "$(grep -c "gpmgm-stub.sh [a-z]* " "$MK_D/launch.log")" -eq 9 ]; then ok
    else bad "mk: launcher recorded $(wc -l <"$MK_D/launch.log") calls, want 9"; fi
    for f in fit endpoints constrain interpolate project graph prune refit; do
        [ -f "$MK_D/out/$f.xml" ] && ok || bad "mk: out/$f.xml not made"
    done
    [ -f "$MK_D/out/clips/index.tsv" ] && [ -f "$MK_D/out/clips/walk-jog-0.bvh" ] && ok || bad "mk: export outputs missing"
    expect 0 "fit --actions data/actions.txt -o out/fit.xml" cat "$MK_D/log.args"
    expect 0 "export out/refit.xml -d out/clips -o out/clips/index.tsv" cat "$MK_D/log.args"

    mk_make gpmgm-all; mk_check "second run" ""
    [ "$(wc -l <"$MK_D/launch.log")" -eq 0 ] && ok || bad "mk: second run launched jobs"
    (cd "$MK_D" && env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL make -q GPMGM=false gpmgm-all) && ok || bad "mk: make -q says out of date"

    mk_touch data/clips/walk2.bvh; mk_make gpmgm-all; mk_check "touch a clip with a range" "$MK_ALL"
    mk_touch data/clips/jog.bvh; mk_make gpmgm-all; mk_check "touch a clip with an open range" "$MK_ALL"
    mk_touch data/clips/walk1.bvh; mk_make gpmgm-all; mk_check "touch a plain clip" "$MK_ALL"
    mk_touch data/clips/unused.bvh; mk_make gpmgm-all; mk_check "touch a clip not listed" ""
    mk_touch data/actions.txt; mk_make gpmgm-all; mk_check "touch the actions file" "$MK_ALL"
    mk_touch out/project.xml; mk_make gpmgm-all; mk_check "touch project.xml" "graph prune refit export"
    mk_touch out/refit.xml; mk_make gpmgm-all; mk_check "touch refit.xml" "export"
    mk_touch out/endpoints.xml; mk_make out/graph.xml; mk_check "one stage target" "constrain interpolate project graph"
    mk_make gpmgm-all; mk_check "the rest" "prune refit export"

    # a failing stage leaves its old target, make stops, the next run resumes there
    mk_touch out/interpolate.xml
    cp "$MK_D/out/graph.xml" "$MK_D/graph.before"
    MK_FAIL=graph mk_make gpmgm-all
    if [ $? != 0 ]; then ok; else bad "mk: make succeeded although graph failed"; fi
    mk_check "failing graph" "project graph"
    cmp -s "$MK_D/out/graph.xml" "$MK_D/graph.before" && ok || bad "mk: failed graph changed graph.xml"
    [ -z "$(find "$MK_D/out" -name '*.tmp')" ] && ok || bad "mk: temp file left behind"
    mk_make gpmgm-all; mk_check "resume after failure" "graph prune refit export"

    # flags: GPMGM_FLAGS reach every stage, per-stage flags only theirs
    mk_make -B GPMGM_FLAGS="-S 7" GPMGM_GRAPH_FLAGS="--k-nearest 3" GPMGM_FIT_FLAGS="--iters 5" gpmgm-all
    mk_check "make -B" "$MK_ALL"
    [ "$(grep -c -- '-S 7' "$MK_D/log.args")" -eq 9 ] && ok || bad "mk: GPMGM_FLAGS not given to all 9 stages"
    [ "$(grep -c -- '--k-nearest 3' "$MK_D/log.args")" -eq 1 ] && grep -q '^graph .*--k-nearest 3' "$MK_D/log.args" && ok \
        || bad "mk: GPMGM_GRAPH_FLAGS not given to graph alone"
    grep -q '^fit .*--iters 5' "$MK_D/log.args" && [ "$(grep -c -- '--iters 5' "$MK_D/log.args")" -eq 1 ] && ok \
        || bad "mk: GPMGM_FIT_FLAGS not given to fit alone"

    # a missing clip is a make error before anything runs
    mv "$MK_D/data/clips/jog.bvh" "$MK_D/jog.away"
    mk_make gpmgm-all
    if [ $? != 0 ] && grep -q "jog.bvh" "$MK_D/make.out"; then ok; else bad "mk: a missing clip was not an error"; fi
    mk_check "missing clip" ""
    mv "$MK_D/jog.away" "$MK_D/data/clips/jog.bvh"
    mk_make gpmgm-clean
    [ ! -e "$MK_D/out/fit.xml" ] && [ ! -e "$MK_D/out/clips" ] && ok || bad "mk: gpmgm-clean left outputs"
fi
