#!/bin/sh
# purity: the model layer knows neither YAML nor HDF5.  No model module
# (its .h and .c) includes config.h, session.h, hdf5.h or yaml.h, directly
# or through any chain of lib/ headers; a failure prints the chain
# (e.g. lib/trim.h -> lib/pose.h -> config.h).  The checker is first run
# on a copy of lib/ with deliberate impure includes (one direct, one
# through two headers), which it must catch, so the test can fail.
. tests/lib.sh

# The model modules (README "How the code is laid out").
MODEL="skel quat joints body dyn pose signals ctl tf trim track skyplant freq margin fit"
FORBIDDEN="config.h session.h hdf5.h yaml.h"

# includes FILE: the names FILE includes, "..." and <...>, one a line.
includes() {
    sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*["<]\([^">]*\)[">].*/\1/p' "$1"
}

# chain DIR FILE PATH SEEN: print "PATH -> NAME" for every forbidden NAME
# reached from FILE through headers of DIR (SEEN: headers already visited,
# a file of names, so cycles end).
chain() {
    for inc in $(includes "$2"); do
        for f in $FORBIDDEN; do
            [ "$inc" = "$f" ] && echo "$3 -> $inc"
        done
        if [ -f "$1/$inc" ] && ! grep -qx "$inc" "$4"; then
            echo "$inc" >>"$4"
            chain "$1" "$1/$inc" "$3 -> $1/$inc" "$4"
        fi
    done
}

# impure DIR: the forbidden chains of every model module in DIR.
impure() {
    for m in $MODEL; do
        for f in "$1/$m.h" "$1/$m.c"; do
            [ -f "$f" ] || { echo "$f: model module file missing"; continue; }
            : >"$T/seen"
            chain "$1" "$f" "$f" "$T/seen"
        done
    done
}

# the checker catches a direct and an indirect impure include
mkdir -p "$T/lib" && cp lib/*.h lib/*.c "$T/lib/" || exit 73
printf '#include <hdf5.h>\n' >>"$T/lib/signals.c"
printf '#include "subject.h"\n' >>"$T/lib/tf.h"    # subject.h -> cli.h -> config.h
impure "$T/lib" >"$T/bad"
t_true "the checker sees a direct #include <hdf5.h> in signals.c" \
    grep -qxF "$T/lib/signals.c -> hdf5.h" "$T/bad"
t_true "the checker follows tf.h -> subject.h -> cli.h -> config.h" \
    grep -qxF "$T/lib/tf.h -> $T/lib/subject.h -> $T/lib/cli.h -> config.h" "$T/bad"
t_true "the deliberate include in tf.h taints track.h, which includes tf.h" \
    grep -qF "$T/lib/track.h -> $T/lib/tf.h -> $T/lib/subject.h" "$T/bad"

# the real tree is pure
impure lib >"$T/real"
if [ -s "$T/real" ]; then
    cat "$T/real" >&2
fi
t_true "no model module includes config.h, session.h, hdf5.h or yaml.h" \
    test ! -s "$T/real"
t_done
