#!/bin/sh
# euler_test.sh - stage `euler` end to end: real MVNX samples and a
# synthetic recording with known angles and spin, through xsens2h5 and
# euler; partial recordings, reruns, options and bad input.
. tests/lib.sh
D=${BF_TESTDATA:-tests/data}/mvnx
BF_TESTS=${BF_TESTS:-build/tests}
X=$BF_BIN/xsens2h5
E=$BF_BIN/euler

# values FILE DATASET: one number per line (row-major)
values() {
    h5dump -d "$2" -y -w 0 -m %.17g -o "$T/values.txt" "$1" >/dev/null 2>&1 &&
        tr ', ' '\n\n' <"$T/values.txt" | grep -v '^$'
}
# attr FILE OBJ@NAME... as h5dump -a path: first value
attr() { h5dump -m %.17g -a "$2" "$1" 2>/dev/null | sed -n 's/^ *(0): *//p' | head -n 1; }
# awk_true 'expr': passes when the awk program prints 1 (reads stdin)
count() { grep -c -x "$1"; }

# --- 1. full-body MVNX v3 sample ---------------------------------------
t_ok "xsens2h5 v3 sample" "$X" "$D/fullbody_v3_240hz_4frames.mvnx" "$T/v3.h5"
t_ok "euler on v3" "$E" "$T/v3.h5"
t_true "angles are 45 x 4" [ "$(values "$T/v3.h5" /euler/angles | wc -l)" = 180 ]
t_true "all 45 DOFs valid" [ "$(values "$T/v3.h5" /euler/dof_valid | count 1)" = 45 ]
t_true "angles finite, within +-2pi" [ "$(values "$T/v3.h5" /euler/angles |
    awk '{ if (!($1 > -6.3 && $1 < 6.3)) bad++ } END { print bad + 0 }')" = 0 ]
err=$(attr "$T/v3.h5" /euler/mvn_joint_angle_max_error_deg)
t_true "v3: MVN jointAngle reproduced to 0.02 deg (got $err)" \
    awk -v e="$err" 'BEGIN { exit !(e != "" && e >= 0 && e < 0.02) }'
