#!/bin/sh
# xsens2h5_test.sh - the import stage on the real MVNX files, a CSV made
# from one of them, and damaged / hostile recordings (which must leave an
# existing session byte-identical and create no new one).
. tests/lib.sh
X=$BF_BIN/xsens2h5
D=${BF_TESTDATA:-tests/data}/mvnx
V4=$D/upperbody_v4_60hz.mvnx
V3=$D/fullbody_v3_240hz_4frames.mvnx

# h5dump of one dataset's values (no attributes: scale references name
# addresses that differ between files)
dset() { h5dump -A 0 -d "$2" "$1" 2>/dev/null | sed 1d; }
attr() { h5dump -a "$2" "$1" 2>/dev/null; }

# --- v4 --------------------------------------------------------------------
S4=$T/v4.h5
t_ok "import v4" "$X" "$V4" "$S4"
t_grep "summary names the frames" "112 frames at 60 Hz" "$T_LOG"
h5ls -r "$S4" > "$T/v4.ls" 2>&1
t_grep "orientation 112 x 23 x 4" '^/xsens/orientation +Dataset \{112/Inf, 23, 4\}' "$T/v4.ls"
t_grep "position 112 x 23 x 3" '^/xsens/position +Dataset \{112/Inf, 23, 3\}' "$T/v4.ls"
t_grep "joint_angle 112 x 22 x 3" '^/xsens/joint_angle +Dataset \{112/Inf, 22, 3\}' "$T/v4.ls"
t_grep "time" '^/xsens/time +Dataset \{112/Inf\}' "$T/v4.ls"
t_grep "time_ms" '^/xsens/time_ms +Dataset \{112/Inf\}' "$T/v4.ls"
t_grep "epoch_ms" '^/xsens/epoch_ms +Dataset \{112/Inf\}' "$T/v4.ls"
t_grep "frame_index" '^/xsens/frame_index +Dataset \{112/Inf\}' "$T/v4.ls"
t_grep "segment_names" '^/xsens/segment_names +Dataset \{23\}' "$T/v4.ls"
t_grep "joint_names" '^/xsens/joint_names +Dataset \{22\}' "$T/v4.ls"
for c in identity tpose tpose-isb; do
    t_grep "calibration $c" "^/xsens/calibration/$c/orientation +Dataset \\{23, 4\\}" "$T/v4.ls"
    t_grep "calibration $c position" "^/xsens/calibration/$c/position +Dataset \\{23, 3\\}" "$T/v4.ls"
done
# the recording is stored as the printed numbers: integers at 6 decimals
h5dump -w 0 -d /xsens/orientation -s 0,0,0 -c 1,1,4 "$S4" > "$T/q0" 2>&1
t_grep "frame 0 Pelvis quaternion, as printed" '988107, 8481, -146731, -45195' "$T/q0"
t_grep "orientation: 6 decimals" 'ATTRIBUTE "decimals".*\(0\): 6' "$(tr -d '\n' < "$T/q0" > "$T/q0.1"; echo "$T/q0.1")"
t_grep "orientation: CF scale_factor 1e-06" 'ATTRIBUTE "scale_factor".*\(0\): 1e-06' "$T/q0.1"
h5dump -m %.9g -w 0 -d /xsens/calibration/tpose-isb/orientation -s 8,0 -c 1,4 "$S4" > "$T/isb" 2>&1
t_grep "tpose-isb RightUpperArm" '0\.707107, -0\.707107, 0, 0' "$T/isb"
h5dump -w 0 -d /xsens/epoch_ms -s 0 -c 1 "$S4" > "$T/ms" 2>&1
t_grep "epoch ms" '1542082631842' "$T/ms"
h5dump -m %.9g -w 0 -d /xsens/time -s 111 -c 1 "$S4" > "$T/t" 2>&1
t_grep "time = (index - index0) / rate" '1\.85' "$T/t"
h5dump -A -g /xsens "$S4" > "$T/attrs" 2>&1
t_grep "mvnx_version 4" '"mvnx_version"' "$T/attrs"
t_grep "configuration" 'UpperBody' "$T/attrs"
t_grep "source_format" '"mvnx"' "$T/attrs"
t_grep "rec_date kept" 'Tue Nov 13 05:17:11.827 2018' "$T/attrs"
t_grep "mvn_version" '2019\.0\.0' "$T/attrs"
h5dump "$S4" > "$T/all" 2>&1
t_true "originalFilename not copied" sh -c "! grep -q 'take.mvn' '$T/all'"
t_grep "units of position" 'units' "$T/all"

