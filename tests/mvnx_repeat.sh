#!/bin/sh
# tests/mvnx_repeat.sh IN.mvnx OUT.mvnx NFRAMES - a longer recording made
# of a real MVNX file's own frames: the header and calibration frames as
# they are, then NFRAMES motion frames that play the file's normal frames
# forward and back (0 1 2 3 2 1 0 1 ...: no jump between the last frame
# and the first), each frame's text kept as written except its `index`,
# `time` (ms from the first frame, at the file's frameRate) and `ms`
# attributes.  For tests and benchmarks that need real frames at length.
set -eu
[ $# = 3 ] || { echo "usage: tests/mvnx_repeat.sh IN.mvnx OUT.mvnx NFRAMES" >&2; exit 64; }
case $3 in ''|*[!0-9]*) echo "mvnx_repeat: NFRAMES must be a whole number" >&2; exit 64 ;; esac
LC_ALL=C awk -v want="$3" '
    function attr(s, a,   i, r) { i = index(s, " " a "=\""); if (!i) return ""
        r = substr(s, i + length(a) + 3); return substr(r, 1, index(r, "\"") - 1) }
    function setattr(s, a, v,   i, r, j) { i = index(s, " " a "=\""); if (!i) return s
        r = substr(s, i + length(a) + 3); j = index(r, "\"")
        return substr(s, 1, i + length(a) + 2) v substr(r, j) }
    /frameRate="/ && !rate { rate = attr($0, "frameRate") + 0 }
    /<frame / && /type="normal"/ { inf = 1; nf++; head[nf] = $0; body[nf] = ""; if (nf == 1) ms0 = attr($0, "ms"); next }
    inf && /<\/frame>/ { inf = 0; next }
    inf { body[nf] = body[nf] $0 "\n"; next }
    /<\/frames>/ {
        if (nf == 0 || rate <= 0) { print "mvnx_repeat: no normal frames or no frameRate" > "/dev/stderr"; exit 65 }
        period = nf > 1 ? 2 * (nf - 1) : 1
        for (k = 0; k < want; k++) {
            p = k % period; f = (p < nf ? p : period - p) + 1
            t = int(k * 1000 / rate + 0.5)
            h = setattr(setattr(head[f], "index", k), "time", t)
            if (ms0 != "") h = setattr(h, "ms", sprintf("%.0f", ms0 + t))
            printf "%s\n%s", h, body[f]
            printf "            </frame>\n"
        }
    }
    { print }' "$1" >"$2"