h5dump -A -d /euler/angles "$T/v3.h5" >"$T/angles_attrs.txt" 2>&1
t_grep "angles carry dimension scales" DIMENSION_LIST "$T/angles_attrs.txt"
t_grep "angles have units rad" '"rad"' "$T/angles_attrs.txt"
h5dump -d /euler/dof_names -y -w 0 -o "$T/names.txt" "$T/v3.h5" >/dev/null 2>&1
t_true "dof_names[12] is RightElbow.phi" [ "$(tr ',' '\n' <"$T/names.txt" | grep -o '"[^"]*"' | sed -n 13p)" = '"RightElbow.phi"' ]
t_ok "rerun" "$E" "$T/v3.h5"
t_grep "rerun says up to date" "up to date" "$T_LOG"
# the /euler group conforms to schema/euler.yaml (checked with the schemas
# of this file's groups only; other groups are not this stage's business)
mkdir -p "$T/schema" && cp schema/session.yaml schema/xsens2h5.yaml schema/euler.yaml "$T/schema/"
"$BF_BIN/h5check" "$T/v3.h5" "$T/schema" >"$T/h5check.txt" 2>&1
t_true "h5check: /euler conforms to the schema" sh -c "! grep ': /euler' '$T/h5check.txt'"
t_grep "h5check ran" "v3.h5" "$T/h5check.txt"

# --- 2. upper-body MVNX v4 sample: refused, then partial ----------------
t_ok "xsens2h5 v4 sample" "$X" "$D/upperbody_v4_60hz.mvnx" "$T/v4.h5"
cp "$T/v4.h5" "$T/v4_before.h5"
t_code 65 "euler refuses an UpperBody recording" "$E" "$T/v4.h5"
t_grep "refusal names the configuration" "UpperBody" "$T_LOG"
t_grep "refusal names missing joints" "RightHip" "$T_LOG"
t_grep "refusal says how to proceed" "allow_partial" "$T_LOG"
t_true "refused run leaves the session unchanged" cmp -s "$T/v4.h5" "$T/v4_before.h5"
t_ok "euler allow_partial" "$E" --set euler.allow_partial=true "$T/v4.h5"
t_true "27 DOFs valid" [ "$(values "$T/v4.h5" /euler/dof_valid | count 1)" = 27 ]
values "$T/v4.h5" /euler/angles >"$T/v4_angles.txt"
n4=$(($(wc -l <"$T/v4_angles.txt") / 45))
t_true "v4: 112 frames" [ "$n4" = 112 ]
# rows 27..44 (hips, knees, ankles) are 0, the arm rows are not
t_true "missing DOFs written as 0" [ "$(awk -v n="$n4" 'NR > 27 * n && $1 != 0' "$T/v4_angles.txt" | wc -l)" = 0 ]
t_true "measured DOFs not all 0" [ "$(awk -v n="$n4" 'NR <= 27 * n && $1 != 0' "$T/v4_angles.txt" | wc -l)" -gt 1000 ]
err=$(attr "$T/v4.h5" /euler/mvn_joint_angle_max_error_deg)
t_true "v4: MVN jointAngle reproduced to 0.02 deg (got $err)" \
    awk -v e="$err" 'BEGIN { exit !(e != "" && e >= 0 && e < 0.02) }'

# --- 3. synthetic recording: known angles, spin 3.5 rad/s ---------------
t_ok "generate a synthetic recording" "$BF_TESTS/test_joints" --write-recording "$T/gen.mvnx" "$T/gen_expected.txt"
t_ok "xsens2h5 synthetic" "$X" "$T/gen.mvnx" "$T/gen.h5"
t_ok "euler synthetic" "$E" "$T/gen.h5"
values "$T/gen.h5" /euler/angles >"$T/gen_angles.txt"
tr ' ' '\n' <"$T/gen_expected.txt" | grep -v '^$' >"$T/gen_expected1.txt"
worst=$(paste "$T/gen_angles.txt" "$T/gen_expected1.txt" |
    awk '{ d = $1 - $2; if (d < 0) d = -d; if (d > w) w = d; n++ }
         END { if (n != 45 * 480) print "count " n; else printf "%.3g\n", w }')
t_true "angles equal the generated ones to 1e-4 rad (worst $worst)" \
    awk -v w="$worst" 'BEGIN { exit !(w ~ /^[0-9.e+-]+$/ && w < 1e-4) }'
yw=$(values "$T/gen.h5" /euler/yaw_rate | awk '{ d = $1 - 3.5; if (d < 0) d = -d; if (d > w) w = d } END { printf "%.3g\n", w }')
t_true "yaw rate 3.5 rad/s to 2e-3 (worst $yw)" awk -v w="$yw" 'BEGIN { exit !(w < 2e-3) }'
values "$T/gen.h5" /euler/heading >"$T/gen_heading.txt"
values "$T/gen.h5" /euler/time >"$T/gen_time.txt"
slope=$(paste "$T/gen_heading.txt" "$T/gen_time.txt" |
    awk 'NR == 1 { h0 = $1; t0 = $2 } { h = $1; t = $2 } END { printf "%.9f\n", (h - h0) / (t - t0) }')
t_true "heading unwrapped past +-pi, slope 3.5 rad/s (got $slope)" \
    awk -v s="$slope" 'BEGIN { exit !(s > 3.49999 && s < 3.50001) }'
t_true "heading valid in every frame" [ "$(values "$T/gen.h5" /euler/heading_valid | count 1)" = 480 ]
t_ok "rerun synthetic" "$E" "$T/gen.h5"
t_grep "rerun says up to date" "up to date" "$T_LOG"
# MVN's integer-ms stamps instead of the sample grid: a new run, rates
# off by the stamp rounding (up to 0.5 ms in 4.2 ms), mean rate unchanged
t_ok "euler with time = recorded" "$E" --set euler.time=recorded "$T/gen.h5"
t_true "time = recorded is a new run, not up to date" sh -c "! grep -q 'up to date' '$T_LOG'"
yw=$(values "$T/gen.h5" /euler/yaw_rate | awk '{ d = $1 - 3.5; if (d < 0) d = -d; if (d > w) w = d } END { printf "%.3g\n", w }')
t_true "recorded stamps: yaw rate off by the rounding (worst $yw)" awk -v w="$yw" 'BEGIN { exit !(w > 0.05 && w < 1) }'
t_true "recorded time is the integer-ms stamps" [ "$(values "$T/gen.h5" /euler/time | sed -n 4p)" = 0.012999999999999999 ]

# --- 4. options and bad input ------------------------------------------
t_ok "print-config" "$E" --print-config "$T/gen.h5"
t_grep "print-config lists allow_partial" "allow_partial" "$T_LOG"
t_code 64 "heading_vertical_deg out of range" "$E" --set euler.heading_vertical_deg=90 "$T/gen.h5"
t_code 64 "unknown key" "$E" --set euler.alow_partial=true "$T/gen.h5"
t_grep "unknown key suggests the right one" "allow_partial" "$T_LOG"
t_code 64 "no session argument" "$E"
t_code 66 "missing session" "$E" "$T/nope.h5"
printf 'not hdf5\n' >"$T/junk.h5"
t_code 65 "not an HDF5 file" "$E" "$T/junk.h5"

t_done
