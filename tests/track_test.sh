#!/bin/sh
# track_test.sh - the closed-loop tracking stage: analytic closed loops of
# linear test plants, the paper's Elite Skydiver cases (Eq. 14 vs Eq. 17,
# configs/track/), limits active on a too-fast reference, and bad input
# (missing pattern, negative limit, divergence: nothing written).
. tests/lib.sh
X=$BF_BIN/track
Q=$BF_BIN/bfq
D=${BF_TESTDATA:-tests/data}
PP=$(pwd)/$D/published_patterns.yaml

# a session (any: the cases use published patterns around the box pose)
S0=$T/base.h5
t_ok "make a session" "$BF_BIN/xsens2h5" "$D/mvnx/fullbody_v3_240hz_4frames.mvnx" "$S0"

attr() { "$Q" attr "$1" "$2" "$3"; }
# awk test on numbers: t_awk "what" 'expr using a, b, ...' a=.. b=..
t_awk() {
    what=$1; expr=$2; shift 2
    if awk "$@" "BEGIN { exit !($expr) }" </dev/null; then t_pass; else
        echo "values: $*" > "$T_LOG"; t_failmsg "$what"; fi
}

# --- linear plants: the analytic closed loop -------------------------------
# P control of G = 1/(s+1): K/(s+1+K); step (constant) reference and a sine
# with feed-forward, (kp+kf)/(s+1+kp).  The sampled loop lags one step, so
# its error is O(dt): below 1.2 K dt (step) and 2 (kp+kf) A w dt (sine).
cat > "$T/tf.yaml" <<'EOF'
track:
  cases:
    p_step:
      plant: {tf: {num: [1], den: [1, 1]}}
      reference: {constant: 1}
      dt: 0.001
      duration: 4
      channels:
        u: {kp: 2}
    pf_sine:
      plant: {tf: {num: [1], den: [1, 1]}}
      reference: {sine: {amplitude: 3.5, frequency: 0.2}}
      dt: 0.001
      duration: 10
      channels:
        u: {kp: 2.5, kf: 0.15}
    superposition:
      plant: {tf: {num: [1], den: [1, 1]}}
      reference: {sine: {amplitude: 3.5, frequency: 0.2}}
      dt: 0.001
      duration: 10
      channels:
        p: {kp: 2.5, kf: 1}
        d: {kd: 1}
EOF
S=$T/tf.h5; cp "$S0" "$S"
t_ok "tf cases" "$X" --config "$T/tf.yaml" "$S"
"$Q" dump "$S" /track/p_step/time /track/p_step/yaw_rate > "$T/step.txt"
t_ok "step response matches 2/3 (1 - exp(-3t))" awk '
    { d = $2 - 2 / 3 * (1 - exp(-3 * $1)); if (d < 0) d = -d; if (d > m) m = d }
    END { print "max error", m; exit !(m < 1.2 * 2 * 0.001 && NR == 4001) }' "$T/step.txt"
"$Q" dump "$S" /track/pf_sine/time /track/pf_sine/yaw_rate > "$T/sine.txt"
t_ok "sine response matches (kp+kf)/(s+1+kp)" awk '
    BEGIN { A = 3.5; w = 2 * 3.14159265358979 * 0.2; a = 3.5; b = 2.65 }
    { y = b * A / (a * a + w * w) * (a * sin(w * $1) - w * cos(w * $1) + w * exp(-a * $1))
      d = $2 - y; if (d < 0) d = -d; if (d > m) m = d }
    END { print "max error", m; exit !(m < 2 * b * A * w * 0.001) }' "$T/sine.txt"
rs=$(attr "$S" /track/superposition rms_error)
rp=$(attr "$S" /track/pf_sine rms_error)
t_awk "feed-forward of dref/dt gives exact tracking on 1/(s+1)" \
    's < 2 * 3.5 * 1.2566 * 0.001 && s < 0.05 * p' -v s="$rs" -v p="$rp"

# rerun: up to date; --print-config shows the defaults
t_ok "rerun" "$X" --config "$T/tf.yaml" "$S"
t_grep "up to date" "up to date" "$T_LOG"
t_ok "print-config" "$X" --config "$T/tf.yaml" --print-config
t_grep "sense_lowpass in the template" "sense_lowpass" "$T_LOG"
t_grep "limit in the template" "rate: \.inf" "$T_LOG"