# rerun on the same file: up to date, file unchanged
cp "$S4" "$T/v4.bak"
t_ok "rerun" "$X" "$V4" "$S4"
t_grep "rerun says up to date" "up to date" "$T_LOG"
t_ok "rerun leaves the file as it was" cmp "$S4" "$T/v4.bak"

# --- every optional element of the v4 sample: units, labels, scales --------
for du in velocity:m/s acceleration:m/s^2 angular_velocity:rad/s \
          angular_acceleration:rad/s^2 foot_contacts:1 \
          sensor_free_acceleration:m/s^2 sensor_magnetic_field:a.u. \
          sensor_orientation:1 joint_angle_xzy:deg joint_angle_ergo:deg \
          center_of_mass:m; do
    d=${du%%:*} u=${du#*:}
    t_grep "v4 $d imported" "^/xsens/$d +Dataset \\{112/Inf" "$T/v4.ls"
    h5dump -A -d "/xsens/$d" "$S4" 2>/dev/null | tr -d '\n' > "$T/a.$d"
    t_grep "v4 $d: units $u" "\"units\".*\\(0\\): \"$(printf '%s' "$u" | sed 's/\^/\\^/')\"" "$T/a.$d"
    t_grep "v4 $d: description" '"description"' "$T/a.$d"
done
t_grep "v4 sensors: 11 x 3" '^/xsens/sensor_free_acceleration +Dataset \{112/Inf, 11, 3\}' "$T/v4.ls"
t_grep "v4 foot contacts: 4" '^/xsens/foot_contacts +Dataset \{112/Inf, 4\}' "$T/v4.ls"
t_grep "v4 ergonomic joints: 4 x 3" '^/xsens/joint_angle_ergo +Dataset \{112/Inf, 4, 3\}' "$T/v4.ls"
h5dump -d /xsens/sensor_names -d /xsens/ergo_joint_names -d /xsens/foot_contact_names -d /xsens/point_names "$S4" > "$T/names" 2>&1
t_grep "sensor labels" '"RightHand"' "$T/names"
t_grep "ergonomic joint labels" '"T8_Head"' "$T/names"
t_grep "foot contact labels" '"LeftFoot_Heel"' "$T/names"
t_grep "segment points" '"Pelvis/jL5S1"' "$T/names"
t_grep "sensor scale attached" 'DATASET [0-9]+ "/xsens/sensor_names"' "$T/a.sensor_orientation"
t_grep "foot contact scale attached" 'DATASET [0-9]+ "/xsens/foot_contact_names"' "$T/a.foot_contacts"
h5dump -w 0 -d /xsens/center_of_mass -s 0,0 -c 1,3 "$S4" > "$T/com" 2>&1
t_grep "centre of mass, frame 0" '31696, -8734, 51804' "$T/com"
h5dump -w 0 -d /xsens/foot_contacts -s 0,0 -c 1,4 "$S4" > "$T/fc" 2>&1
t_grep "foot contacts, frame 0" '1, 1, 1, 1' "$T/fc"
h5dump -w 0 -d /xsens/sensor_free_acceleration -s 0,0,0 -c 1,1,3 "$S4" > "$T/sfa" 2>&1
t_grep "sensor free acceleration, frame 0" '-27436, 163358, -87386' "$T/sfa"
h5dump -m %.9g -w 0 -d /xsens/point_position -s 1,0 -c 1,3 "$S4" > "$T/pt" 2>&1
t_grep "point Pelvis/jL5S1 in the segment frame" '-0\.00022, 0, 0\.11496' "$T/pt"
t_grep "sample_rate 60" '"sample_rate"' "$T/attrs"
t_grep "index_stride 1" '"index_stride"' "$T/attrs"

# --- v3 --------------------------------------------------------------------
S3=$T/v3.h5
t_ok "import v3" "$X" "$V3" "$S3"
h5dump -w 0 -d /xsens/joint_angle -s 2,15,0 -c 1,1,3 "$S3" > "$T/knee" 2>&1
t_grep "v3 jRightKnee at frame 2" '2528243, -10207265, 3179121' "$T/knee"
h5dump -d /xsens/joint_names "$S3" > "$T/jn" 2>&1
t_grep "v3 joints named j*C7Shoulder" 'jRightC7Shoulder' "$T/jn"
h5ls -r "$S3" > "$T/v3.ls" 2>&1
t_grep "v3 npose" '^/xsens/calibration/npose/orientation' "$T/v3.ls"
t_grep "v3 4 frames" '^/xsens/orientation +Dataset \{4/Inf, 23, 4\}' "$T/v3.ls"

# --- CSV made from the v4 file ---------------------------------------------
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
                                gsub(/ +/, ","); print idx "," $0; f = 0 }' "$V4"
} > "$CSV"
SC=$T/csv.h5
t_code 64 "CSV without a frame rate" "$X" "$CSV" "$SC"
t_grep "says how to give the rate" 'xsens2h5\.frame_rate' "$T_LOG"
t_ok "import CSV" "$X" --set xsens2h5.frame_rate=60 "$CSV" "$SC"
dset "$S4" /xsens/orientation > "$T/q.mvnx"
dset "$SC" /xsens/orientation > "$T/q.csv"
t_ok "CSV quaternions equal the MVNX ones" cmp "$T/q.mvnx" "$T/q.csv"
h5ls -r "$SC" > "$T/csv.ls" 2>&1
t_true "CSV: no /xsens/position" sh -c "! grep -q '^/xsens/position' '$T/csv.ls'"
h5dump -A -g /xsens "$SC" > "$T/csv.attrs" 2>&1
t_grep "CSV source_format" '"csv"' "$T/csv.attrs"
t_code 64 "MVNX with a contradicting frame_rate" "$X" --set xsens2h5.frame_rate=100 "$V4" "$T/fr.h5"

