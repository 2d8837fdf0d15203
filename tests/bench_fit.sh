# tests/bench_fit.sh - sourced by tests/bench.sh: stage fit on a 2-minute
# 240 Hz recording (the demo instructor's: 40 windows of 3 s, 30 of them
# fitted, the six coefficients free), on 2 threads (target < 60 s) and on
# one, same input, same run: the ratio is the parallel Jacobian's speed-up.
C=configs/demo/instructor.yaml
if "$B/synth" -q --config "$C" "$W/fit.mvnx" && "$B/xsens2h5" -q "$W/fit.mvnx" "$W/fit.h5" &&
   "$B/euler" -q "$W/fit.h5"; then
    r2=$(measure "$B/fit" --force --config "$C" --set fit.threads=2 "$W/fit.h5")
    it=$(sed -n 's/.*\(converged\|stopped\) after \([0-9]*\) iterations (\([0-9]*\) flights.*/\2 iterations, \3 flights of the fit windows/p' "$W/.err")
    echo "fit, 2 min at 240 Hz, 6 free coefficients, 2 threads: $r2 (wall s, peak kB; target < 60 s); $it"
    r1=$(measure "$B/fit" --force --config "$C" --set fit.threads=1 "$W/fit.h5")
    echo "fit, the same on 1 thread: $r1 (wall s, peak kB); speed-up $(echo "$r1 $r2" | awk '{ printf "%.2f", $1 / $3 }')x on 2 threads"
else
    echo "bench fit: cannot make the recording"
fi
