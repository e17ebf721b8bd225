# gpmgm particles: the rollout figures and reachability, on a small fit of the synth clips.
expect 0 "Usage: gpmgm particles" "$G" particles --help
expect 0 "--n N .*\[256\]" "$G" particles --help
expect 0 "--noise S .*\[1\]" "$G" particles --help
expect 2 "expected one model file" "$G" particles
expect 2 "--n expects" "$G" particles --n 0 m.xml
expect 2 "--noise expects a number >= 0" "$G" particles --noise -1 m.xml
expect 1 "cannot open" "$G" particles "$T/missing.xml"
"$G" synth --action walk --seconds 1.5 --seed 1 -o "$T/pw.bvh" -q
"$G" synth --action jog --seconds 1.5 --seed 2 -o "$T/pj.bvh" -q
"$G" fit --action walk "$T/pw.bvh" --action jog "$T/pj.bvh" --iters 30 -q -o "$T/pfit.xml"
expect 0 "^rollout	action=walk	frames=45	moving=" "$G" particles "$T/pfit.xml" --rollout-only
expect 0 "^reach	from=walk	to=jog	reached=" "$G" particles "$T/pfit.xml" --n 16 --steps 20
# seeded: the same seed, the same report; written atomically with -o
"$G" particles "$T/pfit.xml" --n 16 --steps 20 --seed 3 -o "$T/p1.txt"
"$G" particles "$T/pfit.xml" --n 16 --steps 20 --seed 3 -o "$T/p2.txt"
expect 0 "" cmp "$T/p1.txt" "$T/p2.txt"
expect 0 "16 particles per action, 20 steps" cat "$T/p1.txt"
# --constrain-weight auto: a search on the criterion that says what it chose (or that none met it)
"$G" endpoints "$T/pfit.xml" -q -o "$T/pep.xml"
"$G" constrain "$T/pep.xml" --constrain-weight auto --constrain-iters 10 -v -o "$T/pcon.xml" 2>"$T/pcon.err"
expect 0 "constrain-weight auto( chose [0-9e+.]+|: criterion not met)" "$G" constrain "$T/pep.xml" --constrain-weight auto \
    --constrain-iters 10 -o "$T/pcon1.xml"
expect 0 "constrain-weight auto( chose [0-9e+.]+|: criterion not met)" cat "$T/pcon.err"
# the stage's closing line names the weight kept, not the last one tried
"$G" constrain "$T/pep.xml" --constrain-weight auto --constrain-iters 10 -o "$T/pcon4.xml" 2>"$T/pcon4.err"
expect 0 "^gpmgm constrain: .*kept weight [0-9e+.]+ \\((the smallest|the default)" tail -n 1 "$T/pcon4.err"
expect 0 "weight 100: \(a\) [0-9.e+-]+, \(b\) x[0-9.]+ / x[0-9.]+ \(held out" cat "$T/pcon.err"
# the summary names every weight it tried, and (c) where (a) and (b) held
expect 0 "the fit: walk -> jog [0-9.]+%, jog -> walk [0-9.]+%" "$G" constrain "$T/pep.xml" --constrain-weight auto \
    --constrain-iters 10 -o "$T/pcon3.xml"
expect 0 'stage="constrained"' cat "$T/pcon.xml"
expect 0 "meeting the criterion \(README\), else the default \[1000\]" "$G" help constrain
expect 2 "--constrain-weight expects a number >= 0" "$G" constrain "$T/pep.xml" --constrain-weight x -o "$T/pcon2.xml"
