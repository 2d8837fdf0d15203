#!/bin/sh
# freqresp: the stage on linear test plants (simulated, measured by Eq. 9,
# compared with analytic answers), on the skydiver with the Instructor's
# published PC1, and on bad input.
. tests/lib.sh
F=$BF_BIN/freqresp
Q=$BF_BIN/bfq
D=$(pwd)/tests/data
# near A B TOL: |A - B| <= TOL
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }

# --- linear test plants on a new, empty session ----------------------------
cat > "$T/tf.yaml" <<'YAML'
freqresp:
  amplitudes: [0.3]
  step: {ramp: 0, dt: 0.002, duration: 30}
  plants:
    L: {tf: {num: [24], den: [1, 6, 11, 6]}}
    lag2: {tf: {num: [4], den: [1, 0.8, 4]}}
    integrator: {tf: {num: [1], den: [1, 0]}}
    nmp: {tf: {num: [-1, 1], den: [1, 2, 1]}}
YAML
S=$T/s.h5
t_ok "tf plants on a session that does not exist yet" $F --config "$T/tf.yaml" "$S"
t_grep "margins reported" "GM 7.96 dB \(x2.5\) at 3.32 rad/s, PM 35.4 deg at 2.06 rad/s" "$T_LOG"
t_true "gain margin 7.96 dB" near "$($Q dump "$S" /freqresp/L/margins/gain_margin_db | head -1)" 7.96 0.005
t_true "at 3.32 rad/s" near "$($Q dump "$S" /freqresp/L/margins/w_phase_crossover | head -1)" 3.32 0.005
t_true "phase margin 35.4 deg" near "$($Q dump "$S" /freqresp/L/margins/phase_margin_deg | head -1)" 35.4 0.05
t_true "at 2.06 rad/s" near "$($Q dump "$S" /freqresp/L/margins/w_gain_crossover | head -1)" 2.06 0.005
# worst deviation from the analytic response over the grid, both amplitudes
worst() { # plant awk-expression-for-gain-dB awk-expression-for-phase-deg
    { $Q dump "$S" /freqresp/$1/omega /freqresp/$1/gain_db:row0 /freqresp/$1/phase_deg:row0; } |
    awk -v pi=3.14159265358979 "
        { w = \$1; g = $2; p = $3; dg = \$2 - g; dp = \$3 - p
          if (dg < 0) dg = -dg; if (dp < 0) dp = -dp
          if (dg > mg) mg = dg; if (dp > mp) mp = dp; n++ }
        END { printf \"%d %.3g %.3g\", n, mg, mp }"
}
check_worst() {
    set -- $1
    echo "  $1: $2 points, worst $3 dB, $4 deg"
    [ "$2" = 41 ] && near "$3" 0 0.05 && near "$4" 0 0.5
}
r=$(worst L "20*log(24/sqrt((6-6*w*w)^2+(11*w-w^3)^2))/log(10)" "-(atan2(w,1)+atan2(w,2)+atan2(w,3))*180/pi")
t_true "L matches 24/(s^3+6s^2+11s+6) within 0.05 dB, 0.5 deg" check_worst "L $r"
r=$(worst lag2 "20*log(4/sqrt((4-w*w)^2+(0.8*w)^2))/log(10)" "-atan2(0.8*w,4-w*w)*180/pi")
t_true "second order matches within 0.05 dB, 0.5 deg" check_worst "lag2 $r"
r=$(worst integrator "-20*log(w)/log(10)" "-90")
t_true "integrator: -20 dB/decade, phase -90 deg" check_worst "integrator $r"
r=$(worst nmp "20*log(sqrt(1+w*w)/(1+w*w))/log(10)" "-3*atan2(w,1)*180/pi")
t_true "(1-s)/(s+1)^2: phase unwrapped to -3 atan(w)" check_worst "nmp $r"
t_true "NMP step: undershoot 2/sqrt(e) - 1" near "$($Q dump "$S" /freqresp/nmp/step/undershoot)" 0.21306 0.001
t_true "second-order step: overshoot exp(-pi zeta/sqrt(1-zeta^2))" near "$($Q dump "$S" /freqresp/lag2/step/overshoot)" 0.5266 0.001
t_true "L: 41 frequencies" [ "$($Q dump "$S" /freqresp/L/gain_db:T | wc -l)" = 41 ]
t_true "cost recorded" [ -n "$($Q dump "$S" /freqresp/L/cost/total_sim_seconds)" ]
t_ok "a rerun with the same settings" $F --config "$T/tf.yaml" "$S"
t_grep "says up to date" "up to date" "$T_LOG"
t_ok "multisine and sine on L" $F --config "$T/tf.yaml" --set freqresp.select=[L] --set freqresp.method=both --set freqresp.step.enabled=false --set 'freqresp.omega={min: 0.1, max: 10}' "$S"
t_true "multisine agrees with the sine method on L" [ "$($Q dump "$S" /freqresp/L/multisine/disagree | sort -u | tr -d '\n')" = 0 ]
t_grep "multisine comparison reported" "plant L: multisine agrees with the sine method" "$T_LOG"
t_true "multisine: 21 tones" [ "$($Q dump "$S" /freqresp/L/multisine/omega | wc -l)" = 21 ]
t_ok "kp changes the margins" $F --config "$T/tf.yaml" --set freqresp.select=[L] --set freqresp.method=sine --set freqresp.plants.L.kp=2.5 "$S"
t_true "kp = 2.5 puts L at the stability limit (GM 0 dB)" near "$($Q dump "$S" /freqresp/L/margins/gain_margin_db | head -1)" 0 0.01

# --- bad input ----------------------------------------------------------------
bad() { # code pattern what --set...
    code=$1 pat=$2 what=$3; shift 3
    t_code "$code" "$what" $F --config "$T/tf.yaml" --set freqresp.select=[L] "$@" "$T/bad.h5"
    t_grep "$what: message" "$pat" "$T_LOG"
}
bad 64 "frequency grid is empty" "empty grid" --set 'freqresp.omega=[]'
bad 64 "must be a positive number" "non-positive grid" --set 'freqresp.omega=[1, -2]'
bad 64 "not sorted" "unsorted grid" --set 'freqresp.omega=[1, 0.5, 2]'
bad 64 "amplitude 2 is 0" "zero amplitude" --set 'freqresp.amplitudes=[0.1, 0]'
bad 64 "no plant named 'LL'.*did you mean 'L'" "unknown plant name" --set 'freqresp.select=[LL]'
bad 64 "improper" "improper tf" --set 'freqresp.plants.L.tf.num=[1, 0, 0, 0, 0]'
bad 64 "either 'pattern'.*or 'tf'" "pattern and tf" --set 'freqresp.plants.L.pattern={pc: 1}'
bad 64 "unknown key" "a typo" --set 'freqresp.periodz=3'
t_true "bad input left no session behind" [ ! -e "$T/bad.h5" ]

# --- the skydiver, the Instructor's published PC1 (Table 1) --------------------
# About the demo's hovering neutral pose (the box with knees 25 deg less
# flexed), over the full default range at 4 points per decade and the
# default amplitudes 0.1 and 0.3 rad; once with the full formulation
# (the pelvis counter-rotates to limb motion, model.md 4) and once with the
# paper's (rigid: Newton-Euler on one body of changing inertia; the
# subject's default).
cat > "$T/sky.yaml" <<YAML
freqresp:
  omega: {min: 0.01, max: 100, per_decade: 4}
  step: {duration: 10}
  plants:
    pc1:
      pattern: {file: $D/published_patterns.yaml, name: instructor.PC1, normalize: true}
      neutral: {from: box, edits: [{dof: "*Knee.phi", add: 25}]}
      momentum: full
    pc1_rigid:
      pattern: {file: $D/published_patterns.yaml, name: instructor.PC1, normalize: true}
      neutral: {from: box, edits: [{dof: "*Knee.phi", add: 25}]}
YAML
K=$T/sky.h5
t_ok "the published Instructor PC1 on the skydiver, both formulations" $F --config "$T/sky.yaml" "$K"
# one line per frequency: omega, gain (A = 0.1), gain (A = 0.3), spread, phase
table() {
    $Q dump "$K" /freqresp/$1/omega /freqresp/$1/gain_db:row0 /freqresp/$1/gain_db:row1 \
        /freqresp/$1/linearity/gain_spread_db /freqresp/$1/phase_deg:row0 > "$T/$1.txt"
    sed "s/^/  $1: /" "$T/$1.txt"
}
table pc1_rigid
table pc1
# g PLANT OMEGA [COLUMN]: the value at that grid frequency (default: gain, A = 0.1)
g() { awk -v w="$2" -v c="${3:-2}" '$1 > w * 0.999 && $1 < w * 1.001 { print $c }' "$T/$1.txt"; }
# the paper's Fig. 6 shape, on the paper's formulation
t_true "rigid: flat at low frequency (0.01 to 0.316 rad/s within 1 dB)" near "$(g pc1_rigid 0.01)" "$(g pc1_rigid 0.316228)" 1
t_true "rigid: rolls off by about -20 dB/decade from 1 to 10 rad/s (-12 .. -30)" \
    awk -v a="$(g pc1_rigid 1)" -v b="$(g pc1_rigid 10)" 'BEGIN { exit !(b - a < -12 && b - a > -30) }'
t_true "rigid: the gain keeps falling from 1 to 31.6 rad/s" \
    awk '$1 >= 0.999 && $1 <= 31.7 { if (n++ && $2 > p + 0.01) bad = 1; p = $2 } END { exit bad || n < 7 }' "$T/pc1_rigid.txt"
t_true "rigid: gain independent of amplitude within 0.5 dB up to 31.6 rad/s" \
    awk '$1 <= 31.7 && $4 > m { m = $4 } END { exit !(m < 0.5) }' "$T/pc1_rigid.txt"
# the full formulation: the same plant at low frequency, the kinematic
# counter-rotation -c j w above the notch (+20 dB/decade, 90 deg lead over
# the low-frequency phase); test_dyn checks c against the mass properties
t_true "full: the same low-frequency gain as rigid (0.3 dB)" near "$(g pc1 0.01)" "$(g pc1_rigid 0.01)" 0.3
t_true "full: +20 dB/decade from 10 to 100 rad/s (17 .. 23 dB)" \
    awk -v a="$(g pc1 10)" -v b="$(g pc1 100)" 'BEGIN { exit !(b - a > 17 && b - a < 23) }'
t_true "full: phase at 100 rad/s 90 deg from the low-frequency phase (5 deg)" \
    awk -v a="$(g pc1 0.01 5)" -v b="$(g pc1 100 5)" 'BEGIN { d = b - a + 90; if (d < 0) d = -d; exit !(d < 5) }'
t_true "full: gain independent of amplitude within 0.5 dB" awk '$4 > m { m = $4 } END { exit !(m < 0.5) }' "$T/pc1.txt"
# what was flown is stored: the normalised pattern and the edited neutral
$Q strings "$K" /freqresp/pc1/dof_names > "$T/dofs.txt"
$Q dump "$K" /freqresp/pc1/pattern > "$T/pat.txt"
$Q dump "$K" /freqresp/pc1/neutral_pose > "$T/neu.txt"
t_true "stored pattern has unit norm (normalize: true)" \
    awk '{ s += $1 * $1 } END { d = s - 1; if (d < 0) d = -d; exit !(NR == 45 && d < 1e-7) }' "$T/pat.txt"
t_true "stored pattern: LeftHip.phi / RightHip.phi = 20 / -25 as in Table 1" \
    sh -c "paste -d' ' '$T/dofs.txt' '$T/pat.txt' | awk '\$1 == \"RightHip.phi\" { r = \$2 } \$1 == \"LeftHip.phi\" { l = \$2 } END { d = l / r + 0.8; if (d < 0) d = -d; exit !(d < 1e-7) }'"
t_true "stored neutral: knees at -70 + 25 = -45 deg" \
    sh -c "paste -d' ' '$T/dofs.txt' '$T/neu.txt' | awk '\$1 ~ /Knee.phi/ { d = \$2 + 45 * 3.14159265358979 / 180; if (d < 0) d = -d; if (d > m) m = d; n++ } END { exit !(n == 2 && m < 1e-8) }'"
t_true "the formulation is recorded" [ "$(h5dump -a /freqresp/pc1_rigid/momentum "$K" | grep -c '"rigid"')" = 1 ]

# trim_pattern: a neutral that turns (the right shoulder 3 deg off the
# hovering pose), a plant pattern that cannot trim it (both knees:
# symmetric), trimmed along the Instructor's PC1 instead
cat > "$T/trimwith.yaml" <<YAML
freqresp:
  omega: [1]
  amplitudes: [0.1]
  step: {enabled: false}
  plants:
    knees:
      pattern: {dofs: {RightKnee.phi: 20, LeftKnee.phi: 20}}
      trim_pattern: {file: $D/published_patterns.yaml, name: instructor.PC1, normalize: true}
      neutral: {from: box, edits: [{dof: "*Knee.phi", add: 25}, {dof: RightShoulder.psi, add: 3}]}
    knees_own:
      pattern: {dofs: {RightKnee.phi: 20, LeftKnee.phi: 20}}
      neutral: {from: box, edits: [{dof: "*Knee.phi", add: 25}, {dof: RightShoulder.psi, add: 3}]}
YAML
W=$T/trimwith.h5
t_ok "a plant trimmed along another pattern (trim_pattern)" $F --config "$T/trimwith.yaml" "$W"
t_grep "trimmed with the trim pattern" "plant knees: operating point: the neutral pose turns at .* trimmed to .* with the trim pattern at" "$T_LOG"
t_grep "its own symmetric pattern cannot trim it" "plant knees_own: operating point: no angle of the pattern" "$T_LOG"
t_true "trimmed: residual yaw rate below 1e-3 rad/s" \
    awk -v w="$($Q attr "$W" /freqresp/knees trim_yaw_rate)" 'BEGIN { if (w < 0) w = -w; exit !(w < 1e-3) }'
t_true "the neutral turned: more than 0.01 rad/s" \
    awk -v w="$($Q attr "$W" /freqresp/knees trim_yaw_rate_neutral)" 'BEGIN { if (w < 0) w = -w; exit !(w > 0.01) }'
$Q dump "$W" /freqresp/knees/neutral_pose > "$T/tw_n.txt"
$Q dump "$W" /freqresp/knees/trim_pattern > "$T/tw_t.txt"
$Q dump "$W" /freqresp/knees/operating_pose > "$T/tw_o.txt"
t_true "operating pose = neutral + trim_offset x trim_pattern (1e-7, as printed)" \
    sh -c "paste -d' ' '$T/tw_n.txt' '$T/tw_t.txt' '$T/tw_o.txt' | awk -v a='$($Q attr "$W" /freqresp/knees trim_offset)' '{ d = \$1 + a * \$2 - \$3; if (d < 0) d = -d; if (d > m) m = d } END { exit !(NR == 45 && m < 1e-7 && a != 0) }'"
t_true "no trim_pattern dataset for a plant trimmed along its own" [ "$($Q has "$W" /freqresp/knees_own/trim_pattern; echo $?)" != 0 ]
bad 64 "trim_pattern" "a bad trim_pattern names its key" --set 'freqresp.plants.L={pattern: {pc: 1}, trim_pattern: {pcc: 1}}'
t_true "every run reached periodic steady state" [ "$($Q dump "$K" /freqresp/pc1/steady:T /freqresp/pc1_rigid/steady:T | tr -s ' \n' '\n' | sort -u | tr -d '\n')" = 1 ]
t_true "step response recorded" [ "$($Q dump "$K" /freqresp/pc1/step/time | wc -l)" = 1001 ]
cp "$K" "$T/sky0.h5"
t_code 64 "unknown momentum formulation" $F --config "$T/sky.yaml" --set 'freqresp.plants.pc1.momentum=rigdi' "$K"
t_grep "unknown momentum formulation: message" "momentum.*rigid" "$T_LOG"
t_true "the session is untouched by the bad run" cmp -s "$K" "$T/sky0.h5"
# the files follow schema/freqresp.yaml
mkdir -p "$T/schema" && cp schema/session.yaml schema/freqresp.yaml "$T/schema/"
t_ok "tf session conforms to schema/freqresp.yaml" $BF_BIN/h5check "$S" "$T/schema"
t_ok "skydiver session conforms to schema/freqresp.yaml" $BF_BIN/h5check "$K" "$T/schema"
t_ok "--print-config" $F --print-config
t_grep "the template documents the grid and the plants" "per_decade: 10" "$T_LOG"
t_done
