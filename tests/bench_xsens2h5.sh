# tests/bench_xsens2h5.sh - sourced by tests/bench.sh: MVNX import speed
# and memory.  The reader alone streams in constant memory; the stage
# gathers the frames in memory (about 1.9 KB per frame) before writing.
make -s build/tests/test_mvnx >/dev/null 2>&1 || echo "bench_xsens2h5: cannot build build/tests/test_mvnx"
if [ -x build/tests/test_mvnx ]; then
    build/tests/test_mvnx --bench 50000
    for n in 28800 115200; do   # 2 and 8 minutes at 240 Hz
        build/tests/test_mvnx --make-big $n "$W/big.mvnx" || continue
        mb=$(( $(wc -c < "$W/big.mvnx") / 1000000 ))
        if r=$(measure "$B/xsens2h5" -q "$W/big.mvnx" "$W/big.h5"); then
            echo "xsens2h5: $n frames, $mb MB MVNX: $r (wall s, peak RSS kB)"
        else
            echo "xsens2h5: $n frames: failed: $(tail -n 1 "$W/.err")"
        fi
        rm -f "$W/big.mvnx" "$W/big.h5"
    done
fi
