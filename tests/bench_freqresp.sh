# tests/bench_freqresp.sh - sourced by tests/bench.sh: the default full
# frequency sweep (0.01-100 rad/s, 10 points per decade, amplitudes 0.1 and
# 0.3 rad, step halving) of the Instructor's published PC1 on the skydiver,
# on 2 threads; target under 60 s wall.
cat > "$W/freqresp.yaml" <<YAML
freqresp:
  threads: 2
  step: {enabled: false}
  plants:
    instructor_pc1:
      pattern: {file: $(pwd)/tests/data/published_patterns.yaml, name: instructor.PC1, normalize: true}
      neutral: box
YAML
rm -f "$W/freqresp.h5"
if r=$(measure "$B/freqresp" -q --config "$W/freqresp.yaml" "$W/freqresp.h5"); then
    set -- $r
    sim=$("$B/bfq" dump "$W/freqresp.h5" /freqresp/instructor_pc1/cost/total_sim_seconds)
    evals=$("$B/bfq" dump "$W/freqresp.h5" /freqresp/instructor_pc1/cost/rhs_evals | awk '{ s += $1 } END { printf "%.0f", s }')
    echo "freqresp: default sweep (41 frequencies x 2 amplitudes, 2 threads): wall $1 s, peak $2 kB, simulated $(printf %.0f "$sim") s ($(awk -v s="$sim" -v w="$1" 'BEGIN { printf "%.0f", s / w }')x real time), $evals RHS evaluations"
else
    echo "freqresp: benchmark failed:"; tail -n 5 "$W/.err"
fi
