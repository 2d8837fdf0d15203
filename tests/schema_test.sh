#!/bin/sh
# schema_test.sh - the real stages write exactly what schema/*.yaml
# declare: real and synthetic recordings go through the stages and h5check
# must find every group conforming (a dataset, attribute or dimension scale
# a stage writes but its schema does not declare, or an input it reads
# that is not in reads:, fails here).  Also: each schema's config:
# documents exactly the keys `STAGE --print-config` prints.
. tests/lib.sh
H=$BF_BIN/h5check
Q=$BF_BIN/bfq
S=schema
D=${BF_TESTDATA:-tests/data}/mvnx
BF_TESTS=${BF_TESTS:-build/tests}

# conforms WHAT FILE [-g /GROUP ...]: h5check finds no problem.
conforms() {
    what=$1 f=$2; shift 2
    t_ok "$what: h5check" "$H" "$@" "$f" $S
    t_grep "$what: conforms" "conforms to the schema" "$T_LOG"
}

# --- 1. the real MVNX v3 sample: xsens2h5 + euler ----------------------
t_ok "xsens2h5 v3 sample" "$BF_BIN/xsens2h5" -q "$D/fullbody_v3_240hz_4frames.mvnx" "$T/v3.h5"
t_ok "euler v3 sample" "$BF_BIN/euler" -q "$T/v3.h5"
conforms "v3 sample" "$T/v3.h5"
# negative control: the same file against a schema that forgets what
# euler writes fails, naming the dataset and the attribute
rm -rf "$T/s_forget" && cp -r $S "$T/s_forget"
sed -i '/path: \/euler\/yaw_rate$/,/meaning/ { /^    attributes:/d; /name: description/d; }' "$T/s_forget/euler.yaml"
t_code 65 "undeclared attribute fails" "$H" "$T/v3.h5" "$T/s_forget"
t_grep "undeclared attribute named" "v3.h5: /euler/yaw_rate: attribute 'description' is not in the schema" "$T_LOG"

# --- 2. the real upper-body MVNX v4 sample, partial euler ---------------
t_ok "xsens2h5 v4 sample" "$BF_BIN/xsens2h5" -q "$D/upperbody_v4_60hz.mvnx" "$T/v4.h5"
t_ok "euler v4 sample (allow_partial)" "$BF_BIN/euler" -q --set euler.allow_partial=true "$T/v4.h5"
conforms "v4 sample" "$T/v4.h5"

# --- 3. a CSV import (no position, no time_ms) and a gapped MVNX --------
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
                                gsub(/ +/, ","); print idx "," $0; f = 0 }' "$D/upperbody_v4_60hz.mvnx"
} > "$CSV"
t_ok "xsens2h5 CSV" "$BF_BIN/xsens2h5" -q --set xsens2h5.frame_rate=60 "$CSV" "$T/csv.h5"
conforms "CSV import" "$T/csv.h5"
awk '/<frame / { skip = ($0 ~ /index="(10|11|12)" /) } !skip { print } /<\/frame>/ { skip = 0 }' \
    "$D/upperbody_v4_60hz.mvnx" > "$T/gaps.mvnx"
t_ok "xsens2h5 gapped MVNX (allow_gaps)" "$BF_BIN/xsens2h5" -q --set xsens2h5.allow_gaps=true "$T/gaps.mvnx" "$T/gaps.h5"
conforms "gapped import (n_missing_frames)" "$T/gaps.h5"

# --- 4. a synthetic full-body recording through every stage -------------
cat > "$T/config.yaml" <<YAML
fit:
  air_speed: 0
  window: 2
  free: [C_yaw, C_roll]
  max_iterations: 3
similarity:
  n: [0, 1, 45]
  trim: 1
dofrank:
  trim: 1
  runs:
    pc1: {component: 1, top: 3}
    head_and_hips: {component: 1, engage: ["Neck.*", "*Hip.*"]}
sim:
  runs:
    recorded: {recorded: true, duration: 2, trim: 1}
    turn:
      program: $(pwd)/configs/programs/eq10_anti_orbit.yaml
      duration: 2
      trim: 1
      record_segments: true
freqresp:
  aero: subject       # the recording spins: its fit is no model to sweep
  omega: [1, 3]
  amplitudes: [0.05]
  periods: 3
  method: both
  trim: 2
  step: {duration: 2}
  plants:
    L: {tf: {num: [24], den: [1, 6, 11, 6]}}
    fall: {pattern: {pc: 1}, output: fall_rate}
track:
  cases:
    tf_step:
      plant: {tf: {num: [1], den: [1, 1]}}
      reference: {constant: 1}
      dt: 0.01
      duration: 2
      channels:
        u: {kp: 2}
    sky:
      description: PC1 tracking a slow sine
      neutral: pca
      reference: {sine: {amplitude: 0.5, frequency: 0.5}}
      duration: 2
      trim: 1
      channels:
        pc1: {pattern: {pc: 1}, kp: 1, limit: {angle: 1}}
