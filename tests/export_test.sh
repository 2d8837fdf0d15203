#!/bin/sh
# export_test.sh - `export` end to end on three demo-like sessions (the
# demo configs, 3 s each): a Motion-BIDS dataset checked by the official
# BIDS validator, the round trip BIDS -> xsens2h5 -> euler, the OpenSim
# file and the CSV re-read by independent awk parsers, and bad input.
. tests/lib.sh
SY=$BF_BIN/synth
X=$BF_BIN/xsens2h5
EU=$BF_BIN/euler
EX=$BF_BIN/export
V=${BF_BIDS_VALIDATOR:-build/deps/bids-validator/node_modules/bids-validator/bin/bids-validator}
C=configs/demo

# values FILE DATASET: one number per line (row-major), exact
# (a packed recording dataset, int32 with a `decimals` attribute, as the
# values it stands for: stored / 10^decimals, a correctly rounded division,
# so the same double that strtod gives for the printed number)
values() {
    dec=$("$BF_BIN/bfq" attr "$1" "$2" decimals 2>/dev/null) || dec=
    h5dump -d "$2" -y -w 0 -m %.17g -o "$T/values.txt" "$1" >/dev/null 2>&1 &&
        tr ', ' '\n\n' <"$T/values.txt" | grep -v '^$' |
        if [ -n "$dec" ]; then
            LC_ALL=C awk -v d="$dec" 'BEGIN { s = 1; for (i = 0; i < d; i++) s *= 10 }
                { printf "%.17g\n", $1 / s }'
        else
            cat
        fi
}
# names FILE DATASET: one string per line
names() {
    h5dump -d "$2" -y -w 0 -o "$T/names.txt" "$1" >/dev/null 2>&1 &&
        tr ',' '\n' <"$T/names.txt" | grep -o '"[^"]*"' | tr -d '"'
}
# the validator: report facts of DIR into FILE (tests/bids_check.js)
validate() {
    node "$V" --json "$1" >"$T/bv.json" 2>"$T/bv.err"
    node tests/bids_check.js "$T/bv.json" >"$2" 2>>"$T/bv.err"
}
no_temp() { ! ls -A "$1" | grep -q '\.tmp\.'; }

# --- sessions: the three demo configs, 3 s at 240 Hz --------------------
for n in instructor student elite; do
    t_ok "synth $n" "$SY" --config "$C/$n.yaml" --set synth.duration=3 "$T/$n.mvnx"
    t_ok "xsens2h5 $n" "$X" --config "$C/$n.yaml" "$T/$n.mvnx" "$T/$n.h5"
    t_ok "euler $n" "$EU" --config "$C/$n.yaml" "$T/$n.h5"
done
t_ok "pca instructor" "$BF_BIN/pca" --config "$C/instructor.yaml" "$T/instructor.h5"
t_ok "similarity instructor" "$BF_BIN/similarity" --config "$C/instructor.yaml" "$T/instructor.h5"
t_ok "pca student" "$BF_BIN/pca" --config "$C/student.yaml" "$T/student.h5"
cp "$T/instructor.h5" "$T/instructor_before.h5"

values "$T/instructor.h5" /euler/yaw_rate >"$T/yaw.txt"

