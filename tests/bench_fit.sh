# tests/bench_fit.sh - sourced by tests/bench.sh: stage fit on a 2-minute
# 240 Hz recording (the demo instructor's: 40 windows of 3 s, 30 of them
# fitted, the six coefficients free), on 2 threads (target < 60 s) and on
# one, same input, same run: the ratio is the parallel Jacobian's speed-up.
C=configs/demo/instructor.yaml
if "$B/synth" -q --config "$C" "$W/fit.mvnx" && "$B/xsens2h5" -q "$W/fit.mvnx" "$W/fit.h5" &&
   "$B/euler" -q "$W/fit.h5"; then
    echo "fit: load average before: $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null) ($(nproc) cores)"
    r2=$(measure "$B/fit" --force --config "$C" --set fit.threads=2 "$W/fit.h5")
    it=$(sed -n 's/.*\(converged\|stopped\) after \([0-9]*\) iterations (\([0-9]*\) flights.*/\2 iterations, \3 flights of the fit windows/p' "$W/.err")
    echo "fit, 2 min at 240 Hz, 6 free coefficients, 2 threads: $r2 (wall s, peak kB; target < 60 s); $it"
    r1=$(measure "$B/fit" --force --config "$C" --set fit.threads=1 "$W/fit.h5")
    echo "fit, the same on 1 thread: $r1 (wall s, peak kB); speed-up $(echo "$r1 $r2" | awk '{ printf "%.2f", $1 / $3 }')x on 2 threads"
else
    echo "bench fit: cannot make the recording"
fi

# Are the standard errors honest?  8 synthetic 40 s recordings (seeds
# 1..8) flown by a truth with C_D, C_L, C_yaw, C_roll planted 29-40 % away
# (configs/subjects/instructor_truth.yaml), tunnel air speed 48 m/s known,
# the six coefficients free: z = log(fitted / truth) / standard error for
# each; about 95 % should lie within 2 if the errors are calibrated.
: > "$W/cal_z.txt"
for seed in 1 2 3 4 5 6 7 8; do
    rm -f "$W/cal.h5"
    "$B/synth" -q --config "$C" --set synth.seed=$seed --set synth.duration=40 "$W/cal.mvnx" &&
        "$B/xsens2h5" -q "$W/cal.mvnx" "$W/cal.h5" && "$B/euler" -q "$W/cal.h5" &&
        "$B/fit" -q --config "$C" "$W/cal.h5" || { echo "bench fit: calibration seed $seed failed"; continue; }
    "$B/bfq" dump "$W/cal.h5" /fit/coefficients /fit/truth_coefficients /fit/std_error |
        head -n 6 | awk '{ print log($1 / $2) / $3 }' >> "$W/cal_z.txt"
done
awk '{ n++; a = $1 < 0 ? -$1 : $1; if (a <= 1) n1++; if (a <= 2) n2++; if (a > m) m = a; s += $1 * $1 }
     END { if (n) printf "fit, standard errors on 8 recordings x 6 coefficients: %d of %d within 1 s.e. (%.0f %%), %d within 2 (%.0f %%), RMS z %.2f, largest |z| %.2f\n",
                         n1, n, 100 * n1 / n, n2, 100 * n2 / n, sqrt(s / n), m }' "$W/cal_z.txt"
