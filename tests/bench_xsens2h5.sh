# tests/bench_xsens2h5.sh - sourced by tests/bench.sh: the import, side by
# side with a Python reader, on real frames.
#
# * Speed: the real MVNX samples of tests/data/mvnx/ with their motion
#   frames repeated to >= 200 MB (tests/mvnx_repeat.sh), imported by
#   xsens2h5 (end to end: parse, convert, compress, write, commit) and read
#   by the Python standard-library streaming reader of bench_import.py
#   (iterparse + numpy), in interleaved pairs; medians of 3 pairs and the
#   ratio are printed.  The Python reader converts the elements xsens2h5
#   imports (all of them), and again only orientation + position +
#   jointAngle (a lighter peer).
# * Memory: peak RSS of xsens2h5 on a 2-minute and a 60-minute recording
#   (real 60 Hz frames repeated).
# * Size: the session file xsens2h5 writes against the recording gzipped
#   (gzip -6), on the real files as they are and on a generated 2-minute
#   synth recording.
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
if ! "$PY" -c 'import numpy' 2>/dev/null; then
    echo "bench xsens2h5: python3-numpy is missing (tests/deps.sh --bench installs it); skipped"
else
D=tests/data/mvnx
make -s build/tests/test_mvnx >/dev/null 2>&1 && build/tests/test_mvnx --bench 50000 | sed 's/^mvnx bench/MVNX reader alone (lib\/mvnx.c, no HDF5)/'
# repeat SRC OUT MB: SRC's real frames repeated until OUT holds >= MB MB
repeat_mb() {
    sh tests/mvnx_repeat.sh "$1" "$2" 1000 && s1=$(wc -c < "$2") &&
    sh tests/mvnx_repeat.sh "$1" "$2" 2000 && s2=$(wc -c < "$2") &&
    n=$(awk -v a="$s1" -v b="$s2" -v mb="$3" 'BEGIN { per = (b - a) / 1000
        n = (mb * 1e6 - (a - 1000 * per)) / per; printf "%d", n + 1 }') &&
    sh tests/mvnx_repeat.sh "$1" "$2" "$n"
}
# median of numbers on stdin
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
# time CMD...: wall s, peak kB, CPU s (user + system) of the command, in
# $W/.time (measure of bench.sh gives no CPU time)
timed() {
    /usr/bin/time -f "%e %M %U %S" -o "$W/.time" "$@" >"$W/.out" 2>"$W/.err"
}
wall() { cut -d' ' -f1 "$W/.time"; }
peak() { cut -d' ' -f2 "$W/.time"; }
cpu() { awk '{ printf "%.2f", $3 + $4 }' "$W/.time"; }
mib() { awk -v k="$1" 'BEGIN { printf "%.1f", k / 1024 }'; }

echo "xsens2h5 against a Python stdlib streaming reader (iterparse + numpy), real frames repeated, medians of 3 interleaved pairs (load average $(cut -d' ' -f1 /proc/loadavg) on $(nproc) cores):"
for src in fullbody_v3_240hz_4frames upperbody_v4_60hz; do
    big="$W/$src.big.mvnx"
    repeat_mb "$D/$src.mvnx" "$big" 200 || continue
    mb=$(awk -v b="$(wc -c < "$big")" 'BEGIN { printf "%.0f", b / 1e6 }')
    nf=$(grep -c 'type="normal"' "$big")
    for f in c.t c.m c.u p.t p.u p3.t p3.u; do : > "$W/$f"; done
    for k in 1 2 3; do
        rm -f "$W/big.h5"
        if timed "$B/xsens2h5" -q "$big" "$W/big.h5"; then
            wall >> "$W/c.t"; peak >> "$W/c.m"; cpu >> "$W/c.u"
        else
            echo "  xsens2h5 failed: $(tail -n 1 "$W/.err")"
        fi
        rm -rf "$W/py"
        timed "$PY" tests/bench_import.py read "$big" "$W/py" && { wall >> "$W/p.t"; cpu >> "$W/p.u"; }
        rm -rf "$W/py"
        timed "$PY" tests/bench_import.py read "$big" "$W/py" orientation,position,jointAngle && { wall >> "$W/p3.t"; cpu >> "$W/p3.u"; }
    done
    rm -rf "$W/py"
    awk -v n="$src" -v mb="$mb" -v nf="$nf" -v m="$(median < "$W/c.m")" \
        -v c="$(median < "$W/c.t")" -v p="$(median < "$W/p.t")" -v p3="$(median < "$W/p3.t")" \
        -v cu="$(median < "$W/c.u")" -v pu="$(median < "$W/p.u")" -v p3u="$(median < "$W/p3.u")" 'BEGIN {
        printf "  %s: %d MB, %d frames\n", n, mb, nf
        printf "    xsens2h5          %6.2f s wall = %4.0f MB/s, %5.2f CPU s, peak %.1f MiB\n", c, mb / c, cu, m / 1024
        printf "    Python, every element (the same work)     %6.2f s wall: ratio %.1f (CPU %.2f s: ratio %.1f)\n", p, p / c, pu, pu / cu
        printf "    Python, orientation + position + jointAngle %6.2f s wall: ratio %.1f (CPU %.2f s: ratio %.1f)\n", p3, p3 / c, p3u, p3u / cu }'
    rm -f "$big" "$W/big.h5"
done

# memory: 2 and 60 minutes of real 60 Hz frames (every element)
for min in 2 60; do
    big="$W/mem.mvnx"
    sh tests/mvnx_repeat.sh "$D/upperbody_v4_60hz.mvnx" "$big" $((min * 60 * 60)) || continue
    mb=$(awk -v b="$(wc -c < "$big")" 'BEGIN { printf "%.0f", b / 1e6 }')
    rm -f "$W/mem.h5"
    if timed "$B/xsens2h5" -q "$big" "$W/mem.h5"; then
        echo "xsens2h5 memory, $min-minute recording (60 Hz, $mb MB): peak RSS $(mib "$(peak)") MiB, $(wall) s"
    else
        echo "xsens2h5 memory, $min minutes: failed: $(tail -n 1 "$W/.err")"
    fi
    rm -f "$big" "$W/mem.h5"
done

# archive size against the gzipped recording
size_row() { # label recording
    rm -f "$W/size.h5"
    "$B/xsens2h5" -q "$2" "$W/size.h5" || return
    s=$(wc -c < "$W/size.h5"); g=$(gzip -6 -c "$2" | wc -c); r=$(wc -c < "$2")
    awk -v l="$1" -v r="$r" -v g="$g" -v s="$s" 'BEGIN {
        printf "  %-34s MVNX %10d B, gzip -6 %10d B, session %10d B = %.2f x gzip\n", l, r, g, s, s / g }'
}
echo "archive size (the session file after xsens2h5, /xsens and the root) against gzip of the recording:"
size_row "real v4 60 Hz upper body, 112 fr" "$D/upperbody_v4_60hz.mvnx"
size_row "real v3 240 Hz full body, 4 fr" "$D/fullbody_v3_240hz_4frames.mvnx"
if "$B/synth" -q --config configs/demo/elite.yaml "$W/synth.mvnx" 2>"$W/.err"; then
    size_row "synth demo elite, 2 min 240 Hz" "$W/synth.mvnx"
else
    echo "  synth failed: $(tail -n 1 "$W/.err")"
fi
rm -f "$W/synth.mvnx" "$W/size.h5"
fi
