#!/bin/sh
# fit_test.sh - stage `fit` end to end (issue 12) on a short synthetic
# recording flown by a planted truth (synth.subject): the fit recovers
# what it reports as identifiable, writes a schema-conforming /fit, is up
# to date on a rerun; sim flies /fit by default (aero: auto), records what
# it flew and reruns when /fit changes; a validation session; and bad
# input (recording shorter than a window, every parameter fixed, a channel
# the recording lacks, NaN in the data, bounds excluding the start, a
# validation session with other DOFs), each a clear error with nothing
# written.  Small on purpose (16 s at 120 Hz, two free coefficients): the
# demo test checks the 2-minute recoveries.
. tests/lib.sh
Q=$BF_BIN/bfq
F=$BF_BIN/fit
D=${BF_TESTDATA:-tests/data}/mvnx
C=$(pwd)/configs

# t_awk "what" 'expr in a, b, ...' a=.. b=..: values passed as data
t_awk() {
    what=$1; expr=$2; shift 2
    vars=""
    for v in "$@"; do vars="$vars -v $v"; done
    # shellcheck disable=SC2086
    if awk $vars "BEGIN { exit !($expr) }" </dev/null; then t_pass; else
        echo "values: $*" > "$T_LOG"; t_failmsg "$what"; fi
}
val() { "$Q" dump "$1" "$2" | sed -n "$3p"; }   # FILE DSET LINE (1-based)

# --- a recording flown by a truth the analysis does not know ---------------
sed -e 's/^  C_yaw: 0.5 /  C_yaw: 0.7 /' -e 's/^  C_roll: 0.3 /  C_roll: 0.4 /' \
    "$C/subjects/default.yaml" > "$T/truth.yaml"
cat > "$T/s.yaml" <<EOF
subject: $C/subjects/default.yaml
synth:
  subject: truth.yaml
  seed: 7
  duration: 16
  rate: 120
  trim: 10
  air_speed: 50
  turns: {time: 4.0, pause: 0.5}
  neutral: {from: box, edits: [{dof: "*Knee.phi", add: 25}]}
  turning:
    - pattern: {file: $C/patterns/published.yaml, name: instructor.PC1, normalize: true}
  variability: {amplitude: 2.0}
fit:
  window: 2
  air_speed: 50
  free: [C_yaw, C_roll]
  truth: truth.yaml
sim:
  runs:
    recorded: {recorded: true, trim: 2, duration: 4}
EOF
S=$T/s.h5
t_ok "synth flies the truth" "$BF_BIN/synth" --config "$T/s.yaml" "$T/s.mvnx"
t_ok "xsens2h5" "$BF_BIN/xsens2h5" -q "$T/s.mvnx" "$S"
t_ok "euler" "$BF_BIN/euler" -q "$S"
cp "$S" "$T/euler_only.h5"

t_ok "fit --print-config needs no session" "$F" --print-config
t_grep "print-config lists the free parameters" "free: \[C_D, C_L, C_M, C_pitch, C_yaw, C_roll\]" "$T_LOG"
t_ok "fit" "$F" --config "$T/s.yaml" "$S"
cp "$T_LOG" "$T/fit.log"
t_grep "the log says the iterations" "converged after [0-9]+ iterations" "$T/fit.log"
t_grep "the log prints the table beside the paper's 0.15 rad/s" "yaw_rate \(rad/s\) .*\| +0\.15$" "$T/fit.log"
t_grep "... 0.45 m/s horizontal" "horizontal_velocity \(m/s\) .*\| +0\.45$" "$T/fit.log"
t_grep "... 1.5 m/s vertical" "vertical_velocity \(m/s\) .*\| +1\.50$" "$T/fit.log"
t_grep "the log reports the condition numbers" "condition number .* yaw rate alone" "$T/fit.log"
mkdir -p "$T/schema" && cp schema/session.yaml schema/xsens2h5.yaml schema/euler.yaml schema/fit.yaml schema/sim.yaml "$T/schema/"
t_ok "h5check: /fit conforms to schema/fit.yaml" "$BF_BIN/h5check" "$S" "$T/schema"

# recovery: C_yaw (row 5) and C_roll (row 6) within 10 % and 2 standard
# errors where identifiable; the fixed ones untouched
for row in 5 6; do
    name=$("$Q" strings "$S" /fit/coefficient_names | sed -n "${row}p")
    est=$(val "$S" /fit/coefficients $row); tru=$(val "$S" /fit/truth_coefficients $row)
    se=$(val "$S" /fit/std_error $row); id=$(val "$S" /fit/identifiable $row)
    t_awk "$name = $est (truth $tru, s.e. $se, identifiable $id): within 10 % and 2 s.e. when identifiable" \
        'id == 0 || (e / t < 1.1 && e / t > 0.9 && (log(e / t) < 2 * s && log(e / t) > -2 * s))' \
        e="$est" t="$tru" s="$se" id="$id"