# --- export quirks -----------------------------------------------------------
Q=$T/quirks
mkdir -p "$Q"
# markers in frames 10 and 40 (text with an escaped ampersand)
awk '{ print } /<frame .*index="(10|40)" /{ print "<marker>take off &amp; turn</marker>" }' "$V4" > "$Q/marker.mvnx"
t_ok "markers imported" "$X" "$Q/marker.mvnx" "$Q/marker.h5"
h5dump -d /xsens/marker_frame -d /xsens/marker_text "$Q/marker.h5" > "$Q/m" 2>&1
t_grep "marker frames 10 and 40" '\(0\): 10, 40' "$Q/m"
t_grep "marker text unescaped" '"take off & turn"' "$Q/m"
# an export keeping every 4th frame: not gaps; the rate of what is stored
awk '/<frame / { skip = 0 } /<frame .*type="normal"/ { match($0, /index="[0-9]+"/); i = substr($0, RSTART + 7, RLENGTH - 8) + 0; skip = i % 4 != 0 }
     !skip { print } /<\/frame>/ { skip = 0 }' "$V4" > "$Q/stride.mvnx"
t_ok "every 4th frame: accepted" "$X" "$Q/stride.mvnx" "$Q/stride.h5"
t_grep "stride named" 'every 4-th frame was exported: 15 Hz of the 60 Hz' "$T_LOG"
h5dump -a /xsens/index_stride -a /xsens/sample_rate "$Q/stride.h5" > "$Q/s" 2>&1
t_grep "index_stride 4" '\(0\): 4$' "$Q/s"
t_grep "sample_rate 15" '\(0\): 15$' "$Q/s"
h5dump -m %.9g -w 0 -d /xsens/time -s 1 -c 1 "$Q/stride.h5" > "$Q/t" 2>&1
t_grep "time of the 2nd stored frame = 4/60 s" '0\.0666666' "$Q/t"
# frameRate that contradicts the time attribute: warned, both kept
sed 's/frameRate="60"/frameRate="120"/' "$V4" > "$Q/rate.mvnx"
t_ok "frameRate against time: imported" "$X" "$Q/rate.mvnx" "$Q/rate.h5"
t_grep "frameRate against time: warned" 'time attribute advances 60.* not the frameRate 120' "$T_LOG"
h5dump -a /xsens/time_rate "$Q/rate.h5" > "$Q/r" 2>&1
t_grep "time_rate stored" '\(0\): 6[01]' "$Q/r"
# an element xsens2h5 does not know: named, not silently dropped
awk '{ print } /<frame .*type="normal"/ { print "<fingerTrackingLeft>1 2 3</fingerTrackingLeft>" }' "$V4" > "$Q/finger.mvnx"
t_ok "unknown element: imported" "$X" "$Q/finger.mvnx" "$Q/finger.h5"
t_grep "unknown element: named" 'not imported .*fingerTrackingLeft' "$T_LOG"
h5dump -a /xsens/elements_not_imported "$Q/finger.h5" > "$Q/f" 2>&1
t_grep "unknown element: attribute" '"fingerTrackingLeft"' "$Q/f"

