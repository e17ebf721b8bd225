#!/bin/sh
# make demo: the main job on the project's own embedded example.
# Makes walk and jog clips with `gpmgm synth`, then runs the pipeline on them. Outputs go to
# examples/out/ (ignored by git).
set -eu
G=${1:-build/gpmgm}
O=${DEMO_OUT:-examples/out}
mkdir -p "$O"
# replace_if_changed FILE: FILE.tmp becomes FILE only when it differs, so a second demo finds every
# clip (and so every stage) up to date and make does nothing
replace_if_changed() { if cmp -s "$1.tmp" "$1"; then rm -f "$1.tmp"; else mv "$1.tmp" "$1"; fi; }
"$G" synth --action walk --seconds 4 --fps 30 --seed 1 -o "$O/walk.bvh.tmp" && replace_if_changed "$O/walk.bvh"
"$G" synth --action jog --seconds 4 --fps 30 --seed 2 --start 150,0 -o "$O/jog.bvh.tmp" && replace_if_changed "$O/jog.bvh"

# ---- pipeline (helper "mk"): the whole pipeline on the example clips through the make fragment
# pipeline/gpmgm.mk (examples/Makefile), one stage per model file, then plots. ------------------
case $G in /*) GA=$G ;; *) GA=$(pwd)/$G ;; esac
case $O in /*) OA=$O ;; *) OA=$(pwd)/$O ;; esac
printf '# the demo clips (gpmgm synth)\nwalk walk.bvh\njog  jog.bvh\n' >"$O/actions.txt.tmp"
replace_if_changed "$O/actions.txt"
# one line per stage that runs (the fragment's recipes are silent unless V=1), then eval's summary
env -u MAKEFLAGS -u MFLAGS make --no-print-directory -C examples GPMGM="$GA" ACTIONS="$OA/actions.txt" OUT="$OA/pipeline" all
"$G" eval "$O/pipeline/refit.xml" -d "$O/pipeline/clips" -o "$O/pipeline/eval.txt"
echo "demo: clips $O/walk.bvh $O/jog.bvh; every stage's model, transition clips (clips/index.tsv) and plots in $O/pipeline/, eval.txt the verdict per clip; README \"The three methods on real data\" explains eval's figures"
# ---- end pipeline --------------------------------------------------------------------------------
# ---- authoring (helper "author"): a clip from an action script and the page of every clip -------
# (compose printed its summary line above; the per-seam verdicts of the composed clip go to a file)
"$G" eval "$O/pipeline/refit.xml" --clip "$O/pipeline/composed.bvh" -o "$O/pipeline/composed-eval.txt" >/dev/null
echo "demo: composed clip $O/pipeline/composed.bvh (timing report composed.tsv, verdicts composed-eval.txt, pose strip composed-strip.svg); open $O/pipeline/report.html to see every transition and the composed clip moving"
# ---- end authoring -------------------------------------------------------------------------------
