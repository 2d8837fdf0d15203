#!/bin/sh
# bench_cohort: the cohort stage on 100 sessions' summaries (copies of one
# small analysed session in 100 folders): the first run, and a rerun with
# nothing changed (up to date: it reads every session to hash what it
# uses); and the pipeline's overhead per session when nothing changed
# (every stage and page up to date), on 10 short synthetic sessions.
set -u
B=${BF_BIN:-build/bin}
W=${BF_TMP:-build/tmp}/bench_cohort
rm -rf "$W" && mkdir -p "$W/o/s000"
build/tests/test_pca_stages --make-session "$W/o/s000/session.h5" 12 60 >/dev/null 2>&1 || { echo "bench_cohort: make build/tests/test_pca_stages first"; exit 1; }
printf 'sim:\n  runs:\n    recorded: {recorded: true, trim: 1}\nfreqresp:\n  omega: [0.5, 2]\n  amplitudes: [0.1]\n  trim: 1\n  step: {duration: 2}\n  plants:\n    pc1: {pattern: {pc: 1}}\n' >"$W/s.yaml"
for s in pca sim freqresp; do "$B/$s" -q --config "$W/s.yaml" "$W/o/s000/session.h5" || exit 1; done
for i in $(seq -w 1 99); do mkdir -p "$W/o/s0$i" && cp "$W/o/s000/session.h5" "$W/o/s0$i/"; done
t0=$(date +%s.%N); "$B/cohort" -q "$W"/o/s*/session.h5 -o "$W/c" || exit 1; t1=$(date +%s.%N)
"$B/cohort" "$W"/o/s*/session.h5 -o "$W/c" 2>"$W/u.txt"; t2=$(date +%s.%N)
grep -q 'up to date' "$W/u.txt" || { echo "bench_cohort: the rerun was not up to date"; exit 1; }
awk -v a="$t0" -v b="$t1" -v c="$t2" 'BEGIN { printf "cohort, 100 sessions: %.2f s (%.1f ms a session); rerun, up to date: %.2f s\n", b - a, 1000 * (b - a) / 100, c - b }'