YAML
G=$T/gen.h5
t_ok "synthetic MVNX (test_joints)" "$BF_TESTS/test_joints" --write-recording "$T/gen.mvnx" - 2400
t_ok "xsens2h5 synthetic" "$BF_BIN/xsens2h5" -q "$T/gen.mvnx" "$G"
t_ok "euler synthetic" "$BF_BIN/euler" -q "$G"
cp "$G" "$T/gen_rec.h5"
t_ok "euler, time = recorded" "$BF_BIN/euler" -q --set euler.time=recorded "$T/gen_rec.h5"
conforms "euler time = recorded (reads /xsens/time_ms)" "$T/gen_rec.h5"
t_ok "pca synthetic" "$BF_BIN/pca" -q "$G"
t_ok "fit synthetic" "$BF_BIN/fit" -q --config "$T/config.yaml" "$G"
t_ok "similarity synthetic" "$BF_BIN/similarity" -q --config "$T/config.yaml" "$G"
t_ok "dofrank synthetic" "$BF_BIN/dofrank" -q --config "$T/config.yaml" "$G"
t_ok "sim synthetic" "$BF_BIN/sim" -q --config "$T/config.yaml" "$G"
t_ok "freqresp synthetic (tf and skydiver fall-rate plants)" "$BF_BIN/freqresp" -q --config "$T/config.yaml" "$G"
t_ok "track synthetic (tf and skydiver cases)" "$BF_BIN/track" -q --config "$T/config.yaml" "$G"
conforms "synthetic recording, all stages" "$G"
t_grep "all nine groups checked" "\(9 groups, [0-9]+ datasets\)" "$T_LOG"
t_true "the stages after fit flew /fit (aero: auto)" [ "$("$Q" attr "$G" /sim/turn aero)" = fit ]
t_true "a velocity plant writes m/s (schema's unit list)" [ "$("$Q" attr "$G" /freqresp/fall/step/response units)" = m/s ]

# --- 5. the synthetic turning session of test_pca_stages ----------------
# (its /euler and root are written by the fixture, not by the stages:
# only the stages' groups are checked)
P=$T/turn.h5
t_ok "synthetic session (test_pca_stages)" "$BF_TESTS/test_pca_stages" --make-session "$P" 20 240
t_ok "pca" "$BF_BIN/pca" -q "$P"
t_ok "similarity (short)" "$BF_BIN/similarity" -q --set 'similarity.n=[0,1,45]' --set similarity.trim=1 "$P"
t_ok "dofrank (short)" "$BF_BIN/dofrank" -q --config "$T/config.yaml" "$P"
t_ok "sim (recorded and a program)" "$BF_BIN/sim" -q --config "$T/config.yaml" "$P"
conforms "turning session" "$P" -g /pca -g /similarity -g /dofrank -g /sim

# --- 6. config: documents exactly what --print-config prints ------------
# leaves FILE: the dotted leaf keys of a --print-config section (2 spaces
# per level), without the stage's own key; a map written on one line is a
# leaf (`weights: {}`).
leaves() {
    awk '/^ *(#|$)/ { next }
         { match($0, /^ */); d = RLENGTH / 2; line = substr($0, RLENGTH + 1)
           key = line; sub(/:.*/, "", key); path[d] = key
           val = line; sub(/^[^:]*: */, "", val)
           if (d == 0 || val == "") next
           full = path[1]; for (i = 2; i <= d; i++) full = full "." path[i]
           print full }' "$1"
}
for f in $S/*.yaml; do
    stage=$(basename "$f" .yaml)
    [ "$stage" = session ] && continue
    [ -x "$BF_BIN/$stage" ] || { t_failmsg "$f: no stage $BF_BIN/$stage"; continue; }
    "$BF_BIN/$stage" --print-config > "$T/$stage.cfg" 2>"$T_LOG" || { t_failmsg "$stage --print-config"; continue; }
    leaves "$T/$stage.cfg" > "$T/$stage.printed"
    t_true "$stage: --print-config has keys" [ -s "$T/$stage.printed" ]
    "$Q" keys "$f" config > "$T/$stage.documented" 2>/dev/null
    # documented keys as anchored regexes (<x> = one key component)
    sed 's/\./\\./g; s/<[^>]*>/[^.]+/g' "$T/$stage.documented" > "$T/$stage.re"
    undoc=$(while read -r p; do
        echo "$p" | grep -q -x -E -f "$T/$stage.re" || echo "$p"; done < "$T/$stage.printed")
    t_true "$stage: every printed config key is documented in $f (missing:$undoc)" [ -z "$undoc" ]
    # a documented key is printed, has printed keys under it, or lies
    # under a printed leaf (plants: {} documents plants.<plant>.kp)
    stale=$(while read -r d; do
        re=$(echo "$d" | sed 's/\./\\./g; s/<[^>]*>/[^.]+/g')
        grep -q -E "^$re(\.|\$)" "$T/$stage.printed" && continue
        under=0
        while read -r p; do
            case "$d" in "$p".*) under=1 ;; esac
        done < "$T/$stage.printed"
        [ $under = 1 ] || echo "$d"; done < "$T/$stage.documented")
    t_true "$stage: every documented config key is printed by --print-config (stale:$stale)" [ -z "$stale" ]
done
t_done