# --- 1. a Motion-BIDS dataset of the three ------------------------------
DS=$T/ds
t_ok "export bids: a new dataset, with derivatives" "$EX" --config "$C/instructor.yaml" "$T/instructor.h5" --format bids --out "$DS" --set 'export.authors=[bodyflight tests]' --set export.bids.derivatives=true
t_grep "5 analysis tables (euler, pca x3, similarity)" "derivatives/bodyflight: 5 analysis tables" "$T_LOG"
t_true "the session is only read" cmp -s "$T/instructor.h5" "$T/instructor_before.h5"
t_ok "add a second subject, with derivatives" "$EX" --config "$C/student.yaml" "$T/student.h5" --format bids --out "$DS" --set export.bids.add=true --set export.bids.derivatives=true
t_grep "4 analysis tables (no similarity)" "derivatives/bodyflight: 4 analysis tables" "$T_LOG"
t_ok "add a third subject with a session" "$EX" --config "$C/elite.yaml" "$T/elite.h5" --format bids --out "$DS" --set export.bids.add=true --set export.session=tunnel1
t_ok "add a second session of that subject" "$EX" --config "$C/elite.yaml" "$T/elite.h5" --format bids --out "$DS" --set export.bids.add=true --set export.session=tunnel2 --set export.run=2
# a partial suit: the real upper-body MVNX v4 sample as a fourth subject
UB=${BF_TESTDATA:-tests/data}/mvnx/upperbody_v4_60hz.mvnx
t_ok "upper-body sample: import, euler (allow_partial)" sh -c "'$X' -q '$UB' '$T/ub.h5' && '$EU' -q --set euler.allow_partial=true '$T/ub.h5'"
t_ok "add the upper-body recording" "$EX" "$T/ub.h5" --format bids --out "$DS" --set export.bids.add=true --set export.subject=ub
UBC=$DS/sub-ub/motion/sub-ub_task-flight_tracksys-xsens_channels.tsv
t_true "upper body: 74 channels marked bad (8 leg segments x 7, 18 leg DOFs)" [ "$(grep -c '	bad	not measured in the MVN UpperBody configuration$' "$UBC")" = 74 ]
t_grep "upper body: the leg angles are n/a" 'n/a$' "$DS/sub-ub/motion/sub-ub_task-flight_tracksys-xsens_motion.tsv"
B=$DS/sub-instructor/motion/sub-instructor_task-flight_tracksys-xsens
for f in "$DS/dataset_description.json" "$DS/participants.tsv" "$DS/participants.json" "$DS/README" \
         "${B}_motion.tsv" "${B}_channels.tsv" "${B}_channels.json" "${B}_motion.json" \
         "$DS/sub-instructor/sub-instructor_scans.tsv" \
         "$DS/sub-elite/ses-tunnel1/motion/sub-elite_ses-tunnel1_task-flight_tracksys-xsens_motion.tsv" \
         "$DS/sub-elite/ses-tunnel2/motion/sub-elite_ses-tunnel2_task-flight_tracksys-xsens_run-2_channels.tsv"; do
    t_true "written: ${f#"$DS"/}" [ -s "$f" ]
done
t_true "participants.tsv: header and 4 subjects" [ "$(cut -f1 "$DS/participants.tsv" | tr '\n' ' ')" = "participant_id sub-instructor sub-student sub-elite sub-ub " ]
t_grep "participants.tsv: the subject file's stature and mass" '^sub-instructor	1\.8	80$' "$DS/participants.tsv"
t_grep "motion.json: TaskName" '"TaskName": "flight"' "${B}_motion.json"
t_grep "motion.json: SamplingFrequency" '"SamplingFrequency": 240' "${B}_motion.json"
t_grep "motion.json: TrackingSystemName = tracksys" '"TrackingSystemName": "xsens"' "${B}_motion.json"
t_grep "motion.json: Manufacturer" '"Manufacturer": "Xsens"' "${B}_motion.json"
t_grep "motion.json: RecordingDuration 3 s" '"RecordingDuration": 3\.0' "${B}_motion.json"
# MotionChannelCount: every row of _channels.tsv (the latency one too),
# and it is the number of columns of every _motion.tsv row
nch=$(($(wc -l < "${B}_channels.tsv") - 1))
t_grep "motion.json: MotionChannelCount = the channels listed ($nch)" "\"MotionChannelCount\": $nch([^0-9]|$)" "${B}_motion.json"
t_true "motion.tsv: $nch columns in every row" \
    awk -F '\t' -v n="$nch" 'NF != n { bad = 1 } END { exit bad }' "${B}_motion.tsv"