# --- the paper's Elite Skydiver cases ---------------------------------------
# flown in the full formulation (model.md 4), the setting these cases'
# gains were chosen on (configs/track/README.md); the paper's rigid
# formulation below, and tests/paper_test.sh sets the findings against the
# paper's on the demo sessions
S14=$T/e14.h5; S17=$T/e17.h5; cp "$S0" "$S14"; cp "$S0" "$S17"
full="--set track.cases.eq14_paper.momentum=full --set track.cases.eq14_normalised.momentum=full"
t_ok "Eq. 14 cases" "$X" --config configs/track/elite_eq14.yaml $full "$S14"
full="--set track.cases.eq17_paper.momentum=full --set track.cases.eq17_normalised.momentum=full"
t_ok "Eq. 17 cases" "$X" --config configs/track/elite_eq17.yaml $full "$S17"
for v in paper normalised; do
    r14=$(attr "$S14" /track/eq14_$v rms_error); d14=$(attr "$S14" /track/eq14_$v delay)
    r17=$(attr "$S17" /track/eq17_$v rms_error); d17=$(attr "$S17" /track/eq17_$v delay)
    echo "$v: PC1 only rms $r14 delay $d14; superposition rms $r17 delay $d17"
    t_awk "$v: superposition has the smaller RMS error" 'b < a' -v a="$r14" -v b="$r17"
    t_awk "$v: superposition has the smaller delay" \
        'b < a && b > -a && a > 0' -v a="$d14" -v b="$d17"
done
# the paper's formulation of the angular momentum, the subjects' default
S14r=$T/e14r.h5; cp "$S0" "$S14r"
t_ok "Eq. 14 case in the default formulation" "$X" --config configs/track/elite_eq14.yaml "$S14r"
t_true "the default case records momentum rigid" [ "$(attr "$S14r" /track/eq14_normalised momentum)" = rigid ]
t_true "the case asked for full records it" [ "$(attr "$S14" /track/eq14_normalised momentum)" = full ]
t_awk "the formulation changes the flight" 'a != b' \
    -v a="$(attr "$S14" /track/eq14_normalised rms_error)" -v b="$(attr "$S14r" /track/eq14_normalised rms_error)"
