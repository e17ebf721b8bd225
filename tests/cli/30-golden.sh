# Golden regression: a small fit of the project's own synth clips against tests/data/golden/.
# Models are compared with `gpmgm diff --tol` (BLAS kernels change last bits between CPUs). On a
# mismatch the new model is written next to the golden one as NAME.new with the command to look
# at it; `make test REDO=1` rewrites the golden files on purpose.
case $G in /*) GA=$G ;; *) GA=$(pwd)/$G ;; esac
golden() { # name gpmgm-args... (run inside $T, so the model records the clips' names as given)
    name=$1; shift
    gold=tests/data/golden/$name.xml
    (cd "$T" && "$GA" "$@" --no-provenance -q -o "$name.xml") 2>"$T/$name.err" || { bad "golden $name: gpmgm $* failed"; sed 's/^/    /' "$T/$name.err" | head -3; return; }
    if [ "${REDO:-}" = 1 ]; then cp "$T/$name.xml" "$gold"; ok; return; fi
    if [ ! -f "$gold" ]; then bad "golden $name: $gold missing (make test REDO=1 writes it)"; return; fi
    if "$G" diff --tol 1e-5 "$gold" "$T/$name.xml" >"$T/$name.diff" 2>&1; then ok; else
        cp "$T/$name.xml" "$gold.new"
        bad "golden $name: $(cat "$T/$name.diff") (see: $G diff $gold $gold.new)"
    fi
}
"$G" synth --action walk --seconds 1 --seed 1 -o "$T/gw.bvh"
"$G" synth --action jog --seconds 1 --seed 2 --start 150,0 -o "$T/gj.bvh"
golden fit-synth fit --action walk gw.bvh --action jog gj.bvh --iters 20