t_grep "channels: header in Motion-BIDS order" '^name	component	type	tracked_point	units' "${B}_channels.tsv"
t_grep "channels: quaternion component naming" '^RightHand_quat_x	quat_x	ORNT	RightHand	n/a' "${B}_channels.tsv"
t_grep "channels: positions in m" '^Head_pos_z	z	POS	Head	m' "${B}_channels.tsv"
t_grep "channels: joint angles in deg, x = phi" '^RightElbow_phi	x	JNTANG	RightElbow	deg' "${B}_channels.tsv"
nch=$(($(wc -l <"${B}_channels.tsv") - 1))
t_true "207 channels: latency + 92 ORNT + 69 POS + 45 JNTANG (got $nch)" [ "$nch" = 207 ]
t_true "motion.tsv: 720 rows of 207 values, no header" [ "$(awk -F '\t' '{ n[NF]++ } END { for (k in n) print k, n[k] }' "${B}_motion.tsv")" = "207 720" ]
t_true "no temporary left in the dataset" no_temp "$DS"
DV=$DS/derivatives/bodyflight
t_grep "derivatives: a derivative dataset" '"DatasetType": "derivative"' "$DV/dataset_description.json"
DB=$DV/sub-instructor/motion/sub-instructor_task-flight_tracksys-xsens
for f in euler_timeseries pca_timeseries pca_patterns pca_components similarity_components; do
    t_true "derivatives: desc-$f .tsv and .json" [ -s "${DB}_desc-$f.tsv" ] && [ -s "${DB}_desc-$f.json" ]
done
t_true "derivatives: student's tables" [ -s "$DV/sub-student/motion/sub-student_task-flight_tracksys-xsens_desc-pca_patterns.tsv" ]
t_true "derivatives: euler table header" [ "$(head -n 1 "${DB}_desc-euler_timeseries.tsv" | cut -f 1-4)" = "time	yaw_rate	heading	angular_velocity.1" ]
t_grep "derivatives: sidecar gives units" '"Units": "rad/s"' "${DB}_desc-euler_timeseries.json"
t_true "derivatives: yaw_rate column exact" sh -c "awk -F '\t' 'NR > 1 { print \$2 }' '${DB}_desc-euler_timeseries.tsv' | paste '$T/yaw.txt' - | awk '\$1 != \$2 + 0 { bad++ } END { exit bad > 0 || NR != 720 }'"
t_true "derivatives: patterns rows are the DOFs" [ "$(cut -f 1 "${DB}_desc-pca_patterns.tsv" | sed -n '1p;14p' | tr '\n' ' ')" = "dof_names RightElbow.phi " ]

# --- 2. the official BIDS validator --------------------------------------
if [ ! -f "$V" ] || ! command -v node >/dev/null 2>&1; then
    t_failmsg "the BIDS validator is not installed at $V (run tests/deps.sh): Motion-BIDS output cannot be validated"
else
    vv=$(node "$V" --version 2>&1)
    t_true "bids-validator runs (version $vv)" [ "$vv" = 1.15.0 ]
    validate "$DS" "$T/bv.txt"
    cp "$T/bv.txt" "$T_LOG"
    t_grep "validator: the dataset has no errors" '^errors 0$' "$T/bv.txt"
    t_grep "validator: it knows the motion datatype" '^datatype motion$' "$T/bv.txt"
    t_grep "validator: four subjects" '^subject ub$' "$T/bv.txt"
    # it inspects motion files: a sidecar without SamplingFrequency and a
    # misnamed motion file are errors
    cp -r "$DS" "$T/ds_bad"
    grep -v SamplingFrequency "${B}_motion.json" \
        >"$T/ds_bad/sub-instructor/motion/sub-instructor_task-flight_tracksys-xsens_motion.json"
    validate "$T/ds_bad" "$T/bv_bad.txt"
    cp "$T/bv_bad.txt" "$T_LOG"
    t_grep "validator: a motion.json without SamplingFrequency is an error" '^error 55 JSON_SCHEMA_VALIDATION_ERROR /sub-instructor/motion/' "$T/bv_bad.txt"
    cp -r "$DS" "$T/ds_bad2"
    mv "$T/ds_bad2/sub-student/motion/sub-student_task-flight_tracksys-xsens_motion.tsv" \
        "$T/ds_bad2/sub-student/motion/sub-student_task-flight_tracksys-xsens_motoin.tsv"
    validate "$T/ds_bad2" "$T/bv_bad2.txt"
    cp "$T/bv_bad2.txt" "$T_LOG"
    t_grep "validator: a misnamed motion file is an error" '^error 1 NOT_INCLUDED .*motoin' "$T/bv_bad2.txt"