# --- SIGKILL during a long streaming import: the session stays as it was ---
LONG=$T/long.mvnx
sh tests/mvnx_repeat.sh "$V4" "$LONG" 6000
cp "$S4" "$T/kill.h5"
cp "$S4" "$T/kill.before"
# the session is the old one, byte for byte, or (killed after its rename)
# the complete new import
old_or_new() {
    cmp -s "$T/kill.h5" "$T/kill.before" && return 0
    h5ls "$T/kill.h5/xsens/orientation" 2>/dev/null | grep -q '{6000/Inf, 23, 4}' &&
        "$BF_BIN/h5check" -q "$T/kill.h5" >/dev/null 2>&1
}
killed=0
# wait_transaction NAME: until NAME's transaction file (.NAME.*.tmp) is
# in $T, at most 5 s
wait_transaction() {
    for i in $(seq 1 500); do
        for f in "$T"/."$1".*.tmp; do [ -e "$f" ] && return 0; done
        sleep 0.01
    done
}
# ("poll": as soon as the transaction file exists, so that at least one
# kill lands while streaming however fast or loaded the machine is)
for wait in poll 0.1 0.25 0.5 0.8; do
    cp "$T/kill.before" "$T/kill.h5"
    "$X" -q --force "$LONG" "$T/kill.h5" 2>/dev/null &
    pid=$!
    if [ $wait = poll ]; then
        wait_transaction kill.h5
    else
        sleep $wait
    fi
    # streaming: the transaction file exists while frames go in
    busy=$(ls -a "$T" | grep -c '^\.kill\.h5\.[0-9a-f]*\.tmp$')
    kill -9 $pid 2>/dev/null && killed=$((killed + busy))
    wait $pid 2>/dev/null
    t_true "killed import ($wait s): the old session or the complete new one" old_or_new
done
t_true "killed while streaming (at least once)" test "$killed" -ge 1
t_ok "the next import completes (and removes the dead one's file)" "$X" -q --force "$LONG" "$T/kill.h5"
t_true "no transaction file left" sh -c "! ls -a '$T' | grep -q '^\.kill\.h5\..*\.tmp\$'"
h5ls "$T/kill.h5/xsens/orientation" > "$T/kill.ls" 2>&1
t_grep "the long import: 6000 frames" '\{6000/Inf, 23, 4\}' "$T/kill.ls"
# a killed import of a new session leaves no session
# (killed as soon as its transaction file exists: the import takes a
# fraction of a second on an idle machine, a fixed delay may miss it)
"$X" -q "$LONG" "$T/newkill.h5" 2>/dev/null &
pid=$!
wait_transaction newkill.h5
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
t_true "killed first import: no session file" test ! -e "$T/newkill.h5"
rm -f "$LONG"

# --- bad recordings: exit 65, message names the file, session untouched ----
B=$T/bad
mkdir -p "$B"
head -c 300000 "$V4" > "$B/truncated.mvnx"
awk '/index="5" tc=/ { f = 1 } f && /<orientation>/ { sub(/<orientation>[^ ]* /, "<orientation>"); f = 0 } { print }' "$V4" > "$B/count.mvnx"
awk '/index="7" tc=/ { f = 1 } f && /<orientation>/ { sub(/<orientation>[^ ]*/, "<orientation>nan"); f = 0 } { print }' "$V4" > "$B/nan.mvnx"
awk '/index="9" tc=/ { f = 1 } f && /<orientation>/ { sub(/<orientation>[^ ]*/, "<orientation>0.900000"); f = 0 } { print }' "$V4" > "$B/nonunit.mvnx"
awk '/<frame / { skip = ($0 ~ /index="(10|11|12|50)" /) } !skip { print } /<\/frame>/ { skip = 0 }' "$V4" > "$B/gaps.mvnx"
awk '/<frame .*type="normal"/ { skip = 1 } !skip { print } /<\/frame>/ { skip = 0 }' "$V4" > "$B/noframes.mvnx"
printf '<?xml version="1.0"?>\n<html><body/></html>\n' > "$B/html.mvnx"
printf '<?xml version="1.0"?>\n<mvnx version="2"><mvnxInfo frameRate="120"/><F v="1 0 0 0 0 0 0"/></mvnx>\n' > "$B/v2.mvnx"
: > "$B/empty.mvnx"
head -c 4096 "$BF_BIN/xsens2h5" > "$B/garbage.mvnx"
{
    printf '<?xml version="1.0"?>\n<!DOCTYPE mvnx [\n<!ENTITY a "lollollollollollollollollollol">\n'
    prev=a
    for e in b c d f g h i j k; do
        printf '<!ENTITY %s "' $e
        for n in 1 2 3 4 5 6 7 8 9 10; do printf '&%s;' $prev; done
        printf '">\n'
        prev=$e
    done
    printf ']>\n<mvnx version="4"><comment>&k;</comment></mvnx>\n'
} > "$B/laughs.mvnx"