# both respect the limits of Eq. 15 on every channel
for s in "$S14:eq14_paper" "$S14:eq14_normalised" "$S17:eq17_paper" "$S17:eq17_normalised"; do
    f=${s%%:*}; c=${s#*:}
    "$Q" dump "$f" /track/$c/metrics/max_abs_alpha /track/$c/metrics/max_abs_alpha_rate > "$T/lim.txt"
    t_ok "$c: |alpha| <= 1.5, |dalpha/dt| <= 3.5" awk '
        { if ($1 > 1.5 + 1e-12 || $2 > 3.5 + 1e-9) bad = 1 } END { exit bad || NR == 0 }' "$T/lim.txt"
    "$Q" dump "$f" /track/$c/alpha_rate:T > "$T/rate.txt"
    t_ok "$c: every recorded rate within the limit" awk '
        { for (i = 1; i <= NF; i++) if ($i > 3.5 + 1e-9 || $i < -3.5 - 1e-9) bad = 1 }
        END { exit bad || NR != 4801 }' "$T/rate.txt"
done
h5ls -r "$S17" > "$T/ls.txt"
t_grep "alpha is channels x time" '^/track/eq17_paper/alpha +Dataset \{2, 4801\}' "$T/ls.txt"
t_grep "yaw rate series" '^/track/eq17_paper/yaw_rate +Dataset \{4801\}' "$T/ls.txt"
t_grep "horizontal position" '^/track/eq17_paper/horizontal_position +Dataset \{4801, 2\}' "$T/ls.txt"

# --- limits active on a reference too fast for them --------------------------
cat > "$T/fast.yaml" <<EOF
track:
  cases:
    fast:
      neutral: box
      reference: {sine: {amplitude: 1.0, frequency: 0.7}}
      duration: 6
      trim: 10
      channels:
        pc1:
          pattern: {file: $PP, name: elite.PC1}
          kp: 5
          kf: 1.28
          limit: {angle: 1.2, rate: 3.5}
EOF
S=$T/fast.h5; cp "$S0" "$S"
t_ok "fast reference" "$X" --config "$T/fast.yaml" "$S"
"$Q" dump "$S" /track/fast/metrics/channel_angle_saturation_fraction \
    /track/fast/metrics/channel_rate_saturation_fraction \
    /track/fast/metrics/max_abs_alpha /track/fast/metrics/max_abs_alpha_rate > "$T/fast.txt"
t_ok "both bounds active, reached, respected" awk '
    { print; exit !($1 > 0.05 && $2 > 0.2 && $3 > 1.2 - 1e-12 && $3 <= 1.2 + 1e-12 &&
                    $4 > 3.5 - 1e-9 && $4 <= 3.5 + 1e-9) }' "$T/fast.txt"
sat=$(attr "$S" /track/fast saturation_fraction)
t_awk "saturated most of the time" 's > 0.5' -v s="$sat"

# --- Eq. 18 synergy channel: k = 0 is the plain switched pair ---------------
# syn K NAME: |a| (PC2 - K PC1) for a < 0, a (PC3 - K PC1) otherwise
syn() {
    cat <<EOF
    syn$2:
      neutral: box
      trim: 10
      duration: 8
      reference: {sine: {amplitude: 0.3, frequency: 0.2}}
      channels:
        s:
          kp: 2
          kf: 1
          limit: {angle: 1.5, rate: 3.5}
          synergy:
            k: $1
            negative: {base: {file: $PP, name: elite.PC2}, extra: {file: $PP, name: elite.PC1}}
            positive: {base: {file: $PP, name: elite.PC3}, extra: {file: $PP, name: elite.PC1}}
EOF
}
{ echo "track:"; echo "  cases:"; syn 0 a; syn 0.8 b; cat <<EOF
    switched:
      neutral: box
      trim: 10
      duration: 8
      reference: {sine: {amplitude: 0.3, frequency: 0.2}}
      channels:
        s:
          kp: 2
          kf: 1
          limit: {angle: 1.5, rate: 3.5}
          pattern: {switch: {negative: {file: $PP, name: elite.PC2}, positive: {file: $PP, name: elite.PC3}}}
EOF
} > "$T/syn.yaml"
S=$T/syn.h5; cp "$S0" "$S"
t_ok "synergy cases" "$X" --config "$T/syn.yaml" "$S"
ra=$(attr "$S" /track/syna rms_error); rb=$(attr "$S" /track/synb rms_error)
rw=$(attr "$S" /track/switched rms_error)
t_awk "synergy k = 0 is the switched pair" 'a == w' -v a="$ra" -v w="$rw"
t_awk "synergy k = 0.8 differs" 'b != w' -v b="$rb" -v w="$rw"

# --- bad input: clear message, nothing written ------------------------------
S=$T/bad.h5; cp "$S0" "$S"; cp "$S" "$T/bad.orig"
bad() { # bad CODE WHAT PATTERN YAML
    code=$1; what=$2; pat=$3
    printf '%s\n' "$4" > "$T/bad.yaml"
    t_code "$code" "$what" "$X" --config "$T/bad.yaml" "$S"
    t_grep "$what: message" "$pat" "$T_LOG"
    t_true "$what: session unchanged" cmp -s "$S" "$T/bad.orig"
}
bad 64 "missing pattern" "elite.PC9" "track:
  cases:
    c:
      neutral: box
      channels:
        pc9: {pattern: {file: $PP, name: elite.PC9}, kp: 1}"
bad 66 "a PC without /pca" "pca" "track:
  cases:
    c:
      neutral: box
      channels:
        pc4: {pattern: {pc: 4}, kp: 1}"
bad 64 "negative limit" "track.cases.c.channels.pc1.limit.rate" "track:
  cases:
    c:
      neutral: box
      channels:
        pc1: {pattern: {file: $PP, name: elite.PC1}, kp: 1, limit: {angle: 1.5, rate: -3.5}}"
bad 65 "unstable loop diverges" "diverged at t = .*max_yaw_rate" "track:
  cases:
    c:
      plant: {tf: {num: [1], den: [1, 1]}}
      reference: {constant: 1}
      duration: 30
      channels:
        u: {kp: -3}"
# (in the full formulation: under the rigid one this loop does not spin up
# but locks into a steady wrong-way turn at -0.87 rad/s with the pattern at
# -6.9 rad, a stable equilibrium of the saturated plant, not a divergence)
bad 65 "skydiver positive feedback spins up" "track.cases.c: .*diverged" "track:
  cases:
    c:
      neutral: box
      momentum: full
      trim: 10
      reference: {constant: 0.5}
      duration: 30
      max_yaw_rate: 3
      channels:
        pc1: {pattern: {file: $PP, name: elite.PC1}, kp: -5}"
bad 64 "pattern on a tf plant" "remove the pattern" "track:
  cases:
    c:
      plant: {tf: {num: [1], den: [1, 1]}}
      channels:
        u: {kp: 1, pattern: {file: $PP, name: elite.PC1}}"
bad 64 "improper tf" "improper|degree" "track:
  cases:
    c:
      plant: {tf: {num: [1, 0, 0], den: [1, 1]}}
      channels:
        u: {kp: 1}"
# nothing configured: says so, exit 0, the session untouched
bad 0 "no cases" "no cases configured .*nothing to do" "track: {}"
bad 66 "recorded reference without /euler" "euler stage" "track:
  cases:
    c:
      neutral: box
      reference: {recorded: {lowpass: 2}}
      channels:
        pc1: {pattern: {file: $PP, name: elite.PC1}, kp: 1}"
bad 64 "typo in a channel" "did you mean 'kp'" "track:
  cases:
    c:
      plant: {tf: {num: [1], den: [1, 1]}}
      channels:
        u: {kpp: 1}"

# --- the written groups follow schema/track.yaml ------------------------------
mkdir -p "$T/schema" && cp schema/session.yaml schema/track.yaml "$T/schema/"
for f in "$T/tf.h5" "$S17" "$T/syn.h5"; do
    "$BF_BIN/h5check" "$f" "$T/schema" > "$T/check.txt" 2>&1
    t_true "$(basename "$f"): /track conforms to schema/track.yaml" \
        sh -c "! grep -qE ': /track(/|:| )' '$T/check.txt'"
done
t_done