fi

# --- 3. round trip: BIDS -> xsens2h5 -> euler ---------------------------
for n in instructor elite; do
    case $n in
        elite) m=$DS/sub-elite/ses-tunnel1/motion/sub-elite_ses-tunnel1_task-flight_tracksys-xsens_motion.tsv ;;
        *) m=${B}_motion.tsv ;;
    esac
    t_ok "$n: import the BIDS recording" "$X" "$m" "$T/${n}_back.h5"
    t_grep "$n: import says Motion-BIDS" "Motion-BIDS, 720 frames at 240 Hz" "$T_LOG"
    t_ok "$n: euler on it" "$EU" "$T/${n}_back.h5"
    for d in /euler/angles /euler/time /euler/yaw_rate /xsens/orientation /xsens/position; do
        values "$T/$n.h5" "$d" >"$T/rt_a.txt"
        values "$T/${n}_back.h5" "$d" >"$T/rt_b.txt"
        t_true "$n: $d identical after the round trip ($(wc -l <"$T/rt_a.txt") values)" \
            sh -c "[ -s '$T/rt_a.txt' ] && cmp -s '$T/rt_a.txt' '$T/rt_b.txt'"
    done
done
# the real MVNX v3 sample: its arm chain is converted to native axes
V3=${BF_TESTDATA:-tests/data}/mvnx/fullbody_v3_240hz_4frames.mvnx
t_ok "v3 sample: import, euler" sh -c "'$X' -q '$V3' '$T/v3.h5' && '$EU' -q '$T/v3.h5'"
t_ok "v3 sample: export bids" "$EX" "$T/v3.h5" --format bids --out "$T/v3ds" --set export.subject=v3
t_ok "v3 sample: import it back, euler" sh -c "'$X' -q '$T/v3ds/sub-v3/motion/sub-v3_task-flight_tracksys-xsens_motion.tsv' '$T/v3b.h5' && '$EU' -q '$T/v3b.h5'"
values "$T/v3.h5" /euler/angles >"$T/rt_a.txt"
values "$T/v3b.h5" /euler/angles >"$T/rt_b.txt"
worst=$(paste "$T/rt_a.txt" "$T/rt_b.txt" | awk '{ d = $1 - $2; if (d < 0) d = -d; if (d > w) w = d; n++ } END { printf "%s %.3g\n", n, w }')
t_true "v3 sample: the 45 angles of 4 frames come back within 1e-14 rad (n, worst: $worst)" \
    awk -v w="$worst" 'BEGIN { split(w, a, " "); exit !(a[1] == 180 && a[2] < 1e-14) }'
# the partial suit comes back as one: euler refuses it, allow_partial
# gives the same angles and the same measured DOFs
t_ok "upper body: import the BIDS recording" "$X" -q "$DS/sub-ub/motion/sub-ub_task-flight_tracksys-xsens_motion.tsv" "$T/ub_back.h5"
t_code 65 "upper body: euler refuses it as it refuses the MVNX" "$EU" "$T/ub_back.h5"
t_grep "upper body: naming the configuration" "configuration is 'UpperBody'" "$T_LOG"
t_ok "upper body: euler allow_partial" "$EU" -q --set euler.allow_partial=true "$T/ub_back.h5"
for d in /euler/angles /euler/dof_valid; do
    values "$T/ub.h5" "$d" >"$T/rt_a.txt"
    values "$T/ub_back.h5" "$d" >"$T/rt_b.txt"
    t_true "upper body: $d identical after the round trip" sh -c "[ -s '$T/rt_a.txt' ] && cmp -s '$T/rt_a.txt' '$T/rt_b.txt'"