done
t_awk "C_yaw is identifiable on this recording" 'id == 1' id="$(val "$S" /fit/identifiable 5)"
t_awk "C_D stays at the subject file's value (fixed)" 'x == 0.85' x="$(val "$S" /fit/coefficients 1)"
t_awk "a fixed parameter has no standard error" 'x == "nan"' x="$(val "$S" /fit/std_error 1)"
# /fit/rms/yaw_rate: rows fit, held_out, validation; columns before, after, truth
hb=$("$Q" dump "$S" /fit/rms/yaw_rate | sed -n 2p | awk '{ print $1 }')
ha=$("$Q" dump "$S" /fit/rms/yaw_rate | sed -n 2p | awk '{ print $2 }')
ht=$("$Q" dump "$S" /fit/rms/yaw_rate | sed -n 2p | awk '{ print $3 }')
t_awk "held-out yaw rate RMS $hb -> $ha rad/s, at most 1.2 x the truth's $ht" \
    'a < b / 2 && a <= 1.2 * t' a="$ha" b="$hb" t="$ht"
t_awk "condition number: yaw rate alone above all channels" \
    'y > a && a >= 1' y="$(val "$S" /fit/condition_number_channel 3)" a="$(val "$S" /fit/condition_number 1)"
t_ok "fit rerun" "$F" --config "$T/s.yaml" "$S"
t_grep "a rerun is up to date" "up to date" "$T_LOG"

# --- downstream: sim flies /fit (aero: auto) and reruns on a new /fit -------
t_ok "sim" "$BF_BIN/sim" -q --config "$T/s.yaml" "$S"
t_true "sim records the source: fit" [ "$("$Q" attr "$S" /sim/recorded aero)" = fit ]
t_awk "sim flew /fit's C_yaw" 'a == b' a="$(val "$S" /sim/recorded/aero_coefficients 5)" b="$(val "$S" /fit/coefficients 5)"
t_ok "h5check: /sim conforms" "$BF_BIN/h5check" "$S" "$T/schema"
t_ok "sim rerun" "$BF_BIN/sim" --config "$T/s.yaml" "$S"
t_grep "sim is up to date while /fit is" "up to date" "$T_LOG"
t_ok "fit with C_pitch free too" "$F" -q --config "$T/s.yaml" --set 'fit.free=[C_yaw, C_roll, C_pitch]' "$S"
t_ok "sim after the new fit" "$BF_BIN/sim" --config "$T/s.yaml" "$S"
t_grep "a new /fit reruns sim" "wrote /sim" "$T_LOG"
t_ok "sim aero: subject" "$BF_BIN/sim" -q --config "$T/s.yaml" --set sim.aero=subject "$S"
t_true "sim records the source: subject" [ "$("$Q" attr "$S" /sim/recorded aero)" = subject ]
t_awk "sim flew the subject file's C_yaw" 'a == 0.5' a="$(val "$S" /sim/recorded/aero_coefficients 5)"
cp "$T/euler_only.h5" "$T/nofit.h5"
t_code 66 "sim aero: fit without /fit" "$BF_BIN/sim" --config "$T/s.yaml" --set sim.aero=fit "$T/nofit.h5"
t_grep "... names the key and the stage to run" "aero: fit \(the section's aero\) .* no /fit; run the fit stage" "$T_LOG"

# --- a validation session ---------------------------------------------------
sed 's/^  seed: 7/  seed: 8/' "$T/s.yaml" > "$T/v.yaml"
t_ok "synth a second session" "$BF_BIN/synth" -q --config "$T/v.yaml" "$T/v.mvnx"
t_ok "xsens2h5 (validation)" "$BF_BIN/xsens2h5" -q "$T/v.mvnx" "$T/v.h5"
t_ok "euler (validation)" "$BF_BIN/euler" -q "$T/v.h5"
t_ok "fit with a validation session" "$F" --config "$T/s.yaml" --set "fit.validation=$T/v.h5" "$S"
t_grep "the log reports the validation windows" "validation: before [0-9.]+, after [0-9.]+" "$T_LOG"
vb=$("$Q" dump "$S" /fit/rms/yaw_rate | sed -n 3p | awk '{ print $1 }')
va=$("$Q" dump "$S" /fit/rms/yaw_rate | sed -n 3p | awk '{ print $2 }')
t_awk "validation yaw rate RMS $vb -> $va rad/s" 'a < b / 2' a="$va" b="$vb"
t_awk "7 validation windows of 2 s in 16 s (the last one partial)" 'n == 7' n="$(val "$S" /fit/rms/windows 3)"

# --- a config without a fit section: nothing to do ------------------------
cp "$T/euler_only.h5" "$T/untouched.h5"
t_ok "fit without a fit section" "$F" "$T/untouched.h5"
t_grep "... says it has nothing to do" "no fit configured .*nothing to do" "$T_LOG"
t_true "... and leaves the session alone" cmp -s "$T/untouched.h5" "$T/euler_only.h5"

