# gpmgm fit (matrix path): exit codes, the objective line, no partial output on failure.
PEERS_GPDM=${PEERS_DIR:-../shared/peers}/gpdm
expect 0 "Usage: gpmgm fit" "$G" fit --help
expect 0 "--iters N .*\[1000\]" "$G" fit --help
expect 2 "--matrix is required" "$G" fit -o "$T/fit.xml"
expect 2 "--theta expects 3 positive numbers" "$G" fit --matrix x.txt --theta 1,2 -o "$T/fit.xml"
expect 2 "exclude each other" "$G" fit --matrix x.txt --lambda 2 --balanced -o "$T/fit.xml"
expect 1 "cannot open" "$G" fit --matrix "$T/missing.txt" -o "$T/fit.xml"
absent "$T/fit.xml" "fit of a missing matrix"
printf '1 2\n3\n' > "$T/ragged.txt"
expect 1 "ragged.txt:2: expected 2 values as on line 1, found 1" "$G" fit --matrix "$T/ragged.txt" -o "$T/fit.xml"
absent "$T/fit.xml" "fit of a ragged matrix"
# The reference is 4839.203377930797; BLAS kernels move the last digit (...0799 on one CPU, ...0800 on another).
if [ -f "$PEERS_GPDM/Y_train_centered.txt" ]; then
    expect 0 "objective start=4839.203377930[78][0-9]* end=4839.203377930[78]" "$G" fit \
        --matrix "$PEERS_GPDM/Y_train_centered.txt" --init-x "$PEERS_GPDM/X_init_pca.txt" \
        --objective reference --theta 1,1,2.718281828459045 --thetad 0.9,1,0.1,2.718281828459045 --lambda 1 --iters 0 -o "$T/fit.xml"
    expect 0 "<gpmgm-model" cat "$T/fit.xml"
    expect 0 "objective start=" "$G" fit --matrix "$PEERS_GPDM/Y_train_centered.txt" --objective reference --segments 0,65 \
        --iters 5 --balanced -o "$T/fit2.xml"
    expect 2 "sequence 2 \(rows 129..129\)" "$G" fit --matrix "$PEERS_GPDM/Y_train_centered.txt" --segments 0,129 -o "$T/fit3.xml"
    absent "$T/fit3.xml" "fit with a one-row sequence"
else
    echo "SKIP fit: PEERS_DIR not found ($PEERS_GPDM)"
fi
# progress like the clip form: at the default verbosity one summary line, not one per iteration
awk 'BEGIN { for (t = 0; t < 40; t++) { for (k = 0; k < 4; k++) printf "%.5f ", sin(0.2 * t + k); print "" } }' >"$T/cyc.txt"
"$G" fit --matrix "$T/cyc.txt" --iters 30 -o "$T/cyc.xml" 2>"$T/cyc.err"
n=$(grep -c "iteration [0-9]*/30" "$T/cyc.err")
[ "$n" = 0 ] && grep -q "^gpmgm fit: 40 x 4 rows" "$T/cyc.err" && ok || bad "matrix fit printed $n iteration lines: $(head -c 300 "$T/cyc.err")"