done
h5dump -A -g /xsens "$T/instructor_back.h5" >"$T/back_attrs.txt" 2>&1
t_grep "source_format bids" '"bids"' "$T/back_attrs.txt"
t_ok "the re-imported /xsens conforms to the schema" sh -c "'$BF_BIN/h5check' '$T/instructor_back.h5' schema >'$T/h5check.txt' 2>&1; ! grep ': /xsens' '$T/h5check.txt'"
# the JNTANG columns are the angles in degrees, exactly as written
values "$T/instructor.h5" /euler/angles >"$T/rad.txt"
awk -F '\t' '{ for (c = 163; c <= 207; c++) v[c, NR] = $c; n = NR }
    END { for (c = 163; c <= 207; c++) for (r = 1; r <= n; r++) print v[c, r] }' "${B}_motion.tsv" >"$T/deg_bids.txt"
bad=$(paste "$T/rad.txt" "$T/deg_bids.txt" | awk 'BEGIN { k = 180 / atan2(0, -1) }
    { if ($1 * k != $2) bad++; n++ } END { print (n == 45 * 720 ? bad + 0 : "count " n) }')
t_true "JNTANG = /euler/angles x 180/pi exactly (mismatches: $bad)" [ "$bad" = 0 ]

# --- 4. OpenSim storage file, re-read by an awk parser -------------------
t_ok "export opensim" "$EX" "$T/instructor.h5" --format opensim --out "$T/i.mot"
# the parser: header up to endheader (key=value lines), labels, rows
awk -F '\t' -v out="$T/osim" '
    !body && $0 == "endheader" { body = 1; next }
    !body { if (index($0, "=")) { k = substr($0, 1, index($0, "=") - 1); meta[k] = substr($0, index($0, "=") + 1) }
            else if (NR > 1 && $0 != "") ncomment++
            next }
    body == 1 { for (i = 1; i <= NF; i++) lab[i] = $i; nl = NF; body = 2; next }
    { rows++; if (NF != nl) badnf++; for (i = 1; i <= NF; i++) v[i, rows] = $i }
    END {
        print "nRows " meta["nRows"] " " rows > (out ".meta")
        print "nColumns " meta["nColumns"] " " nl > (out ".meta")
        print "inDegrees " meta["inDegrees"] > (out ".meta")
        print "comments " ncomment > (out ".meta")
        print "badnf " badnf + 0 > (out ".meta")
        for (i = 1; i <= nl; i++) print lab[i] > (out ".labels")
        for (r = 1; r <= rows; r++) print v[1, r] > (out ".time")
        for (i = 2; i <= nl; i++) for (r = 1; r <= rows; r++) print v[i, r] > (out ".values")
    }' "$T/i.mot"
t_grep "opensim: nRows 720 (header and rows agree)" '^nRows 720 720$' "$T/osim.meta"
t_grep "opensim: nColumns 46 (time + 45)" '^nColumns 46 46$' "$T/osim.meta"
t_grep "opensim: inDegrees=yes" '^inDegrees yes$' "$T/osim.meta"
t_grep "opensim: every row has 46 values" '^badnf 0$' "$T/osim.meta"
t_grep "opensim: header says the Euler convention" 'Rz\(psi\) Ry\(theta\) Rx\(phi\)' "$T/i.mot"
t_grep "opensim: header says the segment frames" 'X lateral, Y anterior' "$T/i.mot"
t_grep "opensim: header says they are not model coordinates" 'NOT OpenSim model coordinates' "$T/i.mot"
{ echo time; names "$T/instructor.h5" /euler/dof_names | tr . _; } >"$T/osim_labels_want.txt"
t_ok "opensim: labels time, <Joint>_<axis> in DOF order" cmp "$T/osim.labels" "$T/osim_labels_want.txt"
values "$T/instructor.h5" /euler/time >"$T/time.txt"
t_true "opensim: time column = /euler/time exactly" sh -c "paste '$T/time.txt' '$T/osim.time' | awk '\$1 != \$2 { bad++ } END { exit bad > 0 || NR != 720 }'"
bad=$(paste "$T/rad.txt" "$T/osim.values" | awk 'BEGIN { k = 180 / atan2(0, -1) }
    { if ($1 * k != $2) bad++; n++ } END { print (n == 45 * 720 ? bad + 0 : "count " n) }')
t_true "opensim: values = /euler/angles in degrees exactly (mismatches: $bad)" [ "$bad" = 0 ]
t_ok "export opensim with the body attitude" "$EX" "$T/instructor.h5" --format opensim --out "$T/ia.sto" --set export.opensim.attitude=true
t_grep "opensim: attitude columns" '	Body_phi	Body_theta	Body_psi$' "$T/ia.sto"

# --- 5. CSV, re-read -----------------------------------------------------
t_ok "export csv (default /euler/angles)" "$EX" "$T/instructor.h5" --format csv --out "$T/a.csv"
{ echo "time [s]"; names "$T/instructor.h5" /euler/dof_names | sed 's/$/ [rad]/'; } >"$T/csv_want.txt"
head -n 1 "$T/a.csv" | tr ',' '\n' >"$T/csv_header.txt"
t_ok "csv: header = time and the dof_names with units" cmp "$T/csv_header.txt" "$T/csv_want.txt"
awk -F , 'NR > 1 { for (c = 2; c <= NF; c++) v[c, NR] = $c; n = NR }
    END { for (c = 2; c <= 46; c++) for (r = 2; r <= n; r++) print v[c, r] }' "$T/a.csv" >"$T/csv_values.txt"
bad=$(paste "$T/rad.txt" "$T/csv_values.txt" | awk '{ if ($1 != $2 + 0) bad++; n++ } END { print (n == 45 * 720 ? bad + 0 : "count " n) }')
t_true "csv: values = /euler/angles numerically exact (mismatches: $bad)" [ "$bad" = 0 ]
t_ok "export csv of several datasets" "$EX" "$T/instructor.h5" --format csv --out "$T/b.csv" --set 'export.csv.datasets=[/euler/yaw_rate, /euler/attitude, /xsens/orientation]'
t_true "csv: columns yaw_rate, attitude.1..4, orientation.<Segment>.1..4" \
    [ "$(head -n 1 "$T/b.csv" | cut -d , -f 1-3,7,98)" = "time [s],yaw_rate [rad/s],attitude.1 [1],orientation.Pelvis.1 [1],orientation.LeftToe.4 [1]" ]
t_true "csv: yaw_rate column exact" sh -c "awk -F , 'NR > 1 { print \$2 }' '$T/b.csv' | paste '$T/yaw.txt' - | awk '\$1 != \$2 + 0 { bad++ } END { exit bad > 0 || NR != 720 }'"

# --- 6. bad input: a clear error, nothing written ------------------------
t_ok "a session without /euler" "$X" "$T/instructor.mvnx" "$T/noeuler.h5"
t_code 66 "bids: a session without /euler is refused" "$EX" "$T/noeuler.h5" --format bids --out "$T/out_noeuler"
t_grep "the message says to run euler" 'no /euler/angles: run `euler' "$T_LOG"
t_true "nothing written" [ ! -e "$T/out_noeuler" ]
t_code 66 "opensim: a session without /euler is refused" "$EX" "$T/noeuler.h5" --format opensim --out "$T/noeuler.mot"
t_code 66 "csv: a session without /euler is refused" "$EX" "$T/noeuler.h5" --format csv --out "$T/noeuler.csv"
t_true "nothing written (files)" [ ! -e "$T/noeuler.mot" ] && [ ! -e "$T/noeuler.csv" ]
mkdir -p "$T/busy" && echo keep >"$T/busy/notes.txt"
t_code 73 "an output folder with other content is refused" "$EX" "$T/instructor.h5" --format bids --out "$T/busy"
t_grep "the message says so" 'exists and is not empty' "$T_LOG"
t_true "the folder is as it was" [ "$(ls -A "$T/busy")" = notes.txt ]
mkdir -p "$T/empty"
t_ok "an empty output folder is fine" "$EX" "$T/instructor.h5" --format bids --out "$T/empty"
t_code 64 "a subject label that sanitises to nothing" "$EX" "$T/instructor.h5" --format bids --out "$T/out_label" --set 'export.subject=_-_'
t_grep "the message names the key and the rule" 'export.subject.*letters and digits' "$T_LOG"
t_code 64 "a task label that sanitises to nothing" "$EX" "$T/instructor.h5" --format bids --out "$T/out_label" --set 'export.task=.'
t_true "nothing written" [ ! -e "$T/out_label" ]
t_ok "labels keep their letters and digits" "$EX" "$T/instructor.h5" --format bids --out "$T/out_label" --set 'export.subject=Anna-M_01' --set 'export.task=turns (360)'
t_true "sub-AnnaM01, task-turns360" [ -s "$T/out_label/sub-AnnaM01/motion/sub-AnnaM01_task-turns360_tracksys-xsens_motion.tsv" ]
# adding to a dataset made elsewhere: its participants.tsv columns are kept
mkdir -p "$T/other/sub-x" && echo '{"Name": "other", "BIDSVersion": "1.9.0"}' >"$T/other/dataset_description.json"
printf 'participant_id\tage\tmass' >"$T/other/participants.tsv"
t_ok "add to a dataset made elsewhere" "$EX" --config "$C/instructor.yaml" "$T/instructor.h5" --format bids --out "$T/other" --set export.bids.add=true
t_true "its participants.tsv gets our row in its columns" [ "$(cat "$T/other/participants.tsv")" = "$(printf 'participant_id\tage\tmass\nsub-instructor\tn/a\t80')" ]
cp "$DS/participants.tsv" "$T/participants_before.tsv"
t_code 73 "adding a subject that is there already" "$EX" --config "$C/student.yaml" "$T/student.h5" --format bids --out "$DS" --set export.bids.add=true
t_true "the dataset is unchanged" cmp -s "$DS/participants.tsv" "$T/participants_before.tsv"
t_code 73 "adding to a folder that is not a dataset" "$EX" "$T/student.h5" --format bids --out "$T/busy" --set export.bids.add=true
t_code 73 "an existing output file is kept without --force" "$EX" "$T/instructor.h5" --format csv --out "$T/a.csv"
t_ok "and replaced with --force" "$EX" "$T/instructor.h5" --format csv --out "$T/a.csv" --force
t_code 65 "datasets on different time axes" "$EX" "$T/instructor.h5" --format csv --out "$T/c.csv" --set 'export.csv.datasets=[/euler/angles, /xsens/calibration/tpose/orientation]'
t_code 64 "an unknown format" "$EX" "$T/instructor.h5" --format bdis --out "$T/x"
t_grep "did you mean" "did you mean bids" "$T_LOG"
t_code 64 "no --out" "$EX" "$T/instructor.h5" --format csv
# a BIDS recording whose channels lack segments the skeleton needs
cp -r "$DS/sub-student" "$T/partial"
P=$T/partial/motion/sub-student_task-flight_tracksys-xsens
grep -v -E '^(RightHand|LeftFoot)_quat' "${P}_channels.tsv" >"$T/ch.tsv" && mv "$T/ch.tsv" "${P}_channels.tsv"
t_code 65 "import: channels without RightHand and LeftFoot quaternions" "$X" "${P}_motion.tsv" "$T/partial.h5"
t_grep "the message names the missing segments" 'RightHand, LeftFoot' "$T_LOG"
t_true "no session was created" [ ! -e "$T/partial.h5" ]
cp "$T/instructor.h5" "$T/keep.h5"
t_code 65 "import into an existing session" "$X" "${P}_motion.tsv" "$T/keep.h5"
t_true "the session is unchanged" cmp -s "$T/keep.h5" "$T/instructor.h5"
t_true "no temporary left beside the outputs" no_temp "$T"
t_done
