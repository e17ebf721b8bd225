#!/bin/sh
# make demo: the main job on the project's own embedded example.
# Makes walk and jog clips with `gpmgm synth`, then runs the pipeline on them. Outputs go to
# examples/out/ (ignored by git).
set -eu
G=${1:-build/gpmgm}
O=${DEMO_OUT:-examples/out}
mkdir -p "$O"
echo "== example clips (gpmgm synth): $O/walk.bvh, $O/jog.bvh"
"$G" synth --action walk --seconds 4 --fps 30 --seed 1 -o "$O/walk.bvh"
"$G" synth --action jog --seconds 4 --fps 30 --seed 2 --start 150,0 -o "$O/jog.bvh"
"$G" info "$O/walk.bvh" "$O/jog.bvh"