cp "$S4" "$T/before.h5"
check_bad() { # file code what
    t_code "$2" "$1 refused" "$X" "$B/$1" "$S4"
    t_grep "$1: message names the file" "$B/$1" "$T_LOG"
    [ -n "$3" ] && t_grep "$1: message says why" "$3" "$T_LOG"
    t_ok "$1: session byte-identical" cmp "$S4" "$T/before.h5"
    t_code "$2" "$1 refused for a new session" "$X" "$B/$1" "$T/new.h5"
    t_true "$1: no new session created" test ! -e "$T/new.h5"
}
check_bad truncated.mvnx 65 'truncated'
check_bad count.mvnx 65 'motion frame index 5: <orientation> has 91 values, expected 92'
check_bad nan.mvnx 65 'motion frame index 7: .*not finite'
check_bad nonunit.mvnx 65 'motion frame index 9: .*not a unit quaternion'
check_bad gaps.mvnx 65 '2 gaps .*10-12 .*50 '
check_bad noframes.mvnx 65 'no motion frames'
check_bad html.mvnx 65 'root element is <html>, not <mvnx>'
check_bad v2.mvnx 65 'MVNX version 2 \(Moven 2008\) is not supported; export version 3 or 4'
check_bad empty.mvnx 65 'empty'
check_bad garbage.mvnx 65 ''
check_bad laughs.mvnx 65 ''
t_code 66 "missing recording" "$X" "$B/nothere.mvnx" "$S4"
t_ok "missing recording: session byte-identical" cmp "$S4" "$T/before.h5"
# not a regular file: refused at once (a FIFO used to block forever)
mkfifo "$T/fifo.mvnx"
t_code 64 "a FIFO as the recording" timeout 10 "$X" "$T/fifo.mvnx" "$S4"
t_grep "... named as one" "'.*fifo.mvnx' is a FIFO \(named pipe\), not a regular file" "$T_LOG"
t_code 64 "a directory as the recording" "$X" "$T" "$S4"
t_code 64 "a FIFO as the config" timeout 10 "$X" --config "$T/fifo.mvnx" "$V4" "$S4"
t_code 64 "a directory as the config" "$X" --config "$T" "$V4" "$S4"
t_grep "... named as one" "config file '.*' is a directory, not a regular file" "$T_LOG"
t_ok "... the session byte-identical" cmp "$S4" "$T/before.h5"

# gaps accepted on request; the time axis keeps the true spacing
t_ok "gaps with allow_gaps" "$X" --set xsens2h5.allow_gaps=true "$B/gaps.mvnx" "$T/gaps.h5"
t_grep "gaps reported" '2 gaps' "$T_LOG"
h5dump -m %.9g -w 0 -d /xsens/time -s 10 -c 1 "$T/gaps.h5" > "$T/gt" 2>&1
t_grep "time after the gap is 13/60 s" '0\.21666' "$T/gt"

# a tighter quaternion norm limit refuses the real file's 6-decimal values?
# no: they are within 2e-6; a limit of 1e-7 must refuse it
t_code 65 "norm limit 1e-7 refuses" "$X" --set xsens2h5.max_quat_norm_error=1e-7 "$V4" "$T/tight.h5"
t_grep "norm limit named" 'not a unit quaternion' "$T_LOG"

t_done