# --- bad input: a clear error, nothing written --------------------------------
B=$T/bad.h5
bad() { # CODE WHAT PATTERN ARGS...: fit fails with CODE, says PATTERN, leaves B as it was
    code=$1 what=$2 pat=$3; shift 3
    cp "$B" "$T/bad_before.h5"
    t_code "$code" "$what" "$F" "$@" "$B"
    t_grep "$what: the message" "$pat" "$T_LOG"
    t_true "$what: nothing written" cmp -s "$B" "$T/bad_before.h5"
}
cp "$T/euler_only.h5" "$B"
bad 65 "a recording shorter than one window" "16 s long, shorter than one window \(fit.window = 30 s\)" \
    --config "$T/s.yaml" --set fit.window=30
printf 'fit: {window: 2}\n' > "$T/noair.yaml"
bad 64 "no air speed" "fit.air_speed is required: the tunnel's air speed in m/s, 0 when" --config "$T/noair.yaml"
bad 64 "every parameter fixed" "fit.free: every parameter is fixed" --config "$T/s.yaml" --set 'fit.free=[]'
bad 64 "bounds excluding the start" "bounds of C_yaw \[0.6, 1\] exclude its starting value 0.5" \
    --config "$T/s.yaml" --set 'fit.bounds.C_yaw=[0.6, 1]'
bad 64 "an unknown parameter" "unknown parameter 'C_yaww'; did you mean 'C_yaw'" --config "$T/s.yaml" --set 'fit.free=[C_yaww]'
bad 64 "air_speed auto without fitting it" "fit.air_speed: auto .* add air_speed to fit.free" \
    --config "$T/s.yaml" --set fit.air_speed=auto
t_ok "xsens2h5 upper-body sample" "$BF_BIN/xsens2h5" -q "$D/upperbody_v4_60hz.mvnx" "$T/upper.h5"
t_ok "euler (allow_partial)" "$BF_BIN/euler" -q --set euler.allow_partial=true "$T/upper.h5"
bad 65 "a validation session with other DOFs" "fit.validation: .*upper.h5: /euler/dof_valid: the recording lacks 18 of the 45 DOFs" \
    --config "$T/s.yaml" --set "fit.validation=$T/upper.h5"
bad 64 "the session as its own validation" "fit.validation: .* is the session itself" \
    --config "$T/s.yaml" --set "fit.validation=$B"
cp "$T/upper.h5" "$B"
bad 65 "an upper-body recording" "lacks 18 of the 45 DOFs \(RightHip.phi" --config "$T/s.yaml"

# a channel the recording lacks: a CSV import has no positions
CSV=$T/quat.csv
{
    printf 'Frame'
    for s in Pelvis L5 L3 T12 T8 Neck Head "Right Shoulder" "Right Upper Arm" \
             "Right Forearm" "Right Hand" "Left Shoulder" "Left Upper Arm" \
             "Left Forearm" "Left Hand" "Right Upper Leg" "Right Lower Leg" \
             "Right Foot" "Right Toe" "Left Upper Leg" "Left Lower Leg" \
             "Left Foot" "Left Toe"; do
        printf ',%s q0,%s q1,%s q2,%s q3' "$s" "$s" "$s" "$s"
    done
    printf '\n'
    awk '/type="normal"/ { match($0, /index="[0-9]+"/); idx = substr($0, RSTART + 7, RLENGTH - 8); f = 1 }
         f && /<orientation>/ { sub(/.*<orientation>/, ""); sub(/<\/orientation>.*/, "");
                                gsub(/ +/, ","); print idx "," $0; f = 0 }' "$T/s.mvnx"
} > "$CSV"
t_ok "xsens2h5 CSV (orientations only)" "$BF_BIN/xsens2h5" -q --set xsens2h5.frame_rate=120 "$CSV" "$B"
t_ok "euler CSV" "$BF_BIN/euler" -q "$B"
bad 66 "a channel the recording lacks" "fit.channels: horizontal_velocity needs the pelvis positions, .* no /xsens/position" \
    --config "$T/s.yaml"

# NaN in the data (xsens2h5 refuses a NaN in an MVNX, so the session is
# corrupted in place): one body rate, then one joint angle
BF_TESTS=${BF_TESTS:-build/tests}
cp "$T/euler_only.h5" "$B"
t_ok "corrupt /euler/angular_velocity" "$BF_TESTS/test_fit" --poison "$B" /euler/angular_velocity 1501
bad 65 "NaN in the body rates" "/euler/angular_velocity: value 2 of frame 500 is not finite" --config "$T/s.yaml"
cp "$T/euler_only.h5" "$B"
t_ok "corrupt /euler/angles" "$BF_TESTS/test_fit" --poison "$B" /euler/angles 10
bad 65 "NaN in the joint angles" "/euler/angles: element \(0, 10\) \(Lumbar.phi, time [0-9.e-]*\) is nan" --config "$T/s.yaml"
t_done
