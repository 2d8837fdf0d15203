#!/bin/sh
# tests/bench.sh - the benchmarks behind `make bench`.  Prints figures
# (wall time, simulated seconds, real-time factors, peak memory); asserts
# nothing.  Runs the optimised build in build/bin.
set -u
B=${BF_BIN:-build/bin}
W=${BF_TMP:-build/tmp}/bench
rm -rf "$W" && mkdir -p "$W"
export BF_BENCH_DIR="$W"

# peak RSS (kB) and wall seconds of a command: "wall_s peak_kB"
measure() {
    if command -v /usr/bin/time >/dev/null 2>&1; then
        /usr/bin/time -f "%e %M" -o "$W/.time" "$@" >"$W/.out" 2>"$W/.err"
        rc=$?
        cat "$W/.time"
    else
        start=$(date +%s.%N)
        "$@" >"$W/.out" 2>"$W/.err"; rc=$?
        end=$(date +%s.%N)
        echo "$(echo "$end - $start" | bc) ?"
    fi
    return $rc
}

echo "bodyflight benchmarks ($(nproc) cores, $(date -u +%Y-%m-%dT%H:%MZ))"
for b in tests/bench_*.sh; do
    [ -e "$b" ] || continue
    . "$b"
done
