#!/bin/sh
# pipeline: the README's own example config, verbatim, on a recording of
# real Xsens frames, into an output folder whose path has spaces, quotes
# and command substitutions: every stage runs or says it has nothing to
# do, every figure is drawn, no injected command runs.  Then what
# pipeline.sh checks itself: -j, -o, repeated session names, a failing
# late stage (the figures of the others are still drawn), SIGTERM (every
# running stage stops, nothing is left behind, the session is intact).
#
# Runs the optimised stages (build/bin) like demo_test.sh: the sanitizer
# build of every stage is exercised by the stage tests.
. tests/lib.sh
BIN=${BF_DEMO_BIN:-build/bin}
BIN=$(cd "$BIN" && pwd)
Q=$BIN/bfq
ok_no_marker() { [ -z "$(find . "$T" -maxdepth 6 -name 'PWNED*' 2>/dev/null | head -n 1)" ]; }

# a recording of real frames: the full-body v3 export's own frames, 5 s
T=$(cd "$T" && pwd)
t_ok "a 5 s recording of real MVNX frames" sh tests/mvnx_repeat.sh tests/data/mvnx/fullbody_v3_240hz_4frames.mvnx "$T/turns.mvnx" 1200

# the README's example, as the README prints it; only the recording path
# is the test's (the subject path resolves beside the config, as there)
awk '/^## Analysing your own recording/ { s = 1 } s && /^   ```yaml/ { y = 1; next }
     y && /^   ```/ { exit } y { sub(/^   /, ""); print }' README.md >"$T/example.yaml"
t_true "the README has the example config" grep -q '^freqresp:' "$T/example.yaml"
REC=$T/turns.mvnx awk '/^recording:/ { print "recording: " ENVIRON["REC"]; next } { print }' "$T/example.yaml" >"$T/mysession.yaml"
t_true "... only the recording line differs" [ "$(diff "$T/example.yaml" "$T/mysession.yaml" | grep -c '^[<>]')" = 2 ]
mkdir -p "$T/configs/subjects" && cp configs/subjects/default.yaml "$T/configs/subjects/"
name=$($Q name "$T/mysession.yaml")
OUT="$T/out put/it's \$(touch PWNED) \`touch PWNED\` ; \"x\" & |"
t_ok "pipeline.sh runs the README's example" env BF_BIN="$BIN" ./pipeline.sh -o "$OUT" "$T/mysession.yaml"
cp "$T_LOG" "$T/readme.log"
D=$OUT/$name
t_true "no injected command ran" ok_no_marker
for f in pca similarity dofrank_pc1 validation_recorded trajectory bode step stickfig_pc1; do
    case $f in stickfig*) x=gif ;; *) x=png ;; esac
    t_true "README example: $f.$x drawn" [ -s "$D/$f.$x" ]
done
t_true "... no empty figure" [ -z "$(find "$D" -name '*.png' -size 0)" ]
t_grep "track, with nothing configured, says so and is skipped" "no cases configured .*nothing to do" "$D/log/track.log"
no_group() { ! "$Q" has "$1" "$2"; }
t_true "... and writes nothing" no_group "$D/session.h5" /track
t_grep "the paper's plant on the Bode figure" "^LEG\[1\] = 'pc1 " "$D/data/bode.par"
t_grep "the full formulation's on its companion figure" "^LEG\[1\] = 'pc1\\\\_full " "$D/data/bode_full.par"
t_true "... bode_full.png drawn" [ -s "$D/bode_full.png" ]
t_ok "the session conforms to the schema" "$BIN/h5check" "$D/session.h5"
t_ok "a rerun" env BF_BIN="$BIN" ./pipeline.sh -o "$OUT" "$T/mysession.yaml"
t_grep "... does nothing" "figures in .* are up to date" "$T_LOG"

# -j: a whole number 1..256, else 64 at once (0 and -1 used to hang)
for j in 0 -1 abc 1.5 '' 257 99999999999999999999 ' 2'; do
    t_code 64 "-j '$j' is refused" timeout 20 env BF_BIN="$BIN" ./pipeline.sh -j "$j" -o "$T/oj" "$T/mysession.yaml"
done
t_grep "... naming the option" "^pipeline: -j: expected a whole number" "$T_LOG"
t_true "... before anything is written" [ ! -e "$T/oj" ]
t_code 64 "-j without a value" env BF_BIN="$BIN" ./pipeline.sh -j
t_code 64 "an unknown option" env BF_BIN="$BIN" ./pipeline.sh --jobs 2 "$T/mysession.yaml"

# -o: a folder that cannot be created is 73 before anything runs
printf 'x' >"$T/afile"
t_code 73 "-o under a regular file" env BF_BIN="$BIN" ./pipeline.sh -o "$T/afile/sub" "$T/mysession.yaml"
t_grep "... names the folder" "afile/sub: cannot create or write the output folder" "$T_LOG"
t_code 73 "-o under /proc" env BF_BIN="$BIN" ./pipeline.sh -o /proc/bodyflight_test_out "$T/mysession.yaml"
t_true "... nothing written at the filesystem root" [ ! -e /1 ]

# two configs with the same session name: refused before anything runs
cp "$T/mysession.yaml" "$T/again.yaml"
t_code 64 "two configs, one session name" env BF_BIN="$BIN" ./pipeline.sh -o "$T/od" "$T/mysession.yaml" "$T/again.yaml"
t_grep "... names both" "again.yaml: session name '$name' is also the name of .*mysession.yaml" "$T_LOG"
t_true "... nothing written" [ ! -e "$T/od" ]
t_code 64 "a config that is a directory" env BF_BIN="$BIN" ./pipeline.sh -o "$T/od" "$T"

# a failing late stage: the session stops there, the figures of the
# stages that succeeded are drawn, the exit status says it failed
sed 's/^name: .*/name: late_failure/' "$T/mysession.yaml" >"$T/late.yaml"
printf 'pipeline: {stages: [xsens2h5, euler, sim, freqresp]}   # no pca: freqresp fails\n' >>"$T/late.yaml"
t_code 1 "a failing late stage (freqresp without /pca) fails the session" env BF_BIN="$BIN" ./pipeline.sh -o "$T/ol" "$T/late.yaml"
cp "$T_LOG" "$T/late.log"
t_grep "... naming the stage and its log" "late_failure: stage 'freqresp' failed; see .*log/freqresp.log" "$T/late.log"
t_grep "... the figures of the others are drawn" "late_failure: figures in" "$T/late.log"
t_true "... validation_recorded.png is there" [ -s "$T/ol/late_failure/validation_recorded.png" ]

# SIGTERM: every running stage stops, the status folder goes, the
# session is as it was before the stage; a rerun completes
rm -rf "$T/ot"
env BF_BIN="$BIN" ./pipeline.sh -o "$T/ot" "$T/mysession.yaml" >"$T/term.log" 2>&1 &
pp=$!
k=0
while [ ! -s "$T/ot/$name/log/freqresp.log" ] && [ $k -lt 600 ]; do sleep 0.1; k=$((k + 1)); done
t_true "the pipeline reached freqresp" [ -s "$T/ot/$name/log/freqresp.log" ]
kill -TERM "$pp"
wait "$pp"; rc=$?
t_true "SIGTERM: exit 143 (got $rc)" [ "$rc" = 143 ]
sleep 0.5
none_running() { ! pgrep -f "$1" >/dev/null; }
t_true "... no stage of the session still runs" none_running "$T/ot/"
t_true "... no status folder left" [ -z "$(ls -A "$T/ot" | grep '^\.status')" ]
t_grep "... says what happened" "stopped by a signal" "$T/term.log"
t_ok "... the session is readable" "$Q" ls "$T/ot/$name/session.h5" /
t_true "... without the stopped stage's group" no_group "$T/ot/$name/session.h5" /freqresp
t_ok "a rerun completes" env BF_BIN="$BIN" ./pipeline.sh -o "$T/ot" "$T/mysession.yaml"
t_true "... and leaves no temp file" [ -z "$(ls -A "$T/ot/$name" | grep '\.tmp$')" ]
t_done
