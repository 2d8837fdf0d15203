#!/bin/sh
# synth_test.sh - the generator's up-to-date check (stages/synth.c): the
# provenance comment the MVNX writer records (generator version, seed,
# hash of the settings and of the truth's subject file) is read back with
# the MVNX reader; a rerun with the same inputs leaves the file alone; a
# new seed, a changed truth file or --force regenerates; a file at the
# output that is not an MVNX recording is regenerated, not an error; a bad
# setting is exit 64 and the file already there is kept.  Small on purpose
# (2 s at 60 Hz).
. tests/lib.sh
S=$BF_BIN/synth
C=$(pwd)/configs
cp "$C/subjects/default.yaml" "$T/truth.yaml"
cat > "$T/s.yaml" <<EOF2
subject: $C/subjects/default.yaml
synth:
  subject: truth.yaml
  seed: 3
  duration: 2
  rate: 60
  trim: 10
  air_speed: 50
  turns: {time: 2.0}
  neutral: {from: box, edits: [{dof: "*Knee.phi", add: 25}]}
  turning:
    - pattern: {file: $C/patterns/published.yaml, name: instructor.PC1, normalize: true}
EOF2
R=$T/r.mvnx
sum() { cksum < "$1"; }
t_ok "synth writes the recording" "$S" --config "$T/s.yaml" "$R"
t_grep "the provenance in the header" "<comment>bodyflight synth [^ ]+ seed=3 config-hash=[0-9a-f]{16}</comment>" "$R"
a=$(sum "$R"); touch -d '2000-01-01' "$R"
t_ok "rerun" "$S" --config "$T/s.yaml" "$R"
t_grep "rerun: up to date" "up to date" "$T_LOG"
t_true "rerun: the file is not rewritten" [ "$(find "$R" -newermt '2001-01-01' | wc -l)" = 0 ]
t_ok "a new seed" "$S" --config "$T/s.yaml" --set synth.seed=4 "$R"
t_grep "a new seed: regenerated" "wrote" "$T_LOG"
t_true "a new seed: another recording" [ "$(sum "$R")" != "$a" ]
t_ok "back to seed 3" "$S" -q --config "$T/s.yaml" "$R"
t_true "seed 3 again: the same bytes (deterministic)" [ "$(sum "$R")" = "$a" ]
# the truth's coefficients change, the config does not
sed 's/^  C_yaw: 0.5 /  C_yaw: 0.7 /' "$C/subjects/default.yaml" > "$T/truth.yaml"
t_true "the truth file really changed" sh -c "! cmp -s '$C/subjects/default.yaml' '$T/truth.yaml'"
t_ok "a changed truth" "$S" --config "$T/s.yaml" "$R"
t_grep "a changed truth: regenerated" "wrote" "$T_LOG"
t_true "a changed truth: another recording" [ "$(sum "$R")" != "$a" ]
t_ok "--force" "$S" --force --config "$T/s.yaml" "$R"
t_grep "--force: regenerated" "wrote" "$T_LOG"
# not a recording at the output: regenerated
echo "config-hash= not MVNX" > "$R"
t_ok "a non-MVNX file at the output" "$S" --config "$T/s.yaml" "$R"
t_grep "non-MVNX output: regenerated" "wrote" "$T_LOG"
# bad setting: exit 64 naming the key, the recording kept
b=$(sum "$R")
t_code 64 "a bad setting" "$S" --config "$T/s.yaml" --set synth.rate=5 "$R"
t_grep "a bad setting names the key" "rate" "$T_LOG"
t_true "a bad setting: the recording is kept" [ "$(sum "$R")" = "$b" ]
# turbulence (synth.turbulence): vertical gusts make the fall-rate loop
# work; the same seed gives the same gusts
cat > "$T/g.yaml" <<EOF2
subject: $C/subjects/default.yaml
synth:
  seed: 5
  duration: 6
  rate: 60
  trim: 10
  turns: {time: 60.0}     # one slow turn: the turning hardly changes the fall rate
  neutral: {from: box, edits: [{dof: "*Knee.phi", add: 25}]}
  turning:
    - pattern: {file: $C/patterns/published.yaml, name: instructor.PC1, normalize: true}
  fall_rate:
    pattern: {dofs: {RightKnee.phi: 20, LeftKnee.phi: 20}, normalize: true}
    gain: 1.0
  variability: {amplitude: 0}
EOF2
G=$T/g.mvnx
# the fall-rate channel (the second) RMS angle, from synth -v
fall_rms() { awk '/channel 2: pattern angle/ { print $NF == "rad" ? $(NF - 1) : $NF }' "$T_LOG"; }
t_ok "still air" "$S" -v --force --config "$T/g.yaml" "$G"
still=$(fall_rms)
t_ok "vertical gusts" "$S" -v --force --config "$T/g.yaml" --set 'synth.turbulence={vertical: 1.0}' "$G"
gusty=$(fall_rms); g1=$(sum "$G")
t_true "gusts: the fall-rate loop works harder (RMS $gusty against $still rad)" \
    awk -v a="$gusty" -v b="$still" 'BEGIN { exit !(b > 0 && a > 2 * b) }'
t_ok "the same gusts again" "$S" -q --force --config "$T/g.yaml" --set 'synth.turbulence={vertical: 1.0}' "$G"
t_true "the same seed, the same gusts (same bytes)" [ "$(sum "$G")" = "$g1" ]
t_code 64 "a zero correlation time" "$S" --force --config "$T/g.yaml" --set 'synth.turbulence={vertical: 1, correlation: 0}' "$G"
t_grep "a zero correlation time names the key" "correlation" "$T_LOG"
t_code 64 "negative gusts" "$S" --force --config "$T/g.yaml" --set 'synth.turbulence={horizontal: -1}' "$G"
t_grep "negative gusts name the key" "horizontal" "$T_LOG"
t_done
