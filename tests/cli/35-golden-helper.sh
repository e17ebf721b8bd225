# The golden helper (tests/golden.sh) can fail: a value changed beyond the tolerance, an element,
# attribute, joint or key renamed, a frame dropped each fail it and leave NAME.new; a change
# within the tolerance passes; an empty REDO (what `make test` passes when REDO is not given)
# compares as usual, and only REDO=1 rewrites. The unit tests' format goldens go through it too:
# test_model on a copy of its golden files fails when one is corrupted and REDO=1 restores it.
case $G in /*) GA=$G ;; *) GA=$(pwd)/$G ;; esac
GH=$T/golden-helper
mkdir -p "$GH"
gh() { GPMGM=$GA sh tests/golden.sh "$@"; } # runs with the caller's REDO
# gh_case WANT-EXIT WHAT SRC SED-EXPR [golden.sh options]: golden = SRC edited by SED-EXPR, new = SRC
gh_case() {
    want=$1 what=$2 src=$3 ed=$4; shift 4
    g=$GH/gold.${src##*.}
    sed "$ed" "$src" >"$g"
    cmp -s "$g" "$src" && { bad "golden helper: $what: the edit changed nothing"; return; }
    rm -f "$g.new"
    REDO= gh "$@" "$g" "$src" 2>"$GH/err"
    got=$?
    if [ "$got" != "$want" ]; then bad "golden helper: $what: exit $got, want $want"; sed 's/^/    /' "$GH/err" | head -3; return; fi
    if [ "$want" = 1 ]; then
        if cmp -s "$g.new" "$src" && ! cmp -s "$g" "$src"; then ok; else bad "golden helper: $what: no $g.new or the golden changed"; fi
    else
        ok
    fi
}
M=tests/data/golden/fit-synth.xml C=tests/data/golden/demo-walk-jog-1.bvh E=tests/data/golden/demo-eval.tsv
gh_case 1 "model value beyond tol" $M '269s/<theta>1 1 100</<theta>1 1 100.1</' --tol 1e-5
gh_case 0 "model value within tol" $M '269s/<theta>1 1 100</<theta>1 1 100.0000001</' --tol 1e-5
gh_case 1 "model element renamed" $M 's/<theta>\(.*\)<\/theta>/<thetax>\1<\/thetax>/' --tol 1e-5
gh_case 1 "model attribute renamed" $M '3s/ iterations=/ iters=/' --tol 1e-5
gh_case 1 "clip value beyond tol" $C '150s/^\([0-9-]*\)\.\([0-9]\)/\1.9\2/' --tol 1e-4
gh_case 0 "clip value within tol" $C '150s/^\([0-9-]*\.[0-9]*\) /\11 /' --tol 1e-1  # one more digit: 1e-7 off, whatever the value
gh_case 1 "clip joint renamed" $C 's/JOINT LeftLeg$/JOINT LeftKnee/' --tol 1e-4
gh_case 1 "clip frame dropped" $C '$d' --tol 1e-4
gh_case 1 "clip frame count" $C 's/^Frames: \([0-9]*\)/Frames: 1\1/' --tol 1e-4
gh_case 1 "eval key renamed" $E 's/seam_vel_ratio=/seam_velocity_ratio=/' --tol 2e-4
gh_case 1 "eval value beyond tol" $E 's/plaus_all=0\.\([0-9]\)/plaus_all=0.1\1/' --tol 2e-4
gh_case 1 "exact: one byte" $M '3s/seed="1"/seed="1" /' --exact

# REDO: empty compares (and fails on the corrupted golden), 1 rewrites it
sed '269s/<theta>1 1 100</<theta>1 1 100.1</' $M >"$GH/redo.xml"
REDO= gh --tol 1e-5 "$GH/redo.xml" $M 2>/dev/null && bad "golden helper: REDO= (empty) accepted a corrupted golden" || ok
cmp -s "$GH/redo.xml" $M && bad "golden helper: REDO= (empty) rewrote the golden" || ok
REDO=0 gh --tol 1e-5 "$GH/redo.xml" $M 2>/dev/null && bad "golden helper: REDO=0 accepted a corrupted golden" || ok
REDO=1 gh --tol 1e-5 "$GH/redo.xml" $M 2>/dev/null && cmp -s "$GH/redo.xml" $M && [ ! -e "$GH/redo.xml.new" ] && ok \
    || bad "golden helper: REDO=1 did not rewrite the golden"
rm -f "$GH/missing.xml"
expect 1 "missing \(make test REDO=1 writes it\)" env GPMGM="$GA" sh tests/golden.sh "$GH/missing.xml" $M

# A unit test's format golden, through the same helper: test_model in a copy of its data
TM=$GH/tm
mkdir -p "$TM/tests/data"
cp tests/golden.sh "$TM/tests/"
cp -R tests/data/model tests/data/bad "$TM/tests/data/"
sed -i 's/<theta>/<thetaa>/' "$TM/tests/data/model/small.xml"
TMB=$(cd "${BUILD:-build}" && pwd)/tests/test_model
if [ -x "$TMB" ]; then
    (cd "$TM" && REDO= GPM_TEST_CASE=test_golden "$TMB") >"$GH/tm.out" 2>&1 && bad "golden helper: test_model passed with a corrupted golden" || ok
    grep -q 'golden tests/data/model/small.xml: differs' "$GH/tm.out" && [ -f "$TM/tests/data/model/small.xml.new" ] && ok \
        || bad "golden helper: test_model did not report the corrupted golden"
    (cd "$TM" && REDO=1 GPM_TEST_CASE=test_golden "$TMB") >"$GH/tm.out" 2>&1 && ok || bad "golden helper: test_model REDO=1 failed"
    cmp -s "$TM/tests/data/model/small.xml" tests/data/model/small.xml && ok || bad "golden helper: test_model REDO=1 did not rewrite the golden"
else
    echo "SKIP golden helper: $TMB not built"
fi

# gpmgm diff itself: a model against a clip is a difference (1), an unreadable file a usage error (2)
expect 1 'is a model \(XML\) file' "$G" diff $M $C
expect 0 '' "$G" diff --tol 0 $C $C
expect 2 'diff' "$G" diff $C "$GH/no-such-file.bvh"
