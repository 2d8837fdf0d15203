# tests/bench_cohort.sh - sourced by tests/bench.sh: the cohort of 100
# sessions' summaries (copies of one small analysed session in 100
# folders, their stages up to date): the cohort stage's first run, its
# rerun with nothing changed (up to date: it still reads what it uses from
# every session to hash it), the cohort page and the cohort figures (the
# Fig. 6 overlay of 100 PC1 plants); then the pipeline's overhead per
# session when nothing changed: 10 short synthetic sessions (4 s at 60 Hz,
# six stages, their pages) run once, then again with every stage and page
# up to date, wall and CPU (user + sys of every process) per session.
bench_cohort() {
    local C=$W/cohort i t0 t1 t2
    rm -rf "$C" && mkdir -p "$C/o/s000"
    make -s build/tests/test_pca_stages >/dev/null 2>&1 &&
        build/tests/test_pca_stages --make-session "$C/o/s000/session.h5" 12 60 >/dev/null 2>&1 ||
        { echo "bench cohort: cannot make a session (build/tests/test_pca_stages)"; return 0; }
    printf 'sim:\n  runs:\n    recorded: {recorded: true, trim: 1}\nfreqresp:\n  omega: [0.5, 2]\n  amplitudes: [0.1]\n  trim: 1\n  step: {duration: 2}\n  plants:\n    pc1: {pattern: {pc: 1}}\n' >"$C/s.yaml"
    for i in pca sim freqresp; do "$B/$i" -q --config "$C/s.yaml" "$C/o/s000/session.h5" || { echo "bench cohort: $i failed"; return 0; }; done
    for i in $(seq -w 1 99); do mkdir -p "$C/o/s0$i" && cp "$C/o/s000/session.h5" "$C/o/s0$i/"; done
    echo "cohort stage, 100 sessions: $(measure "$B/cohort" "$C"/o/s*/session.h5 -o "$C/o/_cohort") (wall s, peak kB)"
    echo "cohort stage rerun, up to date: $(measure "$B/cohort" "$C"/o/s*/session.h5 -o "$C/o/_cohort") (wall s, peak kB)"
    grep -q 'up to date' "$W/.err" || echo "    (the rerun was NOT up to date)"
    echo "cohort page (report cohort), 100 sessions: $(measure "$B/report" cohort "$C/o/_cohort/cohort.h5" "$C/o") (wall s, peak kB)"
    echo "cohort figures (draw.sh: overlay of 100 plants, PCs against the reference): $(measure env BF_BIN="$B" plots/draw.sh "$C/o/_cohort/cohort.h5" "$C/o/_cohort") (wall s, peak kB)"

    # the pipeline's overhead per session when nothing changed
    mkdir -p "$C/p"
    for i in $(seq -w 1 10); do
        cat >"$C/p/b$i.yaml" <<EOF
name: b$i
subject: $(pwd)/configs/subjects/default.yaml
synth:
  seed: $i
  duration: 4
  rate: 60
  turns: {time: 2}
  turning:
    - pattern: {file: $(pwd)/configs/patterns/published.yaml, name: instructor.PC1, normalize: true}
plots: {figures: false}
pipeline:
  stages: [xsens2h5, euler, pca, similarity, sim, freqresp]
similarity: {n: [0, 1, 2, 45], trim: 1}
sim:
  runs:
    recorded: {recorded: true, trim: 1}
freqresp:
  omega: [0.5, 2]
  amplitudes: [0.1]
  trim: 1
  periods: 2
  step: {duration: 2}
  plants:
    pc1: {pattern: {pc: 1}}
EOF
    done
    env BF_BIN="$B" ./pipeline.sh -o "$C/p/out" --no-cohort "$C"/p/b*.yaml >/dev/null 2>&1 ||
        { echo "bench cohort: the pipeline on 10 sessions failed"; return 0; }
    t0=$(date +%s.%N)
    /usr/bin/time -f '%U %S' -o "$C/p/time" env BF_BIN="$B" ./pipeline.sh -o "$C/p/out" --no-cohort "$C"/p/b*.yaml >"$C/p/rerun.txt" 2>&1
    t1=$(date +%s.%N)
    t2=$(grep -c 'up to date' "$C/p/rerun.txt")
    awk -v a="$t0" -v b="$t1" -v u="$(cat "$C/p/time")" -v n="$t2" -v j="$(nproc)" 'BEGIN { split(u, c, " ")
        printf "pipeline rerun, nothing changed, 10 sessions (-j %d): %.2f s wall, %.3f s wall and %.3f s CPU a session (%d of 70 stages and pages up to date)\n",
               j, b - a, (b - a) / 10, (c[1] + c[2]) / 10, n }'
    echo "    (load average $(cut -d' ' -f1-3 /proc/loadavg))"
}
bench_cohort
