# tests/bench_demo.sh - sourced by tests/bench.sh: the whole embedded demo
# (three synthetic sessions generated, every stage, every figure), wall
# time and the peak memory of the largest process.
rm -rf "$W/demo"
echo "demo pipeline (3 sessions, -j $(nproc)): $(measure env BF_BIN="$(cd "$B" && pwd)" ./pipeline.sh -o "$W/demo") (wall s, peak kB of one process)"
grep -E '^pipeline' "$W/.out" "$W/.err" | sed 's/^[^:]*://; s/^/    /' | head -n 6
echo "demo rerun, everything up to date: $(measure env BF_BIN="$(cd "$B" && pwd)" ./pipeline.sh -o "$W/demo") (wall s, peak kB)"
